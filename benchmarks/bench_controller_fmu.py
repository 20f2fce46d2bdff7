"""Microseconds per closed-loop step with the controller as an FMU against the Python
controller block (issue 14), in one run.

For each paper experiment (1-DOF link, 2-DOF robot) and controller (TDC, TDCIM),
:func:`tdcim_cosim.experiment.runner.run_controller` is timed with

* the Python controller block (``class: tdcim``), the baseline;
* the built-in controller FMU, FMI 2 and FMI 3 (``fmu: builtin``): the master sets its
  inputs and gets its torque at t_k (direct feedthrough), then doSteps it after the plant.

A run's one-off cost (building the system, instantiating and initialising the FMUs) is
taken out by subtracting the best 10-step run from the best long run. Loops are timed
with the process's CPU time (``time.process_time``): on a shared machine the waiting for
a CPU is not counted. Every
figure is from the best of ``--repeat`` runs; the ratio is to the Python block of the same
experiment and controller; the torques of the runs are checked to be equal.

Usage: ``python benchmarks/bench_controller_fmu.py [--steps N] [--repeat R]``
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from tdcim_cosim.experiment.runner import run_controller
from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.paths import EXPERIMENTS

VARIANTS = (("Python block", None), ("FMU, FMI 2", 2), ("FMU, FMI 3", 3))


def _experiment(name: str, index: int, version: int | None, steps: int):
    experiment = load_experiment(EXPERIMENTS / f"{name}.yaml")
    spec = experiment.controllers[index]
    if version is not None:
        spec = spec.model_copy(update={"fmu": "builtin", "fmi_version": version})
    return experiment.model_copy(update={"controllers": [spec],
                                         "duration": steps * experiment.step})


def _cpu(experiment) -> tuple[float, object]:
    t = time.process_time()
    run = run_controller(experiment, 0)
    return time.process_time() - t, run


def per_step_us(name: str, index: int, version: int | None, steps: int, repeat: int
                ) -> tuple[float, np.ndarray]:
    """Best CPU time per step [us] (less a 10-step run) and the torques of the run."""
    long, short = (_experiment(name, index, version, s) for s in (steps, 10))
    _cpu(short)  # builds the FMUs once
    best_long, best_short, tau = float("inf"), float("inf"), None
    for _ in range(repeat):
        t_long, run = _cpu(long)
        assert run.status == "ok", run.failure
        best_long = min(best_long, t_long)
        best_short = min(best_short, _cpu(short)[0])
        tau = run.recording.signals["tau"]
    return (best_long - best_short) / (steps - 10) * 1e6, tau


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"steps per run: {args.steps}, best of {args.repeat}, load average "
          f"{os.getloadavg()[0]:.1f}")
    print(f"{'experiment':<22}{'controller':<11}{'variant':<14}{'us/step':>9}{'ratio':>8}")
    for name in ("paper_1dof_coulomb", "paper_2dof_circle"):
        labels = [c.label for c in load_experiment(EXPERIMENTS / f"{name}.yaml").controllers]
        for index, label in enumerate(labels):
            base, base_tau = None, None
            for variant, version in VARIANTS:
                us, tau = per_step_us(name, index, version, args.steps, args.repeat)
                if base is None:
                    base, base_tau = us, tau
                same = "" if np.array_equal(tau, base_tau) else "  (torques differ!)"
                print(f"{name:<22}{label:<11}{variant:<14}{us:>9.1f}{us / base:>8.2f}{same}")


if __name__ == "__main__":
    main()
