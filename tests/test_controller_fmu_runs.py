"""Experiments run with the controller FMUs: the same torques and errors as with the Python
blocks (paper experiments, FMI 2 and 3, Gauss-Seidel and Jacobi), a plain fmpy loop with
feedthrough equal to our master, what a master ignoring the feedthrough gets, and the
errors of a controller FMU that does not fit the plant."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from numpy.testing import assert_allclose, assert_array_equal

from tdcim_cosim.controllers.tdc import TDC
from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.controller_fmus import fmu_parameters
from tdcim_cosim.experiment.fmubuild import builtin_fmu
from tdcim_cosim.experiment.runner import plant_parameters_at, run_controller
from tdcim_cosim.experiment.schema import experiment_from_dict, load_experiment
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.paths import PROJECT_ROOT
from tests.test_controller_fmus import fmi2_callbacks

EXPERIMENTS = PROJECT_ROOT / "experiments"


def _with_fmu(experiment, index: int, version: int, **update):
    spec = experiment.controllers[index].model_copy(update={"fmu": "builtin",
                                                            "fmi_version": version})
    return experiment.model_copy(update={"controllers": [spec], **update})


def _assert_same_run(python, fmu):
    assert (python.status, fmu.status) == ("ok", "ok")
    for signal in ("tau", "q", "qd"):
        a, b = python.recording.signals[signal], fmu.recording.signals[signal]
        assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max(), err_msg=signal)
    assert_allclose(fmu.metrics.max_abs_error_deg, python.metrics.max_abs_error_deg,
                    rtol=1e-12)


@pytest.fixture(scope="module")
def python_runs():
    """The Python-block runs of the paper experiments, once."""
    runs = {}
    for name in ("paper_1dof_coulomb", "paper_2dof_circle"):
        experiment = load_experiment(EXPERIMENTS / f"{name}.yaml")
        runs[name] = (experiment, [run_controller(experiment, i)
                                   for i in range(len(experiment.controllers))])
    return runs


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", ["paper_1dof_coulomb", "paper_2dof_circle"])
def test_paper_experiments_with_controller_fmus_equal_the_python_blocks(python_runs, name,
                                                                        version):
    experiment, runs = python_runs[name]
    for index, python in enumerate(runs):
        fmu = run_controller(_with_fmu(experiment, index, version), 0)
        assert fmu.controller == f"{experiment.controllers[index].class_} (FMU, FMI {version})"
        _assert_same_run(python, fmu)


def test_paper_figures_with_the_controller_fmus(python_runs):
    """TDC 0.02114 deg, TDCIM 0.001221 deg on paper_1dof_coulomb, as with the blocks."""
    experiment, _ = python_runs["paper_1dof_coulomb"]
    errors = [run_controller(_with_fmu(experiment, i, 2), 0).metrics.max_abs_error_deg[0]
              for i in range(2)]
    assert_allclose(errors, [0.02114, 0.001221], rtol=5e-4)


def test_jacobi_master_gives_the_feedthrough_controller_no_delay(python_runs):
    experiment, runs = python_runs["paper_1dof_coulomb"]
    fmu = run_controller(_with_fmu(experiment, 1, 3, algorithm="jacobi"), 0)
    _assert_same_run(runs[1], fmu)


def test_drive_component_with_controller_fmu():
    experiment = load_experiment(EXPERIMENTS / "drive_link1dof.yaml")
    python = run_controller(experiment, 1)
    _assert_same_run(python, run_controller(_with_fmu(experiment, 1, 2), 0))


def test_plain_fmpy_loop_with_feedthrough_equals_our_master(tmp_path):
    """Link1DOF and the TDCIM FMU driven by hand: at t_k get the plant's q, qd, set them and
    the reference on the controller, get tau, set it on the plant, doStep the plant, then
    the controller (which commits): the same as our master, bit for bit."""
    experiment = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml")
    master = run_controller(_with_fmu(experiment, 1, 2), 0)
    L, n_steps = experiment.step, experiment.n_steps
    trajectory = experiment.trajectory.build()
    q_d, qd_d, qdd_d = trajectory.sample_times(np.arange(n_steps + 1) * L)
    controller = experiment.controllers[1].make(1)
    with FMUModel(builtin_fmu("Link1DOF", 2)) as plant_model:
        plant_params = plant_parameters_at(experiment, plant_model, q_d[0], qd_d[0])
    plant = _slave("Link1DOF", tmp_path, plant_params)
    ctrl = _slave("TDCIM", tmp_path, fmu_parameters(controller, velocity=True, step=L))
    taus, qs = [], []
    for k in range(n_steps + 1):
        t = k * L
        q, qd = plant.fmu.getReal([plant.vr["q"], plant.vr["qd"]])
        ctrl.fmu.setReal([ctrl.vr[v] for v in ("q_d[1]", "qd_d[1]", "qdd_d[1]", "q[1]",
                                               "qd[1]")],
                         [q_d[k, 0], qd_d[k, 0], qdd_d[k, 0], q, qd])
        (tau,) = ctrl.fmu.getReal([ctrl.vr["tau[1]"]])
        taus.append(tau)
        qs.append(q)
        if k == n_steps:
            break
        plant.fmu.setReal([plant.vr["tau"]], [tau])
        plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=L)
        ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=L)
    for s in (plant, ctrl):
        s.fmu.terminate()
        s.fmu.freeInstance()
    assert_array_equal(np.array(taus), master.recording.signals["tau"][:, 0])
    assert_array_equal(np.array(qs), master.recording.signals["q"][:, 0])


class _Handle:
    def __init__(self, fmu, vr):
        self.fmu, self.vr = fmu, vr


def _slave(name: str, tmp_path, parameters) -> _Handle:
    path = builtin_fmu(name, 2)
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ints = {v.name for v in md.modelVariables if v.type == "Integer"}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path), str(tmp_path / name)),
                    modelIdentifier=name, instanceName=name)
    handle = _Handle(fmu, vr)
    fmu.instantiate(callbacks=fmi2_callbacks(handle))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for key, value in parameters.items():
        if key in ints:
            fmu.setInteger([vr[key]], [int(value)])
        else:
            fmu.setReal([vr[key]], [float(value)])
    fmu.exitInitializationMode()
    return handle


def test_master_ignoring_the_feedthrough_delays_the_torque_one_step(python_runs):
    """What a master gets that reads the controller's output before setting its inputs
    (feedthrough ignored, ``feedthrough: false``): tau[k-1] over [t_k, t_k+1). With the
    paper's gains neither controller tolerates that step of delay on the 1-DOF link: both
    diverge."""
    experiment, runs = python_runs["paper_1dof_coulomb"]
    results = []
    for index in range(2):
        e = _with_fmu(experiment, index, 2, algorithm="jacobi")
        spec = e.controllers[0].model_copy(update={"feedthrough": False})
        results.append(run_controller(e.model_copy(update={"controllers": [spec]}), 0))
    for delayed, python in zip(results, runs, strict=True):
        assert python.status == "ok"
        assert delayed.status == "failed" and "diverged" in delayed.failure.cause
        # at t0 the plant gets the output before any input was set: tau of zero inputs
        assert delayed.recording.signals["tau"][0, 0] == 0.0
        assert python.recording.signals["tau"][0, 0] != 0.0
    assert [r.failure.time for r in results] == pytest.approx([1.259, 0.066])


class MyController(TDC):
    """A user's controller class: no built-in FMU computes it."""


def test_shipped_sweep_experiment_with_controller_fmus():
    """stability_map_1dof.yaml (the base of the stability sweep) as with the blocks."""
    experiment = load_experiment(EXPERIMENTS / "stability_map_1dof.yaml")
    for index in range(len(experiment.controllers)):
        python = run_controller(experiment, index)
        for version in (2, 3):
            _assert_same_run(python, run_controller(_with_fmu(experiment, index, version),
                                                    0))


def _experiment(controller: dict, plant: str = "Link1DOF", tmp_path=None):
    data = {
        "name": "x", "plant": {"builtin": plant}, "controllers": [{"label": "C", **controller}],
        "trajectory": ({"type": "paper_ramp", "acceleration": 1.0, "t_cross": 1.0}
                       if plant == "Link1DOF" else
                       {"type": "circle", "radius": 0.01, "period": 4.0,
                        "centre": [0.32, 0.32]}),
        "duration": 0.01,
    }
    return experiment_from_dict(data, source="x.yaml", base_dir=tmp_path)


@pytest.mark.parametrize("controller, message", [
    ({"class": "tdc", "fmu": "builtin", "ports": {"tau": ["tau[1]"]}},
     r"controllers\[0\]\.ports: only for a controller FMU file"),
    ({"fmu": "builtin"}, r"controllers\[0\]\.class: 'fmu: builtin' runs the built-in"),
    ({"class": "tdc", "fmi_version": 3}, r"controllers\[0\]\.fmi_version: only for a "
                                         r"controller FMU"),
    ({"label": "C"}, r"controllers\[0\]: expected 'class' .* or 'fmu'"),
    ({"class": "tdc", "fmu": "builtin", "params": {"Mbar": 1.0, "period": 0.002}},
     r"controllers\[0\]\.params\.period: 0\.002 s: a controller FMU samples at every "
     r"communication step"),
    ({"class": "tests.test_controller_fmu_runs:MyController", "fmu": "builtin"},
     r"controllers\[0\]\.fmu: MyController has no controller FMU"),
])
def test_bad_controller_fmu_entries_are_one_line(controller, message, tmp_path):
    with pytest.raises(ExperimentError, match=message):
        _experiment(controller, tmp_path=tmp_path)


def test_controller_fmu_that_is_no_controller_is_refused(tmp_path):
    fmu = builtin_fmu("Link1DOF", 2)
    with pytest.raises(ExperimentError, match=r"x.yaml: controllers\[0\]\.fmu: FMU "
                       r"'Link1DOF' has no input 'q_d\[1\]'"):
        _experiment({"fmu": str(fmu)}, tmp_path=tmp_path)


def test_controller_fmu_ports_must_match_the_plant_joints(tmp_path):
    fmu = builtin_fmu("TDC", 2)
    ports = {p: [f"{p}[1]"] for p in ("q_d", "qd_d", "qdd_d", "q", "tau")}
    with pytest.raises(ExperimentError, match=r"controllers\[0\]\.ports\.q_d: expected 2 "
                       r"variables \(one per plant joint\), got 1"):
        _experiment({"fmu": str(fmu), "ports": ports}, plant="Scara2DOF", tmp_path=tmp_path)


def test_user_controller_fmu_file_runs_with_its_parameters(python_runs, tmp_path):
    """Our TDCIM FMU given as a file, with FMU parameters by name: as the Python block."""
    experiment, runs = python_runs["paper_1dof_coulomb"]
    spec = experiment.controllers[1].model_copy(update={
        "class_": None, "fmu": str(builtin_fmu("TDCIM", 3)),
        "params": {"Mbar[1,1]": 0.5, "KD[1]": 20.0, "KP[1]": 100.0}})
    fmu = run_controller(experiment.model_copy(update={"controllers": [spec]}), 0)
    _assert_same_run(runs[1], fmu)


def test_feedthrough_is_what_every_output_declares():
    """A controller FMU (every output depends on the inputs) is feedthrough; a plant is
    not, even with an output that depends on its input, nor an FMU declaring nothing."""
    from types import SimpleNamespace

    from tdcim_cosim.master.slave import _declares_feedthrough

    assert FMUModel(builtin_fmu("TDCIM", 3), validate=False).feedthrough
    assert not FMUModel(builtin_fmu("Link1DOF", 3), validate=False).feedthrough
    u = SimpleNamespace(causality="input")
    mixed = SimpleNamespace(outputs=[SimpleNamespace(dependencies=[]),
                                     SimpleNamespace(dependencies=[u])])
    undeclared = SimpleNamespace(outputs=[SimpleNamespace(dependencies=None)])
    assert not _declares_feedthrough(mixed) and not _declares_feedthrough(undeclared)
    assert _declares_feedthrough(SimpleNamespace(outputs=[SimpleNamespace(dependencies=[u])]))
