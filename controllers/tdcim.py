"""Time-delay control with internal model (TDCIM), paper section 3.

Two implementations of the same law, selected by ``form``:

``internal_model`` (eqs. 19-20): an internal model G_m = (s^2 + KD s + KP)^-1 is driven by
the IMC controller output v_delta = Q theta_delta; the reference of the TDC is replaced by

    theta_delta[k] = theta_d[k] - theta[k-1] + theta_m[k-1]          (19)

(and likewise for its first and second derivatives), and

    tau[k] = tau[k-1] - Mbar thdd[k-1]
             + Mbar [thdd_delta + KD (thd_delta - thd[k]) + KP (theta_delta - theta[k])]   (20)

``compact`` (eq. 30):

    tau[k] = 2 (tau[k-1] - Mbar thdd[k-1]) - (tau[k-2] - Mbar thdd[k-2]) + Mbar u_TDC[k]

Both reduce to u[k] = u_TDC[k] + eps[k-1], eps = u - thdd (eq. 24), so they give the same
torques up to round-off: the internal model's state cancels out of eq. (20) because its
acceleration is computed from the model equation at the same instant (eq. 23). The model
state is still integrated (semi-implicit Euler at the sample period) so that theta_m is
the signal of Fig. 7 and can be inspected.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from tdcim_cosim.controllers.base import Vector
from tdcim_cosim.controllers.tde import JointSpaceController


class TDCIM(JointSpaceController):
    """TDC with internal model, eqs. (19)-(20) or (30): Mbar, KD, KP, form, estimator.

    Parameters
    ----------
    form : {'internal_model', 'compact'}
        eqs. (19)-(20) with an explicit internal model, or eq. (30)
    **kwargs
        as :class:`tdcim_cosim.controllers.tde.JointSpaceController`

    Attributes
    ----------
    theta_m, thd_m : ndarray, shape (n,)
        internal-model angle [rad] and velocity [rad/s] for the next sample
        (``internal_model`` form)
    """

    def __init__(self, *, form: Literal["internal_model", "compact"] = "internal_model",
                 **kwargs) -> None:
        if form not in ("internal_model", "compact"):
            raise ValueError(f"form: expected 'internal_model' or 'compact', got {form!r}")
        self.form = form
        self._form_law = self._law_compact if form == "compact" else self._law_internal_model
        super().__init__(**kwargs)

    def _reset_state(self) -> None:
        n = self.n
        self._tau_prev = [0.0] * n
        self._H_prev = [0.0] * n  # tau[k-2] - Mbar thdd[k-2] (compact form)
        # internal-model form: model state, and at k-1 the model-minus-plant errors
        # theta_m - q, thd_m - qd and the model acceleration thdd_m (None before k = 0)
        self._theta_m, self._thd_m = [0.0] * n, [0.0] * n
        self._prev: tuple[list[float], list[float], list[float]] | None = None

    @property
    def theta_m(self) -> Vector:
        return np.array(self._theta_m)

    @property
    def thd_m(self) -> Vector:
        return np.array(self._thd_m)

    def _law(self, q_d, qd_d, qdd_d, q, qd, thdd_prev):
        tau = self._form_law(q_d, qd_d, qdd_d, q, qd, thdd_prev)
        self._tau_prev = tau
        return tau

    def _law_compact(self, q_d, qd_d, qdd_d, q, qd, thdd_prev) -> list[float]:
        u = self.u_pd(q_d, qd_d, qdd_d, q, qd)
        tau = [0.0] * self.n
        for j, M in enumerate(self._Mbar):
            H_prev = self._tau_prev[j] - M * thdd_prev[j]  # tau[k-1] - Mbar thdd[k-1]
            tau[j] = 2.0 * H_prev - self._H_prev[j] + M * u[j]
            self._H_prev[j] = H_prev
        return tau

    def _law_internal_model(self, q_d, qd_d, qdd_d, q, qd, thdd_prev) -> list[float]:
        n, L = self.n, self._L
        if self._prev is None:  # k = 0: model starts at the plant, no IMC feedback yet
            self._theta_m, self._thd_m = list(q), list(qd)
            e_q, e_qd, thdd_m_prev = [0.0] * n, [0.0] * n, list(thdd_prev)
        else:
            e_q, e_qd, thdd_m_prev = self._prev
        tau, theta_m, thd_m = [0.0] * n, self._theta_m, self._thd_m
        errors = ([0.0] * n, [0.0] * n, [0.0] * n)
        for j in range(n):
            M, KD, KP = self._Mbar[j], self._KD[j], self._KP[j]
            theta_delta = q_d[j] + e_q[j]                           # eq. (19)
            thd_delta = qd_d[j] + e_qd[j]
            thdd_delta = qdd_d[j] + (thdd_m_prev[j] - thdd_prev[j])
            u = thdd_delta + KD * (thd_delta - qd[j]) + KP * (theta_delta - q[j])
            tau[j] = self._tau_prev[j] - M * thdd_prev[j] + M * u     # eq. (20)
            # internal model G_m driven by v_delta; record the signals at k, advance to k+1
            v_delta = thdd_delta + KD * thd_delta + KP * theta_delta
            thdd_m = v_delta - KD * thd_m[j] - KP * theta_m[j]
            errors[0][j], errors[1][j], errors[2][j] = (theta_m[j] - q[j],
                                                        thd_m[j] - qd[j], thdd_m)
            thd_m[j] = thd_m[j] + L * thdd_m
            theta_m[j] = theta_m[j] + L * thd_m[j]
        self._prev = errors
        return tau
