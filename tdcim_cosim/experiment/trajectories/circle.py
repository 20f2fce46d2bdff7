"""The paper's 2-DOF reference (Fig. 11): the end effector draws a circle in the plane.

The angle along the circle follows a quintic time scaling

    phi(t) = phi0 + 2 pi s(t / T),   s(x) = 10 x^3 - 15 x^4 + 6 x^5   (0 <= x <= 1)

so the motion starts and ends at rest with zero acceleration: no velocity or torque step
at t = 0. After T the reference stays at the end point. Joint references come from the
inverse kinematics of :mod:`tdcim_cosim.experiment.kinematics`, with velocities and accelerations
from the Jacobian and its derivative, in closed form on arrays of many instants at once
(:meth:`CircleTrajectory.sample_times`; the reference block evaluates ahead).
"""

from __future__ import annotations

import numpy as np

from tdcim_cosim.experiment import kinematics
from tdcim_cosim.experiment.plants import BUILTIN_PLANTS
from tdcim_cosim.experiment.trajectories.base import Trajectory, Vector, sample_via_times

# The default arm is the built-in Scara2DOF (Table II); the default centre puts its elbow
# near 90 deg, far from the singularities at q2 = 0 and q2 = pi.
TABLE_II_LENGTHS = BUILTIN_PLANTS["Scara2DOF"].link_lengths
DEFAULT_CENTRE = (0.32, 0.32)


class CircleTrajectory(Trajectory):
    """End effector on a circle of ``radius`` [m] about ``centre`` [m] in ``period`` [s].

    Parameters
    ----------
    radius : float
        circle radius [m] (paper: 0.010)
    period : float
        duration of one revolution T [s] (paper: 4)
    centre : (float, float)
        circle centre in the base frame [m]
    start_angle : float
        angle of the start point on the circle, from the +x axis [rad]
    clockwise : bool
        direction of travel
    link_lengths : (float, float)
        l1, l2 [m]; must match the plant
    elbow : {'up', 'down'}
        inverse-kinematics branch: q2 > 0 ('up') or q2 < 0 ('down')
    """

    n = 2

    def __init__(self, *, radius: float = 0.010, period: float = 4.0,
                 centre: tuple[float, float] = DEFAULT_CENTRE, start_angle: float = 0.0,
                 clockwise: bool = False,
                 link_lengths: tuple[float, float] = TABLE_II_LENGTHS,
                 elbow: kinematics.Elbow = "up") -> None:
        if not radius > 0 or not period > 0:
            raise ValueError(f"radius and period must be positive, got {radius}, {period}")
        if elbow not in ("up", "down"):
            raise ValueError(f"elbow: expected 'up' or 'down', got {elbow!r}")
        self.radius, self.period = float(radius), float(period)
        self.centre = np.asarray(centre, dtype=float)
        self.start_angle = float(start_angle)
        self.direction = -1.0 if clockwise else 1.0
        self.l = np.asarray(link_lengths, dtype=float)
        self.elbow = elbow
        self._check_reach()
        self._cx, self._cy = (float(c) for c in self.centre)
        self._l1, self._l2 = (float(x) for x in self.l)

    def _check_reach(self) -> None:
        d = float(np.hypot(*self.centre))
        inner, outer = abs(self.l[0] - self.l[1]), self.l[0] + self.l[1]
        if d - self.radius <= inner or d + self.radius >= outer:
            raise ValueError(
                f"circle of radius {self.radius} m about {tuple(self.centre)} m leaves the "
                f"workspace {inner:.3f} m < r < {outer:.3f} m of links {tuple(self.l)} m"
            )

    def phase(self, t: float | Vector) -> tuple[float | Vector, float | Vector,
                                                  float | Vector]:
        """Angle along the circle [rad] and its first two time derivatives at t [s] (a
        float or an array of times)."""
        x = np.clip(np.asarray(t, dtype=float) / self.period, 0.0, 1.0)
        s = x**3 * (10 - 15 * x + 6 * x**2)
        inside = (x > 0.0) & (x < 1.0)
        sd = np.where(inside, 30 * x**2 * (1 - x) ** 2 / self.period, 0.0)
        sdd = np.where(inside, 60 * x * (1 - x) * (1 - 2 * x) / self.period**2, 0.0)
        k = 2.0 * np.pi * self.direction
        return self.start_angle + k * s, k * sd, k * sdd

    def cartesian(self, t: float | Vector) -> tuple[Vector, Vector, Vector]:
        """End-effector position [m], velocity [m/s] and acceleration [m/s2] at t [s]:
        shapes (2,) for a float t, (m, 2) for an array of m times."""
        px, py, vx, vy, ax, ay = self._cartesian_times(np.asarray(t, dtype=float))
        return (np.stack([px, py], axis=-1), np.stack([vx, vy], axis=-1),
                np.stack([ax, ay], axis=-1))

    def _cartesian_times(self, t: Vector) -> tuple[Vector, ...]:
        """:meth:`cartesian` at the times t as (px, py, vx, vy, ax, ay): p = c + r e,
        pd = r w e_t, pdd = r (wd e_t - w^2 e), e = (cos phi, sin phi),
        e_t = (-sin phi, cos phi)."""
        phi, w, wd = self.phase(t)
        c, s = np.cos(phi), np.sin(phi)
        r, rw, w2 = self.radius, self.radius * w, w**2
        return (self._cx + r * c, self._cy + r * s, rw * -s, rw * c,
                r * (wd * -s - w2 * c), r * (wd * c - w2 * s))

    def sample(self, t: float) -> tuple[Vector, Vector, Vector]:
        return sample_via_times(self, t)

    def sample_times(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        q1, q2, qd1, qd2, qdd1, qdd2 = kinematics.joint_motion_times(
            *self._cartesian_times(t), self._l1, self._l2, self.elbow)
        return (np.stack([q1, q2], axis=1), np.stack([qd1, qd2], axis=1),
                np.stack([qdd1, qdd2], axis=1))
