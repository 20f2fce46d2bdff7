"""Wall time of ``tdcim-cosim run`` on the paper experiments, by phase (issue 15).

For ``paper_1dof_coulomb.yaml`` and ``paper_2dof_circle.yaml``, two measures, each in
fresh processes, interleaved:

* the whole command, ``tdcim-cosim run ... --force -q``, as a user runs it;
* the same command run by ``tdcim_cosim.cli.entry`` in ``python -c`` with a clock on
  the functions that bound its phases (the wall clock, shared with this process):

  - start and imports: from the launch of the process to the experiment file's loading
    (the interpreter, the CLI, the run command's modules);
  - load: the experiment file validated;
  - build check: the built-in FMU found in the cache (``fmu_source``);
  - simulation: ``run_experiment`` (every controller; the build check left out);
  - outputs: the CSVs and summary.json;
  - plots and report: the figures and report.md (what is left of matplotlib's import
    after the simulation, the figures drawn side by side by forked helpers);
  - other: the rest up to the written folder (options, locks, the folder renamed);
  - exit: from the written folder to the end of the process;
  - total (timed): launch to end, the sum of the above.

Each is the min (median) of ``--repeat`` runs. Target: the 2-DOF paper run, plots
included, under a second.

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

TIMED = r"""
import json, sys, time
clock = {}
import tdcim_cosim.experiment.runner as runner
import tdcim_cosim.experiment.schema as schema
import tdcim_cosim.outputs.results as results
from tdcim_cosim import cli

def timed(module, name, key):
    function = getattr(module, name)
    def wrapper(*args, **kwargs):
        start = time.time()
        try:
            return function(*args, **kwargs)
        finally:
            clock.setdefault(key, []).append((start, time.time()))
    setattr(module, name, wrapper)

for module, name in [(schema, "load_experiment"), (runner, "fmu_source"),
                     (runner, "run_experiment"), (results, "_write_data"),
                     (results, "_write_documents"), (results, "write_results")]:
    timed(module, name, name)
sys.argv = ["tdcim-cosim", "run", sys.argv[1], "--force", "-q", "-o", sys.argv[2]]
try:
    cli.entry()
finally:
    print(json.dumps(clock), flush=True)
"""


def timed_phases(path: str, folder: str) -> dict[str, float]:
    launch = time.time()
    out = subprocess.run([sys.executable, "-c", TIMED, path, folder], check=True,
                         capture_output=True, text=True).stdout
    end = time.time()
    clock = json.loads(out.strip().splitlines()[-1])

    def span(key: str) -> float:
        return sum(b - a for a, b in clock[key])

    written = clock["write_results"][0][1]
    phases = {"start and imports": clock["load_experiment"][0][0] - launch,
              "load": span("load_experiment"), "build check": span("fmu_source"),
              "simulation": span("run_experiment") - span("fmu_source"),
              "outputs": span("_write_data"), "plots and report": span("_write_documents")}
    phases["other"] = written - launch - sum(phases.values())
    phases["exit"] = end - written
    phases["total (timed)"] = end - launch
    return phases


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
                for phase, seconds in timed_phases(path, os.path.join(folder, "a")).items():
                    times[name].setdefault(phase, []).append(seconds)
                times[name].setdefault("whole command", []).append(
                    whole(path, os.path.join(folder, "b")))
    for name in names:
        print(f"{name}: wall s, min (median) of {args.repeat} fresh processes")
        for phase, values in times[name].items():
            print(f"  {phase:<22} {min(values):6.3f} ({statistics.median(values):6.3f})")
    print(f"machine: load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs; target: "
          "the 2-DOF whole command < 1 s")


if __name__ == "__main__":
    main()
