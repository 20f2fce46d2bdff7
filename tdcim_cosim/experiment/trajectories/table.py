"""Tabulated reference from a CSV file: time and one angle per joint, interpolated by a
cubic spline, which also gives the velocity and the acceleration.

The file has a header line and the columns ``t`` [s], then one column per joint [rad]
(any names), e.g.::

    t,q1,q2
    0.0,0.0,0.1
    0.1,0.01,0.1

Before the first and after the last time the reference holds the end value at rest.
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

import numpy as np

from tdcim_cosim.experiment.trajectories.base import Trajectory, Vector, sample_via_times


class Table(Trajectory):
    """Cubic-spline interpolation of a table of joint angles.

    Parameters
    ----------
    file : str or Path
        the CSV file (relative to the experiment file when given there)
    bc_type : {'not-a-knot', 'natural', 'clamped'}
        spline end conditions (scipy ``CubicSpline``); 'clamped' = zero end velocity
    """

    path_parameters: ClassVar[tuple[str, ...]] = ("file",)

    def __init__(self, *, file: str | Path, bc_type: str = "not-a-knot") -> None:
        path = Path(file)
        if not path.is_file():
            raise ValueError(f"file: no such file {str(path)!r}")
        if bc_type not in ("not-a-knot", "natural", "clamped"):
            raise ValueError(f"bc_type: expected 'not-a-knot', 'natural' or 'clamped', "
                             f"got {bc_type!r}")
        try:
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        except ValueError as err:
            raise ValueError(f"file {str(path)!r}: not a numeric CSV table: {err}") from None
        if data.shape[1] < 2 or data.shape[0] < 4:
            raise ValueError(f"file {str(path)!r}: expected columns t, q1[, q2 ...] and at "
                             "least 4 rows")
        t, q = data[:, 0], data[:, 1:]
        if not np.all(np.diff(t) > 0):
            raise ValueError(f"file {str(path)!r}: times must increase strictly")
        self.n = q.shape[1]
        self.file = path
        self._t0, self._t1 = float(t[0]), float(t[-1])
        from scipy.interpolate import CubicSpline  # scipy only where a table is used

        self._spline = CubicSpline(t, q, axis=0, bc_type=bc_type)
        self._d1 = self._spline.derivative(1)
        self._d2 = self._spline.derivative(2)

    def sample(self, t: float) -> tuple[Vector, Vector, Vector]:
        return sample_via_times(self, t)

    def sample_times(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        inside = ((t >= self._t0) & (t <= self._t1))[:, None]
        held = np.clip(t, self._t0, self._t1)  # outside: the end value, at rest
        return (self._spline(held), np.where(inside, self._d1(held), 0.0),
                np.where(inside, self._d2(held), 0.0))
