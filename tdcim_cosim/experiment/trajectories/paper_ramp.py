"""The paper's 1-DOF reference (section 2.1.3): velocity rising linearly, crossing zero.

    q_d(t) = q0 + a/2 (t - t_cross)^2,   qd_d = a (t - t_cross),   qdd_d = a
"""

from __future__ import annotations

import numpy as np

from tdcim_cosim.experiment.trajectories.base import Trajectory, Vector, sample_via_times


class PaperRamp(Trajectory):
    """Constant desired acceleration, so the desired velocity crosses zero at ``t_cross``.

    Parameters
    ----------
    acceleration : float or list of float
        a [rad/s2], per joint or for all
    t_cross : float or list of float
        time [s] at which the desired velocity is zero
    q0 : float or list of float
        desired angle at ``t_cross`` [rad]
    """

    def __init__(self, *, acceleration: float | list[float] = 1.0,
                 t_cross: float | list[float] = 1.0, q0: float | list[float] = 0.0) -> None:
        a, tc, q0_ = (np.atleast_1d(np.asarray(v, dtype=float))
                      for v in (acceleration, t_cross, q0))
        try:
            a, tc, q0_ = np.broadcast_arrays(a, tc, q0_)
        except ValueError:
            raise ValueError("acceleration, t_cross, q0: lists must have the same length") \
                from None
        if a.ndim != 1 or not np.all(np.isfinite(np.concatenate([a, tc, q0_]))):
            raise ValueError("acceleration, t_cross, q0: expected finite numbers")
        self.n = a.size
        self.acceleration, self.t_cross, self.q0 = a.copy(), tc.copy(), q0_.copy()

    def sample(self, t: float) -> tuple[Vector, Vector, Vector]:
        return sample_via_times(self, t)

    def sample_times(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        dt = t[:, None] - self.t_cross
        a = np.empty(dt.shape)
        a[...] = self.acceleration  # qdd_d, a new array (np.broadcast_to costs more)
        return self.q0 + 0.5 * a * dt * dt, a * dt, a

    def events(self, t_end: float) -> list[tuple[float, int]]:
        """Zero-velocity crossings: at ``t_cross`` for every joint with a != 0."""
        pairs = zip(self.t_cross, self.acceleration, strict=True)
        return sorted((float(tc), i) for i, (tc, a) in enumerate(pairs)
                      if a != 0 and 0.0 <= tc <= t_end)
