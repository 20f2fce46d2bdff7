"""Baselines without time-delay estimation: PD and PID with the paper's gains.

    tau[k] = Mbar (qdd_d + KD (qd_d - qd) + KP (q_d - q) + KI sum(e) L)

i.e. the TDC of eq. (8) with the estimate of H dropped (H_hat = 0).
"""

from __future__ import annotations

from tdcim_cosim.controllers.base import as_diagonal
from tdcim_cosim.controllers.tde import JointSpaceController


class PD(JointSpaceController):
    """Baseline PD with inertia feed-forward, no time-delay estimate: Mbar, KD, KP.

    Parameters as :class:`tdcim_cosim.controllers.tde.JointSpaceController`.
    """

    def _law(self, q_d, qd_d, qdd_d, q, qd, thdd_prev):
        u = self.u_pd(q_d, qd_d, qdd_d, q, qd)
        for j, M in enumerate(self._Mbar):
            u[j] = M * u[j]
        return u


class PID(JointSpaceController):
    """Baseline PID: the PD plus integral action KI [1/s3] on the angle error."""

    def __init__(self, *, KI: float | list[float] = 100.0, **kwargs) -> None:
        super().__init__(**kwargs)
        self.KI = as_diagonal(KI, self.n, "KI")
        self._KI = self.KI.tolist()

    def _reset_state(self) -> None:
        self._integral = [0.0] * self.n

    def _law(self, q_d, qd_d, qdd_d, q, qd, thdd_prev):
        u = self.u_pd(q_d, qd_d, qdd_d, q, qd)
        L, integral, tau = self._L, self._integral, [0.0] * self.n
        for j in range(self.n):
            integral[j] = integral[j] + (q_d[j] - q[j]) * L
            tau[j] = self._Mbar[j] * (u[j] + self._KI[j] * integral[j])
        return tau
