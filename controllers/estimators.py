"""Estimators of the joint acceleration one sample ago, thdd[k-1] in the TDE of eq. (7).

Which estimate the TDE uses changes the stable range of Mbar (see
../shared/paper/NOTES.md, "Stability"), for M the joint inertia:

=======================  =================================  ===========  ===========
name                     estimate at step k                  TDC          TDCIM
=======================  =================================  ===========  ===========
``plant``                the plant's acceleration output      Mbar < 2 M   Mbar < 4/3 M
                         at t_k (needs an ``qdd`` output)
``velocity_difference``  (qd[k] - qd[k-1]) / L  (default)     Mbar < 2 M   Mbar < 4/3 M
``position_difference``  (q[k] - 2 q[k-1] + q[k-2]) / L^2     Mbar < 2 M   Mbar < 2/3 M
=======================  =================================  ===========  ===========

The backward velocity difference is the mean acceleration over the interval in which
tau[k-1] was applied, the natural discrete reading of eq. (7). The double position
difference lags half a sample more, which shrinks the TDCIM range to 2/3 M.
An optional first-order low-pass filter (time constant ``filter_time_constant`` [s],
backward-Euler discretised) smooths the estimate against sensor noise at the price of
more lag, hence a smaller stable range.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

from tdcim_cosim.controllers.base import Vector


class AccelerationEstimator(ABC):
    """Gives thdd[k-1] [rad/s2], one float per joint, from the samples seen so far.

    Like the controllers of :mod:`tdcim_cosim.controllers.tde` it works on Python floats,
    one per joint.
    """

    def __init__(self, n: int, period: float, filter_time_constant: float = 0.0) -> None:
        if filter_time_constant < 0:
            raise ValueError(
                f"filter_time_constant: expected >= 0 s, got {filter_time_constant}"
            )
        self.n = n
        self.period = period
        self._filter = filter_time_constant > 0
        self._alpha = period / (filter_time_constant + period)
        self.reset()

    def reset(self) -> None:
        self._filtered: list[float] | None = None
        self._reset_history()

    def update(self, q: list[float], qd: list[float], qdd: Vector | None) -> list[float]:
        """Estimate thdd[k-1] from the sample at t_k: measured angles ``q`` [rad], the
        velocity in use ``qd`` [rad/s] (n floats each; the estimator may keep them, do
        not change them afterwards) and the plant's acceleration ``qdd`` [rad/s2] (None
        when not connected).

        The list returned belongs to the estimator: read it, do not change it.
        """
        raw = self._raw(q, qd, qdd)
        if not self._filter:
            return raw
        if self._filtered is None:
            self._filtered = raw
        else:
            f, alpha = self._filtered, self._alpha
            for j in range(self.n):
                f[j] = f[j] + alpha * (raw[j] - f[j])
        return self._filtered

    @abstractmethod
    def _reset_history(self) -> None: ...

    @abstractmethod
    def _raw(self, q: list[float], qd: list[float], qdd: Vector | None) -> list[float]: ...


class PlantAcceleration(AccelerationEstimator):
    """The plant's own acceleration output at t_k (true acceleration under tau[k-1])."""

    def _reset_history(self) -> None:
        pass

    def _raw(self, q, qd, qdd):
        if qdd is None:
            raise ValueError(
                "acceleration estimator 'plant' needs the plant's acceleration output 'qdd', "
                "which is not connected; use 'velocity_difference' or map 'qdd'"
            )
        return qdd.tolist()


class VelocityDifference(AccelerationEstimator):
    """Backward difference of velocity: (qd[k] - qd[k-1]) / L; zero at k = 0."""

    def _reset_history(self) -> None:
        self._qd_prev: list[float] | None = None

    def _raw(self, q, qd, qdd):
        prev = qd if self._qd_prev is None else self._qd_prev
        self._qd_prev = qd
        L, raw = self.period, [0.0] * self.n
        for j in range(self.n):
            raw[j] = (qd[j] - prev[j]) / L
        return raw


class PositionDifference(AccelerationEstimator):
    """Double backward difference of position: (q[k] - 2 q[k-1] + q[k-2]) / L^2; zero for k < 2."""

    def _reset_history(self) -> None:
        self._q1: list[float] | None = None  # q[k-1]
        self._q2: list[float] | None = None  # q[k-2]

    def _raw(self, q, qd, qdd):
        q1, q2 = self._q1, self._q2
        self._q1, self._q2 = q, q1
        if q2 is None:
            return [0.0] * self.n
        L2, raw = self.period**2, [0.0] * self.n
        for j in range(self.n):
            raw[j] = (q[j] - 2.0 * q1[j] + q2[j]) / L2
        return raw


ESTIMATORS: dict[str, type[AccelerationEstimator]] = {
    "plant": PlantAcceleration,
    "velocity_difference": VelocityDifference,
    "position_difference": PositionDifference,
}


def make_estimator(
    name: str, *, n: int, period: float, filter_time_constant: float = 0.0
) -> AccelerationEstimator:
    """The acceleration estimator called ``name`` (one of :data:`ESTIMATORS`)."""
    try:
        cls = ESTIMATORS[name]
    except KeyError:
        raise ValueError(
            f"acceleration: unknown estimator {name!r}; expected one of {sorted(ESTIMATORS)}"
        ) from None
    return cls(n, period, filter_time_constant)


class VelocityFromPosition:
    """Joint velocity [rad/s] from measured angles when the plant gives no velocity:
    backward difference (q[k] - q[k-1]) / L, zero at k = 0; one float per joint."""

    def __init__(self, period: float) -> None:
        self.period = period
        self.reset()

    def reset(self) -> None:
        self._q_prev: list[float] | None = None

    def update(self, q: Sequence[float]) -> list[float]:
        """qd[k] [rad/s] from the angles q[k] [rad] (kept: do not change them afterwards)."""
        prev = q if self._q_prev is None else self._q_prev
        self._q_prev = q
        L, qd = self.period, [0.0] * len(q)
        for j in range(len(q)):
            qd[j] = (q[j] - prev[j]) / L
        return qd
