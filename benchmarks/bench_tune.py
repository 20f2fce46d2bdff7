"""``tdcim-cosim tune`` of ``experiments/paper_2dof_circle.yaml`` (both controllers, the
coarse and the fine grid) against its ideal: CPU and wall time with 1 and 2 local
workers (issue 15).

The ideal is the C-loop limit (``benchmarks/c_loop_limit.c``, see
``bench_stability_map.py``) of every run the tuning evaluates, summed. The runs are
those :func:`tdcim_cosim.analysis.tuning.tune` hands to the sweep engine, recorded while
it runs. CPU time is the tune's whole (its reference masses and condition checks
included): the parent's plus that of the worker processes and their children. The
machine's speed moves: each tune's ratios are to the ideal measured just after it. Each
round also prints the speed-up the machine itself gives the C loops of the same runs in 2
processes at once (``bench_stability_map.machine_speedup``), the most 2 workers can get.

Usage: ``python benchmarks/bench_tune.py [--grid N] [--repeat R]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from bench_stability_map import (
    _cpu,
    _min_median,
    _server_cpu,
    _workers_cpu,
    ideal_cpu,
    machine_speedup,
)

from tdcim_cosim.analysis import tuning
from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.paths import EXPERIMENTS
from tdcim_cosim.sweep.backends import LocalBackend


def timed_tune(experiment, workers: int, grid: int) -> tuple[float, float, list]:
    """(wall s, CPU s, the (base, points) of every evaluation) of one tune on a fresh
    local backend."""
    calls, evaluate = [], tuning.evaluate

    def recorded(base, points, **kwargs):
        calls.append((base, list(points)))
        return evaluate(base, points, **kwargs)

    tuning.evaluate = recorded
    cpu, server, wall = _cpu(), _server_cpu(), time.perf_counter()
    backend = LocalBackend(workers)
    try:
        tuning.tune(experiment, grid=grid, backend=backend, progress=False)
        cpu = _cpu() - cpu + _workers_cpu(backend) - server
    finally:
        backend.close()
        tuning.evaluate = evaluate
    return time.perf_counter() - wall, cpu, calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=9, help="values per joint (tune --grid)")
    parser.add_argument("--repeat", type=int, default=2,
                        help="rounds (each tune followed by its ideal)")
    args = parser.parse_args()
    experiment = load_experiment(EXPERIMENTS / "paper_2dof_circle.yaml")
    rows: dict[int, list[tuple[float, float, float]]] = {1: [], 2: []}
    speedups = []
    for _ in range(args.repeat):
        for workers in rows:
            wall, cpu, calls = timed_tune(experiment, workers, args.grid)
            ideal = sum(ideal_cpu(base, points)[0] for base, points in calls)  # just after
            rows[workers].append((wall, cpu, ideal))
        speedups.append(machine_speedup(calls))
    ideals = [v[2] for values in rows.values() for v in values]
    runs = sum(len(points) for _, points in calls)
    print(f"tune paper_2dof_circle (grid {args.grid}): {runs} runs; C-loop limit "
          f"{min(ideals):.2f} s CPU (min of {len(ideals)}: "
          f"{', '.join(f'{x:.2f}' for x in ideals)} s); times: min of {args.repeat} rounds")
    print(f"{'':<18} {'wall [s]':>9} {'CPU [s]':>8} {'CPU/ideal':>14} {'wall/ideal':>14}")
    walls = {}
    for workers, values in rows.items():
        wall, cpu = min(v[0] for v in values), min(v[1] for v in values)
        walls[workers] = wall
        print(f"local, {workers} worker{'s' * (workers > 1):<3}   {wall:9.2f} {cpu:8.2f} "
              f"{_min_median([v[1] / v[2] for v in values]):>14} "
              f"{_min_median([v[0] / (v[2] / workers) for v in values]):>14}")
    print("(ratios: to the ideal measured just after each tune; min (median) of "
          f"{args.repeat} rounds)")
    print(f"2 workers / 1 worker (wall): {walls[1] / walls[2]:.2f}x; the C loops of the "
          f"same runs, 2 processes at once / 1: {max(speedups):.2f}x "
          f"({statistics.median(speedups):.2f}x), max (median) of {len(speedups)} rounds: "
          "the machine's own speed-up")
    print(f"machine: load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
