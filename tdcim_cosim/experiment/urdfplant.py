"""A URDF plant as the user states it: the chain and the FMU's start values.

Shared by ``plant: {urdf: ...}`` in an experiment and ``tdcim-cosim build-fmus --urdf``.
The user's settings are::

    base: base_link                 # optional: the URDF's root
    tip: tool0                      # optional: the end of the chain
    locked: {finger_joint: 0.0}     # moving joints held [rad or m]
    joints:                         # per-joint start values of the FMU's parameters
      shoulder_pan_joint: {tau_c: 8.0, d: 2.0, peak: 1.3, w_stribeck: 0.05,
                           Jm: 1.2e-4, N: 100}
    g: [0, 0, -9.81]                # gravity in the base frame [m/s2]
    m_payload: 0.0                  # point mass at the tip [kg]

(a joints file given with ``--joints`` holds the same keys except base and tip). Joints
not named keep the URDF's ``<dynamics friction damping>`` as tau_c and d, peak 1, no
Stribeck decay, no rotor.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment.urdf import Chain, read_chain
from tdcim_cosim.experiment.urdfmodel import FRICTION_KEYS, ArmOptions, JointSettings

SETTINGS_KEYS = ("base", "tip", "locked", "joints", "g", "m_payload")
_MINIMUM = {"tau_c": 0.0, "d": 0.0, "peak": 1.0, "w_stribeck": 0.0, "Jm": 0.0}


@cache
def cached_chain(urdf: str, base: str | None, tip: str | None,
                 locked: tuple[tuple[str, float], ...]) -> Chain:
    """:func:`read_chain` once per URDF file, base, tip and locked joints."""
    return read_chain(urdf, base=base, tip=tip, locked=dict(locked))


def _number(value: Any, where: str, minimum: float | None = None,
            positive: bool = False) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and positive:
        ok = value > 0
    elif ok and minimum is not None:
        ok = value >= minimum
    if not ok:
        bound = "> 0" if positive else f">= {minimum:g}" if minimum is not None else "finite"
        raise UserError(f"{where}: expected a number {bound}, got {value!r}")
    return float(value)


def joint_settings(spec: Mapping[str, Any] | None, chain: Chain, where: str
                   ) -> dict[str, JointSettings]:
    """Per-joint settings, checked against the chain's joint names and the keys
    :data:`FRICTION_KEYS`; ``where`` names the file and key for errors."""
    out = {}
    names = [j.name for j in chain.joints]
    for name, values in (spec or {}).items():
        if name not in names:
            close = difflib.get_close_matches(str(name), names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f" (joints: {', '.join(names)})"
            raise UserError(f"{where}.{name}: not a moving joint of the chain{hint}")
        if not isinstance(values, Mapping):
            raise UserError(f"{where}.{name}: expected a mapping of {', '.join(FRICTION_KEYS)}")
        for key in values:
            if key not in FRICTION_KEYS:
                raise UserError(f"{where}.{name}.{key}: unknown setting; expected one of "
                                f"{', '.join(FRICTION_KEYS)}")
        checked = {k: _number(v, f"{where}.{name}.{k}", _MINIMUM.get(k), positive=k == "N")
                   for k, v in values.items()}
        out[name] = JointSettings(**checked)
    return out


def arm_options(settings: Mapping[str, Any], chain: Chain, where: str) -> ArmOptions:
    """:class:`ArmOptions` of the user's settings (see the module docstring)."""
    g = settings.get("g", (0.0, 0.0, -9.81))
    if not isinstance(g, (list, tuple)) or len(g) != 3:
        raise UserError(f"{where}.g: expected 3 numbers [m/s2], got {g!r}")
    return ArmOptions(
        joints=joint_settings(settings.get("joints"), chain, f"{where}.joints"),
        g=tuple(_number(x, f"{where}.g") for x in g),
        m_payload=_number(settings.get("m_payload", 0.0), f"{where}.m_payload", 0.0))


def locked_joints(value: Any, where: str) -> tuple[tuple[str, float], ...]:
    """The ``locked`` mapping as sorted (joint, position) pairs."""
    if value is None:
        return ()
    if not isinstance(value, Mapping):
        raise UserError(f"{where}: expected a mapping joint: position, got {value!r}")
    return tuple(sorted((str(k), _number(v, f"{where}.{k}")) for k, v in value.items()))


def read_joints_file(path: Path) -> dict[str, Any]:
    """The settings of a joints file (YAML with keys locked, joints, g, m_payload)."""
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as err:
        raise UserError(f"{path}: cannot read the joints file: {err}".splitlines()[0]) from None
    if not isinstance(data, dict):
        raise UserError(f"{path}: expected a mapping with keys locked, joints, g, m_payload")
    for key in data:
        if key not in ("locked", "joints", "g", "m_payload"):
            raise UserError(f"{path}: {key}: unknown key; expected locked, joints, g, "
                            "m_payload")
    return data
