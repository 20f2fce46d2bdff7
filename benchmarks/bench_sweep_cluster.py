"""Sweep throughput on a cluster: points per second on the stability map for a local
process pool, a local Dask cluster and a scheduler with separately started workers
(``dask scheduler`` / ``dask worker`` processes, as tests/dask_cluster.py starts them;
with the advised ``worker-saturation`` 1.0 and with Dask's default 1.1, which keeps one
more task queued per worker), each with 1 and 2 workers, in one run; then the cost of
sending an FMU to the workers.

The points are an even selection of ``experiments/stability_map_1dof.yaml`` (TDC and
TDCIM, 3 s at L = 1 ms; the unstable ones stop early, as in the real sweep), prepared
once (``plan``: the client's part, timed apart). Each backend is started and warmed up
with one point per worker (which also sends the files) before the clock starts, so the
figures are the throughput of running points. Ratios are against the local pool with one
worker.

The shipping cost is the time to register the worker plugin that carries the plant's
FMU (sent through the scheduler to both workers, written to their caches), minus that of
an empty plugin (the round trip), and the same for a 20 MB file (the bandwidth).

Usage: ``python benchmarks/bench_sweep_cluster.py [--points N] [--repeat R]``
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
import tempfile
import time
from pathlib import Path

from tdcim_cosim.experiment.runner import fmu_source
from tdcim_cosim.paths import EXPERIMENTS, PROJECT_ROOT
from tdcim_cosim.sweep.backends import Backend, DaskBackend, LocalBackend
from tdcim_cosim.sweep.dask_files import ShippedFiles
from tdcim_cosim.sweep.engine import Plan, execute, plan
from tdcim_cosim.sweep.files import FileRef
from tdcim_cosim.sweep.points import expand, load_sweep

sys.path.insert(0, str(PROJECT_ROOT / "tests"))
from dask_cluster import Cluster  # noqa: E402 -- the test suite's cluster of processes

MBAR = "controllers[*].params.Mbar"


def _points(n: int) -> tuple:
    """The base experiment and n points of the stability map, evenly spread."""
    base, spec = load_sweep(EXPERIMENTS / "stability_map_1dof.yaml")
    points = expand(spec)
    return base, [points[round(i * (len(points) - 1) / max(1, n - 1))] for i in range(n)]


def _rate(backend: Backend, base, todo: Plan, workers: int) -> float:
    """Points per second of ``todo`` on a started, warmed-up backend."""
    warm = plan(base, [{MBAR: 0.011 + 0.001 * i} for i in range(workers)])
    execute(warm, backend=backend, progress=False)
    start = time.perf_counter()
    results = execute(todo, backend=backend, progress=False)
    seconds = time.perf_counter() - start
    assert all(r.status != "error" for r in results), [r.error for r in results]
    return len(results) / seconds


def _throughputs(base, todo: Plan, root: Path) -> dict[tuple[str, int], float]:
    rates = {}
    for workers in (1, 2):
        with LocalBackend(workers) as backend:
            rates["local pool", workers] = _rate(backend, base, todo, workers)
        with DaskBackend(n_workers=workers) as backend:
            rates["Dask local cluster", workers] = _rate(backend, base, todo, workers)
        for saturation in (1.0, 1.1):  # 1.1: Dask's default, a task queued per worker
            name = "separate workers" + ("" if saturation == 1.0 else f" (sat. {saturation})")
            cluster = Cluster(root / f"cluster{workers}-{saturation}", workers,
                              worker_saturation=saturation)
            try:
                with DaskBackend(cluster.address) as backend:
                    rates[name, workers] = _rate(backend, base, todo, workers)
            finally:
                cluster.close()
    return rates


def _register_seconds(client, data: bytes | None, repeat: int) -> float:
    """Median time [s] to register a plugin carrying ``data`` (made a new file each time
    by a suffix, so the workers write it), or no file when None."""
    times = []
    for i in range(repeat):
        files = {}
        if data is not None:
            content = data + os.urandom(16)
            files = {FileRef("x.fmu", hashlib.sha256(content).hexdigest()): content}
        plugin = ShippedFiles(files)
        name = f"{plugin.name}-bench-{i}"
        start = time.perf_counter()
        client.register_plugin(plugin, name=name)
        times.append(time.perf_counter() - start)
        client.unregister_worker_plugin(name)
    return sorted(times)[len(times) // 2]


def _shipping(fmu: Path, root: Path, repeat: int) -> None:
    from distributed import Client

    cluster = Cluster(root / "shipping", 2)
    try:
        with Client(cluster.address) as client:
            empty = _register_seconds(client, None, repeat)
            one = _register_seconds(client, fmu.read_bytes(), repeat)
            big = _register_seconds(client, os.urandom(20 << 20), repeat)
    finally:
        cluster.close()
    size = fmu.stat().st_size
    print(f"\nshipping to 2 separate workers (median of {repeat}):")
    print(f"  empty plugin (the round trip):     {1e3 * empty:7.1f} ms")
    print(f"  plant FMU ({size / 1e3:5.0f} kB):          {1e3 * one:7.1f} ms "
          f"({1e3 * (one - empty):+.1f} ms for {fmu.name})")
    print(f"  20 MB file:                        {1e3 * big:7.1f} ms "
          f"({20 * 2 / max(big - empty, 1e-9):.0f} MB/s to the two workers)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=48, help="points of the map")
    parser.add_argument("--repeat", type=int, default=5, help="shipping repetitions")
    args = parser.parse_args()
    base, points = _points(args.points)
    start = time.perf_counter()
    todo = plan(base, points)
    print(f"{len(points)} points of the stability map; plan (client) "
          f"{time.perf_counter() - start:.2f} s")
    with tempfile.TemporaryDirectory(prefix="bench-sweep-cluster-") as tmp:
        rates = _throughputs(base, todo, Path(tmp))
        reference = rates["local pool", 1]
        print(f"{'backend':<32} {'workers':>7} {'points/s':>9} {'vs local 1':>10}")
        for (name, workers), rate in rates.items():
            print(f"{name:<32} {workers:>7} {rate:>9.2f} {rate / reference:>9.2f}x")
        for name in ("local pool", "Dask local cluster", "separate workers"):
            print(f"scaling 2 / 1 workers, {name}: {rates[name, 2] / rates[name, 1]:.2f}x")
        _shipping(fmu_source(base.plant)[0], Path(tmp), args.repeat)
        print(f"  (one point takes {1e3 / reference:.0f} ms on one local worker)")


if __name__ == "__main__":
    main()
