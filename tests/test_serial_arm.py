"""SerialArm FMUs generated from URDFs against pinocchio, and the stick/slip decision.

Dynamics: M(q) (output ``M[i,j]``), the bias torques h(q, qd) (from ``tau - M qdd`` at
initialization with friction off) and the forward dynamics (``qdd``) of the FMU are
compared with pinocchio's ``crba``, ``rnea`` and ``aba`` on the same URDF at random
states, to RTOL relative to the largest entry; the rotor inertia as pinocchio's
``armature``, the payload as a point inertia added to the last body.

Modes: ``arm.c`` decides the friction modes of the joints at rest by pivoting on the
complementarity problem; the enumeration of every stuck set (``enumerate_modes = 1``)
must give the same modes, accelerations and friction torques, bit for bit, at random
coupled states.
"""

from __future__ import annotations

import ctypes
import re
import subprocess

import numpy as np
import pinocchio as pin  # the reference (pip package 'pin', dev extra)
import pytest
from fmu_helpers import Instance
from numpy.testing import assert_allclose, assert_array_equal
from serial_helpers import arm, mass_names, names, pin_configuration, random_state

from tdcim_cosim.experiment import fmubuild
from tdcim_cosim.paths import FMU_SOURCES

RTOL = 1e-10
TRIALS = 8


def _fmu_dynamics(a, q, qd, tau, values=None):
    """(M, qdd, tip) of the FMU at (q, qd) under tau with friction off."""
    n = a.n
    zero = {name: 0.0 for base in ("tau_c", "d") for name in names(base, n)}
    start = {**dict(zip(names("q_start", n), q, strict=True)),
             **dict(zip(names("qd_start", n), qd, strict=True)),
             **dict(zip(names("tau", n), tau, strict=True)), **zero, **(values or {})}
    with Instance(a.fmu) as inst:
        inst.initialize(**{k: float(v) for k, v in start.items()})
        M = np.array(inst.get(mass_names(n))).reshape(n, n)
        qdd = np.array(inst.get(names("qdd", n)))
        tip = np.array(inst.get(["x", "y", "z"]))
    return M, qdd, tip


def _relative(a, b):
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


@pytest.mark.parametrize(("label", "version"), [("ur5", 2), ("panda", 2), ("panda", 3),
                                                ("rpr", 2)],
                         ids=["ur5-6dof-fmi2", "panda-7dof-fmi2", "panda-7dof-fmi3",
                              "revolute-prismatic-fmi2"])
def test_dynamics_match_pinocchio(label: str, version: int) -> None:
    a = arm(label, version)
    model, data = a.pinocchio()
    assert model.nv == a.n
    rng = np.random.default_rng(13)
    worst = {"M": 0.0, "h": 0.0, "qdd": 0.0, "tip": 0.0}
    for _ in range(TRIALS):
        q, qd, tau = random_state(rng, a.n)
        M, qdd, tip = _fmu_dynamics(a, q, qd, tau)
        qp = pin_configuration(model, q)
        M_ref = pin.crba(model, data, qp)
        M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T
        h_ref = pin.rnea(model, data, qp, qd, np.zeros(a.n))
        qdd_ref = pin.aba(model, data, qp, qd, tau)
        pin.framesForwardKinematics(model, data, qp)
        tip_ref = data.oMf[model.getFrameId(a.chain.tip)].translation
        errors = {"M": _relative(M, M_ref), "h": _relative(tau - M @ qdd, h_ref),
                  "qdd": _relative(qdd, qdd_ref), "tip": float(np.abs(tip - tip_ref).max())}
        worst = {k: max(worst[k], v) for k, v in errors.items()}
    print(f"{label}: worst relative errors {worst}")
    assert worst["M"] < RTOL and worst["h"] < RTOL and worst["qdd"] < RTOL
    assert worst["tip"] < 1e-12


def test_rotor_inertia_and_payload_match_pinocchio() -> None:
    """Jm N^2 = pinocchio's armature; the payload a point mass at the tip frame."""
    a = arm("panda")
    n = a.n
    model, data = a.pinocchio()
    rng = np.random.default_rng(7)
    Jm, N, m_payload = rng.uniform(1e-5, 1e-4, n), rng.uniform(50, 120, n), 1.7
    model.armature = Jm * N**2
    tip = model.frames[model.getFrameId(a.chain.tip)]
    model.inertias[n] = model.inertias[n] + tip.placement.act(
        pin.Inertia(m_payload, np.zeros(3), np.zeros((3, 3))))
    data = model.createData()
    values = {**dict(zip(names("Jm", n), Jm, strict=True)),
              **dict(zip(names("N", n), N, strict=True)), "m_payload": m_payload,
              "g[1]": 0.3, "g[2]": -0.4, "g[3]": -9.7}
    model.gravity.linear = np.array([0.3, -0.4, -9.7])
    for _ in range(4):
        q, qd, tau = random_state(rng, n)
        M, qdd, _ = _fmu_dynamics(a, q, qd, tau, values)
        M_ref = pin.crba(model, data, q)
        M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T
        assert _relative(M, M_ref) < RTOL
        assert _relative(qdd, pin.aba(model, data, q, qd, tau)) < RTOL


def test_urdf_friction_and_damping_are_the_defaults() -> None:
    a = arm("rpr")
    with Instance(a.fmu) as inst:
        inst.initialize()
        assert inst.get(names("tau_c", 3)) == [1.5, 0.0, 0.0]
        assert inst.get(names("d", 3)) == [0.2, 0.0, 0.0]
    units = {v.name: (v.declaredType.unit if v.declaredType else None)
             for v in a.fmu.description.modelVariables}
    assert [units[f"q[{i}]"] for i in (1, 2, 3)] == ["rad", "m", "rad"]
    assert [units[f"tau[{i}]"] for i in (1, 2, 3)] == ["N.m", "N", "N.m"]
    assert units["d[2]"] == "N.s/m" and units["M[1,2]"] == "kg.m" and units["M[2,2]"] == "kg"


# --------------------------------------------------------------------------- mode decision

MAX_JOINTS = int(re.search(r"#define ARM_MAX_JOINTS (\d+)",
                           (FMU_SOURCES / "src" / "arm.h").read_text()).group(1))
MASS_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.POINTER(ctypes.c_double),
                           ctypes.POINTER(ctypes.c_double))
BIAS_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.POINTER(ctypes.c_double),
                           ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double))


class JointFriction(ctypes.Structure):
    _fields_ = [(k, ctypes.c_double) for k in ("tau_c", "d", "peak", "w_stribeck")]


class ArmModel(ctypes.Structure):
    _fields_ = [("n", ctypes.c_int), ("params", ctypes.c_void_p), ("mass", MASS_FN),
                ("bias", BIAS_FN), ("friction", JointFriction * MAX_JOINTS),
                ("h_max", ctypes.c_double), ("enumerate_modes", ctypes.c_int)]


class ArmState(ctypes.Structure):
    _fields_ = [*((k, ctypes.c_double * MAX_JOINTS) for k in ("q", "qd", "qdd", "tau_f")),
                ("mode", ctypes.c_int * MAX_JOINTS)]


@pytest.fixture(scope="module")
def armlib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    """arm.c alone, compiled with the FMUs' compiler and flags."""
    out = tmp_path_factory.mktemp("arm") / "libarm.so"
    subprocess.run([*fmubuild._compiler(), *fmubuild.CFLAGS, f"-I{FMU_SOURCES / 'src'}",
                    str(FMU_SOURCES / "src" / "arm.c"), "-o", str(out), *fmubuild.LIBS],
                   check=True, capture_output=True, text=True)
    lib = ctypes.CDLL(str(out))
    lib.arm_initialize.argtypes = [ctypes.POINTER(ArmModel), ctypes.POINTER(ArmState),
                                   ctypes.POINTER(ctypes.c_double), ctypes.c_char_p,
                                   ctypes.c_size_t]
    return lib


def _decide(lib, M, h, friction, qd, tau, enumerate_modes):
    n = len(qd)

    def mass(_p, _q, out):
        for k, v in enumerate(M.ravel()):
            out[k] = v

    def bias(_p, _q, _qd, out):
        for k, v in enumerate(h):
            out[k] = v

    model = ArmModel(n=n, mass=MASS_FN(mass), bias=BIAS_FN(bias), h_max=1e-4,
                     enumerate_modes=enumerate_modes)
    for i, (tau_c, peak) in enumerate(friction):
        model.friction[i] = JointFriction(tau_c, 0.1, peak, 0.0)
    state = ArmState()
    for i in range(n):
        state.qd[i] = qd[i]
    tau_c = (ctypes.c_double * n)(*tau)
    msg = ctypes.create_string_buffer(512)
    rc = lib.arm_initialize(ctypes.byref(model), ctypes.byref(state), tau_c, msg, 512)
    assert rc == 0, msg.value.decode()
    return (list(state.mode[:n]), list(state.qdd[:n]), list(state.tau_f[:n]))


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7])
def test_pivoting_equals_enumeration(armlib, n: int) -> None:
    rng = np.random.default_rng(100 + n)
    mixed = 0
    for _ in range(300):
        A = rng.normal(size=(n, n))
        M = A @ A.T + 0.05 * np.eye(n)  # coupled, positive definite
        h = rng.normal(scale=5.0, size=n)
        friction = [(rng.uniform(0, 8), rng.uniform(1, 1.5)) for _ in range(n)]
        qd = np.where(rng.random(n) < 0.7, 0.0, rng.normal(size=n))
        tau = rng.normal(scale=10.0, size=n)
        pivot = _decide(armlib, M, h, friction, qd, tau, 0)
        reference = _decide(armlib, M, h, friction, qd, tau, 1)
        assert_array_equal(pivot[0], reference[0])
        assert_array_equal(pivot[1], reference[1])
        assert_array_equal(pivot[2], reference[2])
        rest = [pivot[0][i] for i in range(n) if qd[i] == 0.0]
        mixed += 0 in rest and any(m != 0 for m in rest)
    print(f"n = {n}: {mixed} of 300 states with joints at rest both stuck and released")
    if n > 1:
        assert mixed > 30  # the coupled cases, not only all-stuck or all-sliding


def test_tie_goes_to_sticking(armlib) -> None:
    """A joint whose holding torque equals break-away exactly is stuck."""
    M = np.array([[2.0, 0.0], [0.0, 1.0]])
    modes, qdd, tau_f = _decide(armlib, M, np.zeros(2), [(3.0, 1.0), (1.0, 1.0)],
                                np.zeros(2), [3.0, 0.5], 0)
    assert modes == [0, 0] and qdd == [0.0, 0.0]
    assert_allclose(tau_f, [3.0, 0.5])
