"""Accuracy of the robot plant models (fmus/src/arm.c + fmus/<Model>/dynamics.c).

The C physics is run in two ways: through a shared library compiled here from the C
sources (ctypes; the same code the FMUs contain, without the FMI layer) and through the
built FMUs (FMI 2 and 3, ``tdcim_cosim.experiment.fmubuild.builtin_fmu``). Both are compared
with the independent reference of ``tests/reference_models.py`` over 1 ms communication steps with
held torques.

Tolerances: Q_TOL on angles, QD_TOL on velocities, absolute. They leave a margin of about
two orders of magnitude over the largest deviations observed (see the report of each
case with ``pytest -s``), and lie far below what a wrong event time would give: a velocity
reversal located one inner step (1e-4 s) late shifts q by about 1e-6 rad.
"""

from __future__ import annotations

import ctypes
import re
import subprocess
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache

import numpy as np
import pytest
from fmu_helpers import Instance, built
from numpy.testing import assert_allclose
from numpy.typing import NDArray
from reference_models import (
    Friction,
    HybridReference,
    Link1DOF,
    Scara2DOF,
    Trajectory,
)

from tdcim_cosim.experiment import fmubuild
from tdcim_cosim.experiment.plants import joint_names
from tdcim_cosim.paths import FMU_SOURCES

H = 1e-3  # communication step [s]
Q_TOL = 1e-9  # rad
QD_TOL = 1e-8  # rad/s
MAX_JOINTS = int(re.search(r"#define ARM_MAX_JOINTS (\d+)",
                           (FMU_SOURCES / "src" / "arm.h").read_text()).group(1))

Array = NDArray[np.float64]

# --------------------------------------------------------------------------- ctypes mirror of arm.h


class JointFriction(ctypes.Structure):
    _fields_ = [(k, ctypes.c_double) for k in ("tau_c", "d", "peak", "w_stribeck")]


class ArmModel(ctypes.Structure):
    _fields_ = [
        ("n", ctypes.c_int),
        ("params", ctypes.c_void_p),
        ("mass", ctypes.c_void_p),
        ("bias", ctypes.c_void_p),
        ("friction", JointFriction * MAX_JOINTS),
        ("h_max", ctypes.c_double),
        ("enumerate_modes", ctypes.c_int),
    ]


class ArmState(ctypes.Structure):
    _fields_ = [
        *((k, ctypes.c_double * MAX_JOINTS) for k in ("q", "qd", "qdd", "tau_f")),
        ("mode", ctypes.c_int * MAX_JOINTS),
    ]


class Link1DOFParams(ctypes.Structure):
    _fields_ = [(k, ctypes.c_double) for k in ("m", "l", "lc", "Jc", "g")]


class Scara2DOFParams(ctypes.Structure):
    _fields_ = [(k, ctypes.c_double * 2) for k in ("l", "m", "lc", "Jc", "Jm", "N")]


@pytest.fixture(scope="session")
def clib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    """arm.c and both dynamics.c compiled into a shared library (warnings are errors)."""
    out = tmp_path_factory.mktemp("clib") / "libplant.so"
    sources = [FMU_SOURCES / "src" / "arm.c", *(FMU_SOURCES / m / "dynamics.c" for m in MODELS)]
    subprocess.run(  # the compiler and flags the FMUs are built with
        [*fmubuild._compiler(), *fmubuild.CFLAGS, f"-I{FMU_SOURCES / 'src'}",
         *map(str, sources), "-o", str(out), *fmubuild.LIBS],
        check=True, capture_output=True, text=True,
    )
    lib = ctypes.CDLL(str(out))
    for name in ("arm_initialize", "arm_step"):
        getattr(lib, name).restype = ctypes.c_int
    lib.arm_step.argtypes = [
        ctypes.POINTER(ArmModel), ctypes.POINTER(ArmState), ctypes.POINTER(ctypes.c_double),
        ctypes.c_double, ctypes.c_char_p, ctypes.c_size_t,
    ]
    return lib


# --------------------------------------------------------------------------- plant description

MODELS = ("Link1DOF", "Scara2DOF")
SCARA_DEFAULTS: dict[str, tuple[float, float]] = {
    "l": Scara2DOF.l, "m": Scara2DOF.m, "lc": Scara2DOF.lc, "Jc": Scara2DOF.Jc,
    "Jm": Scara2DOF.Jm, "N": Scara2DOF.N,
    "tau_c": (19.0, 9.0), "d": (0.5, 0.3), "peak": (1.2, 1.2), "w_stribeck": (0.0, 0.0),
}
LINK_DEFAULTS: dict[str, float] = {
    "m": 1.0, "l": 1.0, "lc": 1.0, "Jc": 0.0, "g": 0.0,
    "tau_c": 5.0, "d": 0.0, "peak": 1.0, "w_stribeck": 0.0,
}


@dataclass(frozen=True)
class Case:
    """One plant experiment: model, parameters (FMU names), torque sequence, what it exercises.

    ``torque(t)`` maps the communication times t_k, shape (K,), to the held torques,
    shape (K, n) [N.m]. ``expect`` names phenomena the reference trajectory must show, so
    that a case cannot silently stop testing what it claims to.
    """

    model: str
    params: dict[str, float | tuple[float, float]]
    torque: Callable[[Array], Array]
    duration: float
    expect: frozenset[str]
    q_start: tuple[float, ...] | None = None  # None: zeros [rad]
    qd_start: tuple[float, ...] | None = None  # None: zeros [rad/s]
    h_max: float = 1e-4
    n: int = field(init=False)

    def __post_init__(self) -> None:
        n = 1 if self.model == "Link1DOF" else 2
        object.__setattr__(self, "n", n)
        for key in ("q_start", "qd_start"):
            if getattr(self, key) is None:
                object.__setattr__(self, key, (0.0,) * n)

    def full_params(self) -> dict[str, float | tuple[float, float]]:
        """Parameters with the defaults of fmus/VARIABLES.md filled in."""
        defaults = LINK_DEFAULTS if self.model == "Link1DOF" else SCARA_DEFAULTS
        return {**defaults, **self.params}

    def torques(self) -> Array:
        """Held torques, shape (K, n) [N.m]."""
        t = np.arange(round(self.duration / H)) * H
        return np.asarray(self.torque(t), dtype=float).reshape(len(t), self.n)


def _joint(p: dict, key: str, i: int) -> float:
    v = p[key]
    return float(v[i]) if isinstance(v, tuple) else float(v)


def reference_plant(case: Case) -> HybridReference:
    """The Python reference built from the case's parameters."""
    p = case.full_params()
    friction = [
        Friction(*(_joint(p, k, i) for k in ("tau_c", "d", "peak", "w_stribeck")))
        for i in range(case.n)
    ]
    if case.model == "Link1DOF":
        model: Link1DOF | Scara2DOF = Link1DOF(m=p["m"], lc=p["lc"], Jc=p["Jc"], g=p["g"])
    else:
        model = Scara2DOF(**{k: tuple(p[k]) for k in ("l", "m", "lc", "Jc", "Jm", "N")})
    return HybridReference(model, friction)


# --------------------------------------------------------------------------- C backends


@dataclass
class CTrajectory:
    """Communication-point samples from the C plant: q, qd, modes, shape (K+1, n)."""

    q: Array
    qd: Array
    mode: NDArray[np.int_]


def c_arm(lib: ctypes.CDLL, case: Case) -> tuple[ArmModel, ctypes.Structure]:
    """The ArmModel that the FMU's model.c would set up, pointing at the compiled dynamics."""
    p = case.full_params()
    if case.model == "Link1DOF":
        params: ctypes.Structure = Link1DOFParams(*(p[k] for k in ("m", "l", "lc", "Jc", "g")))
        mass, bias = lib.link1dof_mass, lib.link1dof_bias
    else:
        params = Scara2DOFParams(
            *((ctypes.c_double * 2)(*p[k]) for k in ("l", "m", "lc", "Jc", "Jm", "N"))
        )
        mass, bias = lib.scara2dof_mass, lib.scara2dof_bias
    model = ArmModel(n=case.n, h_max=case.h_max)
    model.params = ctypes.cast(ctypes.pointer(params), ctypes.c_void_p)
    model.mass = ctypes.cast(mass, ctypes.c_void_p)
    model.bias = ctypes.cast(bias, ctypes.c_void_p)
    for i in range(case.n):
        model.friction[i] = JointFriction(
            *(_joint(p, k, i) for k in ("tau_c", "d", "peak", "w_stribeck"))
        )
    return model, params  # params must outlive model


def simulate_ctypes(lib: ctypes.CDLL, case: Case) -> CTrajectory:
    """Run the case through arm_initialize / arm_step of the compiled library."""
    model, _keep = c_arm(lib, case)
    torques = case.torques()
    K, n = torques.shape
    state = ArmState()
    for i in range(n):
        state.q[i], state.qd[i] = case.q_start[i], case.qd_start[i]
    msg = ctypes.create_string_buffer(512)
    tau = (ctypes.c_double * MAX_JOINTS)(*torques[0])
    assert lib.arm_initialize(ctypes.byref(model), ctypes.byref(state), tau, msg, 512) == 0, (
        msg.value
    )
    out = CTrajectory(np.empty((K + 1, n)), np.empty((K + 1, n)), np.empty((K + 1, n), int))

    def record(k: int) -> None:
        out.q[k], out.qd[k], out.mode[k] = state.q[:n], state.qd[:n], state.mode[:n]

    record(0)
    for k in range(K):
        tau[:n] = torques[k]
        rc = lib.arm_step(ctypes.byref(model), ctypes.byref(state), tau, H, msg, 512)
        assert rc == 0, msg.value.decode()
        record(k + 1)
    return out


def fmu_parameters(case: Case) -> dict[str, float]:
    """The case's parameters and start values under their FMU names."""
    out: dict[str, float] = {}
    for key, value in case.params.items():
        names = joint_names(key, case.n)
        values = value if isinstance(value, tuple) else (value,) * case.n
        out.update(zip(names, map(float, values), strict=True))
    out.update(zip(joint_names("q_start", case.n), case.q_start, strict=True))
    out.update(zip(joint_names("qd_start", case.n), case.qd_start, strict=True))
    out["h_max"] = case.h_max
    return out


def simulate_fmu(case: Case, version: int) -> CTrajectory:
    """Run the case through the built FMU, 1 ms doSteps with held torques."""
    torques = case.torques()
    K, n = torques.shape
    tau, q, qd, mode = (joint_names(b, case.n) for b in ("tau", "q", "qd", "mode"))
    out = CTrajectory(np.empty((K + 1, n)), np.empty((K + 1, n)), np.empty((K + 1, n), int))
    with Instance(built(case.model, version)) as plant:
        plant.initialize(**fmu_parameters(case), **dict(zip(tau, torques[0].tolist(), strict=True)))
        out.q[0], out.qd[0], out.mode[0] = plant.get(q), plant.get(qd), plant.get_int(mode)
        for k in range(K):
            plant.set(dict(zip(tau, torques[k].tolist(), strict=True)))
            plant.do_step(k * H, H)
            out.q[k + 1], out.qd[k + 1] = plant.get(q), plant.get(qd)
            out.mode[k + 1] = plant.get_int(mode)
    return out


# --------------------------------------------------------------------------- cases


def _held_sine(amplitude: float, freq: float, offset: float = 0.0) -> Callable[[Array], Array]:
    return lambda t: offset + amplitude * np.sin(2 * np.pi * freq * t)


def _square(amplitude: float, freq: float, bias: float) -> Callable[[Array], Array]:
    return lambda t: amplitude * np.sign(np.sin(2 * np.pi * freq * t) + bias)


def _two(f1: Callable[[Array], Array], f2: Callable[[Array], Array]) -> Callable[[Array], Array]:
    return lambda t: np.column_stack([f1(t), f2(t)])


CASES = {
    # paper 2.1.3 plant: tau_slip = 5 N.m, J = 1; two sines drive reversals through zero
    # velocity and stops where |tau| < tau_c at the turn
    "link-coulomb-reversals": Case(
        "Link1DOF", {},
        lambda t: 9.0 * np.sin(4 * np.pi * t) + 4.0 * np.sin(10.6 * np.pi * t) + 1.0, 1.2,
        frozenset({"reversal", "stick", "breakaway"}),
    ),
    "link-peak-breakaway": Case(
        "Link1DOF", {"peak": 1.4, "d": 0.8},
        lambda t: np.where(t < 0.6, 12.0 * t, 7.2 - 30.0 * (t - 0.6)), 1.2,
        frozenset({"stick", "breakaway"}),
    ),
    "link-stribeck": Case(
        "Link1DOF", {"peak": 1.5, "w_stribeck": 0.05, "d": 0.3, "m": 2.0, "lc": 0.6, "Jc": 0.1},
        _held_sine(11.0, 2.5, offset=-0.7), 1.2,
        frozenset({"reversal", "stick", "breakaway"}),
    ),
    # a pendulum (gravity along -y) released off its hanging position, driven by a sine
    "link-gravity-stribeck": Case(
        "Link1DOF",
        {"g": 9.81, "m": 1.0, "lc": 0.5, "Jc": 0.02, "peak": 1.3, "w_stribeck": 0.2, "d": 0.1,
         "tau_c": 1.0},
        _held_sine(4.0, 1.5), 1.2,
        frozenset({"reversal", "stick", "breakaway"}), q_start=(-1.2,),
    ),
    # joint 1 held by friction (21 N.m against 22.8 N.m break-away) while a square-wave
    # torque swings joint 2; within a held step the reaction torques on joint 1 grow past
    # break-away and break it loose
    "scara-one-stuck": Case(
        "Scara2DOF", {},
        _two(lambda t: np.full_like(t, 21.0), _square(20.0, 2.0, 0.1)),
        1.0, frozenset({"one_stuck", "breakaway", "reversal"}), q_start=(0.2, 0.8),
    ),
    "scara-both-sliding": Case(
        "Scara2DOF", {"w_stribeck": (0.05, 0.1), "peak": (1.3, 1.2)},
        _two(_held_sine(60.0, 1.3, 5.0), _held_sine(30.0, 2.1, -3.0)), 1.0,
        frozenset({"both_sliding", "reversal", "stick"}), q_start=(0.3, -1.1),
        qd_start=(0.5, -0.2),
    ),
}


def phenomena(ref: Trajectory) -> set[str]:
    """What a reference trajectory exercises, from the modes at the communication points."""
    found: set[str] = set()
    mode = ref.mode
    prev, cur = mode[:-1], mode[1:]
    if np.any(prev * cur == -1):
        found.add("reversal")  # forward <-> backward within one step
    if np.any((prev != 0) & (cur == 0)):
        found.add("stick")  # a sliding joint comes to rest
    if np.any((prev == 0) & (cur != 0)):
        found.add("breakaway")
    if mode.shape[1] == 2:
        if np.any(np.all(mode != 0, axis=1)):
            found.add("both_sliding")
        if np.any(np.sum(mode == 0, axis=1) == 1):
            found.add("one_stuck")
    return found


@cache
def reference(name: str) -> Trajectory:
    """Reference trajectory of a case, computed once."""
    case = CASES[name]
    return reference_plant(case).simulate(
        np.array(case.q_start), np.array(case.qd_start), case.torques(), H
    )


def _compare(name: str, got: CTrajectory, ref: Trajectory) -> None:
    dq = np.max(np.abs(got.q - ref.q))
    dqd = np.max(np.abs(got.qd - ref.qd))
    print(f"\n{name}: max |dq| = {dq:.2e} rad, max |dqd| = {dqd:.2e} rad/s, "
          f"{ref.events} reference events")
    assert_allclose(got.q, ref.q, rtol=0, atol=Q_TOL, err_msg=f"{name}: q [rad]")
    assert_allclose(got.qd, ref.qd, rtol=0, atol=QD_TOL, err_msg=f"{name}: qd [rad/s]")
    np.testing.assert_array_equal(got.mode, ref.mode, err_msg=f"{name}: friction modes")


@pytest.mark.parametrize("name", CASES, ids=list(CASES))
def test_case_exercises_what_it_claims(name: str) -> None:
    missing = CASES[name].expect - phenomena(reference(name))
    assert not missing, f"{name}: the reference trajectory shows no {sorted(missing)}"


@pytest.mark.parametrize("name", CASES, ids=list(CASES))
def test_compiled_plant_matches_reference(name: str, clib: ctypes.CDLL) -> None:
    _compare(f"{name} (ctypes)", simulate_ctypes(clib, CASES[name]), reference(name))


@pytest.mark.parametrize("version", [2, 3], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("name", CASES, ids=list(CASES))
def test_fmu_matches_reference(name: str, version: int) -> None:
    got = simulate_fmu(CASES[name], version)
    _compare(f"{name} (FMI {version})", got, reference(name))


# --------------------------------------------------------------------------- exact solutions


def test_stop_located_inside_step(clib: ctypes.CDLL) -> None:
    """A link coasting against Coulomb friction stops at t = qd0 J / tau_c, off the grid.

    Exact: q_stop = qd0^2 J / (2 tau_c), then stuck with qd = 0 exactly.
    """
    qd0, tau_c = 1.000_37, 5.0
    case = Case("Link1DOF", {"tau_c": tau_c}, lambda t: 0.0 * t, 0.25, frozenset(),
                qd_start=(qd0,))
    got = simulate_ctypes(clib, case)
    k_stop = int(np.ceil(qd0 / tau_c / H))
    assert_allclose(got.q[k_stop:, 0], qd0**2 / (2 * tau_c), rtol=0, atol=1e-14)
    assert np.all(got.qd[k_stop:, 0] == 0.0)
    assert np.all(got.mode[k_stop:, 0] == 0)
    assert np.all(got.mode[:k_stop, 0] == 1)


# --------------------------------------------------------------------------- rigid-body dynamics

CONFIGS = [(0.0, 0.0), (0.3, -1.2), (-2.1, 2.5), (1.57, 3.1), (3.0, -0.4), (-0.7, 1.9)]


def _scara_c(lib: ctypes.CDLL, q: Array, qd: Array) -> tuple[Array, Array]:
    p = SCARA_DEFAULTS
    params = Scara2DOFParams(
        *((ctypes.c_double * 2)(*p[k]) for k in ("l", "m", "lc", "Jc", "Jm", "N"))
    )
    M = (ctypes.c_double * 4)()
    h = (ctypes.c_double * 2)()
    qc, qdc = (ctypes.c_double * 2)(*q), (ctypes.c_double * 2)(*qd)
    lib.scara2dof_mass(ctypes.byref(params), qc, M)
    lib.scara2dof_bias(ctypes.byref(params), qc, qdc, h)
    return np.array(M[:]).reshape(2, 2), np.array(h[:])


@pytest.mark.parametrize("q", CONFIGS, ids=[f"q={a:+.2f},{b:+.2f}" for a, b in CONFIGS])
def test_scara_dynamics_match_lagrangian(q: tuple[float, float], clib: ctypes.CDLL) -> None:
    rng = np.random.default_rng(CONFIGS.index(q))
    qd, qdd = rng.uniform(-3, 3, 2), rng.uniform(-20, 20, 2)
    ref = Scara2DOF()
    M_ref, h_ref = ref.mass(np.array(q)), ref.bias(np.array(q), qd)
    M_c, h_c = _scara_c(clib, np.array(q), qd)
    assert_allclose(M_c, M_ref, rtol=1e-13, atol=1e-15, err_msg="M(q) [kg.m2]")
    assert_allclose(M_c @ qdd + h_c, M_ref @ qdd + h_ref, rtol=1e-12, atol=1e-12,
                    err_msg="inverse dynamics tau [N.m]")


@pytest.mark.parametrize("version", [2, 3], ids=["fmi2", "fmi3"])
def test_scara_fmu_mass_and_acceleration(version: int) -> None:
    """M[i,j] and qdd outputs of the FMU (friction off) against the Lagrangian."""
    ref = Scara2DOF()
    scara = built("Scara2DOF", version)
    for j, q in enumerate(CONFIGS):
        qd, tau = np.array([0.7, -1.3]), np.array([3.0, -1.5]) * (j + 1)
        with Instance(scara) as plant:
            plant.initialize(**{
                "tau[1]": tau[0], "tau[2]": tau[1],
                "q_start[1]": q[0], "q_start[2]": q[1], "qd_start[1]": qd[0],
                "qd_start[2]": qd[1], "tau_c[1]": 0.0, "tau_c[2]": 0.0, "d[1]": 0.0,
                "d[2]": 0.0,
            })
            M = np.array(plant.get(["M[1,1]", "M[1,2]", "M[2,1]", "M[2,2]"])).reshape(2, 2)
            qdd = np.array(plant.get(["qdd[1]", "qdd[2]"]))
        M_ref = ref.mass(np.array(q))
        assert_allclose(M, M_ref, rtol=1e-13, err_msg=f"M at q={q}")
        assert_allclose(M_ref @ qdd + ref.bias(np.array(q), qd), tau, rtol=1e-12, atol=1e-12,
                        err_msg=f"tau = M qdd + h at q={q}")


# --------------------------------------------------------------------------- failures


def _one_step(lib: ctypes.CDLL, case: Case, tau: list[float]) -> tuple[int, str, ArmState]:
    model, _keep = c_arm(lib, case)
    state = ArmState()
    for i in range(case.n):
        state.q[i], state.qd[i] = case.q_start[i], case.qd_start[i]
    msg = ctypes.create_string_buffer(256)
    rc = lib.arm_step(ctypes.byref(model), ctypes.byref(state),
                      (ctypes.c_double * MAX_JOINTS)(*tau), H, msg, 256)
    return rc, msg.value.decode(), state


@pytest.mark.parametrize(
    ("case", "tau", "match"),
    [
        (Case("Link1DOF", {"m": 0.0}, np.zeros_like, 0.0, frozenset()), [1.0], "singular"),
        (Case("Link1DOF", {}, np.zeros_like, 0.0, frozenset(), qd_start=(0.3,)),
         [float("nan")], "non-finite"),
        (Case("Link1DOF", {"peak": 0.5}, np.zeros_like, 0.0, frozenset()), [1.0], "peak >= 1"),
        (Case("Scara2DOF", {"m": (0.0, 0.0), "Jc": (0.0, 0.0), "Jm": (0.0, 1e-5)},
              np.zeros_like, 0.0, frozenset(), q_start=(0.0, 0.0), qd_start=(1.0, 0.0)),
         [0.0, 0.0], "singular"),
    ],
    ids=["link-zero-inertia", "nan-torque", "peak-below-one", "scara-singular"],
)
def test_step_failure_leaves_state(clib: ctypes.CDLL, case: Case, tau: list[float],
                                   match: str) -> None:
    rc, msg, state = _one_step(clib, case, tau)
    assert rc != 0
    assert match in msg
    assert state.q[: case.n] == list(case.q_start)
    assert state.qd[: case.n] == list(case.qd_start)
