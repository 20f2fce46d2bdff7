"""The interface of a reference trajectory: desired joint angles and their derivatives."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import NDArray

Vector = NDArray[np.float64]


class Trajectory(ABC):
    """A desired joint trajectory for n joints, defined for all t >= 0 [s].

    A subclass implements :meth:`sample`. The reference block evaluates the trajectory
    ahead, many communication points at once, through :meth:`sample_times`; a
    trajectory that vectorises may override it and then define ``sample`` with
    :func:`sample_via_times`, so that the law is written once.
    """

    n: int

    @abstractmethod
    def sample(self, t: float) -> tuple[Vector, Vector, Vector]:
        """(q_d [rad], qd_d [rad/s], qdd_d [rad/s2]) at time t [s], each shape (n,)."""

    def sample_times(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        """:meth:`sample` at the m times ``t`` [s], shape (m,): (q_d, qd_d, qdd_d), each
        shape (m, n), row i at time t[i]."""
        q_d, qd_d, qdd_d = np.empty((3, t.size, self.n))
        for i, ti in enumerate(t.tolist()):
            q_d[i], qd_d[i], qdd_d[i] = self.sample(ti)
        return q_d, qd_d, qdd_d

    def events(self, t_end: float) -> list[tuple[float, int]]:
        """Instants in [0, t_end] [s] where joint i's desired velocity crosses zero, as
        (t, i) pairs; found numerically on a 1 ms grid and refined by bisection."""
        ts = np.arange(0.0, t_end + 1e-12, 1e-3)
        v = self.sample_times(ts)[1]
        found: list[tuple[float, int]] = []
        for i in range(self.n):
            s = np.sign(v[:, i])
            for j in np.nonzero(s[:-1] * s[1:] < 0)[0]:
                found.append((self._bisect(ts[j], ts[j + 1], i), i))
            found.extend((float(ts[j]), i) for j in _zeros_between_signs(s))
        return sorted(found)

    def _bisect(self, a: float, b: float, i: int) -> float:
        fa = self.sample(a)[1][i]
        for _ in range(50):
            m = 0.5 * (a + b)
            fm = self.sample(m)[1][i]
            if np.sign(fm) == np.sign(fa):
                a, fa = m, fm
            else:
                b = m
        return 0.5 * (a + b)


def sample_via_times(trajectory: Trajectory, t: float) -> tuple[Vector, Vector, Vector]:
    """``trajectory.sample(t)`` from its :meth:`Trajectory.sample_times`, as new arrays of
    shape (n,)."""
    q_d, qd_d, qdd_d = trajectory.sample_times(np.array([float(t)]))
    return q_d[0], qd_d[0], qdd_d[0]


def _zeros_between_signs(s: Vector) -> list[int]:
    """Indices where a run of exact zeros of the signs ``s`` separates opposite signs (a
    crossing that falls on a grid point); the first index of each run."""
    out: list[int] = []
    j = 0
    while j < s.size:
        if s[j] != 0:
            j += 1
            continue
        end = j
        while end < s.size and s[end] == 0:
            end += 1
        if j > 0 and end < s.size and s[j - 1] != s[end]:
            out.append(j)
        j = end
    return out
