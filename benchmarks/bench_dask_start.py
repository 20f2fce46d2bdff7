"""The start of a local Dask cluster, as ``tdcim-cosim sweep --dask-local N`` pays it
(issue 15): a fresh process makes ``DaskBackend(n_workers=N)``, starts it and waits until
its workers run with the sweep's worker module imported; Dask imported in that process
included, as the command imports it.

Workers forked from the forkserver the backend starts as it is made (what it does) against
workers spawned, each importing Dask and the worker module itself (Dask's default, the
baseline), in fresh processes, interleaved, ``--repeat`` rounds: min and median of each,
and their ratio.

Usage: ``python benchmarks/bench_dask_start.py [--workers N ...] [--repeat R]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys

CHILD = r"""
import sys, time
t0 = time.perf_counter()
import tdcim_cosim.sweep.backends as backends
if sys.argv[1] == "spawn":
    backends.forkserver = lambda preload: None  # the baseline: Dask spawns its workers
from tdcim_cosim.sweep.worker import run_points

def main():
    backend = backends.DaskBackend(n_workers=int(sys.argv[2]))
    backend.start(run_points)
    n = backend.workers  # waits for the start: workers up, the module imported there
    elapsed = time.perf_counter() - t0
    assert n == int(sys.argv[2]), n
    print(elapsed)
    backend.close()

if __name__ == "__main__":
    main()
"""


def start_seconds(method: str, workers: int) -> float:
    """Seconds from a fresh process's first import to its cluster's workers running."""
    out = subprocess.run([sys.executable, "-c", CHILD, method, str(workers)],
                         capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeat", type=int, default=5, help="rounds (interleaved)")
    args = parser.parse_args()
    methods = ("forkserver", "spawn")
    times = {(m, n): [] for n in args.workers for m in methods}
    for _ in range(args.repeat):
        for n in args.workers:
            for m in methods:
                times[m, n].append(start_seconds(m, n))
    print(f"local Dask cluster start in a fresh process, {args.repeat} rounds: "
          "min / median [s]")
    for n in args.workers:
        fork, spawn = times["forkserver", n], times["spawn", n]
        print(f"  {n} worker{'s' * (n > 1)}: forked {min(fork):.2f} / "
              f"{statistics.median(fork):.2f}, spawned (baseline) {min(spawn):.2f} / "
              f"{statistics.median(spawn):.2f}; forked / spawned "
              f"{min(fork) / min(spawn):.2f} / "
              f"{statistics.median(fork) / statistics.median(spawn):.2f}")
    print(f"machine: load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
