"""Sweep throughput (points per second) with 1 and 2 local worker processes.

The same points — the paper's 1-DOF experiment (TDC and TDCIM, 2 s at L = 1 ms, no
friction) over Mbar in a grid of stable values — are evaluated without a store, first
with one worker, then with two; the pools are started (and warmed up with one point per
worker) before the clock starts, so the figures are the simulation throughput. Prints
points/s for each and the ratio (the scaling on this machine); optionally the same on a
local Dask cluster.

Usage: ``python benchmarks/bench_sweep.py [--points N] [--duration S] [--dask]``
"""

from __future__ import annotations

import argparse
import time

from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.paths import EXPERIMENTS
from tdcim_cosim.sweep.backends import Backend, DaskBackend, LocalBackend
from tdcim_cosim.sweep.engine import evaluate
from tdcim_cosim.sweep.overrides import apply_overrides


def _points(n: int) -> list[dict[str, float]]:
    """n distinct stable points: Mbar from 0.2 to 1.2 (TDC and TDCIM both bounded)."""
    return [{"controllers[*].params.Mbar": round(0.2 + i / max(1, n - 1), 6)}
            for i in range(n)]


def _throughput(backend: Backend, base, points) -> float:
    warm = [{"controllers[*].params.Mbar": 0.1 + 0.01 * i} for i in range(backend.workers)]
    evaluate(base, warm, backend=backend, progress=False)
    start = time.perf_counter()
    results = evaluate(base, points, backend=backend, progress=False)
    seconds = time.perf_counter() - start
    assert all(r.status == "ok" for r in results), [r.error for r in results]
    return len(points) / seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=40)
    parser.add_argument("--duration", type=float, default=2.0, help="simulated s per run")
    parser.add_argument("--dask", action="store_true", help="also a local Dask cluster")
    args = parser.parse_args()
    base = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml")
    base = apply_overrides(base, {"plant.parameters.tau_c": 0.0, "duration": args.duration})
    points = _points(args.points)
    rates = {}
    for workers in (1, 2):
        with LocalBackend(workers) as backend:
            rates[workers] = _throughput(backend, base, points)
        print(f"local, {workers} worker(s): {rates[workers]:.2f} points/s "
              f"({2 * args.duration * rates[workers]:.1f} simulated s/s)")
    print(f"scaling 2 workers / 1 worker: {rates[2] / rates[1]:.2f}x")
    if args.dask:
        with DaskBackend(n_workers=2) as backend:
            rate = _throughput(backend, base, points)
        print(f"dask local cluster, 2 workers: {rate:.2f} points/s")


if __name__ == "__main__":
    main()
