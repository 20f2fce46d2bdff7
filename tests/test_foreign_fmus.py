"""Third-party FMUs drop in: foreign names and units, model exchange, several FMUs, and
the errors of broken FMUs (all FMUs real, compiled in the session; see foreign_fmus.py)."""

from __future__ import annotations

import copy
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from foreign_fmus import model_exchange_fmu, rewritten, shared_layer_fmu, with_symlink
from numpy.testing import assert_allclose, assert_array_equal

from tdcim_cosim.errors import ExperimentError, FMUError
from tdcim_cosim.experiment.runner import run_controller, run_experiment
from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.master.slave import FMUModel, FMUWarning
from tdcim_cosim.master.system import SystemDescriptionError
from tdcim_cosim.sweep.points import prepare_experiment
from tdcim_cosim.sweep.worker import _model as worker_model

DURATION = 2.0


@pytest.fixture(scope="session")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("foreign-fmus")


@pytest.fixture(scope="session")
def foreign(work) -> Path:
    """ForeignLink, FMI 3.0 CS: joint.angle [deg], joint.torque [mN.m], no acceleration."""
    return shared_layer_fmu("ForeignLink", 3, work)


@pytest.fixture(scope="session")
def smooth_cs(work) -> Path:
    return shared_layer_fmu("SmoothLink", 2, work)


@pytest.fixture(scope="session")
def smooth_me(work) -> Path:
    return model_exchange_fmu(work)


@pytest.fixture(scope="session")
def smooth_me3(work) -> Path:
    return model_exchange_fmu(work, fmi_version=3)


FOREIGN_PLANT = {
    "parameters": {"inertia": 1.0, "coulomb": {"value": 5.0, "unit": "N.m"}},
    "ports": {"tau": ["joint.torque"], "q": ["joint.angle"], "qd": ["joint.speed"],
              "tau_f": ["joint.friction"]},
    "start": {"q": ["angle0"], "qd": ["speed0"]},
}
BUILTIN_PLANT = {
    "builtin": "Link1DOF",
    "parameters": {"m": 1.0, "l": 1.0, "lc": 1.0, "g": 0.0, "tau_c": 5.0},
    "ports": {"tau": ["tau"], "q": ["q"], "qd": ["qd"], "tau_f": ["tau_f"]},
}


def _experiment(paper_dict, plant: dict, **changes):
    data = copy.deepcopy(paper_dict)
    data["plant"] = copy.deepcopy(plant)
    data["duration"] = DURATION
    data.update(changes)
    return experiment_from_dict(data, base_dir=Path.cwd())


def _max_errors(experiment) -> dict[str, float]:
    result = run_experiment(experiment)
    assert result.status == "ok", [r.failure for r in result.runs]
    return {r.label: r.metrics.max_abs_error_deg[0] for r in result.runs}


@pytest.mark.parametrize("velocity", [True, False], ids=["q-qd", "q-only"])
def test_foreign_plant_is_controlled_as_the_builtin(paper_dict, foreign, velocity):
    """TDC and TDCIM on ForeignLink (deg, mN.m, other names) give the built-in's errors."""
    plants = [{**FOREIGN_PLANT, "fmu": str(foreign)}, BUILTIN_PLANT]
    if not velocity:  # the estimators derive the velocity from the angles
        for p in plants:
            p["ports"] = {k: v for k, v in p["ports"].items() if k != "qd"}
    foreign_e, builtin_e = (_max_errors(_experiment(paper_dict, p)) for p in plants)
    assert set(foreign_e) == {"TDC", "TDCIM"}
    for label, e in builtin_e.items():
        assert_allclose(foreign_e[label], e, rtol=1e-3, atol=1e-6, err_msg=label)
    assert foreign_e["TDCIM"] < foreign_e["TDC"]


def test_units_are_converted_end_to_end(paper_dict, foreign):
    """The recorded signals are SI: the FMU's deg, deg/s and mN.m never reach the master."""
    e = _experiment(paper_dict, {**FOREIGN_PLANT, "fmu": str(foreign)})
    run = run_controller(e, 0)
    s = run.recording.signals
    assert_allclose(s["q"][0], [0.5], rtol=1e-12)      # q_d(0) = 0.5 rad, set as 28.6 deg
    assert_allclose(s["qd"][0], [-1.0], rtol=1e-12)    # qd_d(0) = -1 rad/s
    sliding = np.abs(s["qd"][:, 0]) > 1e-3
    assert_allclose(np.abs(s["tau_f"][sliding, 0]), 5.0, rtol=1e-9)  # 5000 mN.m
    assert np.max(np.abs(s["tau"])) < 20.0  # N.m, not mN.m


def test_unit_forms_in_the_mapping(paper_dict, foreign):
    """``"name [unit]"`` and ``{name:, unit:}`` state a unit; a wrong one is refused."""
    plant = {**FOREIGN_PLANT, "fmu": str(foreign)}
    plant["ports"] = {**plant["ports"], "q": ["joint.angle [deg]"],
                      "qd": [{"name": "joint.speed", "unit": "deg/s"}]}
    assert run_controller(_experiment(paper_dict, plant), 0).status == "ok"
    plant["ports"]["q"] = ["joint.angle [N.m]"]
    with pytest.warns(FMUWarning, match="declares 'joint.angle' in 'deg', the mapping says"), \
            pytest.raises(SystemDescriptionError, match=r"plant\.q: FMU 'ForeignLink' variable "
                          r"'joint.angle' is in 'N.m' \[kg.m2.s-2\].*port's 'rad' \[rad\]"):
        run_controller(_experiment(paper_dict, plant), 0)


def test_incompatible_connection_names_both_ends(paper_dict, foreign):
    plant = {**FOREIGN_PLANT, "fmu": str(foreign)}
    e = _experiment(paper_dict, plant, components=[{
        "name": "drive", "builtin": "Drive", "ports": {"tau_cmd": ["tau_cmd"], "tau": ["tau"]}}],
        connections=["plant.tau <- drive.tau", "drive.tau_cmd <- ref.q_d"])
    with pytest.raises(SystemDescriptionError, match=r"connection drive.tau_cmd <- ref.q_d: "
                       r"incompatible units: ref.q_d is 'rad' \[rad\].*drive.tau_cmd is 'N.m' "
                       r"\[kg.m2.s-2\] \(FMU 'Drive' variables 'tau_cmd' \[N.m\]\)"):
        run_controller(e, 0)


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_drive_between_controller_and_foreign_plant(paper_dict, foreign, algorithm):
    """controller -> Drive (lag T_i, saturation) -> ForeignLink [mN.m]. Gauss-Seidel: the
    drive is stepped first and the plant gets its torque at t_k+1, held over [t_k, t_k+1)
    (with T_i = 0: the command at t_k, as a direct connection). Jacobi: the drive's torque
    at t_k (with T_i = 0: the command of the step before, one step of coupling delay)."""

    def with_drive(T_i: float, tau_max: float = 100.0):
        e = _experiment(paper_dict, {**FOREIGN_PLANT, "fmu": str(foreign)}, components=[{
            "name": "drive", "builtin": "Drive", "fmi_version": 3,
            "parameters": {"T_i": T_i, "tau_max": tau_max},
            "ports": {"tau_cmd": ["tau_cmd"], "tau": ["tau"]}}],
            connections=["plant.tau <- drive.tau", "drive.tau_cmd <- ctrl.tau"],
            controllers=[paper_dict["controllers"][0]], algorithm=algorithm)
        return run_controller(e, 0)

    ideal, lagged, limited = with_drive(0.0), with_drive(5e-4), with_drive(5e-4, 6.0)
    s = ideal.recording.signals
    if algorithm == "gauss_seidel":  # the last point has no step: it keeps the last one's
        assert_allclose(s["tau"][:-1], np.clip(s["tau_cmd"][:-1], -100, 100), rtol=1e-12,
                        atol=1e-12)
    else:
        assert_allclose(s["tau"][1:], np.clip(s["tau_cmd"][:-1], -100, 100), rtol=1e-12,
                        atol=1e-12)
    s = lagged.recording.signals
    held = s["drive.tau"][1:] if algorithm == "gauss_seidel" else s["drive.tau"][:-1]
    assert_allclose(s["tau"][:-1], held, rtol=0, atol=0)
    gain = 1 - np.exp(-1e-3 / 5e-4)  # exact discretisation of the lag
    u, drive = np.clip(s["tau_cmd"][:-1], -100, 100), s["drive.tau"]
    assert_allclose(drive[1:] - drive[:-1], gain * (u - drive[:-1]), atol=1e-9)
    assert lagged.status == ideal.status == "ok"
    assert np.max(np.abs(limited.recording.signals["tau"])) <= 6.0 + 1e-12


SMOOTH_PORTS = {"tau": ["tau"], "q": ["q"], "qd": ["qd"]}
SMOOTH_PARAMETERS = {"tau_c": 5.0, "w_s": 0.01}


@pytest.fixture(scope="module")
def smooth_runs(_paper_dict, smooth_cs, smooth_me, smooth_me3) -> dict:
    """The paper experiment on the smooth-friction link built as CS, FMI 2.0 ME and
    FMI 3.0 ME, run once for the tests below."""
    runs = {}
    for kind, path in (("cs", smooth_cs), ("me2", smooth_me), ("me3", smooth_me3)):
        plant = {"fmu": str(path), "ports": SMOOTH_PORTS, "parameters": SMOOTH_PARAMETERS,
                 "record": ["qdd"] if kind == "cs" else ["qdd", "reversals"]}
        runs[kind] = run_experiment(_experiment(_paper_dict, plant))
    return runs


def test_model_exchange_plant_matches_co_simulation(smooth_runs, smooth_me):
    """The same smooth-friction link as ME (CVODE in the master, with a state event at the
    velocity reversal) and as CS (RK4 inside) gives the same run."""
    runs = smooth_runs
    for cs, me in zip(runs["cs"].runs, runs["me2"].runs, strict=True):
        assert cs.status == me.status == "ok"
        assert_allclose(me.recording.signals["q"], cs.recording.signals["q"], atol=1e-7)
        assert_allclose(me.metrics.max_abs_error_deg, cs.metrics.max_abs_error_deg,
                        rtol=1e-3, atol=1e-5)
        assert me.recording.signals["reversals"][-1, 0] >= 1  # the state event was handled
    assert FMUModel(smooth_me).interface == "model-exchange"


def test_fmi3_model_exchange_plant_matches_fmi2_and_co_simulation(smooth_runs, smooth_me3):
    """The FMI 3.0 ME build (fmi3ME.c: a C layer refusing calls in the wrong mode, with
    needsCompletedIntegratorStep) under TDC and TDCIM gives the run of the FMI 2.0 ME
    build -- the same master loop and CVODE: max errors equal to rtol 1e-9, angles to
    1e-10 rad -- and of the CS build (RK4 inside, h = 1e-5 s): max errors to rtol 1e-3 or
    1e-5 deg, angles to 1e-7 rad, as for FMI 2.0 ME. The reversals of the velocity (state
    events) are the same in both ME builds.
    Figures (2 s of the paper experiment), max |e| [deg]: TDC 0.0209788 (ME 2 and 3),
    0.0209807 (CS); TDCIM 7.73300e-4 (ME 2 and 3), 7.75310e-4 (CS)."""
    runs = smooth_runs
    for cs, me2, me3 in zip(runs["cs"].runs, runs["me2"].runs, runs["me3"].runs, strict=True):
        assert cs.status == me2.status == me3.status == "ok", me3.failure
        e_cs, e2, e3 = (r.metrics.max_abs_error_deg[0] for r in (cs, me2, me3))
        assert e3 == pytest.approx(e2, rel=1e-9), me3.label
        assert e3 == pytest.approx(e_cs, rel=1e-3, abs=1e-5), me3.label
        s2, s3 = me2.recording.signals, me3.recording.signals
        assert_allclose(s3["q"], s2["q"], rtol=0, atol=1e-10)
        assert_allclose(s3["q"], cs.recording.signals["q"], rtol=0, atol=1e-7)
        assert s3["reversals"][-1, 0] >= 1  # the reversal state event was handled
        assert_array_equal(s3["reversals"], s2["reversals"])
    tdc, tdcim = (r.metrics.max_abs_error_deg[0] for r in runs["me3"].runs)
    assert [r.label for r in runs["me3"].runs] == ["TDC", "TDCIM"] and tdcim < tdc
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(smooth_me3)) == []
    assert FMUModel(smooth_me3).interface == "model-exchange"


def test_fmi3_model_exchange_time_events(paper_dict, smooth_me3):
    """Time events (nextEventTime = k * 0.25 ms, inside the steps and at every 4th
    communication point) are all handled at their time (the FMU refuses a late one), in
    the step that ends at or after them, and leave the run as it is without them."""
    period, duration = 0.25e-3, 0.5
    plain, sampled = (run_controller(_experiment(paper_dict, {
        "fmu": str(smooth_me3), "ports": SMOOTH_PORTS, "record": ["samples"],
        "parameters": {**SMOOTH_PARAMETERS, "sample_period": T}}, duration=duration), 1)
        for T in (0.0, period))
    assert plain.status == sampled.status == "ok", sampled.failure
    s = sampled.recording.signals
    assert_array_equal(s["samples"][:, 0], np.floor(sampled.recording.time / period + 1e-6))
    assert s["samples"][-1, 0] == round(duration / period) == 2000
    # the solver restarts at every time event: the same run to CVODE's accuracy in closed
    # loop (that of ME against CS, see above)
    assert_allclose(s["q"], plain.recording.signals["q"], rtol=0, atol=1e-6)
    assert_allclose(sampled.metrics.max_abs_error_deg, plain.metrics.max_abs_error_deg,
                    rtol=1e-3, atol=1e-5)


def test_fmi3_model_exchange_discrete_input_is_set_in_event_mode(smooth_me3):
    """A discrete input (tau_bias) is set in Event Mode (the FMU refuses it in
    Continuous-Time Mode), the next step starts with the event iteration; a continuous
    input (tau) is set in Continuous-Time Mode and the solver restarted at its jump."""
    with FMUModel(smooth_me3) as model:
        slave = model.instantiate("plant")
        try:
            slave.setup(parameters={"qd_start": 1.0, "tau_c": 0.0})
            tau, bias = slave.input_port(["tau"]), slave.input_port(["tau_bias"])
            qd = slave.output_port(["qd"])
            L = 1e-3
            for k in range(20):
                tau.write([2.0 if k < 10 else -1.0])
                if k == 5:
                    bias.write([10.0])
                slave.do_step(k * L, L)
            # qd' = tau + tau_bias (J = 1, no friction), tau_bias from step 5 on
            assert qd.read()[0] == pytest.approx(1.0 + 2 * 0.01 - 1 * 0.01 + 10 * 0.015,
                                                 abs=1e-9)
        finally:
            slave.close()


def test_fmi3_model_exchange_error_inside_the_solver_stops_cleanly(paper_dict, smooth_me3):
    """fmi3GetContinuousStateDerivatives failing while CVODE integrates (called from its
    callback) stops the run as failed with the FMU's status and log."""
    plant = {"fmu": str(smooth_me3), "ports": SMOOTH_PORTS,
             "parameters": {**SMOOTH_PARAMETERS, "fail_at": 0.5}}
    run = run_controller(_experiment(paper_dict, plant), 0)
    assert run.status == "failed"
    assert run.failure.time == pytest.approx(0.5, abs=1.5e-3)
    assert "model-exchange integration returned Error" in run.failure.cause
    assert "simulated model failure at t = 0.5" in run.failure.cause  # the FMU's log
    assert "fmi3GetContinuousStateDerivatives failed, called by CVODE" in run.failure.cause
    assert len(run.recording) == round(run.failure.time / 1e-3) + 1


def test_failing_step_stops_cleanly_with_the_fmu_log(paper_dict, foreign):
    plant = {**FOREIGN_PLANT, "fmu": str(foreign)}
    plant["parameters"] = {**plant["parameters"], "fail_at": 0.5}
    run = run_controller(_experiment(paper_dict, plant), 0)
    assert run.status == "failed"
    assert run.failure.time == pytest.approx(0.5)
    assert "fmi3DoStep returned Error" in run.failure.cause
    assert "simulated solver failure at t = 0.5 s" in run.failure.cause  # the FMU's log
    assert len(run.recording) == 501  # t = 0 ... 0.5 s kept


def test_failing_step_stops_alike_in_the_native_and_the_python_loop(paper_dict, foreign):
    plant = {**FOREIGN_PLANT, "fmu": str(foreign)}
    plant["parameters"] = {**plant["parameters"], "fail_at": 0.5}
    e = _experiment(paper_dict, plant)
    python, native = (run_controller(e.model_copy(update={"execution": mode}), 0)
                      for mode in ("python", "native"))
    assert (python.executor, native.executor) == ("python", "native")
    assert native.failure == python.failure
    assert "fmi3DoStep returned Error" in native.failure.cause
    for name, values in python.recording.signals.items():
        assert values.tobytes() == native.recording.signals[name].tobytes(), name


# -- broken FMUs -------------------------------------------------------------------------


def _broken(kind: str, foreign: Path, tmp: Path) -> Path:
    target = tmp / f"{kind}.fmu"
    if kind == "not-a-zip":
        target.write_text("this is not an FMU\n")
    elif kind == "no-model-description":
        rewritten(foreign, target, drop="modelDescription.xml")
    elif kind == "no-binary":
        rewritten(foreign, target, drop="binaries/")
    elif kind == "invalid-xml":
        rewritten(foreign, target, replace={"modelDescription.xml": b"<fmiModelDescription"})
    elif kind == "path-traversal":
        rewritten(foreign, target, replace={"../../evil.txt": b"x"})
    elif kind == "absolute-path":
        rewritten(foreign, target, replace={"/tmp/evil.txt": b"x"})
    elif kind == "symlink":
        with_symlink(foreign, target, "resources/link", "/etc/passwd")
    elif kind == "validation":
        with __import__("zipfile").ZipFile(foreign) as zf:
            xml = zf.read("modelDescription.xml")
        bad = xml.replace(b'name="joint.speed"', b'name="joint.angle"')  # duplicate name
        rewritten(foreign, target, replace={"modelDescription.xml": bad})
    return target


BROKEN = {
    "not-a-zip": r"not an FMU: the file is not a ZIP archive",
    "no-model-description": r"not an FMU: no modelDescription.xml",
    "no-binary": r"no binary for this platform \(binaries/x86_64-linux/ForeignLink.so is "
                 r"missing; platforms in the FMU: none\); it contains C sources: build a "
                 r"binary with 'fmpy compile",
    "invalid-xml": r"fails validation \(1 problem: .*\); if they are harmless, set 'strict: "
                   r"false'",
    "path-traversal": r"refused: archive member '../../evil.txt' leaves the extraction "
                      r"folder",
    "absolute-path": r"refused: archive member '/tmp/evil.txt' is an absolute path",
    "symlink": r"refused: archive member 'resources/link' is a symbolic link",
    "validation": r"fails validation .*joint.angle",
}


@pytest.mark.parametrize("kind", list(BROKEN), ids=list(BROKEN))
def test_broken_fmu_gives_a_clear_error(kind, foreign, tmp_path):
    path = _broken(kind, foreign, tmp_path)
    with pytest.raises(FMUError, match=rf"^FMU '{tmp_path}/{kind}.fmu': {BROKEN[kind]}"):
        FMUModel(path)
    assert not (tmp_path.parent / "evil.txt").exists()


def test_broken_fmu_in_an_experiment_names_the_key(paper_dict, foreign, tmp_path):
    path = _broken("no-binary", foreign, tmp_path)
    with pytest.raises(ExperimentError, match=r"plant.fmu: FMU '.*no-binary.fmu': no binary"):
        _experiment(paper_dict, {**FOREIGN_PLANT, "fmu": str(path)})


def test_strict_false_goes_on_with_a_warning(paper_dict, foreign, tmp_path):
    path = _broken("validation", foreign, tmp_path)
    plant = {**FOREIGN_PLANT, "fmu": str(path), "strict": False,
             "ports": {"tau": ["joint.torque"], "q": ["joint.angle"]}}
    with pytest.warns(FMUWarning, match="validation: .*joint.angle"):
        e = _experiment(paper_dict, plant)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FMUWarning)
        assert e.plant.strict is False and FMUModel(path, strict=False).problems


def test_a_sweep_loads_the_plant_as_a_run_does(paper_dict, foreign, tmp_path):
    """strict: false holds in a sweep too: the point is prepared and its worker loads the
    FMU (both refused it as invalid before)."""
    path = _broken("validation", foreign, tmp_path)
    plant = {**FOREIGN_PLANT, "fmu": str(path), "strict": False,
             "ports": {"tau": ["joint.torque"], "q": ["joint.angle"]}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FMUWarning)
        e = prepare_experiment(_experiment(paper_dict, plant), {})
        assert worker_model(e.plant).problems


@pytest.mark.parametrize(("port", "names", "message"), [
    ("q", ["joint.angel"], r"plant.ports.q\[0\]: FMU 'ForeignLink-fmi3-.*.fmu' has no variable "
                           r"'joint.angel'"),
    ("q", ["inertia"], r"plant.ports.q\[0\]: 'inertia' is not an output of FMU "
                       r"'ForeignLink-fmi3-.*.fmu' \(causality: parameter\)"),
    ("tau", ["joint.angle"], r"plant.ports.tau\[0\]: 'joint.angle' is not an input"),
], ids=["missing", "parameter-as-output", "output-as-input"])
def test_bad_mapping_names_fmu_and_cause(paper_dict, foreign, port, names, message):
    plant = {**FOREIGN_PLANT, "fmu": str(foreign)}
    plant["ports"] = {**plant["ports"], port: names}
    with pytest.raises(ExperimentError, match=message):
        _experiment(paper_dict, plant)


def test_wrong_type_is_refused(paper_dict, smooth_me):
    plant = {"fmu": str(smooth_me), "ports": {"tau": ["tau"], "q": ["reversals"]}}
    with pytest.raises(ExperimentError, match=r"plant.ports.q\[0\]: 'reversals' of FMU "
                       r"'SmoothLinkME.fmu' is of type Integer; expected a Real/Float64"):
        _experiment(paper_dict, plant)


# -- inspect -----------------------------------------------------------------------------


def _inspect(capsys, *args: str) -> str:
    from tdcim_cosim.cli import main

    assert main(["inspect", *args]) == 0
    return capsys.readouterr().out


def test_inspect_builtin_and_foreign_in_a_subprocess(link1dof_fmu, foreign):
    import subprocess
    import sys

    script = ("import sys; from tdcim_cosim.cli import main; "
              "[main(['inspect', *a]) for a in (sys.argv[1:2], sys.argv[2:])]")
    proc = subprocess.run([sys.executable, "-c", script, str(link1dof_fmu[2]), str(foreign),
                           "--mapping"], capture_output=True, text=True, check=True, timeout=60)
    builtin, mapping = proc.stdout.split("# port mapping guessed", 1)
    assert "FMI         2.0" in builtin and "co-simulation (Link1DOF)" in builtin
    assert re.search(r"\n  q +output +continuous +Real +rad +deg +Angle\n", builtin)
    assert "validation  ok" in builtin and "platforms   linux64 (sources included)" in builtin
    ports = yaml.safe_load(mapping.split("\n", 1)[1])["plant"]["ports"]
    assert ports == {"tau": ["joint.torque"], "q": ["joint.angle"], "qd": ["joint.speed"]}


def test_inspect_foreign_model_exchange_and_broken(capsys, foreign, smooth_me, smooth_me3,
                                                  tmp_path):
    assert re.search(r"joint.speed +output +continuous +Float64 +deg/s +rpm",
                     _inspect(capsys, str(foreign)))
    assert "model-exchange (SmoothLinkME)" in _inspect(capsys, str(smooth_me))
    assert "model-exchange (SmoothLinkME3)" in _inspect(capsys, str(smooth_me3))
    mapping = yaml.safe_load(_inspect(capsys, str(smooth_me), "--mapping"))
    assert mapping["plant"]["ports"] == {"tau": ["tau"], "q": ["q"], "qd": ["qd"],
                                         "qdd": ["qdd"]}
    from tdcim_cosim.cli import main

    bad = _broken("not-a-zip", foreign, tmp_path)
    assert main(["inspect", str(bad)]) == 2
    assert capsys.readouterr().err == (f"tdcim-cosim inspect: error: FMU '{bad}': not an "
                                       "FMU: the file is not a ZIP archive\n")
