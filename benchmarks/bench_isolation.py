"""The cost of running each run in a child process (crash containment, issue 10).

Figures, each against a baseline measured in the same run:

* per run: wall-clock and CPU seconds (this process and its children, the running child
  included) of :func:`tdcim_cosim.experiment.runner.run_controller` with
  ``process.isolated`` (the run sent to the child, which is forked at the first run and
  kept; recording in a memory-mapped file, the parent reading it back) against
  :func:`~tdcim_cosim.experiment.runner.run_in_process` (the same run in this process),
  for the paper experiment (2 s, 2001 points), a 20 s and a 0.2 s version of it. The two
  are run alternately, ``--repeat`` times; the median is shown. On a loaded machine the
  wall clock mostly shows the wait for a CPU; the CPU time is the work.
* per experiment: :func:`~tdcim_cosim.experiment.runner.run_experiment` (FMU loaded, every
  controller, the fork of the child included: it is paid once per experiment);
* per command: ``tdcim-cosim run`` of the paper experiment as a subprocess, against
  ``--no-isolation`` (at most 5 times each);
* per FMI call: what the call board (:mod:`tdcim_cosim.master.calls`) adds to the
  per-step calls — the slave's ``do_step`` and a port's ``read``/``write`` against the
  FMU's function called directly (best of ``--repeat`` loops of ``--calls`` calls, CPU
  time), with the closed-loop step time for scale.

Usage: ``python benchmarks/bench_isolation.py [--repeat R] [--calls N]``
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tdcim_cosim.experiment import isolation
from tdcim_cosim.experiment.runner import (
    plant_model,
    run_controller,
    run_experiment,
    run_in_process,
)
from tdcim_cosim.experiment.schema import Experiment, load_experiment
from tdcim_cosim.paths import EXPERIMENTS


def _cpu() -> float:
    """CPU time [s] of this process, of its ended children and of the running child of
    :mod:`~tdcim_cosim.experiment.isolation` (which runs the runs one after another)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime + _child_cpu()


def _child_cpu() -> float:
    """CPU time [s] of the isolation child so far (``/proc/<pid>/schedstat``, ns)."""
    child = isolation.current_child()
    if child is None:
        return 0.0
    try:
        with open(f"/proc/{child.pid}/schedstat") as f:
            return int(f.read().split()[0]) * 1e-9
    except (OSError, ValueError, IndexError):
        return 0.0


def per_run(e: Experiment, repeat: int) -> dict[str, tuple[float, float]]:
    """'in process' / 'isolated' -> (median wall s, median CPU s) of a run of controller 0."""
    inline = e.model_copy(update={"process": e.process.model_copy(update={"isolated": False})})
    times: dict[str, list[tuple[float, float]]] = {"in process": [], "isolated": []}
    with plant_model(e) as model:
        for _ in range(repeat):
            for name, fn, exp in (("in process", run_in_process, inline),
                                  ("isolated", run_controller, e)):
                wall, cpu = time.perf_counter(), _cpu()
                run = fn(exp, 0, model=model)
                times[name].append((time.perf_counter() - wall, _cpu() - cpu))
                assert run.status == "ok", run.failure
    return {name: (statistics.median(t[0] for t in ts), statistics.median(t[1] for t in ts))
            for name, ts in times.items()}


def per_experiment(e: Experiment, repeat: int) -> dict[str, tuple[float, float]]:
    """'in process' / 'isolated' -> (median wall s, median CPU s) of
    :func:`~tdcim_cosim.experiment.runner.run_experiment` (every controller: the runs
    share one child, forked at the first run and ended with the experiment; the FMU
    loaded each time)."""
    inline = e.model_copy(update={"process": e.process.model_copy(update={"isolated": False})})
    times: dict[str, list[tuple[float, float]]] = {"in process": [], "isolated": []}
    for _ in range(repeat):
        for name, exp in (("in process", inline), ("isolated", e)):
            wall, cpu = time.perf_counter(), _cpu()
            result = run_experiment(exp)
            times[name].append((time.perf_counter() - wall, _cpu() - cpu))
            assert result.status == "ok", [r.failure for r in result.runs]
    return {name: (statistics.median(t[0] for t in ts), statistics.median(t[1] for t in ts))
            for name, ts in times.items()}


def per_command(repeat: int) -> dict[str, tuple[float, float]]:
    """'in process' / 'isolated' -> (median wall s, median CPU s) of the whole command
    ``tdcim-cosim run experiments/paper_1dof_coulomb.yaml --force`` (``--no-isolation``
    for in process), run as a subprocess into a temporary folder."""
    times: dict[str, list[tuple[float, float]]] = {"in process": [], "isolated": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            for name, extra in (("in process", ["--no-isolation"]), ("isolated", [])):
                children = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = children.ru_utime + children.ru_stime
                wall = time.perf_counter()
                subprocess.run([sys.executable, "-m", "tdcim_cosim.cli", "run",
                                str(EXPERIMENTS / "paper_1dof_coulomb.yaml"), "--force",
                                "-o", str(Path(tmp) / name.replace(" ", "_")), *extra],
                               check=True, capture_output=True)
                children = resource.getrusage(resource.RUSAGE_CHILDREN)
                times[name].append((time.perf_counter() - wall,
                                    children.ru_utime + children.ru_stime - cpu))
    return {name: (statistics.median(t[0] for t in ts), statistics.median(t[1] for t in ts))
            for name, ts in times.items()}


def per_call(e: Experiment, calls: int, repeat: int) -> list[tuple[str, float, float]]:
    """(call, ns through the slave, ns of the FMU function alone) per kind of call."""
    from tdcim_cosim.experiment.runner import open_fmu
    from tdcim_cosim.master.slave import FMUModel

    model: FMUModel = open_fmu(e.plant)
    slave = model.instantiate("plant")
    slave.setup(start_time=0.0)
    port_in = slave.input_port(["tau"])
    port_out = slave.output_port(["q", "qd"])
    raw_step, h = slave._fmi.do_step, 1e-3
    rows = []
    cases = [("doStep", lambda k: slave.do_step(k * h, h), lambda k: raw_step(k * h, h)),
             ("get (read)", lambda k: port_out.read(), lambda k: port_out._call()),
             ("set (write)", lambda k: port_in.write(), lambda k: port_in._call())]
    for name, through, bare in cases:
        best = {}
        for label, fn in (("slave", through), ("bare", bare)):
            samples = []
            for r in range(repeat):
                base = r * calls
                start = time.process_time()
                for k in range(base, base + calls):
                    fn(k)
                samples.append((time.process_time() - start) / calls * 1e9)
            best[label] = min(samples)
        rows.append((name, best["slave"], best["bare"]))
    slave.close()
    model.close()
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--calls", type=int, default=20000)
    args = parser.parse_args()
    paper = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml")
    print(f"load average {os.getloadavg()[0]:.1f}; median of {args.repeat} runs")
    print(f"{'run':<26}{'clock':<6}{'in process':>12}{'isolated':>12}{'ratio':>8}{'extra':>10}")
    cases = [(f"run, {label}", duration, per_run) for label, duration in
             (("paper 2 s", 2.0), ("20 s", 20.0), ("0.2 s", 0.2))]
    cases += [(f"experiment, {label}", duration, per_experiment) for label, duration in
              (("paper 2 s", 2.0), ("0.2 s", 0.2))]
    cases += [("command `run` paper", None, None)]
    for label, duration, measure in cases:
        if measure is None:
            figures = per_command(min(args.repeat, 5))
        else:
            figures = measure(paper.model_copy(update={"duration": duration}), args.repeat)
        for i, clock in enumerate(("wall", "CPU")):
            inline, isolated = figures["in process"][i], figures["isolated"][i]
            print(f"{label if i == 0 else '':<26}{clock:<6}{inline * 1e3:>10.1f}ms"
                  f"{isolated * 1e3:>10.1f}ms{isolated / inline:>8.3f}"
                  f"{(isolated - inline) * 1e3:>8.1f}ms")
    print(f"\nper FMI call, best of {args.repeat} x {args.calls} calls, CPU time")
    print(f"{'call':<16}{'slave':>10}{'FMU alone':>12}{'board+wrapper':>15}")
    for name, through, bare in per_call(paper, args.calls, args.repeat):
        print(f"{name:<16}{through:>8.0f}ns{bare:>10.0f}ns{through - bare:>13.0f}ns")


if __name__ == "__main__":
    main()
