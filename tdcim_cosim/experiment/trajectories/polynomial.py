"""Polynomial reference: q_d,i(t) = sum_j c_ij t^j, ascending powers of t [s]."""

from __future__ import annotations

import numpy as np
from numpy.polynomial import polynomial as poly

from tdcim_cosim.experiment.trajectories.base import Trajectory, Vector, sample_via_times


class Polynomial(Trajectory):
    """One polynomial in t per joint.

    Parameters
    ----------
    coefficients : list of list of float
        per joint, coefficients in ascending powers of t: ``[c0, c1, c2, ...]`` gives
        q_d = c0 + c1 t + c2 t^2 + ... [rad] (c_j in rad/s^j)
    """

    def __init__(self, *, coefficients: list[list[float]]) -> None:
        if not coefficients or not all(len(c) > 0 for c in coefficients):
            raise ValueError("coefficients: expected one non-empty list of numbers per joint")
        self.n = len(coefficients)
        width = max(len(c) for c in coefficients)
        c = np.zeros((self.n, width + 2))
        for i, ci in enumerate(coefficients):
            c[i, :len(ci)] = ci
        if not np.all(np.isfinite(c)):
            raise ValueError("coefficients: expected finite numbers")
        # per joint: coefficients of q_d, qd_d, qdd_d, highest power first (for Horner)
        self._joints = [tuple(d[::-1].tolist() for d in (ci, poly.polyder(ci),
                                                         poly.polyder(ci, 2)))
                        for ci in c]

    def sample(self, t: float) -> tuple[Vector, Vector, Vector]:
        return sample_via_times(self, t)

    def sample_times(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        out = np.empty((3, t.size, self.n))
        for j, coefficients in enumerate(self._joints):
            for d, c in enumerate(coefficients):
                out[d, :, j] = _horner(c, t)
        return out[0], out[1], out[2]


def _horner(c: list[float], t: Vector) -> Vector:
    """sum_i c[-1-i] t^i at the times t by Horner's rule (the operations of numpy's
    ``polyval``)."""
    value = np.full(t.shape, c[0])
    for ci in c[1:]:
        value = ci + value * t
    return value
