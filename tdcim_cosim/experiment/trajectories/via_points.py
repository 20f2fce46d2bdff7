"""Joint-space reference through via points: quintic segments, each joint on its own
times.

Per joint, via points (t_k, q_k) with velocities qd_k (default 0) and zero acceleration
at each via point; between two via points the quintic polynomial that meets both ends'
position, velocity and acceleration. With the default zero velocities a joint comes to
rest at every via point, so its velocity reverses exactly at the via points where the
positions turn (a local maximum or minimum of q_k), at the times the user chose for that
joint. Before the first and after the last via point the joint holds at rest (give a
non-zero end velocity only where that is meant).
"""

from __future__ import annotations

import numpy as np

from tdcim_cosim.experiment.trajectories.base import Trajectory, Vector, sample_via_times


def _quintic(T: float, q0: float, v0: float, q1: float, v1: float) -> np.ndarray:
    """Coefficients c0..c5 (ascending powers of s = t - t0) of the quintic from (q0, v0, 0)
    to (q1, v1, 0) over T [s]."""
    h = q1 - q0
    c3 = (20 * h - (8 * v1 + 12 * v0) * T) / (2 * T**3)
    c4 = (-30 * h + (14 * v1 + 16 * v0) * T) / (2 * T**4)
    c5 = (12 * h - 6 * (v1 + v0) * T) / (2 * T**5)
    return np.array([q0, v0, 0.0, c3, c4, c5])


class _Joint:
    def __init__(self, t: list[float], q: list[float], qd: list[float] | None, i: int):
        where = f"joints[{i}]"
        self.t = np.asarray(t, dtype=float)
        self.q = np.asarray(q, dtype=float)
        v = np.zeros(len(t)) if qd is None else np.asarray(qd, dtype=float)
        if self.t.ndim != 1 or len(self.t) < 2:
            raise ValueError(f"{where}.t: expected at least 2 times [s]")
        if self.q.shape != self.t.shape or v.shape != self.t.shape:
            raise ValueError(f"{where}: t, q (and qd) must have the same length")
        if not (np.all(np.isfinite(self.t)) and np.all(np.isfinite(self.q))
                and np.all(np.isfinite(v))):
            raise ValueError(f"{where}: expected finite numbers")
        if not np.all(np.diff(self.t) > 0):
            raise ValueError(f"{where}.t: times must increase strictly")
        self.v_end = (float(v[0]), float(v[-1]))
        self.c = np.array([_quintic(self.t[k + 1] - self.t[k], self.q[k], v[k], self.q[k + 1],
                                    v[k + 1]) for k in range(len(t) - 1)])

    def sample(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        k = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.c) - 1)
        s = np.clip(t, self.t[0], self.t[-1]) - self.t[k]
        c = self.c[k]
        powers = s[:, None] ** np.arange(6)
        q = np.sum(c * powers, axis=1)
        qd = np.sum(c[:, 1:] * np.arange(1, 6) * powers[:, :5], axis=1)
        qdd = np.sum(c[:, 2:] * np.array([2, 6, 12, 20]) * powers[:, :4], axis=1)
        before, after = t < self.t[0], t > self.t[-1]
        q = np.where(before, self.q[0] + self.v_end[0] * (t - self.t[0]), q)
        q = np.where(after, self.q[-1] + self.v_end[1] * (t - self.t[-1]), q)
        qd = np.where(before, self.v_end[0], np.where(after, self.v_end[1], qd))
        qdd = np.where(before | after, 0.0, qdd)
        return q, qd, qdd


class ViaPoints(Trajectory):
    """Quintic segments through via points, per joint.

    Parameters
    ----------
    joints : list of dict
        one per joint: ``t`` via-point times [s], ``q`` positions [rad or m], optional
        ``qd`` velocities [rad/s or m/s] (default 0: at rest at every via point)
    """

    def __init__(self, *, joints: list[dict[str, list[float]]]) -> None:
        if not joints:
            raise ValueError("joints: expected one entry {t: [...], q: [...]} per joint")
        self._joints = []
        for i, j in enumerate(joints):
            unknown = set(j) - {"t", "q", "qd"}
            if unknown or not {"t", "q"} <= set(j):
                raise ValueError(f"joints[{i}]: expected keys t, q and optionally qd, got "
                                 f"{sorted(j)}")
            self._joints.append(_Joint(j["t"], j["q"], j.get("qd"), i))
        self.n = len(self._joints)

    def sample(self, t: float) -> tuple[Vector, Vector, Vector]:
        return sample_via_times(self, t)

    def sample_times(self, t: Vector) -> tuple[Vector, Vector, Vector]:
        t = np.asarray(t, dtype=float)
        parts = [j.sample(t) for j in self._joints]
        return tuple(np.stack([p[d] for p in parts], axis=1) for d in range(3))
