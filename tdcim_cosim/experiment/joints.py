"""Revolute and prismatic joints: the SI unit of each plant port and the unit figures are
shown in, per joint.

A revolute joint takes a torque [N.m] and moves by an angle [rad]; a prismatic joint takes
a force [N] and moves by a length [m]. Errors are shown in deg for a revolute joint and in
mm for a prismatic one (metrics, plots, report; summary.json says which per joint).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np

JointType = Literal["revolute", "prismatic"]

SI_UNITS: dict[str, dict[str, str]] = {
    "revolute": {"tau": "N.m", "q": "rad", "qd": "rad/s", "qdd": "rad/s2", "tau_f": "N.m"},
    "prismatic": {"tau": "N", "q": "m", "qd": "m/s", "qdd": "m/s2", "tau_f": "N"},
}
"""Joint type -> plant port -> SI unit of the port's variable."""
_REFERENCE = {"q_d": "q", "qd_d": "qd", "qdd_d": "qdd"}

SHOWN: dict[str, tuple[str, float]] = {"revolute": ("deg", 180.0 / math.pi),
                                       "prismatic": ("mm", 1e3)}
"""Joint type -> (unit errors and positions are shown in, factor from SI)."""


def port_units(types: Sequence[str], port: str) -> list[str] | None:
    """The SI unit of each joint's variable of plant port ``port`` (None for ``mode``)."""
    if port not in SI_UNITS["revolute"]:
        return None
    return [SI_UNITS[t][port] for t in types]


def block_units(types: Sequence[str]) -> dict[str, str]:
    """SI unit of each port of the reference and controller blocks; a port whose joints
    differ in type has none (its connections' units are checked per variable on the
    plant's side)."""
    units = {}
    for port in [*SI_UNITS["revolute"], *_REFERENCE]:
        kinds = {SI_UNITS[t][_REFERENCE.get(port, port)] for t in types}
        if len(kinds) == 1:
            units[port] = kinds.pop()
    return units


def shown(types: Sequence[str]) -> tuple[list[str], np.ndarray]:
    """(unit, factor from SI) per joint of errors and positions as shown."""
    return [SHOWN[t][0] for t in types], np.array([SHOWN[t][1] for t in types])


def effort_units(types: Sequence[str]) -> list[str]:
    """The unit of each joint's torque or force: N.m or N."""
    return [SI_UNITS[t]["tau"] for t in types]


def joint_type_of(unit) -> str:
    """``prismatic`` for a unit of length (a position in m, mm), else ``revolute``."""
    return "prismatic" if unit is not None and unit.exponents[:3] == (0, 1, 0) else "revolute"
