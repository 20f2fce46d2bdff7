"""Independent reference for the robot plant FMUs (Link1DOF, Scara2DOF).

Written from the equations in ``fmus/VARIABLES.md`` and ``fmus/src/arm.h``, not from the
C code:

* the SCARA mass matrix and Coriolis/centrifugal torques come from a symbolic
  Euler-Lagrange derivation (sympy) of the kinetic energy of two rigid links and two
  rotors (the rotors' gyroscopic coupling neglected, as in the C model);
* the hybrid stick/slip dynamics are integrated with scipy's ``solve_ivp`` (DOP853,
  rtol = atol = 1e-12), events located by ``solve_ivp`` on its dense output, the
  constrained dynamics solved as a saddle-point system, and the friction modes chosen
  as the solution of the complementarity conditions over all patterns
  {backward, stuck, forward} of the joints at rest.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import sympy as sp
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

Array = NDArray[np.float64]

RTOL = 1e-12
ATOL = 1e-12
MAX_EVENTS_PER_STEP = 100


@dataclass(frozen=True)
class Friction:
    """BearingFriction-style joint friction.

    Parameters
    ----------
    tau_c : float
        Coulomb friction torque [N.m].
    d : float
        Viscous friction coefficient [N.m.s/rad].
    peak : float
        Break-away torque / Coulomb torque [1], >= 1.
    w_stribeck : float
        Stribeck velocity [rad/s]; 0 means no Stribeck decay.
    """

    tau_c: float
    d: float = 0.0
    peak: float = 1.0
    w_stribeck: float = 0.0

    @property
    def breakaway(self) -> float:
        """Break-away torque peak * tau_c [N.m]."""
        return self.peak * self.tau_c

    def sliding(self, direction: int, w: float) -> float:
        """Friction torque [N.m] when sliding in ``direction`` (+1 / -1) at velocity w [rad/s].

        The exponential is written with ``direction * w`` so that the mode's vector field
        stays analytic slightly past zero velocity (where event location looks).
        """
        coulomb = self.tau_c
        if self.w_stribeck > 0.0:
            coulomb += (self.peak - 1.0) * self.tau_c * np.exp(-direction * w / self.w_stribeck)
        return direction * coulomb + self.d * w


# --------------------------------------------------------------------------- models


@dataclass(frozen=True)
class Link1DOF:
    """One link about a joint, gravity along -y (Link1DOF FMU).

    Parameters
    ----------
    m : float
        Link mass [kg].
    lc : float
        Joint axis to centre of mass [m].
    Jc : float
        Inertia about the centre of mass [kg.m2].
    g : float
        Gravity [m/s2].
    """

    m: float = 1.0
    lc: float = 1.0
    Jc: float = 0.0
    g: float = 0.0
    n: int = field(default=1, init=False)

    def mass(self, q: Array) -> Array:
        """Mass matrix, shape (1, 1) [kg.m2]."""
        return np.array([[self.Jc + self.m * self.lc**2]])

    def bias(self, q: Array, qd: Array) -> Array:
        """Gravity torque, shape (1,) [N.m]."""
        return np.array([self.m * self.g * self.lc * np.cos(q[0])])


@dataclass(frozen=True)
class Scara2DOF:
    """Two-link planar arm in the horizontal plane with geared rotors (Scara2DOF FMU).

    Parameters (all tuples of two, link 1 first)
    ----------
    l : link lengths [m]
    m : link masses [kg]
    lc : joint axis to centre of mass [m]
    Jc : link inertia about its centre of mass [kg.m2]
    Jm : rotor inertia, motor side [kg.m2]
    N : gear ratio [1]
    """

    l: tuple[float, float] = (0.35, 0.29)  # noqa: E741 - the paper's symbol
    m: tuple[float, float] = (11.17, 6.82)
    lc: tuple[float, float] = (0.30, 0.18)
    Jc: tuple[float, float] = (11.17 * 0.35**2 / 12, 6.82 * 0.29**2 / 12)
    Jm: tuple[float, float] = (3.3e-5, 1.4e-5)
    N: tuple[float, float] = (80.0, 100.0)
    n: int = field(default=2, init=False)

    def _p(self) -> tuple[float, ...]:
        return (*self.l, *self.m, *self.lc, *self.Jc, *self.Jm, *self.N)

    def mass(self, q: Array) -> Array:
        """Mass matrix M(q), shape (2, 2) [kg.m2], from the Lagrangian."""
        mass_fn, _ = scara_lagrangian()
        return np.asarray(mass_fn(*q, *self._p()), dtype=float)

    def bias(self, q: Array, qd: Array) -> Array:
        """Coriolis and centrifugal torques, shape (2,) [N.m], from the Lagrangian."""
        _, bias_fn = scara_lagrangian()
        return np.asarray(bias_fn(*q, *qd, *self._p()), dtype=float).reshape(2)


@lru_cache(maxsize=1)
def scara_lagrangian() -> tuple[Callable[..., list], Callable[..., list]]:
    """Derive M(q) and h(q, qd) of the SCARA arm symbolically.

    Returns
    -------
    mass : callable
        ``mass(q1, q2, l1, l2, m1, m2, lc1, lc2, Jc1, Jc2, Jm1, Jm2, N1, N2)`` -> 2x2 list.
    bias : callable
        ``bias(q1, q2, qd1, qd2, <same parameters>)`` -> 2x1 list, h = d/dt(dT/dqd) - dT/dq
        minus the M qdd part.
    """
    q = sp.symbols("q1 q2")
    qd = sp.symbols("qd1 qd2")
    l1, l2, m1, m2, lc1, lc2, Jc1, Jc2, Jm1, Jm2, N1, N2 = params = sp.symbols(
        "l1 l2 m1 m2 lc1 lc2 Jc1 Jc2 Jm1 Jm2 N1 N2"
    )
    del l2  # the tip link length does not enter the dynamics
    qv, qdv = sp.Matrix(q), sp.Matrix(qd)
    com1 = sp.Matrix([lc1 * sp.cos(q[0]), lc1 * sp.sin(q[0])])
    com2 = sp.Matrix([
        l1 * sp.cos(q[0]) + lc2 * sp.cos(q[0] + q[1]),
        l1 * sp.sin(q[0]) + lc2 * sp.sin(q[0] + q[1]),
    ])
    v1 = com1.jacobian(qv) * qdv
    v2 = com2.jacobian(qv) * qdv
    kinetic = (
        m1 * v1.dot(v1) / 2
        + Jc1 * qd[0] ** 2 / 2
        + m2 * v2.dot(v2) / 2
        + Jc2 * (qd[0] + qd[1]) ** 2 / 2
        + Jm1 * (N1 * qd[0]) ** 2 / 2
        + Jm2 * (N2 * qd[1]) ** 2 / 2
    )
    mass = sp.hessian(kinetic, qd).applyfunc(sp.simplify)
    # d/dt dT/dqd_i = sum_j d2T/dqd_i dq_j qd_j + sum_j M_ij qdd_j
    bias = sp.Matrix([
        sum(sp.diff(kinetic, qd[i], q[j]) * qd[j] for j in range(2)) - sp.diff(kinetic, q[i])
        for i in range(2)
    ]).applyfunc(sp.simplify)
    mass_fn = sp.lambdify((*q, *params), mass, "numpy")
    bias_fn = sp.lambdify((*q, *qd, *params), bias, "numpy")
    return mass_fn, bias_fn


# --------------------------------------------------------------------------- hybrid simulation

STUCK, FORWARD, BACKWARD = 0, 1, -1


@dataclass
class Trajectory:
    """Samples at the communication points t_k = k h, k = 0..K.

    Attributes
    ----------
    t : ndarray, shape (K+1,)
        Times [s].
    q, qd : ndarray, shape (K+1, n)
        Joint angles [rad] and velocities [rad/s].
    mode : ndarray of int, shape (K+1, n)
        Friction modes at the end of each step (-1 backward, 0 stuck, 1 forward).
    events : int
        Number of events (velocity zero, break-away) located.
    """

    t: Array
    q: Array
    qd: Array
    mode: NDArray[np.int_]
    events: int = 0


class HybridReference:
    """Stick/slip simulation of an arm ``M(q) qdd + h(q, qd) + tau_f = tau`` with solve_ivp.

    Parameters
    ----------
    model : Link1DOF or Scara2DOF
        Supplies ``n``, ``mass(q)`` and ``bias(q, qd)``.
    friction : sequence of Friction, length n
        Friction of each joint.
    """

    def __init__(self, model: Link1DOF | Scara2DOF, friction: Sequence[Friction]) -> None:
        self.model = model
        self.friction = tuple(friction)
        self.n = model.n

    # -- dynamics of a fixed mode pattern

    def constrained(
        self, q: Array, qd: Array, tau: Array, modes: Sequence[int], at_breakaway: bool = False
    ) -> tuple[Array, Array]:
        """Accelerations and friction torques with the stuck joints held.

        Solves the saddle-point system ``[[M, E^T], [E, 0]] [qdd; lam] = [tau - h - f; 0]``
        where E selects the stuck joints and lam are their holding torques.

        Returns
        -------
        qdd : ndarray, shape (n,)
            Joint accelerations [rad/s2].
        tau_f : ndarray, shape (n,)
            Friction torques [N.m] (holding torques for stuck joints).
        """
        n = self.n
        stuck = [i for i in range(n) if modes[i] == STUCK]
        f = np.zeros(n)
        for i in range(n):
            if modes[i] != STUCK:
                fr = self.friction[i]
                at_rest = at_breakaway and qd[i] == 0.0
                f[i] = modes[i] * fr.breakaway if at_rest else fr.sliding(modes[i], qd[i])
        size = n + len(stuck)
        K = np.zeros((size, size))
        K[:n, :n] = self.model.mass(q)
        for k, i in enumerate(stuck):
            K[i, n + k] = K[n + k, i] = 1.0
        rhs = np.zeros(size)
        rhs[:n] = tau - self.model.bias(q, qd) - f
        sol = np.linalg.solve(K, rhs)
        qdd = sol[:n]
        qdd[stuck] = 0.0  # exactly: the solve leaves rounding residue, which would drift qd
        f[stuck] = sol[n:]
        return qdd, f

    # -- mode decision

    def decide(
        self, q: Array, qd: Array, tau: Array, must_release: Sequence[int] = ()
    ) -> list[int]:
        """Friction modes at (q, qd) under tau, by the complementarity conditions.

        A joint with qd != 0 slides along qd. For the joints at rest every pattern of
        {stuck, forward, backward} is tested: stuck joints need |holding| <= break-away,
        released joints must accelerate in their direction against break-away friction.
        M positive definite makes the solution unique up to ties; ties go to the pattern
        with the most stuck joints. ``must_release`` lists joints whose break-away event
        just fired (their holding torque is at break-away and rising).
        """
        base = [int(np.sign(w)) for w in qd]
        rest = [i for i in range(self.n) if qd[i] == 0.0]
        scale = 1.0 + float(np.max(np.abs(tau)))
        best: tuple[int, list[int]] | None = None
        for pattern in itertools.product((STUCK, FORWARD, BACKWARD), repeat=len(rest)):
            modes = list(base)
            for i, p in zip(rest, pattern, strict=True):
                modes[i] = p
            if any(modes[i] == STUCK for i in must_release):
                continue
            qdd, f = self.constrained(q, qd, tau, modes, at_breakaway=True)
            diag = np.diag(self.model.mass(q))
            ok = all(
                abs(f[i]) <= self.friction[i].breakaway
                if modes[i] == STUCK
                else modes[i] * qdd[i] * diag[i] >= -1e-10 * scale
                for i in rest
            )
            n_stuck = pattern.count(STUCK)
            if ok and (best is None or n_stuck > best[0]):
                best = (n_stuck, modes)
        if best is None:
            raise RuntimeError(f"no consistent friction modes at q={q}, qd={qd}, tau={tau}")
        return best[1]

    # -- integration

    def _events(self, tau: Array, modes: list[int]) -> list[Callable[[float, Array], float]]:
        n = self.n

        def velocity(i: int) -> Callable[[float, Array], float]:
            return lambda t, y: modes[i] * y[n + i]

        def breakaway(i: int) -> Callable[[float, Array], float]:
            def g(t: float, y: Array) -> float:
                _, f = self.constrained(y[:n], y[n:], tau, modes)
                return self.friction[i].breakaway - abs(f[i])

            return g

        events = [velocity(i) if modes[i] != STUCK else breakaway(i) for i in range(n)]
        for ev in events:
            ev.terminal = True  # type: ignore[attr-defined]
            ev.direction = -1  # type: ignore[attr-defined]
        return events

    def step(self, y: Array, tau: Array, h: float) -> tuple[Array, list[int], int]:
        """Advance the state y = (q, qd) by h [s] with tau [N.m] held.

        Returns the new state, the modes at the end and the number of events.
        """
        n = self.n
        modes = self.decide(y[:n], y[n:], tau)
        t, events = 0.0, 0
        while t < h:
            def rhs(t: float, y: Array, modes: list[int] = modes) -> Array:
                qdd, _ = self.constrained(y[:n], y[n:], tau, modes)
                return np.concatenate([y[n:], qdd])

            sol = solve_ivp(
                rhs, (t, h), y, method="DOP853", rtol=RTOL, atol=ATOL,
                events=self._events(tau, modes),
            )
            if sol.status < 0:
                raise RuntimeError(sol.message)
            t, y = float(sol.t[-1]), sol.y[:, -1].copy()
            if sol.status == 0:
                break
            events += 1
            if events > MAX_EVENTS_PER_STEP:
                raise RuntimeError("too many events in one step")
            fired = [i for i, te in enumerate(sol.t_events) if len(te)]
            release = [i for i in fired if modes[i] == STUCK]
            for i in fired:
                if modes[i] != STUCK:
                    y[n + i] = 0.0
            modes = self.decide(y[:n], y[n:], tau, must_release=release)
        return y, modes, events

    def simulate(self, q0: Array, qd0: Array, torques: Array, h: float) -> Trajectory:
        """Simulate K communication steps of length h [s].

        Parameters
        ----------
        q0, qd0 : ndarray, shape (n,)
            Initial angles [rad] and velocities [rad/s].
        torques : ndarray, shape (K, n)
            Torque held over step k [N.m].
        h : float
            Communication step [s].
        """
        K = len(torques)
        y = np.concatenate([q0, qd0]).astype(float)
        q = np.empty((K + 1, self.n))
        qd = np.empty((K + 1, self.n))
        mode = np.empty((K + 1, self.n), dtype=int)
        q[0], qd[0] = y[: self.n], y[self.n :]
        mode[0] = self.decide(q[0], qd[0], torques[0])
        total = 0
        for k in range(K):
            y, modes, ev = self.step(y, np.asarray(torques[k], dtype=float), h)
            total += ev
            q[k + 1], qd[k + 1], mode[k + 1] = y[: self.n], y[self.n :], modes
        return Trajectory(np.arange(K + 1) * h, q, qd, mode, total)
