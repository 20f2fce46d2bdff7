"""Whether the plant really starts where the reference does (``initial_state:
from_reference``).

Setting start values is not enough: an FMU may have no start parameters the master knows
of (a Dymola plant exposes its states as locals with ``initial="exact"``), or may reset
values set before Initialization Mode. :func:`check_initial_state` compares q(t0),
qd(t0) read from the initialised plant with the reference; a difference beyond
:data:`TOLERANCE` is a warning naming the joint, both values and how to fix it — or,
with ``plant.initial_state_check: error``, an :class:`InitialStateError`.
"""

from __future__ import annotations

import warnings

import numpy as np

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.master.slave import FMUModel, FMUWarning
from tdcim_cosim.master.system import System

TOLERANCE = {"q": 1e-6, "qd": 1e-6}
"""Largest accepted |plant - reference| at t0: q [rad], qd [rad/s]."""

_SHOWN = {"q": ("deg", np.rad2deg(1.0)), "qd": ("deg/s", np.rad2deg(1.0))}


class InitialStateError(ExperimentError):
    """The plant does not start at the reference and the experiment asks for an error."""


def check_initial_state(experiment: Experiment, system: System, model: FMUModel,
                        q_d: np.ndarray, qd_d: np.ndarray) -> list[str]:
    """Notes (one per joint and signal) where the plant at t0 differs from the reference.

    Parameters
    ----------
    experiment : Experiment
    system : System
        the built system (plant initialised, its outputs read at t0)
    model : FMUModel
        the plant's FMU, for the hint on settable start variables
    q_d, qd_d : ndarray, shape (n,)
        the reference at t0 [rad], [rad/s]

    Raises
    ------
    InitialStateError
        with ``plant.initial_state_check: error``, when there is a note
    """
    if experiment.plant.initial_state != "from_reference":
        return []
    notes = []
    for port, reference in (("q", q_d), ("qd", qd_d)):
        if not system.has_port(f"plant.{port}"):
            continue
        actual = system.port(f"plant.{port}")
        unit, factor = _SHOWN[port]
        for j in np.flatnonzero(np.abs(actual - reference) > TOLERANCE[port]):
            notes.append(f"joint {j + 1}: {port}(t0) = {actual[j] * factor:.4g} {unit}, the "
                         f"reference {reference[j] * factor:.4g} {unit}")
    if not notes:
        return []
    message = (f"plant {experiment.plant.label!r} does not start at the reference "
               f"(initial_state: from_reference): {'; '.join(notes)}. {_hint(experiment, model)}")
    if experiment.plant.initial_state_check == "error":
        raise InitialStateError(f"{experiment.source or '<experiment>'}: plant: {message}")
    warnings.warn(message, FMUWarning, stacklevel=2)
    return notes


def _hint(experiment: Experiment, model: FMUModel) -> str:
    """How to fix it: the start variables to name (settable ones of the FMU)."""
    given = experiment.plant.start_names
    candidates = [v.name for v in model.variables.values()
                  if v.settable_before_initialization and v.causality not in ("input",)
                  and v.kind == "real" and v.name not in experiment.plant.parameters]
    states = [n for n in candidates if model.variables[n].causality == "local"]
    shown = ", ".join((states or candidates)[:8]) or "none"
    if not any(given) or not all(n in model.variables for n in given[0] + given[1]):
        how = "name the FMU's start variables in plant.start: {q: [...], qd: [...]}"
    else:
        how = "the start variables in plant.start do not set the state: name others"
    return (f"To fix it, {how} (settable before initialization: {shown}); or set "
            "'initial_state: parameters' to start from the FMU's own start values")
