"""The linear analysis of :mod:`tdcim_cosim.analysis.linear` for an experiment's controllers.

Each TDC or TDCIM controller of a 1-DOF experiment becomes a :class:`~linear.Loop` with its
own Mbar, KD, KP, estimator, filter and sample period, on the frictionless plant of inertia
M read from the plant FMU along the reference (the smallest value when it varies: the
upper edge is then the most demanding).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

from tdcim_cosim.analysis import linear
from tdcim_cosim.analysis.stability_check import condition_of, reference_masses
from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.schema import ControllerSpec, Experiment


@dataclass(frozen=True)
class LinearCheck:
    """One controller's linear closed loop.

    Attributes
    ----------
    label : str
    loop : linear.Loop
    stable_range : (float, float)
        the stable interval of Mbar / M [1] of the whole loop (KD, KP in it)
    tde_edge : float
        the largest stable Mbar / M [1] of the TDE loop alone (the closed form)
    margins : linear.Margins
        at the controller's Mbar
    stable : bool
        whether the closed loop is stable at the controller's Mbar
    """

    label: str
    loop: linear.Loop
    stable_range: tuple[float, float]
    tde_edge: float
    margins: linear.Margins
    stable: bool


def loop_of(spec: ControllerSpec, experiment: Experiment, M: float) -> linear.Loop | None:
    """The linear loop of one controller on inertia M [kg.m2]; None when it is neither a
    TDC nor a TDCIM."""
    return _loop_of(spec, experiment.step, M)


def _loop_of(spec: ControllerSpec, step: float, M: float) -> linear.Loop | None:
    condition = condition_of(spec.class_)
    if condition is None:
        return None
    controller = spec.make(1)
    return linear.Loop("tdcim" if condition == "theorem1" else "tdc", M=M,
                       Mbar=float(controller.Mbar[0]), KD=float(controller.KD[0]),
                       KP=float(controller.KP[0]), L=controller.period or step,
                       acceleration=controller.acceleration,
                       filter_time_constant=controller.filter_time_constant)


def linear_edge(class_spec: str, params: dict[str, Any], step: float, M: float
                ) -> float | None:
    """The largest stable Mbar / M [1] of a TDC/TDCIM controller given by class and
    parameters (its own Mbar is irrelevant) on inertia M [kg.m2] with the master step
    ``step`` [s]; None for another controller. Tolerance 1e-6."""
    others = {k: v for k, v in params.items() if k != "Mbar"}
    return _linear_edge(class_spec, json.dumps(others, sort_keys=True), step, M)


@lru_cache(maxsize=256)
def _linear_edge(class_spec: str, params_json: str, step: float, M: float) -> float | None:
    params = {**json.loads(params_json), "Mbar": M}  # any Mbar: the edge is searched over
    spec = ControllerSpec.model_validate({"label": "linear", "class": class_spec,
                                          "params": params})
    loop = _loop_of(spec, step, M)
    return None if loop is None else linear.edge(loop, tol=1e-6)


def check_linear(experiment: Experiment, *, interval: float = 0.02,
                 mass_matrix: list[str] | None = None,
                 ratio: float | None = None) -> list[LinearCheck]:
    """The linear analysis of every TDC/TDCIM controller of a 1-DOF experiment, at each
    controller's Mbar or, when given, at Mbar / M = ``ratio``.

    Raises ExperimentError when the plant has more than one joint.
    """
    if experiment.plant.n != 1:
        raise ExperimentError(f"{experiment.source}: --linear: the linear analysis is of a "
                              f"1-DOF plant; {experiment.plant.label} has "
                              f"{experiment.plant.n} joints")
    _, masses = reference_masses(experiment, interval, mass_matrix)
    M = float(masses.min())
    checks = []
    for spec in experiment.controllers:
        loop = loop_of(spec, experiment, M)
        if loop is not None and ratio is not None:
            loop = replace(loop, Mbar=ratio * M)
        if loop is not None:
            checks.append(LinearCheck(spec.label, loop, linear.stable_range(loop),
                                      linear.edge(loop, which=linear.tde_loop),
                                      linear.margins(loop), linear.stable(loop)))
    return checks
