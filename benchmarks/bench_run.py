"""Wall time of ``tdcim-cosim run`` on the paper experiments, by phase (issue 15).

For ``paper_1dof_coulomb.yaml`` and ``paper_2dof_circle.yaml``: each phase of a run in a
fresh interpreter (``python -c``, so that the imports are measured as a user meets them):

* imports: what the run command imports before it plots (``tdcim_cosim.commands.run``,
  the experiment schema, the runner, the results writer);
* load and build check: the experiment file validated, the built-in FMU found in the cache;
* simulation: ``run_experiment`` (every controller);
* outputs: CSVs, summary.json, report.md (``write_results`` with no plots);
* plots: the experiment's figures (``write_plots``), matplotlib's import included;
* the whole command, ``tdcim-cosim run ... --force``, in its own process.

Each is the min (median) of ``--repeat`` fresh processes. Target: the 2-DOF paper run,
plots included, under a second.

Usage: ``python benchmarks/bench_run.py [--repeat R]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from tdcim_cosim.paths import EXPERIMENTS

PHASES = r"""
import json, sys, time
t = {}
start = time.perf_counter()
import tdcim_cosim.commands.run
from pathlib import Path
from dataclasses import replace
from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.experiment.runner import fmu_source, run_experiment
from tdcim_cosim.outputs.results import write_results
t["imports"] = time.perf_counter() - start
start = time.perf_counter()
e = load_experiment(sys.argv[1])
fmu_source(e.plant)
t["load and build check"] = time.perf_counter() - start
start = time.perf_counter()
result = run_experiment(e)
t["simulation"] = time.perf_counter() - start
out = Path(sys.argv[2])
no_plots = replace(result, experiment=e.model_copy(update={"outputs": e.outputs.model_copy(
    update={"plots": []})}))
start = time.perf_counter()
write_results(no_plots, out / "a", force=True)
t["outputs"] = time.perf_counter() - start
start = time.perf_counter()
from tdcim_cosim.outputs.plots import write_plots
(out / "b").mkdir(exist_ok=True)
write_plots(result, out / "b", e.outputs.plots)
t["plots"] = time.perf_counter() - start
print(json.dumps(t))
"""


def phases(path: str, folder: str) -> dict[str, float]:
    out = subprocess.run([sys.executable, "-c", PHASES, path, folder], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def whole(path: str, folder: str) -> float:
    command = os.path.join(os.path.dirname(sys.executable), "tdcim-cosim")
    start = time.perf_counter()
    subprocess.run([command, "run", path, "--force", "-q", "-o", folder], check=True,
                   capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    names = ("paper_1dof_coulomb.yaml", "paper_2dof_circle.yaml")
    times: dict[str, dict[str, list[float]]] = {n: {} for n in names}
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(args.repeat):  # interleaved
            for name in names:
                path = str(EXPERIMENTS / name)
                for phase, seconds in phases(path, folder).items():
                    times[name].setdefault(phase, []).append(seconds)
                times[name].setdefault("whole command", []).append(
                    whole(path, os.path.join(folder, "cmd")))
    for name in names:
        print(f"{name}: wall s, min (median) of {args.repeat} fresh processes")
        for phase, values in times[name].items():
            print(f"  {phase:<22} {min(values):6.3f} ({statistics.median(values):6.3f})")
    print(f"machine: load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs; target: "
          "the 2-DOF whole command < 1 s")


if __name__ == "__main__":
    main()
