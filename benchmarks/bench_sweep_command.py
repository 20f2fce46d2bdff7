"""Wall time of the whole ``tdcim-cosim sweep`` of the shipped stability map, as a user
runs it (issue 15): ``tdcim-cosim sweep experiments/stability_map_1dof.yaml -o NEW -q``
with 2 local workers and on a local Dask cluster of 2 workers, each in a fresh process
into a new folder: imports, the points prepared, the workers (or cluster) started, the
300 points run and stored, the linear edges, the figures, sweep.md. Then the same command
with 2 local workers run again into its folder, as after an interrupt or to redraw the
figures: every point reused, the linear edges read back.

``--baseline REV`` runs the code of git revision REV too (as ``bench_run.py`` does:
exported into a temporary folder, first on ``PYTHONPATH``), interleaved with this
checkout, and prints the min and median of ``--repeat`` runs of each and their ratio.

Usage: ``python benchmarks/bench_sweep_command.py [--repeat R] [--baseline REV]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

from bench_run import export

from tdcim_cosim.paths import EXPERIMENTS

BACKENDS = {"local, 2 workers": ["--workers", "2"], "Dask local, 2 workers": ["--dask-local", "2"]}
AGAIN = "local, 2 workers, run again"
"""The local sweep run again into its folder (its points and linear edges reused)."""
COMMAND = "import sys; from tdcim_cosim.cli import entry; sys.argv[0] = 'tdcim-cosim'; entry()"


def sweep_seconds(options: list[str], folder: str, env: dict[str, str]) -> float:
    """Wall seconds of one whole sweep command into the new ``folder``."""
    path = str(EXPERIMENTS / "stability_map_1dof.yaml")
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", COMMAND, "sweep", path, "-o", folder, "-q",
                    *options], check=True, capture_output=True, env=env,
                   cwd=os.path.dirname(folder))
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--baseline", metavar="REV", help="git revision to time too")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        trees = {"this checkout": os.environ.get("PYTHONPATH", "")}
        if args.baseline:
            trees[args.baseline] = export(args.baseline, tmp)
        times: dict[tuple[str, str], list[float]] = {
            (b, t): [] for b in [*BACKENDS, AGAIN] for t in trees}
        for r in range(args.repeat):
            for b, (backend, options) in enumerate(BACKENDS.items()):
                for t, (tree, pythonpath) in enumerate(trees.items()):
                    env = {**os.environ, "PYTHONPATH": pythonpath}
                    folder = os.path.join(tmp, f"out-{r}-{b}-{t}")
                    times[backend, tree].append(sweep_seconds(options, folder, env))
                    if b == 0:
                        times[AGAIN, tree].append(sweep_seconds(options, folder, env))
    print(f"tdcim-cosim sweep of the stability map (300 points), whole command, wall s, "
          f"min / median of {args.repeat}")
    for backend in [*BACKENDS, AGAIN]:
        cells = [f"{tree} {min(times[backend, tree]):.2f} / "
                 f"{statistics.median(times[backend, tree]):.2f}" for tree in trees]
        line = f"  {backend:<28} " + ", ".join(cells)
        if args.baseline:
            new, old = times[backend, "this checkout"], times[backend, args.baseline]
            line += (f"; this / {args.baseline} {min(new) / min(old):.2f} / "
                     f"{statistics.median(new) / statistics.median(old):.2f}")
        print(line)
    print(f"machine: load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
