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

``--baseline REV`` measures the code of git revision REV too (exported into a temporary
folder and put first on ``PYTHONPATH``; same interpreter, packages and FMU cache),
interleaved with this checkout, and prints each phase of both and their ratio. On a
shared machine, ``--idle`` starts each process only once the CPUs have been idle for a
moment (up to 30 s of waiting; the count of processes that did not get that is printed).

Usage: ``python benchmarks/bench_run.py [--repeat R] [--baseline REV] [--idle]``
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from importlib import metadata
from pathlib import Path

from tdcim_cosim.paths import EXPERIMENTS

ROOT = Path(__file__).resolve().parents[1]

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


def timed_phases(path: str, folder: str, env: dict[str, str]) -> dict[str, float]:
    launch = time.time()
    # run from the results' folder: ``python -c`` puts the working folder first on
    # sys.path, which would hide the baseline behind a checkout there
    out = subprocess.run([sys.executable, "-c", TIMED, path, folder], check=True,
                         capture_output=True, text=True, env=env,
                         cwd=os.path.dirname(folder)).stdout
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


def whole(path: str, folder: str, env: dict[str, str]) -> float:
    command = os.path.join(os.path.dirname(sys.executable), "tdcim-cosim")
    start = time.perf_counter()
    subprocess.run([command, "run", path, "--force", "-q", "-o", folder], check=True,
                   capture_output=True, env=env, cwd=os.path.dirname(folder))
    return time.perf_counter() - start


def export(revision: str, folder: str) -> str:
    """The tree of git ``revision`` unpacked under ``folder`` (the package finds its FMU
    sources beside it); the folder to put on PYTHONPATH."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", revision],
                             check=True, capture_output=True).stdout
    target = os.path.join(folder, "baseline")
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(target, filter="data")
    return target


def busy(seconds: float = 0.3) -> float:
    """Share of the CPUs' time not idle over ``seconds`` (Linux /proc/stat; 0 elsewhere)."""
    def sample() -> tuple[int, int]:
        with open("/proc/stat") as f:
            ticks = [int(v) for v in f.readline().split()[1:]]
        return ticks[3] + ticks[4], sum(ticks)

    try:
        idle0, total0 = sample()
        time.sleep(seconds)
        idle1, total1 = sample()
    except OSError:
        return 0.0
    return 1 - (idle1 - idle0) / max(1, total1 - total0)


def wait_idle(limit: float = 0.1, patience: float = 30.0) -> bool:
    """Wait until the CPUs are less than ``limit`` busy; False if not within ``patience`` s."""
    deadline = time.monotonic() + patience
    while time.monotonic() < deadline:
        if busy() < limit:
            return True
    return False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--baseline", metavar="REV",
                        help="git revision to measure too, interleaved (e.g. main)")
    parser.add_argument("--idle", action="store_true",
                        help="start each process once the CPUs are idle (shared machines)")
    args = parser.parse_args()
    names = ("paper_1dof_coulomb.yaml", "paper_2dof_circle.yaml")
    times: dict[tuple[str, str], dict[str, list[float]]] = {}
    not_idle = 0
    with tempfile.TemporaryDirectory() as folder:
        envs = {"this checkout": {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}}
        if args.baseline:
            envs[args.baseline] = {**envs["this checkout"],
                                   "PYTHONPATH": export(args.baseline, folder)}
        for _ in range(args.repeat):  # interleaved
            for name in names:
                path = str(EXPERIMENTS / name)
                for code, env in envs.items():
                    phases = times.setdefault((name, code), {})
                    not_idle += args.idle and not wait_idle()
                    for phase, s in timed_phases(path, os.path.join(folder, "a"), env).items():
                        phases.setdefault(phase, []).append(s)
                    not_idle += args.idle and not wait_idle()
                    phases.setdefault("whole command", []).append(
                        whole(path, os.path.join(folder, "b"), env))
    report(times, names, list(envs), args.repeat)
    idle = f"; {not_idle} process(es) started on a busy machine" if args.idle else ""
    print(f"machine: load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs{idle}; "
          f"matplotlib {metadata.version('matplotlib')} (3.11 shapes text with libraqm: its "
          "figures cost more CPU than 3.10's); target: the 2-DOF whole command < 1 s")


def report(times: dict, names: tuple[str, ...], codes: list[str], repeat: int) -> None:
    """One table per experiment: min (median) per phase of each code, and the ratio of
    this checkout's min to the baseline's."""
    for name in names:
        print(f"{name}: wall s, min (median) of {repeat} fresh processes")
        print(f"  {'':<22}" + "".join(f" {code[:17]:>17}" for code in codes)
              + ("   ratio" if len(codes) > 1 else ""))
        for phase in times[(name, codes[0])]:
            cells = [times[(name, code)][phase] for code in codes]
            line = "".join(f" {min(v):7.3f} ({statistics.median(v):6.3f})" for v in cells)
            ratio = (f"   {min(cells[0]) / min(cells[1]):5.2f}"
                     if len(codes) > 1 and min(cells[1]) > 0 else "")
            print(f"  {phase:<22}{line}{ratio}")


if __name__ == "__main__":
    main()
