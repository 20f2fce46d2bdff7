"""Controllers without a plant: hand-computed steps, estimators on known signals, the two
TDCIM forms, the errors of make_controller and what a controller gets from its block."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tdcim_cosim.controllers.base import Sample, as_diagonal
from tdcim_cosim.controllers.estimators import VelocityFromPosition, make_estimator
from tdcim_cosim.controllers.registry import make_controller, resolve_controller
from tdcim_cosim.controllers.tdc import TDC
from tdcim_cosim.controllers.tdcim import TDCIM
from tdcim_cosim.master.blocks import ControllerBlock

L = 1e-3


def _arr(x):
    return None if x is None else np.atleast_1d(np.asarray(x, dtype=float))


def sample(t, q_d, qd_d, qdd_d, q, qd=None, qdd=None) -> Sample:
    arr = _arr
    return Sample(t=t, q_d=arr(q_d), qd_d=arr(qd_d), qdd_d=arr(qdd_d), q=arr(q), qd=arr(qd),
                  qdd=arr(qdd))


# Three samples and the TDC torques computed by hand (Mbar = 2, KD = 20, KP = 100):
#  k = 0: thdd^ = 0 (no history)       u = 0.3 + 20 (0.2 - 0) + 100 (0.1 - 0)        = 14.3
#         tau0 = 0 - 2 * 0 + 2 * 14.3                                                 = 28.6
#  k = 1: thdd^ = (0.02 - 0) / L = 20  u = 0.3 + 20 (0.2003 - 0.02) + 100 (0.1002 - 1e-5) = 13.925
#         tau1 = 28.6 - 2 * 20 + 2 * 13.925                                           = 16.45
#  k = 2: thdd^ = (0.035 - 0.02) / L = 15
#         u = 0.3 + 20 (0.2006 - 0.035) + 100 (0.1004 - 4e-5)                         = 13.648
#         tau2 = 16.45 - 2 * 15 + 2 * 13.648                                          = 13.746
TDC_SAMPLES = [
    sample(0.000, 0.1000, 0.2000, 0.3, 0.00000, 0.000),
    sample(0.001, 0.1002, 0.2003, 0.3, 0.00001, 0.020),
    sample(0.002, 0.1004, 0.2006, 0.3, 0.00004, 0.035),
]
TDC_TORQUES = [28.6, 16.45, 13.746]


def test_tdc_matches_hand_computation_over_three_steps():
    tdc = TDC(Mbar=2.0, KD=20.0, KP=100.0)
    tdc.bind(L)
    torques = [tdc.step(s)[0] for s in TDC_SAMPLES]
    assert_allclose(torques, TDC_TORQUES, rtol=1e-12)


def test_tdc_reset_forgets_history():
    tdc = TDC(Mbar=2.0)
    tdc.bind(L)
    first = [tdc.step(s)[0] for s in TDC_SAMPLES]
    tdc.reset()
    assert_allclose([tdc.step(s)[0] for s in TDC_SAMPLES], first, rtol=0, atol=0)


def _random_samples(rng, n, steps):
    out = []
    for k in range(steps):
        q_d, qd_d, qdd_d, q, qd = rng.normal(size=(5, n))
        out.append(Sample(t=k * L, q_d=q_d, qd_d=qd_d, qdd_d=qdd_d, q=q, qd=qd))
    return out


@pytest.mark.parametrize("acceleration", ["velocity_difference", "position_difference"])
def test_tdcim_forms_agree_on_arbitrary_samples(acceleration):
    samples = _random_samples(np.random.default_rng(1), n=2, steps=50)
    forms = [TDCIM(Mbar=[0.5, 0.2], form=f, acceleration=acceleration, n=2)
             for f in ("internal_model", "compact")]
    for c in forms:
        c.bind(L)
    tau = np.array([[c.step(s) for c in forms] for s in samples])
    assert_allclose(tau[:, 0], tau[:, 1], rtol=1e-9, atol=1e-9)


def test_tdcim_is_tdc_plus_previous_tde_error():
    """eq. (24): u[k] = u_TDC[k] + eps[k-1], eps = u - thdd (estimated)."""
    samples = _random_samples(np.random.default_rng(2), n=1, steps=5)
    tdcim = TDCIM(Mbar=0.7, form="compact")
    tdcim.bind(L)
    taus = [tdcim.step(s)[0] for s in samples]
    u_prev, tau_prev, qd_prev = None, 0.0, None
    for s, tau in zip(samples, taus, strict=True):
        thdd = 0.0 if qd_prev is None else (s.qd[0] - qd_prev) / L
        u_tdc = s.qdd_d[0] + 20 * (s.qd_d[0] - s.qd[0]) + 100 * (s.q_d[0] - s.q[0])
        u = u_tdc + (0.0 if u_prev is None else u_prev - thdd)
        expected = tau_prev - 0.7 * thdd + 0.7 * u
        assert tau == pytest.approx(expected, rel=1e-12, abs=1e-12)
        u_prev, tau_prev, qd_prev = u, tau, s.qd[0]


def test_pd_and_pid_values():
    s = sample(0.0, 0.1, 0.2, 0.3, 0.0, 0.0)
    pd = make_controller("pd", {"Mbar": 2.0}, n=1)
    pd.bind(L)
    assert pd.step(s)[0] == pytest.approx(2.0 * 14.3, rel=1e-12)
    pid = make_controller("pid", {"Mbar": 2.0, "KI": 50.0}, n=1)
    pid.bind(L)
    # integral after one sample: (0.1 - 0) L
    assert pid.step(s)[0] == pytest.approx(2.0 * (14.3 + 50.0 * 0.1 * L), rel=1e-12)


# -- estimators ---------------------------------------------------------------------------

def _run_estimator(name, qs, qds, **kwargs):
    est = make_estimator(name, n=1, period=L, **kwargs)
    out = []
    for q, qd in zip(qs, qds, strict=True):
        out.append(est.update([float(q)], [float(qd)], None)[0])
    return np.array(out)


def test_velocity_difference_on_a_sine():
    t = np.arange(10) * L
    est = _run_estimator("velocity_difference", np.zeros(10), np.sin(t))
    assert est[0] == 0.0
    assert_allclose(est[1:], (np.sin(t[1:]) - np.sin(t[:-1])) / L, rtol=1e-12)
    # the backward difference is the mean acceleration over the last interval: cos(t - L/2)
    assert_allclose(est[1:], np.cos(t[1:] - L / 2), rtol=1e-6)


def test_position_difference_on_a_parabola():
    t = np.arange(10) * L
    est = _run_estimator("position_difference", 3.0 * t**2, np.zeros(10))
    assert_allclose(est[:2], 0.0, atol=0)
    assert_allclose(est[2:], 6.0, rtol=1e-6)


def test_low_pass_filter_on_a_constant_acceleration():
    """qd = 2 t: raw estimate 0 then 2; with T = 9 L, alpha = 0.1: 2 (1 - 0.9^k)."""
    k = np.arange(20)
    est = _run_estimator("velocity_difference", np.zeros(20), 2.0 * k * L,
                         filter_time_constant=9 * L)
    assert_allclose(est, 2.0 * (1 - 0.9**k), rtol=1e-9)


def test_velocity_from_position():
    v = VelocityFromPosition(L)
    assert_allclose([v.update(np.array([q]))[0] for q in (1.0, 1.002, 1.005)],
                    [0.0, 2.0, 3.0], rtol=1e-9)


def test_measured_acceleration_estimator_needs_qdd():
    est = make_estimator("plant", n=1, period=L)
    with pytest.raises(ValueError, match="needs the plant's acceleration output 'qdd'"):
        est.update([0.0], [0.0], None)


# -- registry errors ----------------------------------------------------------------------

MAKE_ERRORS = [
    pytest.param("tdcx", {"Mbar": 1}, r"unknown controller 'tdcx'; expected one of", id="unknown"),
    pytest.param("os.path:join", {}, r"is not a subclass of tdcim_cosim.controllers.base",
                 id="not-a-class"),
    pytest.param("no_such_module:X", {}, r"cannot import module 'no_such_module'",
                 id="bad-import"),
    pytest.param("tdc", {"Mbar": -1.0}, r"^Mbar: expected positive finite values", id="negative"),
    pytest.param("tdc", {"Mbar": "heavy"}, r"^Mbar: expected a number", id="not-a-number"),
    pytest.param("tdc", {"Mbar": [1, 2]}, r"^Mbar: expected a number or a list of 1", id="size"),
    pytest.param("tdc", {}, r"missing a required argument: 'Mbar'", id="missing"),
    pytest.param("tdc", {"Mbar": 1, "Kp": 1}, r"unexpected keyword argument 'Kp'",
                 id="unknown-param"),
    # TDCIM takes **kwargs: this used to escape as a TypeError (fixed in registry.py)
    pytest.param("tdcim", {"Mbar": 1, "Mbr": 1}, r"unexpected keyword argument 'Mbr'",
                 id="unknown-param-kwargs"),
    pytest.param("tdcim", {}, r"controller 'tdcim': .*'Mbar'", id="missing-kwargs"),
    pytest.param("tdcim", {"Mbar": 1, "form": "fast"}, r"form: expected 'internal_model'",
                 id="bad-form"),
    pytest.param("tdc", {"Mbar": 1, "acceleration": "magic"}, r"unknown estimator 'magic'",
                 id="bad-estimator"),
]


@pytest.mark.parametrize(("spec", "params", "match"), MAKE_ERRORS)
def test_make_controller_errors(spec, params, match):
    with pytest.raises(ValueError, match=match):
        make_controller(spec, params, n=1)


def test_resolve_by_import_path():
    assert resolve_controller("tdcim_cosim.controllers.tdcim:TDCIM") is TDCIM


def test_as_diagonal_broadcasts_a_scalar():
    assert_allclose(as_diagonal(2.0, 3, "Mbar"), [2.0, 2.0, 2.0])


# -- what a controller gets from the block (tdcim_cosim.controllers.base) ---------------------

class _Keeper(TDC):
    """TDC that keeps the sample's q array and a copy of it, as a user controller might."""

    def reset(self):
        super().reset()
        self.kept, self.copies, self.wrote = [], [], None

    def step(self, sample):
        self.kept.append(sample.q)
        self.copies.append(sample.q.copy())
        try:
            sample.q[0] = 99.0
        except ValueError as err:
            self.wrote = str(err)
        return super().step(sample)


def _block_steps(controller, qs):
    block = ControllerBlock("ctrl", controller)
    block.bind(L)
    taus = []
    for k, q in enumerate(qs):
        block.inputs["q_d"][...], block.inputs["q"][...] = 0.1, q
        block.do_step(k * L)
        taus.append(block.outputs["tau"].copy())
    return block, taus


def test_block_sample_is_read_only_view_valid_for_one_step():
    """The rule of tdcim_cosim.controllers.base: a kept sample.q shows the latest sample (0.03 after
    three steps, not 0.01), a copy keeps its own (0.01, 0.02, 0.03), and writing into
    sample.q raises, so the block's input buffer is unchanged."""
    keeper = _Keeper(Mbar=1.0)
    block, _ = _block_steps(keeper, [0.01, 0.02, 0.03])
    assert_allclose([a[0] for a in keeper.kept], [0.03, 0.03, 0.03], rtol=0)
    assert_allclose([a[0] for a in keeper.copies], [0.01, 0.02, 0.03], rtol=0)
    assert "read-only" in keeper.wrote
    assert block.inputs["q"][0] == 0.03


def test_block_gives_the_same_torques_as_direct_calls():
    """Through the block (views, no copies) or with fresh Samples: identical torques."""
    qs = [0.0, 0.00001, 0.00004]
    _, via_block = _block_steps(TDC(Mbar=2.0), qs)
    direct = TDC(Mbar=2.0)
    direct.bind(L)
    expected = [direct.step(sample(k * L, 0.1, 0, 0, q, 0)) for k, q in enumerate(qs)]
    assert_allclose(np.concatenate(via_block), np.concatenate(expected), rtol=0, atol=0)


@pytest.mark.parametrize("spec", ["tdc", "tdcim", "pd", "pid"])
def test_step_returns_a_new_array_each_time(spec):
    """The caller owns the returned torque: a kept result does not change later (TDC
    numbers as in TDC_SAMPLES for spec 'tdc')."""
    c = make_controller(spec, {"Mbar": 2.0}, n=1)
    c.bind(L)
    taus = [c.step(s) for s in TDC_SAMPLES]
    assert len({id(t) for t in taus}) == 3
    assert all(isinstance(t, np.ndarray) and t.shape == (1,) for t in taus)
    if spec == "tdc":
        assert_allclose(np.concatenate(taus), TDC_TORQUES, rtol=1e-12)


def test_tdcim_internal_model_state_for_two_joints():
    """k = 0: the model starts at the plant (theta_m = q, thd_m = qd), then advances by
    semi-implicit Euler: thdd_m = v_delta - KD thd_m - KP theta_m with v_delta = qdd_d +
    KD qd_d + KP q_d, so for q_d = (0.1, 0.2), qd_d = qdd_d = 0, q = qd = 0:
    thdd_m = 100 q_d, thd_m = L thdd_m, theta_m = L thd_m."""
    c = TDCIM(Mbar=[1.0, 1.0], n=2)
    c.bind(L)
    c.step(sample(0.0, [0.1, 0.2], [0, 0], [0, 0], [0, 0], [0, 0]))
    assert_allclose(c.thd_m, [10.0 * L, 20.0 * L], rtol=1e-12)
    assert_allclose(c.theta_m, [10.0 * L**2, 20.0 * L**2], rtol=1e-12)


def test_filter_off_returns_the_raw_estimate_exactly():
    qd = np.array([0.0, 0.1234567, 0.3])
    est = _run_estimator("velocity_difference", np.zeros(3), qd)
    assert est.tolist() == [0.0, 0.1234567 / L, (0.3 - 0.1234567) / L]
