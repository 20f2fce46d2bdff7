"""fmus/src/control_law.c against the Python controllers: the same torques bit for bit on
sample sequences (random, and recorded from a closed loop), for every law, estimator,
filter and velocity source; torque without commit; full Mbar; parameter errors."""

from __future__ import annotations

import ctypes
import itertools

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from tdcim_cosim.controllers.base import Sample
from tdcim_cosim.controllers.pid import PD, PID
from tdcim_cosim.controllers.tdc import TDC
from tdcim_cosim.controllers.tdcim import TDCIM
from tests.control_law_lib import NativeLaw, build, parameters_type

L = 1e-3


@pytest.fixture(scope="module")
def lib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    return build(tmp_path_factory.mktemp("control_law") / "libcontrol_law.so")


def _controllers(n: int, acceleration: str, filter_time_constant: float):
    rng = np.random.default_rng(n)
    gains = dict(Mbar=rng.uniform(0.1, 3.0, n).tolist(), KD=rng.uniform(5, 40, n).tolist(),
                 KP=rng.uniform(50, 400, n).tolist(), acceleration=acceleration,
                 filter_time_constant=filter_time_constant, n=n)
    return {
        "tdc": TDC(**gains),
        "tdcim": TDCIM(**gains),
        "tdcim_compact": TDCIM(form="compact", **gains),
        "pd": PD(**gains),
        "pid": PID(KI=rng.uniform(10, 200, n).tolist(), **gains),
    }


def _random_samples(n: int, steps: int, seed: int = 0) -> list[tuple]:
    """Smooth signals with noise: the differences the estimators take are not exact."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps)[:, None] * L
    w = rng.uniform(1, 5, n)
    q_d, qd_d, qdd_d = np.sin(w * t), w * np.cos(w * t), -w**2 * np.sin(w * t)
    q = q_d + 1e-3 * rng.normal(size=(steps, n))
    qd = qd_d + 1e-2 * rng.normal(size=(steps, n))
    qdd = qdd_d + rng.normal(size=(steps, n))
    return list(zip(q_d, qd_d, qdd_d, q, qd, qdd, strict=True))


def _python_torques(controller, samples, *, velocity: bool, acceleration: bool):
    controller.bind(L)
    out = []
    for k, (q_d, qd_d, qdd_d, q, qd, qdd) in enumerate(samples):
        s = Sample(k * L, q_d, qd_d, qdd_d, q, qd if velocity else None,
                   qdd if acceleration else None)
        out.append(controller.step(s))
    return np.array(out)


def _native_torques(law: NativeLaw, samples, *, velocity: bool, acceleration: bool):
    return np.array([law.step(q_d, qd_d, qdd_d, q, qd if velocity else None,
                              qdd if acceleration else None)
                     for q_d, qd_d, qdd_d, q, qd, qdd in samples])


CASES = [(n, est, tf, vel) for n, est, tf, vel in itertools.product(
    (1, 2, 3), ("velocity_difference", "position_difference", "plant"), (0.0, 0.004),
    (True, False))]


@pytest.mark.parametrize("n, acceleration, filter_time_constant, velocity", CASES,
                         ids=[f"n{c[0]}-{c[1]}-T{c[2]}-{'qd' if c[3] else 'noqd'}" for c in CASES])
def test_native_law_is_bit_identical_to_python(lib, n, acceleration, filter_time_constant,
                                               velocity):
    samples = _random_samples(n, 200, seed=n)
    measured_qdd = acceleration == "plant"
    for name, controller in _controllers(n, acceleration, filter_time_constant).items():
        expected = _python_torques(controller, samples, velocity=velocity,
                                   acceleration=measured_qdd)
        law = NativeLaw.like(lib, controller, velocity=velocity, acceleration=measured_qdd)
        got = _native_torques(law, samples, velocity=velocity, acceleration=measured_qdd)
        assert np.all(np.isfinite(expected)) and np.abs(expected).max() > 0
        assert_array_equal(got, expected, err_msg=name)


def test_native_law_serves_the_arm_maximum_of_joints(lib):
    n = lib.control_law_max_joints()
    assert n >= 6
    samples = _random_samples(n, 50, seed=7)
    for name, controller in _controllers(n, "velocity_difference", 0.0).items():
        expected = _python_torques(controller, samples, velocity=True, acceleration=False)
        got = _native_torques(NativeLaw.like(lib, controller), samples, velocity=True,
                              acceleration=False)
        assert_array_equal(got, expected, err_msg=name)


def test_recorded_closed_loop_samples_bit_identical(lib):
    """Samples of a real closed loop: a 1-DOF link with Coulomb friction under TDCIM,
    integrated here by semi-implicit Euler (what matters is that q, qd come from a
    controlled plant: stick phases give exactly repeated values)."""
    ctrl = TDCIM(Mbar=0.5, KD=20.0, KP=100.0)
    ctrl.bind(L)
    q = qd = 0.0
    samples, tau = [], 0.0
    for k in range(3000):
        t = k * L
        q_d, qd_d, qdd_d = 0.5 * t**2 - t, t - 1.0, 1.0
        sample = tuple(np.array([x]) for x in (q_d, qd_d, qdd_d, q, qd, 0.0))
        samples.append(sample)
        tau = ctrl.step(Sample(t, *sample[:5]))[0]
        stuck = qd == 0.0 and abs(tau) <= 2.0
        qdd = 0.0 if stuck else (tau - 2.0 * np.sign(qd or tau)) / 1.0
        qd_new = qd + L * qdd
        qd = 0.0 if qd * qd_new < 0 else qd_new
        q = q + L * qd
    assert sum(1 for s in samples if s[4][0] == 0.0) >= 3  # the link did stick
    for name, controller in _controllers(1, "velocity_difference", 0.0).items():
        expected = _python_torques(controller, samples, velocity=True, acceleration=False)
        got = _native_torques(NativeLaw.like(lib, controller), samples, velocity=True,
                              acceleration=False)
        assert_array_equal(got, expected, err_msg=name)


def test_torque_does_not_commit(lib):
    """Torques computed for other values at the same instant leave no trace: only the
    last one before the commit counts."""
    samples = _random_samples(2, 100, seed=3)
    for name, controller in _controllers(2, "position_difference", 0.004).items():
        expected = _python_torques(controller, samples, velocity=False, acceleration=False)
        law = NativeLaw.like(lib, controller, velocity=False)
        got = []
        for k, sample in enumerate(samples):
            other = tuple(x + 0.1 * (k + 1) for x in sample)
            law.torque(*other[:4])
            law.torque(*other[:4])
            got.append(law.torque(*sample[:4]))
            assert law.steps == k
            assert law.commit() == 0
        assert_array_equal(np.array(got), expected, err_msg=name)


def test_commit_needs_a_computed_step_and_reset_forgets(lib):
    controller = TDC(Mbar=[1.0, 2.0], n=2)
    controller.bind(L)
    law = NativeLaw.like(lib, controller)
    assert law.commit() != 0
    samples = _random_samples(2, 20)
    first = _native_torques(law, samples, velocity=True, acceleration=False)
    assert law.commit() != 0  # already committed
    law.reset()
    assert law.steps == 0
    assert_array_equal(_native_torques(law, samples, velocity=True, acceleration=False), first)


def test_diagonal_mbar_given_as_full_matrix_is_bit_identical(lib):
    samples = _random_samples(3, 100, seed=5)
    for name, controller in _controllers(3, "velocity_difference", 0.0).items():
        expected = _python_torques(controller, samples, velocity=True, acceleration=False)
        law = NativeLaw.like(lib, controller, Mbar_full=np.diag(controller.Mbar))
        got = _native_torques(law, samples, velocity=True, acceleration=False)
        assert_array_equal(got, expected, err_msg=name)


def test_full_mbar_tdc_and_pd_follow_the_matrix_law(lib):
    """tau[k] = tau[k-1] - Mbar thdd[k-1] + Mbar u[k] (TDC), Mbar u[k] (PD) with a full
    symmetric Mbar, against numpy."""
    n, samples = 2, _random_samples(2, 100, seed=9)
    Mbar = np.array([[1.2, 0.3], [0.3, 0.8]])
    gains = dict(Mbar=[1.0, 1.0], KD=[20.0, 30.0], KP=[100.0, 200.0], n=n)
    KD, KP = np.array(gains["KD"]), np.array(gains["KP"])
    for cls in (TDC, PD):
        controller = cls(**gains)
        controller.bind(L)
        got = _native_torques(NativeLaw.like(lib, controller, Mbar_full=Mbar), samples,
                              velocity=True, acceleration=False)
        tau_prev, qd_prev, expected = np.zeros(n), None, []
        for q_d, qd_d, qdd_d, q, qd, _ in samples:
            thdd = np.zeros(n) if qd_prev is None else (qd - qd_prev) / L
            qd_prev = qd
            u = qdd_d + KD * (qd_d - qd) + KP * (q_d - q)
            tau_prev = tau_prev - Mbar @ thdd + Mbar @ u if cls is TDC else Mbar @ u
            expected.append(tau_prev)
        assert_allclose(got, np.array(expected), rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("field, value, message", [
    ("n", 0, "n: expected 1 to"),
    ("n", 100, "n: expected 1 to"),
    ("kind", 9, "kind: expected"),
    ("estimator", 5, "estimator: expected"),
    ("L", 0.0, "L: expected a positive"),
    ("filter_time_constant", -1.0, "filter_time_constant: expected"),
    ("Mbar", 0.0, r"Mbar\[1\]: expected a positive"),
    ("KD", float("nan"), r"KD\[1\]: expected a positive"),
    ("KP", -1.0, r"KP\[1\]: expected a positive"),
])
def test_bad_parameters_are_refused_naming_them(lib, field, value, message):
    p = parameters_type(lib)()
    p.kind, p.n, p.L = 0, 1, L
    p.Mbar[0], p.KD[0], p.KP[0] = 1.0, 20.0, 100.0
    if isinstance(getattr(p, field), int | float):
        setattr(p, field, value)
    else:
        getattr(p, field)[0] = value
    with pytest.raises(ValueError, match=message):
        NativeLaw(lib, p)


def test_plant_estimator_needs_measured_acceleration(lib):
    controller = TDC(Mbar=1.0, acceleration="plant")
    controller.bind(L)
    with pytest.raises(ValueError, match="estimator: 'plant' needs the plant's acceleration"):
        NativeLaw.like(lib, controller, acceleration=False)
