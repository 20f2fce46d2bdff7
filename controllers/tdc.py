"""Time-delay control (TDC), paper eq. (8):

    tau[k] = tau[k-1] - Mbar thdd[k-1] + Mbar u_TDC[k]

where tau[k-1] - Mbar thdd[k-1] is the time-delay estimate of H (eq. 7).
"""

from __future__ import annotations

from tdcim_cosim.controllers.tde import JointSpaceController


class TDC(JointSpaceController):
    """Time-delay control, eq. (8): Mbar, KD, KP, acceleration estimator.

    Parameters as :class:`tdcim_cosim.controllers.tde.JointSpaceController`.
    """

    def _reset_state(self) -> None:
        self._tau_prev = [0.0] * self.n

    def _law(self, q_d, qd_d, qdd_d, q, qd, thdd_prev):
        u = self.u_pd(q_d, qd_d, qdd_d, q, qd)
        tau = self._tau_prev  # updated in place: joint j's tau[k-1] becomes tau[k]
        for j, M in enumerate(self._Mbar):
            H_hat = tau[j] - M * thdd_prev[j]
            tau[j] = H_hat + M * u[j]
        return tau
