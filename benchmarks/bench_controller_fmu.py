"""Microseconds per closed-loop step with the controller as an FMU, in the native and the
Python executor, against the Python controller block, in one run, interleaved (issues 14
and 15).

For each paper experiment (1-DOF link, 2-DOF robot) and controller (TDC, TDCIM), three
systems:

* ``block``: the built-in controller block (``class: tdcim``), as the experiment runs it;
* ``FMU 2`` / ``FMU 3``: the built-in controller FMU, FMI 2 or 3 (``fmu: builtin``), slave
  ``ctrl`` with direct feedthrough: its inputs set and its torque got at t_k with the
  blocks, its doStep after the plant's;

each run by the :class:`~tdcim_cosim.master.execution.Execution` that
:func:`~tdcim_cosim.experiment.runner.run_controller` makes (reference, controller, plant,
recorder, divergence guard), ``mode="native"`` and ``mode="python"``. The executors are
timed over ``Execution.run`` alone (the system built outside the clock), less the time of
a run of SETUP_STEPS steps (the one-off cost of a run), over the extra steps, in process
CPU time (on a shared machine the waiting for a CPU is not counted). The repeats are
interleaved — repeat r runs every variant of every case before repeat r + 1 — and each
figure is min (median) over the repeats. Ratios: python / native of the same system, and
native / native of the block (what the controller FMU costs in the compiled loop). The
last column says whether the native and the Python run recorded the same bits (every
signal).

Usage: ``python benchmarks/bench_controller_fmu.py [--steps N] [--repeat R]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from contextlib import ExitStack

import numpy as np

from tdcim_cosim.experiment.controller_slaves import open_controller_fmu
from tdcim_cosim.experiment.runner import _guard, _signals, describe_system, plant_model
from tdcim_cosim.experiment.schema import Experiment, load_experiment
from tdcim_cosim.master.execution import Execution
from tdcim_cosim.master.observers import Recorder
from tdcim_cosim.paths import EXPERIMENTS

CLOCK = time.process_time
SETUP_STEPS = 10
EXPERIMENTS_RUN = ("paper_1dof_coulomb", "paper_2dof_circle")
SYSTEMS = (("block", None), ("FMU 2", 2), ("FMU 3", 3))
MODES = ("native", "python")


def _experiment(name: str, index: int, version: int | None, steps: int) -> Experiment:
    """Controller ``index`` of experiment ``name`` only (as the controller FMU of FMI
    ``version``, None: the block), ``steps`` steps long."""
    e = load_experiment(EXPERIMENTS / f"{name}.yaml")
    spec = e.controllers[index]
    if version is not None:
        spec = spec.model_copy(update={"fmu": "builtin", "fmi_version": version})
    return e.model_copy(update={"controllers": [spec], "duration": steps * e.step})


def _run(e: Experiment, model, ctrl_model, mode: str, n_steps: int
         ) -> tuple[float, dict[str, np.ndarray]]:
    """(CPU seconds of Execution.run, recorded signals) of one run of ``n_steps``."""
    spec = e.controllers[0]
    trajectory = e.trajectory.build()
    controller = ctrl_model if ctrl_model is not None else spec.make(e.plant.n)
    description = describe_system(e, model, trajectory, controller, spec=spec)
    with description.build(start_time=e.start_time, stop_time=e.start_time + e.duration,
                           algorithm=e.algorithm) as system:
        recorder = Recorder(system, _signals(e, description))
        execution = Execution(system, step=e.step, start_time=e.start_time,
                              observers=[recorder, _guard(e, system, recorder)], mode=mode)
        start = CLOCK()
        outcome = execution.run(n_steps)
        seconds = CLOCK() - start
    assert outcome.status == "ok" and outcome.executor == mode, outcome
    return seconds, recorder.recording().signals


def per_step(e: Experiment, model, ctrl_model, mode: str) -> tuple[float, dict]:
    """(CPU seconds per step less the one-off cost of a run, recorded signals)."""
    short, _ = _run(e, model, ctrl_model, mode, SETUP_STEPS)
    long, signals = _run(e, model, ctrl_model, mode, e.n_steps)
    return (long - short) / (e.n_steps - SETUP_STEPS), signals


def _same_bits(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    with ExitStack() as stack:
        cases = []  # (experiment name, label, system, experiment, plant FMU, controller FMU)
        for name in EXPERIMENTS_RUN:
            labels = [c.label for c in load_experiment(EXPERIMENTS / f"{name}.yaml")
                      .controllers]
            for index, label in enumerate(labels):
                for system, version in SYSTEMS:
                    e = _experiment(name, index, version, args.steps)
                    model = stack.enter_context(plant_model(e))
                    ctrl = None if version is None else stack.enter_context(
                        open_controller_fmu(e.controllers[0], e.plant.n))
                    cases.append((name, label, system, e, model, ctrl))
        for _, _, _, e, model, ctrl in cases:  # first runs: libraries loaded, caches filled
            for mode in MODES:
                _run(e, model, ctrl, mode, SETUP_STEPS)
        times: dict[tuple[int, str], list[float]] = {}
        same: dict[int, bool] = {}
        for _ in range(args.repeat):  # interleaved: every variant of every case per repeat
            for c, (_, _, _, e, model, ctrl) in enumerate(cases):
                signals = {}
                for mode in MODES:
                    seconds, signals[mode] = per_step(e, model, ctrl, mode)
                    times.setdefault((c, mode), []).append(seconds)
                same[c] = same.get(c, True) and _same_bits(signals["native"],
                                                           signals["python"])
    print(f"{args.steps} steps per run, {args.repeat} interleaved repeats; us/step as min "
          "(median); python/native of the same system; native/block = native / native of "
          "the block")
    print(f"{'experiment':<20} {'ctrl':<6} {'system':<6} {'native':>17} {'python':>17} "
          f"{'python/native':>13} {'native/block':>12}  same bits")
    block_native = 0.0
    for c, (name, label, system, *_) in enumerate(cases):
        native, python = (min(times[(c, m)]) for m in MODES)
        if system == "block":
            block_native = native
        cells = [f"{min(times[(c, m)]) * 1e6:7.2f} "
                 f"({statistics.median(times[(c, m)]) * 1e6:7.2f})" for m in MODES]
        print(f"{name:<20} {label:<6} {system:<6} {cells[0]:>17} {cells[1]:>17} "
              f"{python / native:>13.2f} {native / block_native:>12.2f}  {same[c]}")
    print(f"machine: load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after, "
          f"{os.cpu_count()} CPUs; numpy {np.__version__}")


if __name__ == "__main__":
    main()
