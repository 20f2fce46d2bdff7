"""The sufficient stability conditions of the paper along an experiment's reference.

For every TDC or TDCIM controller of the experiment, M(q) is read from the plant FMU at
the reference configurations (:mod:`tdcim_cosim.analysis.mass_matrix`) and the condition of
:mod:`tdcim_cosim.analysis.stability` is evaluated there: Theorem 1 for TDCIM, the classical
||I - M^-1 Mbar|| < 1 for TDC.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.analysis.mass_matrix import mass_matrices
from tdcim_cosim.analysis.stability import Theorem1Report, along
from tdcim_cosim.controllers.base import as_diagonal
from tdcim_cosim.controllers.registry import resolve_controller
from tdcim_cosim.controllers.tdc import TDC
from tdcim_cosim.controllers.tdcim import TDCIM
from tdcim_cosim.experiment.schema import Experiment

Condition = Literal["theorem1", "tdc"]


@dataclass(frozen=True)
class ControllerCheck:
    """The condition for one controller along the reference.

    Attributes
    ----------
    label : str
    condition : {'theorem1', 'tdc'}
        Theorem 1 (TDCIM) or ||I - M^-1 Mbar|| < 1 (TDC)
    Mbar : ndarray, shape (n,)
        diagonal of Mbar [kg.m2]
    report : Theorem1Report
        the evaluation at every sampled time
    """

    label: str
    condition: Condition
    Mbar: NDArray[np.float64]
    report: Theorem1Report

    @property
    def holds(self) -> bool:
        return condition_holds(self.report, self.condition)

    @property
    def worst_norm(self) -> float:
        """The largest norm that must stay below 1, at the worst point."""
        if self.condition == "theorem1":
            return max(max(p.norm_A, p.norm_B) for p in self.report.points)
        return max(p.norm_tdc for p in self.report.points)

    @property
    def t_worst(self) -> float:
        """Time [s] of the worst point."""
        if self.condition == "theorem1":
            return self.report.t_worst
        return float(self.report.times[int(np.argmax([p.norm_tdc for p in self.report.points]))])


def check_experiment(experiment: Experiment, *, interval: float = 0.02,
                     mass_matrix: Sequence[str] | None = None) -> list[ControllerCheck]:
    """Evaluate the condition of each TDC/TDCIM controller every ``interval`` [s] of the
    reference; other controllers are left out. ``mass_matrix`` names the plant's M(q)
    outputs when it is not a built-in plant."""
    n = experiment.plant.n
    specs = [(c, condition_of(c.class_)) for c in experiment.controllers]
    specs = [(c, cond) for c, cond in specs if cond is not None]
    if not specs:
        return []
    times, masses = reference_masses(experiment, interval, mass_matrix)
    checks = []
    for spec, condition in specs:
        Mbar = as_diagonal(spec.params["Mbar"], n, f"{spec.label}.Mbar")
        checks.append(ControllerCheck(spec.label, condition, Mbar, along(times, masses, Mbar)))
    return checks


def reference_masses(experiment: Experiment, interval: float,
                     mass_matrix: Sequence[str] | None = None
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(times [s], M(q_d(t)) [kg.m2]): the reference sampled every ``interval`` [s] over the
    experiment, end included, and the plant's mass matrix there, shape (K, n, n)."""
    t0 = experiment.start_time
    times = np.arange(t0, t0 + experiment.duration + 0.5 * interval, interval)
    return times, mass_matrices(experiment, times, mass_matrix)


def condition_holds(report: Theorem1Report, condition: Condition) -> bool:
    """Whether the sufficient condition ``condition`` holds at every point of ``report``."""
    return report.tdcim_holds if condition == "theorem1" else report.tdc_holds


def condition_of(class_spec: str | None) -> Condition | None:
    """Which sufficient condition applies to a controller class: 'theorem1' for TDCIM and
    its subclasses, 'tdc' for TDC, None for others (and for a controller FMU file)."""
    if class_spec is None:
        return None
    cls = resolve_controller(class_spec)
    if issubclass(cls, TDCIM):
        return "theorem1"
    if issubclass(cls, TDC):
        return "tdc"
    return None
