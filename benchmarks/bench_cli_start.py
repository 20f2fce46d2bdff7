"""Start-up time of the command line: ``tdcim-cosim --help``, ``list`` and ``schema``.

Each command runs as a fresh process (``python -m tdcim_cosim.cli ...``) several times and
the median wall time and CPU time (user + system of the child, less sensitive to a loaded
machine) are printed, with the ratio to the baseline of the same run: a bare interpreter
(``python -c pass``). For scale, two more rows: importing numpy alone, and
importing the modules the run path needs (runner, results, plots, sweep outputs), which
is what ``--help`` paid before the commands imported them lazily.

Usage: python benchmarks/bench_cli_start.py [--repeat N]
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import time

HEAVY = ("import tdcim_cosim.experiment.runner, tdcim_cosim.outputs.results, "
         "tdcim_cosim.outputs.plots, tdcim_cosim.sweep.outputs")
CASES = [
    ("python -c pass (baseline)", ["-c", "pass"]),
    ("python -c 'import numpy'", ["-c", "import numpy"]),
    ("tdcim-cosim --help", ["-m", "tdcim_cosim.cli", "--help"]),
    ("tdcim-cosim list", ["-m", "tdcim_cosim.cli", "list"]),
    ("tdcim-cosim schema", ["-m", "tdcim_cosim.cli", "schema"]),
    ("import of the run path (for scale)", ["-c", HEAVY]),
]


def median_seconds(args: list[str], repeat: int) -> tuple[float, float]:
    """Median (wall, CPU) time [s] of ``python ARGS`` over ``repeat`` runs (after one
    warm-up)."""
    wall, cpu = [], []
    for k in range(repeat + 1):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL)
        elapsed = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if k:
            wall.append(elapsed)
            cpu.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(wall), statistics.median(cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    rows = [(name, median_seconds(argv, args.repeat)) for name, argv in CASES]
    base_wall, base_cpu = rows[0][1]
    print(f"{'command':<38} {'wall [s]':>9} {'x base':>7} {'CPU [s]':>8} {'x base':>7}")
    for name, (wall, cpu) in rows:
        print(f"{name:<38} {wall:>9.3f} {wall / base_wall:>7.1f} {cpu:>8.3f} "
              f"{cpu / base_cpu:>7.1f}")


if __name__ == "__main__":
    main()
