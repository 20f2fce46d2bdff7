"""Reference trajectories, by the name used in experiment files (``trajectory.type``).

:data:`TRAJECTORIES` maps a name to a :class:`~tdcim_cosim.experiment.trajectories.base.Trajectory`
subclass, or to its import path ``"module:Class"`` (imported when first used). The class
is built with the keyword parameters of the experiment file, validated against the type
hints of its ``__init__``; parameters named in its ``path_parameters`` class attribute
are file names, taken relative to the experiment file.
"""

from __future__ import annotations

import importlib

from tdcim_cosim.experiment.trajectories.base import Trajectory
from tdcim_cosim.experiment.trajectories.circle import CircleTrajectory
from tdcim_cosim.experiment.trajectories.paper_ramp import PaperRamp
from tdcim_cosim.experiment.trajectories.polynomial import Polynomial
from tdcim_cosim.experiment.trajectories.table import Table
from tdcim_cosim.experiment.trajectories.via_points import ViaPoints

TRAJECTORIES: dict[str, type[Trajectory] | str] = {
    "paper_ramp": PaperRamp,
    "polynomial": Polynomial,
    "table": Table,
    "circle": CircleTrajectory,
    "via_points": ViaPoints,
}


def trajectory_class(name: str) -> type[Trajectory]:
    """The trajectory class registered as ``name``.

    Raises
    ------
    ValueError
        when the name is unknown or its class cannot be imported
    """
    try:
        entry = TRAJECTORIES[name]
    except KeyError:
        raise ValueError(f"unknown trajectory type {name!r}; expected one of "
                         f"{sorted(TRAJECTORIES)}") from None
    if isinstance(entry, str):
        module, _, attr = entry.partition(":")
        try:
            entry = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as err:
            raise ValueError(f"trajectory type {name!r}: cannot import {TRAJECTORIES[name]!r}: "
                             f"{err}") from None
    if not (isinstance(entry, type) and issubclass(entry, Trajectory)):
        raise ValueError(f"trajectory type {name!r}: {entry!r} is not a Trajectory subclass")
    return entry


__all__ = ["TRAJECTORIES", "CircleTrajectory", "PaperRamp", "Polynomial", "Table", "Trajectory",
           "ViaPoints", "trajectory_class"]
