"""The interface of a discrete controller block.

A controller block is sampled every ``period`` seconds (the master's communication
step L, or a whole multiple of it); its output torque is held until the next sample.

Writing a controller: subclass :class:`DiscreteController`, implement :meth:`reset` and
:meth:`step`. What ``step`` gets and what it may keep:

* ``sample`` is a new :class:`Sample` at every call. Its arrays are *read-only views* of
  the block's input buffers (writing to them raises ValueError, so a controller cannot
  change what the master or another block sees) and they are valid during the call only:
  at the next sample the block refills the same buffers. A controller that keeps a
  reference to ``sample.q`` therefore sees the next sample's angles there, not the old
  ones; to keep a value across samples, copy it (``self._q_prev = sample.q.copy()``, or
  ``self._q_prev[...] = sample.q`` into an array of your own).
* ``step`` returns the torque as a new array of shape (n,) (or a sequence of n floats);
  the caller owns it and may keep it, so do not return an array you change later.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Vector = NDArray[np.float64]


@dataclass(slots=True)
class Sample:
    """What a controller sees at sample instant t_k (see the module docstring for how
    long its arrays are valid).

    Attributes
    ----------
    t : float
        time t_k [s]
    q_d, qd_d, qdd_d : ndarray, shape (n,)
        desired joint angles [rad], velocities [rad/s], accelerations [rad/s2]
    q : ndarray, shape (n,)
        measured joint angles [rad]
    qd : ndarray, shape (n,) or None
        measured joint velocities [rad/s]; None when the plant does not output them
    qdd : ndarray, shape (n,) or None
        measured joint accelerations at t_k [rad/s2]; None when not available
    """

    t: float
    q_d: Vector
    qd_d: Vector
    qdd_d: Vector
    q: Vector
    qd: Vector | None = None
    qdd: Vector | None = None


def as_diagonal(value: float | list[float] | Vector, n: int, name: str) -> Vector:
    """The diagonal of a diagonal gain matrix: a scalar for every joint, or n values.

    Raises ValueError naming ``name`` when the length is not 1 or n or a value is
    not finite and positive.
    """
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number or a list of {n} numbers, got {value!r}") \
            from None
    if arr.ndim != 1 or arr.size not in (1, n):
        raise ValueError(f"{name}: expected a number or a list of {n} numbers, got {value!r}")
    values = arr.tolist()
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise ValueError(f"{name}: expected positive finite values, got {value!r}")
    return np.array(values * (n // len(values)))


class DiscreteController(ABC):
    """A discrete controller block for an n-joint plant.

    Parameters
    ----------
    n : int
        number of joints
    period : float
        sample period [s]; set by the master to its communication step when None
    """

    def __init__(self, *, n: int = 1, period: float | None = None) -> None:
        if n < 1:
            raise ValueError(f"n: expected a positive number of joints, got {n}")
        if period is not None and not period > 0:
            raise ValueError(f"period: expected a positive sample period [s], got {period}")
        self.n = n
        self.period = period

    def bind(self, period: float) -> None:
        """Fix the sample period [s] (called by the master before the first step)."""
        if self.period is None:
            self.period = period
        self.reset()

    @abstractmethod
    def reset(self) -> None:
        """Forget all history (delayed torques, estimator state)."""

    @abstractmethod
    def step(self, sample: Sample) -> Vector:
        """Joint torque command tau[k] [N.m], shape (n,), for the sample at t_k: a new
        array the caller owns. ``sample``'s arrays are read-only and valid during the
        call only (module docstring)."""

    def _step_floats(self) -> Callable[..., Sequence[float]] | None:
        """Internal fast path of the controller block: a call of the sample's arrays
        (q_d, qd_d, qdd_d, q, qd, qdd: :class:`Sample`'s fields without t, no Sample
        made) giving the same torques as :meth:`step` as n floats (not a new array) that
        the block copies at once into its output, or None (the block then calls
        :meth:`step`). A user controller needs nothing of it."""
        return None
