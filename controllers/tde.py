"""What TDC, TDCIM and the PD/PID baselines share: diagonal gains, the PD law of eq. (5)
and the measurement conditioning (velocity when the plant gives none, acceleration estimate).

The laws are diagonal — joint j's torque depends on joint j's signals only — so they are
written as a loop over the joints on Python floats: for the one to a few joints of an arm
this costs a fraction of numpy calls on arrays of size n
(``benchmarks/bench_closed_loop.py``), and the loop body reads as the paper's scalar
equations. A subclass writes its law as ``_law(q_d, qd_d, qdd_d, q, qd, thdd_prev)`` on
lists of n floats (the sample's arrays turned into lists once per step, the velocity in
use and the acceleration estimate); ``step`` returns a new ndarray (the controller block
takes the floats directly, see ``_step_floats``).
"""

from __future__ import annotations

import numpy as np

from tdcim_cosim.controllers.base import DiscreteController, Sample, Vector, as_diagonal
from tdcim_cosim.controllers.estimators import (
    AccelerationEstimator,
    VelocityFromPosition,
    make_estimator,
)


class JointSpaceController(DiscreteController):
    """Base of the joint-space controllers of the paper.

    Parameters
    ----------
    Mbar : float or sequence of n floats
        diagonal of the constant inertia matrix Mbar [kg.m2]
    KD, KP : float or sequence of n floats
        diagonal PD gains of eq. (5) [1/s], [1/s2]
    acceleration : str
        estimator of thdd[k-1]: 'velocity_difference' (default), 'position_difference'
        or 'plant' (see :mod:`tdcim_cosim.controllers.estimators`)
    filter_time_constant : float
        time constant [s] of a first-order low-pass on the acceleration estimate; 0 = off
    n : int
        number of joints
    period : float or None
        sample period L [s]; the master's communication step when None

    Attributes
    ----------
    Mbar, KD, KP : ndarray, shape (n,)
        the gains, fixed at construction (the laws use copies as lists of floats)
    """

    def __init__(
        self,
        *,
        Mbar: float | list[float],
        KD: float | list[float] = 20.0,
        KP: float | list[float] = 100.0,
        acceleration: str = "velocity_difference",
        filter_time_constant: float = 0.0,
        n: int = 1,
        period: float | None = None,
    ) -> None:
        super().__init__(n=n, period=period)
        self.Mbar = as_diagonal(Mbar, n, "Mbar")
        self.KD = as_diagonal(KD, n, "KD")
        self.KP = as_diagonal(KP, n, "KP")
        self._Mbar, self._KD, self._KP = self.Mbar.tolist(), self.KD.tolist(), self.KP.tolist()
        self.acceleration = acceleration
        self.filter_time_constant = filter_time_constant
        # Validate the estimator settings now, not at the first step.
        make_estimator(acceleration, n=n, period=period or 1.0,
                       filter_time_constant=filter_time_constant)
        self._estimator: AccelerationEstimator | None = None
        self._velocity: VelocityFromPosition | None = None

    def reset(self) -> None:
        period = self._L = self.period or 1.0  # sample period L [s] of the laws
        self._estimator = make_estimator(
            self.acceleration, n=self.n, period=period,
            filter_time_constant=self.filter_time_constant,
        )
        self._velocity = VelocityFromPosition(period)
        self._reset_state()

    def _reset_state(self) -> None:
        """Clear the controller's own delayed signals (subclasses)."""

    def step(self, sample: Sample) -> Vector:
        return np.array(self._torque(sample.q_d, sample.qd_d, sample.qdd_d, sample.q,
                                     sample.qd, sample.qdd))

    def _step_floats(self):
        # Only when step is this class's: a subclass that overrides step gets it called.
        if type(self).step is JointSpaceController.step:
            return self._torque
        return None

    def _torque(self, q_d: Vector, qd_d: Vector, qdd_d: Vector, q: Vector,
                qd: Vector | None, qdd: Vector | None) -> list[float]:
        """tau[k] [N.m] as n floats from the sample's arrays (``Sample``'s fields): the
        velocity in use qd[k] [rad/s] (measured, or from the angles), the acceleration
        estimate thdd[k-1] [rad/s2], then the subclass's law. The list may be the
        controller's own state: the caller copies it at once."""
        if self._estimator is None:
            self.reset()
        q_ = q.tolist()
        qd_ = qd.tolist() if qd is not None else self._velocity.update(q_)
        return self._law(q_d.tolist(), qd_d.tolist(), qdd_d.tolist(), q_, qd_,
                         self._estimator.update(q_, qd_, qdd))

    def _law(self, q_d: list[float], qd_d: list[float], qdd_d: list[float], q: list[float],
             qd: list[float], thdd_prev: list[float]) -> list[float]:
        """tau[k] [N.m] from the desired angles [rad], velocities [rad/s], accelerations
        [rad/s2], the measured angles [rad], the velocity in use [rad/s] and the
        acceleration estimate thdd[k-1] [rad/s2], each n floats (a subclass may instead
        override :meth:`step`)."""
        raise NotImplementedError(f"{type(self).__name__} implements neither step nor _law")

    def u_pd(self, q_d: list[float], qd_d: list[float], qdd_d: list[float], q: list[float],
             qd: list[float]) -> list[float]:
        """u_TDC[k] of eq. (21) per joint: qdd_d + KD (qd_d - qd) + KP (q_d - q) [rad/s2]."""
        KD, KP, u = self._KD, self._KP, [0.0] * self.n
        for j in range(self.n):  # a loop: cheaper than a comprehension for a few joints
            u[j] = qdd_d[j] + KD[j] * (qd_d[j] - qd[j]) + KP[j] * (q_d[j] - q[j])
        return u
