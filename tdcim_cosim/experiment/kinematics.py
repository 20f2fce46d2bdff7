"""Kinematics of the 2-DOF planar (SCARA-type) arm: joint 2 measured relative to link 1.

    x = l1 cos q1 + l2 cos(q1 + q2)
    y = l1 sin q1 + l2 sin(q1 + q2)

:func:`joint_motion_times` is the closed form the circle reference evaluates, on arrays of
many instants at once (the 2 x 2 Jacobian inverted explicitly); :func:`forward`,
:func:`jacobian` and :func:`jacobian_dot` state the kinematics the other way round (the
tests check the reference with them).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

Vector = NDArray[np.float64]
Elbow = Literal["up", "down"]


def forward(q: Vector, l: Vector) -> Vector:
    """End-effector position [m], shape (2,), for joint angles q [rad] and link lengths l [m]."""
    q1, q12 = q[0], q[0] + q[1]
    return np.array([l[0] * np.cos(q1) + l[1] * np.cos(q12),
                     l[0] * np.sin(q1) + l[1] * np.sin(q12)])


def jacobian(q: Vector, l: Vector) -> NDArray[np.float64]:
    """d(x, y)/dq [m/rad], shape (2, 2)."""
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    return np.array([[-l[0] * s1 - l[1] * s12, -l[1] * s12],
                     [l[0] * c1 + l[1] * c12, l[1] * c12]])


def jacobian_dot(q: Vector, qd: Vector, l: Vector) -> NDArray[np.float64]:
    """Time derivative of :func:`jacobian` [m/(rad s)], shape (2, 2)."""
    w1, w12 = qd[0], qd[0] + qd[1]
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    return np.array([[-l[0] * c1 * w1 - l[1] * c12 * w12, -l[1] * c12 * w12],
                     [-l[0] * s1 * w1 - l[1] * s12 * w12, -l[1] * s12 * w12]])


def inverse(p: Vector, l: Vector, elbow: Elbow = "up") -> Vector:
    """Joint angles [rad] that put the end effector at p [m].

    ``elbow='up'`` takes q2 > 0 (counter-clockwise elbow), ``'down'`` q2 < 0.
    Raises ValueError when p is out of reach.
    """
    point = [np.array([float(x)]) for x in (p[0], p[1])]
    zero = np.zeros(1)
    q1, q2, *_ = joint_motion_times(*point, zero, zero, zero, zero, float(l[0]), float(l[1]),
                                    elbow)
    return np.concatenate([q1, q2])


def joint_motion_times(px: Vector, py: Vector, vx: Vector, vy: Vector, ax: Vector,
                       ay: Vector, l1: float, l2: float, elbow: Elbow = "up"
                       ) -> tuple[Vector, Vector, Vector, Vector, Vector, Vector]:
    """Joint angles, velocities and accelerations at m instants: (q1, q2 [rad], qd1, qd2
    [rad/s], qdd1, qdd2 [rad/s2]), each shape (m,), for the end effector at (px, py) [m]
    with velocity (vx, vy) [m/s] and acceleration (ax, ay) [m/s2], each shape (m,); links
    l1, l2 [m].

    qd = J^-1 pd and qdd = J^-1 (pdd - Jdot qd) with the explicit inverse of the 2 x 2
    Jacobian, J^-1 = [[J11, -J01], [-J10, J00]] / det J (det J = l1 l2 sin q2, nonzero
    away from the singularities q2 = 0, pi). Raises ValueError naming the first point
    out of reach.
    """
    c2 = (px * px + py * py - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    outside = np.flatnonzero(~((c2 >= -1.0) & (c2 <= 1.0)))
    if outside.size:
        i = outside[0]
        raise ValueError(f"point ({px[i]:.4f}, {py[i]:.4f}) m is out of reach of links "
                         f"{l1} m and {l2} m")
    q2 = np.arccos(c2) if elbow == "up" else -np.arccos(c2)
    q1 = np.arctan2(py, px) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    j00, j01 = -l1 * s1 - l2 * s12, -l2 * s12
    j10, j11 = l1 * c1 + l2 * c12, l2 * c12
    det = j00 * j11 - j01 * j10
    qd1 = (j11 * vx - j01 * vy) / det
    qd2 = (j00 * vy - j10 * vx) / det
    w1, w12 = qd1, qd1 + qd2  # Jdot qd, Jdot as in jacobian_dot
    bx = ax - ((-l1 * c1 * w1 - l2 * c12 * w12) * qd1 + (-l2 * c12 * w12) * qd2)
    by = ay - ((-l1 * s1 * w1 - l2 * s12 * w12) * qd1 + (-l2 * s12 * w12) * qd2)
    return (q1, q2, qd1, qd2, (j11 * bx - j01 * by) / det, (j00 * by - j10 * bx) / det)
