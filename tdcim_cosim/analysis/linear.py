"""Linear analysis of TDC and TDCIM on the frictionless 1-DOF plant, in z, with python-control.

The plant M qdd = tau is held by a zero-order hold over the sample period L (python-control's
``c2d``); it outputs the angle q [rad], the velocity qd [rad/s] and, for the ``plant``
estimator, the acceleration at t_k under tau[k-1] [rad/s2]. The controller sees these
outputs at t_k and sets tau[k] (regulation: the reference is zero, which does not change
the poles). Its laws are those of :mod:`tdcim_cosim.controllers.tdc` and ``tdcim`` (compact form,
eq. 30, which the internal-model form equals), divided by Mbar:

    TDC:    t[k] = t[k-1] - e[k] - (KD qd[k] + KP q[k])                       tau = Mbar t
    TDCIM:  t[k] = 2 t[k-1] - t[k-2] - 2 e[k] + e[k-1] - (KD qd[k] + KP q[k])

with e[k] the estimate of thdd[k-1] (:mod:`tdcim_cosim.controllers.estimators`, optional
first-order low-pass). Mbar is therefore a pure gain of the loop: the loop gain broken at
the plant input is ``Mbar * C(z) P(z)``, its gain margin times Mbar is the largest stable
Mbar, and the largest stable Mbar of the closed loop's poles is the same number.

Two loops are built:

* :func:`closed_loop` -- the whole loop (TDE and PD gains KD, KP). Its edge depends on KD L
  and KP L^2: with KD = 20, KP = 100, L = 1 ms it is 1.98 M for TDC, as simulated.
* :func:`tde_loop` -- the time-delay-estimation loop alone: the commanded acceleration u
  in, the estimate e out (plant integrators cancelled with ``minreal``). Its poles are those
  of Theorem 1: 1 - Mbar/M for TDC, lambda +- sqrt(lambda^2 - lambda) for TDCIM, so its
  edges are the closed forms of NOTES.md: TDC 2, TDCIM 4/3 (2/3 with position differencing).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Literal

import control
import numpy as np
from numpy.typing import NDArray

Controller = Literal["tdc", "tdcim"]
Estimator = Literal["velocity_difference", "position_difference", "plant"]
CONTROLLERS: tuple[str, ...] = ("tdc", "tdcim")
ESTIMATORS: tuple[str, ...] = ("velocity_difference", "position_difference", "plant")


@dataclass(frozen=True)
class Loop:
    """One controller on the frictionless 1-DOF plant.

    Attributes
    ----------
    controller : {'tdc', 'tdcim'}
    M : float
        the plant's inertia [kg.m2]
    Mbar : float
        the controller's constant inertia [kg.m2]
    KD, KP : float
        PD gains [1/s], [1/s2]
    L : float
        sample period [s]
    acceleration : {'velocity_difference', 'position_difference', 'plant'}
        estimator of thdd[k-1]
    filter_time_constant : float
        first-order low-pass on the estimate [s]; 0 = off
    """

    controller: Controller
    M: float
    Mbar: float
    KD: float = 20.0
    KP: float = 100.0
    L: float = 1e-3
    acceleration: Estimator = "velocity_difference"
    filter_time_constant: float = 0.0

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ValueError(f"controller: expected one of {CONTROLLERS}, got {self.controller!r}")
        if self.acceleration not in ESTIMATORS:
            raise ValueError(f"acceleration: expected one of {ESTIMATORS}, "
                             f"got {self.acceleration!r}")
        for name in ("M", "Mbar", "L"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: expected a positive number, got {getattr(self, name)}")
        if self.filter_time_constant < 0:
            raise ValueError(f"filter_time_constant: expected >= 0 s, "
                             f"got {self.filter_time_constant}")

    @property
    def ratio(self) -> float:
        """Mbar / M [1]."""
        return self.Mbar / self.M


def plant(M: float, L: float) -> control.StateSpace:
    """The plant M qdd = tau under a zero-order hold of period L [s].

    States (q, qd, tau[k-1]); input tau [N.m]; outputs q [rad], qd [rad/s] and the
    acceleration at t_k under tau[k-1], tau[k-1] / M [rad/s2].
    """
    held = control.c2d(control.ss([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0 / M]],
                                  np.eye(2), np.zeros((2, 1))), L, "zoh")
    A = np.zeros((3, 3))
    A[:2, :2] = held.A
    B = np.vstack([held.B, [[1.0]]])
    C = np.zeros((3, 3))
    C[:2, :2] = held.C
    C[2, 2] = 1.0 / M
    return control.ss(A, B, C, np.zeros((3, 1)), L)


def estimator(acceleration: Estimator, L: float, filter_time_constant: float = 0.0
              ) -> control.StateSpace:
    """The estimate e[k] of thdd[k-1] [rad/s2] from the plant's outputs (q, qd, qdd)."""
    if acceleration == "velocity_difference":      # (qd[k] - qd[k-1]) / L
        raw = control.ss([[0.0]], [[0.0, 1.0, 0.0]], [[-1.0 / L]], [[0.0, 1.0 / L, 0.0]], L)
    elif acceleration == "position_difference":    # (q[k] - 2 q[k-1] + q[k-2]) / L^2
        raw = control.ss([[0.0, 0.0], [1.0, 0.0]], [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
                         [[-2.0 / L**2, 1.0 / L**2]], [[1.0 / L**2, 0.0, 0.0]], L)
    else:                                          # the plant's acceleration output
        raw = control.ss([], [], [], [[0.0, 0.0, 1.0]], L)
    if filter_time_constant == 0:
        return raw
    alpha = L / (filter_time_constant + L)         # f[k] = f[k-1] + alpha (raw[k] - f[k-1])
    low_pass = control.ss([[1.0 - alpha]], [[alpha]], [[1.0 - alpha]], [[alpha]], L)
    return low_pass * raw


def law(controller: Controller, L: float) -> control.StateSpace:
    """The control law divided by Mbar: inputs (v, e) with v = KD qd + KP q [rad/s2] and e
    the acceleration estimate [rad/s2]; output t = tau / Mbar [rad/s2]."""
    if controller == "tdc":                        # t = t1 - e - v
        return control.ss([[1.0]], [[-1.0, -1.0]], [[1.0]], [[-1.0, -1.0]], L)
    # t = 2 t1 - t2 - 2 e + e1 - v; states t1 = t[k-1], t2 = t[k-2], e1 = e[k-1]
    A = [[2.0, -1.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    B = [[-1.0, -2.0], [0.0, 0.0], [0.0, 1.0]]
    return control.ss(A, B, [[2.0, -1.0, 1.0]], [[-1.0, -2.0]], L)


def controller_ss(loop: Loop) -> control.StateSpace:
    """C(z): the controller from the plant's outputs (q, qd, qdd) to -tau [N.m], so that
    tau = -C y (negative feedback) and the loop gain is C P."""
    e = estimator(loop.acceleration, loop.L, loop.filter_time_constant)
    nx = e.nstates
    measure = control.ss(e.A, e.B, np.vstack([np.zeros((1, nx)), e.C]),
                         np.vstack([[loop.KP, loop.KD, 0.0], e.D]), loop.L)  # y -> (v, e)
    return -loop.Mbar * (law(loop.controller, loop.L) * measure)


def loop_gain(loop: Loop) -> control.StateSpace:
    """The loop gain C(z) P(z) broken at the plant input (tau), SISO."""
    return controller_ss(loop) * plant(loop.M, loop.L)


def closed_loop(loop: Loop) -> control.StateSpace:
    """The closed loop from an input torque disturbance d [N.m] to the plant's outputs
    (q, qd, qdd): ``feedback(P, C)``."""
    return control.feedback(plant(loop.M, loop.L), controller_ss(loop))


def tde_loop(loop: Loop) -> control.TransferFunction:
    """The time-delay-estimation loop alone: commanded acceleration u [rad/s2] in, estimate
    e [rad/s2] out (KD, KP not in the loop; the plant's integrators, cancelled by the
    estimator's differences, removed with ``minreal``)."""
    seen = _estimate_of_torque(loop.acceleration, loop.L, loop.filter_time_constant, loop.M)
    tde = loop.Mbar * control.tf(law(loop.controller, loop.L)[0, 1])   # e -> t, times Mbar
    return control.feedback(-tde * seen, 1).minreal(tol=1e-6)  # the delays' z = 0 too


@lru_cache(maxsize=64)
def _estimate_of_torque(acceleration: Estimator, L: float, filter_time_constant: float,
                        M: float) -> control.TransferFunction:
    """The estimate e [rad/s2] as a function of the torque tau [N.m], minimal."""
    e = estimator(acceleration, L, filter_time_constant)
    return control.tf(control.ss2tf(e * plant(M, L))).minreal(tol=1e-6)


def spectral_radius(system: control.StateSpace | control.TransferFunction) -> float:
    """max |pole| [1] of a discrete system: below 1 when it is stable."""
    return float(np.max(np.abs(system.poles())))


def stable(loop: Loop) -> bool:
    """Whether the closed loop is asymptotically stable (all poles inside |z| = 1)."""
    return spectral_radius(closed_loop(loop)) < 1.0


def stable_range(loop: Loop, *, which: Callable[[Loop], control.LTI] = closed_loop,
                 tol: float = 1e-10, low: float = 1e-4, high: float = 4.0
                 ) -> tuple[float, float]:
    """The interval of Mbar / M [1] over which the loop is stable, for its gains, estimator
    and L: (lower edge, upper edge).

    The poles of ``which(loop)`` (:func:`closed_loop` or :func:`tde_loop`) are scanned on a
    geometric grid of Mbar / M from ``low`` to ``high`` for the first stable ratio and the
    first unstable one after it; both edges are then bisected to ``tol``. (The whole loop
    is unstable for a very small Mbar too: the TDE's accumulator and the PD feedback then
    leave a slowly growing mode.) Raises ValueError when the scan finds no stable ratio or
    no unstable one above it.
    """
    def is_stable(r: float) -> bool:
        return spectral_radius(which(replace(loop, Mbar=r * loop.M))) < 1.0

    ratios = np.geomspace(low, high, 60)
    flags = [is_stable(r) for r in ratios]
    if not any(flags):
        raise ValueError(f"{loop.controller}: no stable Mbar/M in [{low}, {high}]")
    first = flags.index(True)
    if all(flags[first:]):
        raise ValueError(f"{loop.controller}: stable over the whole range up to Mbar/M = {high}")
    last = first + flags[first:].index(False)
    lower = float(ratios[0]) if first == 0 else _bisect(is_stable, ratios[first - 1],
                                                          ratios[first], tol)
    return lower, _bisect(is_stable, ratios[last - 1], ratios[last], tol)


def edge(loop: Loop, *, which: Callable[[Loop], control.LTI] = closed_loop,
         tol: float = 1e-10) -> float:
    """The largest stable Mbar / M [1] (the upper end of :func:`stable_range`)."""
    return stable_range(loop, which=which, tol=tol)[1]


def _bisect(is_stable: Callable[[float], bool], a: float, b: float, tol: float) -> float:
    """The ratio between a and b where ``is_stable`` changes, to ``tol``."""
    a, b, stable_a = float(a), float(b), is_stable(float(a))
    while b - a > tol:
        mid = 0.5 * (a + b)
        a, b = (mid, b) if is_stable(mid) == stable_a else (a, mid)
    return 0.5 * (a + b)


@dataclass(frozen=True)
class Margins:
    """Stability margins of the loop gain C P at the loop's Mbar.

    Attributes
    ----------
    gain_margin : float
        factor [1] by which Mbar can grow before the loop turns unstable (inf when none):
        the smallest gain margin above 1 over all phase crossovers, the Nyquist frequency
        pi / L included
    lower_gain_margin : float
        factor [1] below which a smaller Mbar turns the loop unstable (0 when none): the
        loop has the plant's and the TDE's integrators, so it is conditionally stable
    phase_margin : float
        the smallest phase margin [deg]
    phase_crossover : float
        frequency [rad/s] of the crossover that sets ``gain_margin`` (nan when none)
    gain_crossover : float
        frequency [rad/s] where |C P| = 1 with the smallest phase margin (nan when none)
    """

    gain_margin: float
    lower_gain_margin: float
    phase_margin: float
    phase_crossover: float
    gain_crossover: float


def margins(loop: Loop) -> Margins:
    """Gain and phase margins of :func:`loop_gain`, with python-control's
    ``stability_margins`` (all crossovers) and the Nyquist frequency, where a discrete loop
    with real coefficients is real and which ``stability_margins`` leaves out. The loop gain
    is first reduced with ``minreal``: the estimator's differences cancel the plant's poles
    at z = 1, which would otherwise leave spurious crossovers near zero frequency."""
    G = control.tf(control.ss2tf(loop_gain(loop))).minreal(tol=1e-6)  # z = 1 cancelled
    gms, pms, _, wpcs, wgcs, _ = control.stability_margins(G, returnall=True)
    crossings = list(zip(np.atleast_1d(gms), np.atleast_1d(wpcs), strict=True))
    at_nyquist = complex(G(-1.0)).real
    if at_nyquist < 0:
        crossings.append((-1.0 / at_nyquist, np.pi / loop.L))
    above = [(g, w) for g, w in crossings if g > 1.0]
    below = [g for g, _ in crossings if g < 1.0]
    gm, wpc = min(above) if above else (np.inf, np.nan)
    pms, wgcs = np.atleast_1d(pms), np.atleast_1d(wgcs)
    k = int(np.argmin(np.abs(pms))) if pms.size else None
    return Margins(float(gm), float(max(below)) if below else 0.0,
                   float(pms[k]) if k is not None else np.inf,
                   float(wpc), float(wgcs[k]) if k is not None else np.nan)


def poles(loop: Loop) -> NDArray[np.complex128]:
    """Poles of :func:`closed_loop` in z, by decreasing magnitude."""
    p = np.asarray(closed_loop(loop).poles())
    return p[np.argsort(-np.abs(p))]


def theoretical_edge(controller: Controller, acceleration: Estimator) -> float:
    """The closed form of NOTES.md "Stability" [1]: TDC 2, TDCIM 4/3 (2/3 with the double
    position difference)."""
    if controller == "tdc":
        return 2.0
    return 2.0 / 3.0 if acceleration == "position_difference" else 4.0 / 3.0


def sensitivity(loop: Loop, omega: NDArray[np.float64]
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Closed-loop frequency responses at ``omega`` [rad/s] (below pi / L):
    |S| = |1 / (1 + C P)| [1] and |P S| from an input torque disturbance to the angle
    [rad/(N.m)]."""
    S = control.feedback(control.ss([], [], [], [[1.0]], loop.L), loop_gain(loop))
    to_angle = closed_loop(loop)[0, 0]
    s_mag = np.abs(control.frequency_response(S, omega).complex).ravel()
    ps_mag = np.abs(control.frequency_response(to_angle, omega).complex).ravel()
    return s_mag, ps_mag
