"""The built-in plant FMUs seen through FMI (2.0 and 3.0), loaded by fmpy.

Simulation: a held torque beyond friction moves the joint in its direction with the
acceleration (tau - tau_c) / J of the model, to 1e-9. The FMI layer: calls out of sequence,
bad parameters and non-finite inputs return an error status with a log message naming the
function or variable, and the instance stays usable after a reset; the variables of the
modelDescription and of the C code agree (name, value reference, start value).
"""

from __future__ import annotations

import math
import re

import fmpy
import numpy as np
import pytest
from fmu_helpers import CASE_IDS, CASES, ERROR, OK, Instance, built, status_of
from numpy.testing import assert_allclose

H = 1e-3  # communication step [s]


def element(fmu_name: str, base: str) -> str:
    """``base`` for Link1DOF, ``base[1]`` for Scara2DOF."""
    return base if fmu_name == "Link1DOF" else f"{base}[1]"


@pytest.fixture(params=CASES, ids=CASE_IDS)
def instance(request: pytest.FixtureRequest):
    with Instance(built(*request.param)) as inst:
        yield inst


# ---- simulation with fmpy.simulate_fmu --------------------------------------------------


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("tau", [8.0, -8.0], ids=["forward", "backward"])
def test_link_accelerates_by_torque_minus_coulomb(version: int, tau: float) -> None:
    """J = 1 kg.m2, tau_c = 5 N.m: qdd = sgn(tau) (|tau| - 5) / 1 = +-3 rad/s2 throughout."""
    fmu = built("Link1DOF", version)
    signal = np.array([(0.0, tau)], dtype=[("time", float), ("tau", float)])
    result = fmpy.simulate_fmu(
        str(fmu.path), stop_time=0.2, output_interval=H, input=signal, validate=True
    )
    t = result["time"]
    qdd = math.copysign(abs(tau) - 5.0, tau)
    assert_allclose(result["qdd"], qdd, rtol=0, atol=1e-9)
    assert_allclose(result["qd"], qdd * t, rtol=0, atol=1e-9)
    assert_allclose(result["q"], 0.5 * qdd * t**2, rtol=0, atol=1e-9)
    assert_allclose(result["tau_f"], math.copysign(5.0, tau), rtol=0, atol=1e-9)
    assert set(result["mode"]) == {1 if tau > 0 else -1}


def scara_mass_matrix(q2: float) -> np.ndarray:
    """M(q) of Table II with the defaults of fmus/VARIABLES.md, written out independently."""
    l1, m1, m2, lc1, lc2 = 0.35, 11.17, 6.82, 0.30, 0.18
    Jc1, Jc2 = m1 * 0.35**2 / 12, m2 * 0.29**2 / 12
    rotor1, rotor2 = 3.3e-5 * 80**2, 1.4e-5 * 100**2
    link2 = Jc2 + m2 * lc2**2
    coupling = m2 * l1 * lc2 * math.cos(q2)
    M11 = Jc1 + m1 * lc1**2 + link2 + m2 * l1**2 + 2 * coupling + rotor1
    return np.array([[M11, link2 + coupling], [link2 + coupling, link2 + rotor2]])


@pytest.mark.parametrize("version", [2, 3])
def test_scara_joint1_breaks_away_joint2_holds(version: int) -> None:
    """tau[1] = 40 N.m > 1.2 * 19 breaks joint 1 away; joint 2 holds the reaction
    |M21 qdd1| ~ 4.5 N.m < 1.2 * 9. Then M11 qdd1 = 40 - 19 - 0.5 qd1 with M11 constant."""
    fmu = built("Scara2DOF", version)
    columns = [("time", float), ("tau[1]", float), ("tau[2]", float)]
    signal = np.array([(0.0, 40.0, 0.0)], dtype=columns)
    result = fmpy.simulate_fmu(str(fmu.path), stop_time=0.2, output_interval=H, input=signal)
    t = result["time"]
    M = scara_mass_matrix(0.0)
    qd1 = 42.0 * (1.0 - np.exp(-0.5 * t / M[0, 0]))
    assert_allclose(result["qd[1]"], qd1, rtol=1e-6, atol=1e-9)
    assert np.all(np.diff(result["q[1]"]) > 0)
    assert_allclose(result["q[2]"], 0.0, atol=1e-12)
    assert set(result["mode[1]"]) == {1} and set(result["mode[2]"]) == {0}
    q1 = result["q[1]"]
    assert_allclose(result["x"], 0.35 * np.cos(q1) + 0.29 * np.cos(q1), rtol=0, atol=1e-12)
    assert_allclose(result["y"], 0.35 * np.sin(q1) + 0.29 * np.sin(q1), rtol=0, atol=1e-12)
    for (i, j), name in np.ndenumerate(np.array([["M[1,1]", "M[1,2]"], ["M[2,1]", "M[2,2]"]])):
        assert_allclose(result[name], M[i, j], rtol=1e-12)


def test_scara_outputs_follow_start_angles() -> None:
    """x, y and M are computed from q: checked at q_start = (0.4, -1.1) in initialization mode."""
    with Instance(built("Scara2DOF", 2)) as inst:
        inst.enter_initialization()
        inst.set({"q_start[1]": 0.4, "q_start[2]": -1.1})
        x, y, M12, M22 = inst.get(["x", "y", "M[1,2]", "M[2,2]"])
        assert_allclose([x, y], [0.35 * math.cos(0.4) + 0.29 * math.cos(-0.7),
                                 0.35 * math.sin(0.4) + 0.29 * math.sin(-0.7)], rtol=1e-14)
        assert_allclose([M12, M22], scara_mass_matrix(-1.1)[:, 1], rtol=1e-12)


# ---- variables: modelDescription against the C code -----------------------------------


def test_variables_match_model_description(instance: Instance) -> None:
    """Every variable: the C side knows it under the XML name and value reference, starts at
    the XML start value, refuses to set outputs and time, and gives finite outputs."""
    variables = instance.fmu.description.modelVariables
    instance.initialize()
    for v in variables:
        if v.type in ("Integer", "Int32"):
            assert instance.get_int([v.name])[0] in (-1, 0, 1)
        else:
            assert math.isfinite(instance.get([v.name])[0]), v.name
        if v.start is not None:
            assert instance.get([v.name])[0] == float(v.start), v.name
    instance.slave.reset()
    instance.enter_initialization()
    for v in variables:
        if v.type in ("Integer", "Int32"):
            continue
        value = math.nan if v.causality in ("parameter", "input") else 0.0
        assert status_of(instance.set, {v.name: value}) == ERROR
        expected = {
            "parameter": f"{v.name} = nan refused",
            "input": f"{v.name} = nan refused",
            "output": f"{v.name} is an output",
            "independent": f"{v.name} is the independent variable",
        }
        assert expected[v.causality] in instance.log[-1][2]


# ---- call sequence ------------------------------------------------------------------------


def _in_step_mode(inst: Instance) -> Instance:
    inst.initialize()
    return inst


def _terminated(inst: Instance) -> Instance:
    inst.initialize()
    inst.slave.terminate()
    return inst


def _in_initialization(inst: Instance) -> Instance:
    inst.enter_initialization()
    return inst


def _get_real(inst: Instance, vr: list[int]) -> list[float]:
    return inst.slave.getReal(vr) if inst.fmu.fmi_version == 2 else inst.slave.getFloat64(vr)


# scenario: (faulty call on a fresh instance -> status, pattern of the logged message)
SEQUENCE_ERRORS = {
    "doStep-before-initialization": (
        lambda i: status_of(i.do_step, 0.0, H),
        r"DoStep: not allowed in the instantiated state",
    ),
    "get-before-initialization": (
        lambda i: status_of(i.get, ["time"]),
        r"Get(Real|Float64): not allowed in the instantiated state",
    ),
    "exit-before-enter-initialization": (
        lambda i: status_of(i.slave.exitInitializationMode),
        r"ExitInitializationMode: not allowed in the instantiated state",
    ),
    "enter-initialization-twice": (
        lambda i: status_of(_in_initialization(i).enter_initialization),
        r"not allowed in initialization mode",
    ),
    "doStep-in-initialization": (
        lambda i: status_of(_in_initialization(i).do_step, 0.0, H),
        r"DoStep: not allowed in initialization mode",
    ),
    "parameter-in-step-mode": (
        lambda i: status_of(_in_step_mode(i).set, {element(i.fmu.name, "tau_c"): 1.0}),
        r"tau_c(\[1\])? is a fixed parameter, it can only be set before the end of initialization",
    ),
    "doStep-after-terminate": (
        lambda i: status_of(_terminated(i).do_step, 0.0, H),
        r"DoStep: not allowed in the terminated state",
    ),
    "input-after-terminate": (
        lambda i: status_of(_terminated(i).set, {element(i.fmu.name, "tau"): 1.0}),
        r"Set(Real|Float64): not allowed in the terminated state",
    ),
    "terminate-twice": (
        lambda i: status_of(_terminated(i).slave.terminate),
        r"Terminate: not allowed in the terminated state",
    ),
    "doStep-at-wrong-time": (
        lambda i: status_of(_in_step_mode(i).do_step, 0.5, H),
        r"currentCommunicationPoint = 0.5 but the FMU is at t = 0",
    ),
    "doStep-zero-step": (
        lambda i: status_of(_in_step_mode(i).do_step, 0.0, 0.0),
        r"communicationStepSize = 0 must be finite and > 0",
    ),
    "doStep-nan-step": (
        lambda i: status_of(_in_step_mode(i).do_step, 0.0, math.nan),
        r"communicationStepSize = nan must be finite and > 0",
    ),
    "unknown-value-reference": (
        lambda i: status_of(_get_real, _in_step_mode(i), [9999]),
        r"unknown value reference 9999",
    ),
    "integer-read-as-real": (
        lambda i: status_of(_in_step_mode(i).get, [element(i.fmu.name, "mode")]),
        r"mode(\[1\])? \(value reference \d+\) is not a Float64",
    ),
    "fmu-state-missing": (  # Link1DOF has FMU states (canGetAndSetFMUstate), Scara2DOF not
        lambda i: status_of(_in_step_mode(i).slave.setFMUState, None),
        r"SetFMU[sS]tate: (not supported|no FMU state given)",
    ),
}


@pytest.mark.parametrize("scenario", list(SEQUENCE_ERRORS))
def test_call_out_of_sequence_is_an_error(instance: Instance, scenario: str) -> None:
    """The faulty call returns an error status and logs why; reset makes the instance usable."""
    run, message = SEQUENCE_ERRORS[scenario]
    assert run(instance) == ERROR
    assert instance.log, "no log message"
    assert instance.log[-1][0] == ERROR
    assert instance.log[-1][1] == "logStatusError"
    assert_message(instance, message)
    instance.slave.reset()
    instance.initialize()
    assert instance.do_step(0.0, H) == pytest.approx(H, abs=0)


def assert_message(instance: Instance, pattern: str) -> None:
    assert re.search(pattern, instance.messages()), instance.messages()


def test_get_after_terminate_gives_final_values(instance: Instance) -> None:
    """Allowed by FMI 2 and 3 (terminated state): the values at the last communication point."""
    tau = element(instance.fmu.name, "tau")
    q = element(instance.fmu.name, "q")
    instance.initialize(**{tau: 50.0})
    for k in range(10):
        instance.do_step(k * H, H)
    before = instance.get([q, "time"])
    instance.slave.terminate()
    assert instance.get([q, "time"]) == before
    assert before[0] > 0 and before[1] == 10 * H


def test_failed_initialization_enters_error_state() -> None:
    """J = Jc + m lc^2 = 0 passes the per-parameter checks but not exitInitializationMode;
    afterwards only get, reset and free are allowed."""
    with Instance(built("Link1DOF", 3)) as inst:
        inst.enter_initialization()
        inst.set({"lc": 0.0})
        assert status_of(inst.slave.exitInitializationMode) == ERROR
        assert_message(inst, r"J = Jc \+ m\*lc\^2 = 0 must be > 0")
        assert status_of(inst.do_step, 0.0, H) == ERROR
        assert_message(inst, r"DoStep: not allowed in the error state")
        assert inst.get(["lc"]) == [0.0]
        inst.slave.reset()
        inst.initialize()
        assert inst.get(["lc"]) == [1.0]


def test_reset_restores_start_values_and_reproduces_run(instance: Instance) -> None:
    tau = element(instance.fmu.name, "tau")
    q = element(instance.fmu.name, "q")
    tau_c = element(instance.fmu.name, "tau_c")

    def run(**parameters: float) -> float:
        instance.initialize(**{tau: 60.0}, **parameters)
        for k in range(50):
            instance.do_step(k * H, H)
        return instance.get([q])[0]

    first = run()
    instance.slave.reset()
    changed = run(**{tau_c: 1.0})
    instance.slave.reset()
    assert run() == first and changed > first


# ---- parameters and inputs ----------------------------------------------------------------

BAD_PARAMETERS = [
    ("Link1DOF", "m", 0.0, "m = 0 refused: must be > 0"),
    ("Link1DOF", "l", -1.0, "l = -1 refused: must be > 0"),
    ("Link1DOF", "Jc", -0.1, "Jc = -0.1 refused: must be >= 0"),
    ("Link1DOF", "tau_c", -1.0, "tau_c = -1 refused: must be >= 0"),
    ("Link1DOF", "d", -0.5, "d = -0.5 refused: must be >= 0"),
    ("Link1DOF", "peak", 0.5, "peak = 0.5 refused: must be >= 1"),
    ("Link1DOF", "w_stribeck", -1.0, "w_stribeck = -1 refused: must be >= 0"),
    ("Link1DOF", "h_max", 0.0, "h_max = 0 refused: must be > 0"),
    ("Link1DOF", "m", math.nan, "m = nan refused: not a finite number"),
    ("Link1DOF", "q_start", math.inf, "q_start = inf refused: not a finite number"),
    ("Scara2DOF", "m[2]", 0.0, "m[2] = 0 refused: must be > 0"),
    ("Scara2DOF", "N[1]", 0.0, "N[1] = 0 refused: must be > 0"),
    ("Scara2DOF", "Jm[2]", -1e-5, "Jm[2] = -1e-05 refused: must be >= 0"),
    ("Scara2DOF", "tau_c[2]", -9.0, "tau_c[2] = -9 refused: must be >= 0"),
    ("Scara2DOF", "peak[1]", 0.9, "peak[1] = 0.9 refused: must be >= 1"),
    ("Scara2DOF", "lc[1]", math.nan, "lc[1] = nan refused: not a finite number"),
]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize(("model", "name", "value", "message"), BAD_PARAMETERS,
                         ids=[f"{m}-{n}={v}" for m, n, v, _ in BAD_PARAMETERS])
def test_bad_parameter_is_refused(model: str, name: str, value: float, message: str,
                                  version: int) -> None:
    """Refused when set (old value kept), with the parameter named; a good value then works."""
    with Instance(built(model, version)) as inst:
        inst.enter_initialization()
        before = inst.get([name])
        assert status_of(inst.set, {name: value}) == ERROR
        assert message in inst.messages()
        assert inst.get([name]) == before
        inst.slave.exitInitializationMode()
        inst.do_step(0.0, H)


@pytest.mark.parametrize("version", [2, 3])
def test_scara_zero_joint_inertia_refused_at_initialization(version: int) -> None:
    with Instance(built("Scara2DOF", version)) as inst:
        inst.enter_initialization()
        inst.set({"Jc[2]": 0.0, "lc[2]": 0.0, "Jm[2]": 0.0})
        assert status_of(inst.slave.exitInitializationMode) == ERROR
        assert "inertia of joint 2, Jc[2] + m[2]*lc[2]^2 + Jm[2]*N[2]^2 = 0" in inst.messages()


@pytest.mark.parametrize(("value", "text"), [(math.nan, "nan"), (-math.inf, "-inf")])
def test_non_finite_input_is_refused(instance: Instance, value: float, text: str) -> None:
    tau = "tau" if instance.fmu.name == "Link1DOF" else "tau[2]"
    instance.initialize()
    assert status_of(instance.set, {tau: value}) == ERROR
    assert f"{tau} = {text} refused: not a finite number" in instance.messages()
    instance.do_step(0.0, H)  # the refused value was not taken
    assert math.isfinite(instance.get([element(instance.fmu.name, "q")])[0])


# ---- time, logging, instantiation ---------------------------------------------------------


def test_time_counts_steps(instance: Instance) -> None:
    """start + n h: 1000 steps of 1 ms end at exactly 1000 * 0.001 (t += h would not);
    a new step size continues from there."""
    instance.initialize(start_time=0.0)
    for k in range(1000):
        last = instance.do_step(k * H, H)
    assert last == 1000 * H
    for k in range(10):
        last = instance.do_step(1.0 + k * H / 2, H / 2)
    assert last == 1.0 + 10 * (H / 2)
    assert instance.get(["time"]) == [last]


@pytest.mark.parametrize(("model", "version"), CASES, ids=CASE_IDS)
def test_debug_logging(model: str, version: int) -> None:
    """Calls are logged (status OK) only with logging on; categories switch on and off."""
    with Instance(built(model, version), logging_on=True) as inst:
        inst.initialize()
        inst.do_step(0.0, H)
        assert "DoStep: t = 0, h = 0.001" in inst.messages(OK)
        assert status_of(inst.slave.setDebugLogging, True, ["logNonsense"]) == ERROR
        assert 'unknown log category "logNonsense"' in inst.messages()
        inst.slave.setDebugLogging(False, ["logStatusError", "logCalls"])
        count = len(inst.log)
        inst.do_step(H, H)
        assert status_of(inst.do_step, 0.0, H) == ERROR  # wrong time, not logged now
        assert len(inst.log) == count


@pytest.mark.parametrize(("model", "version"), CASES, ids=CASE_IDS)
def test_wrong_instantiation_token_is_refused(model: str, version: int) -> None:
    inst = Instance(built(model, version), instantiate=False)
    inst.slave.guid = "{00000000-0000-0000-0000-000000000000}"
    with pytest.raises(Exception, match="instantiate"):
        inst.instantiate()
    assert "does not match" in inst.messages()
    inst.close()


def test_fmi3_event_mode_is_refused() -> None:
    inst = Instance(built("Link1DOF", 3), instantiate=False)
    with pytest.raises(Exception, match="instantiate"):
        inst.instantiate(eventModeUsed=True)
    assert "eventModeUsed = true but this FMU has no event mode" in inst.messages()
    inst.close()
    with Instance(built("Link1DOF", 3)) as inst:
        inst.initialize()
        assert status_of(inst.slave.enterStepMode) == ERROR
        assert "fmi3EnterStepMode: not allowed: this FMU has no event mode" in inst.messages()


def test_fmi2_status_queries() -> None:
    with Instance(built("Link1DOF", 2)) as inst:
        inst.initialize()
        inst.do_step(0.0, H)
        assert inst.slave.getBooleanStatus(3) is False  # fmi2Terminated
        assert status_of(inst.slave.getStatus, 0) == 2  # fmi2DoStepStatus: fmi2Discard
        assert "status kind 0 is not available" in inst.messages(2)


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_link1dof_fmu_state_round_trip(fmi_version: int) -> None:
    """Link1DOF gets and sets its FMU state: a step repeated after setting the state back
    ends where the first one did (time too); another torque from the same state does not."""
    with Instance(built("Link1DOF", fmi_version)) as inst:
        inst.initialize(tau_c=0.0)
        inst.set({"tau": 2.0})
        inst.do_step(0.0, H)
        state = inst.slave.getFMUState()
        inst.do_step(H, H)
        first = inst.get(["q", "qd"])
        inst.slave.setFMUState(state)
        inst.do_step(H, H)  # at the time of the state again, not 2 H
        assert inst.get(["q", "qd"]) == first
        inst.slave.setFMUState(state)
        inst.set({"tau": -2.0})
        inst.do_step(H, H)
        assert inst.get(["qd"])[0] < first[1]
        inst.slave.freeFMUState(state)
