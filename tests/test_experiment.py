"""Experiment files: validation at load time, one-line errors naming file and key path."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.runner import run_controller
from tdcim_cosim.experiment.schema import Experiment, load_experiment
from tdcim_cosim.paths import EXPERIMENTS


def _write(tmp_path, data, name="exp.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def test_shipped_experiments_load():
    paths = sorted(EXPERIMENTS.glob("*.yaml"))
    assert paths
    for path in paths:
        assert isinstance(load_experiment(path), Experiment)


def test_paper_experiment_values():
    e = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml")
    assert (e.name, e.step, e.duration, e.n_steps) == ("paper_1dof_coulomb", 1e-3, 2.0, 2000)
    assert [(c.label, c.class_, c.params["Mbar"]) for c in e.controllers[:2]] == [
        ("TDC", "tdc", 1.0), ("TDCIM", "tdcim", 0.5)]
    assert e.plant.builtin == "Link1DOF" and e.plant.parameters["tau_c"] == 5.0
    assert e.plant.port_map.mapping()["tau"] == ["tau"]


def _set(path_value):
    """A change of the experiment dict: ("a.b[0].c", value), value None deletes."""
    path, value = path_value

    def apply(d):
        parts = re.findall(r"[^.\[\]]+", path)
        for p in parts[:-1]:
            d = d[int(p)] if p.isdigit() else d.setdefault(p, {})
        last = int(parts[-1]) if parts[-1].isdigit() else parts[-1]
        if value is None:
            del d[last]
        else:
            d[last] = value
    return apply


BAD = [
    pytest.param(("stepp", 0.001), r"stepp: unknown key 'stepp'; did you mean 'step'\? "
                 r"\(expected one of: name, description, plant", id="unknown-key"),
    pytest.param(("plant.parameter", {}), r"plant.parameter: unknown key 'parameter'; "
                 r"did you mean 'parameters'\? \(expected one of: builtin, fmu,",
                 id="unknown-nested-key"),
    pytest.param(("controllers.1.param", {}), r"controllers\[1\].param: unknown key",
                 id="unknown-controller-key"),
    pytest.param(("duration", "two seconds"), r"duration: Input should be a valid number",
                 id="wrong-type"),
    pytest.param(("step", -0.001), r"step: Input should be greater than 0", id="negative"),
    pytest.param(("duration", None), r"duration: required key is missing", id="missing-key"),
    pytest.param(("duration", 1.0005), r"duration: 1.0005 s is not a whole number of steps",
                 id="not-whole-steps"),
    pytest.param(("plant.fmu", "exp.yaml"), r"plant: expected exactly one of "
                 r"'builtin'", id="two-sources"),
    pytest.param(("plant.builtin", "Link9DOF"), r"plant.builtin: unknown built-in plant "
                 r"'Link9DOF'; expected one of \['Link1DOF', 'Scara2DOF'\]", id="unknown-builtin"),
    pytest.param(("plant.parameters.tau_c", "five"), r"plant.parameters.tau_c: expected a "
                 r"number", id="parameter-type"),
    pytest.param(("plant.parameters.q_start", 0.1), r"plant.parameters.q_start: conflicts "
                 r"with 'initial_state: from_reference'", id="initial-state"),
    pytest.param(("controllers.1.class", "tdcimm"), r"controllers\[1\].class: unknown "
                 r"controller 'tdcimm'", id="unknown-controller"),
    pytest.param(("controllers.1.class", "nosuchpkg.ctrl:C"), r"controllers\[1\].class: "
                 r"controller 'nosuchpkg.ctrl:C': cannot import", id="bad-import-path"),
    pytest.param(("controllers.1.params.Mbar", -0.5), r"controllers\[1\].params.Mbar: "
                 r"expected positive finite values, got -0.5", id="bad-Mbar"),
    pytest.param(("controllers.1.params.Mbar", [0.5, 0.5]), r"controllers\[1\].params.Mbar: "
                 r"expected a number or a list of 1 numbers", id="Mbar-size"),
    pytest.param(("controllers.1.params.KV", 3.0), r"controllers\[1\].params.KV: controller "
                 r"'tdcim': got an unexpected keyword argument 'KV'", id="unknown-param"),
    pytest.param(("controllers.0.params.Mbar", None), r"controllers\[0\].params: controller "
                 r"'tdc': missing a required argument: 'Mbar'", id="missing-param"),
    pytest.param(("controllers.0.params.acceleration", "spline"),
                 r"controllers\[0\].params.acceleration: unknown estimator 'spline'",
                 id="estimator"),
    pytest.param(("controllers.1.label", "TDC"), r"controllers\[1\].label: 'TDC' is used "
                 "twice", id="duplicate-label"),
    pytest.param(("trajectory.type", "zigzag"), r"trajectory.type: unknown trajectory type "
                 r"'zigzag'", id="unknown-trajectory"),
    pytest.param(("trajectory.slope", 1.0), r"trajectory.slope: unknown key 'slope'; "
                 r"expected one of: acceleration, t_cross, q0", id="trajectory-key"),
    pytest.param(("trajectory.t_cross", "soon"), r"trajectory.t_cross: Input should be a "
                 r"valid number", id="trajectory-type"),
    pytest.param(("trajectory.acceleration", [1.0, 2.0]), r"trajectory: gives 2 joint\(s\), "
                 r"the plant has 1", id="trajectory-size"),
    pytest.param(("divergence.max_abs_error", 0), r"divergence.max_abs_error: Input should "
                 r"be greater than 0", id="divergence"),
    pytest.param(("outputs.plots", ["error", "bode"]), r"outputs.plots\[1\]: Input should be "
                 r"'error', 'torque', 'friction', 'tracking', 'joints' or 'xy'", id="plot-name"),
    pytest.param(("name", "paper 1dof"), r"name: String should match pattern", id="name"),
]


@pytest.mark.parametrize(("change", "match"), BAD)
def test_bad_experiment(tmp_path, paper_dict, change, match):
    _set(change)(paper_dict)
    path = _write(tmp_path, paper_dict)
    with pytest.raises(ExperimentError, match=rf"^{re.escape(str(path))}: {match}") as info:
        load_experiment(path)
    assert "\n" not in str(info.value)


def test_yaml_syntax_error_gives_the_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nplant:\n  builtin: Link1DOF\n  parameters: {tau_c: 5\n"
                    "duration: 1\n", encoding="utf-8")
    with pytest.raises(ExperimentError, match=rf"^{re.escape(str(path))}: YAML syntax error "
                       r"at line 5, column \d+"):
        load_experiment(path)


def test_not_a_mapping_and_missing_file(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n", encoding="utf-8")
    with pytest.raises(ExperimentError, match=r"list.yaml: expected a mapping of keys"):
        load_experiment(path)
    with pytest.raises(ExperimentError, match=r"nothing.yaml: cannot read"):
        load_experiment(tmp_path / "nothing.yaml")


def test_exponent_without_dot_is_a_number(tmp_path, paper_dict):
    text = yaml.safe_dump(paper_dict).replace("step: 0.001", "step: 1e-3")
    assert "1e-3" in text
    path = tmp_path / "exp.yaml"
    path.write_text(text, encoding="utf-8")
    assert load_experiment(path).step == 1e-3


# -- plants given as FMU files (a built FMU copied next to the experiment) ------------------

@pytest.fixture
def third_party(tmp_path, paper_dict, link1dof_fmu):
    (tmp_path / "models").mkdir()
    shutil.copy(link1dof_fmu[2], tmp_path / "models" / "arm.fmu")
    paper_dict["plant"] = {"fmu": "models/arm.fmu", "parameters": {"tau_c": 5.0},
                           "ports": {"tau": ["tau"], "q": ["q"], "qd": ["qd"]}}
    return paper_dict


def test_model_file_relative_to_the_experiment(tmp_path, third_party):
    e = load_experiment(_write(tmp_path, third_party))
    assert e.plant.fmu == (tmp_path / "models" / "arm.fmu").resolve()
    run = run_controller(e, 0)  # TDC, as in the shipped experiment
    assert run.status == "ok"
    assert "tau_f" not in run.recording.signals  # not mapped
    assert run.metrics.max_abs_error_deg[0] == pytest.approx(0.021, rel=0.1)


def test_files_named_from_the_home_folder(tmp_path, third_party, monkeypatch):
    """``~/...`` in an experiment is the home folder, as in a shell, for every file it
    names (plant FMU, trajectory table)."""
    home = tmp_path / "home"
    (home / "plants").mkdir(parents=True)
    shutil.move(tmp_path / "models" / "arm.fmu", home / "plants" / "arm.fmu")
    (home / "q.csv").write_text("t,q1\n0,0\n1,0.1\n2,0\n3,-0.1\n")
    monkeypatch.setenv("HOME", str(home))
    third_party["plant"]["fmu"] = "~/plants/arm.fmu"
    third_party["trajectory"] = {"type": "table", "file": "~/q.csv"}
    (tmp_path / "elsewhere").mkdir()
    e = load_experiment(_write(tmp_path / "elsewhere", third_party))
    assert e.plant.fmu == (home / "plants" / "arm.fmu").resolve()
    assert e.trajectory.params["file"] == str((home / "q.csv").resolve())


BAD_MODEL = [
    pytest.param(("plant.fmu", "models/other.fmu"), r"plant.fmu: no such FMU file "
                 r"'.*models/other.fmu'", id="missing-model-file"),
    pytest.param(("plant.ports.q", ["angle"]), r"plant.ports.q\[0\]: FMU 'arm.fmu' has no "
                 r"variable 'angle'", id="unknown-variable"),
    pytest.param(("plant.ports.tau", ["q"]), r"plant.ports.tau\[0\]: 'q' is not an input of "
                 r"FMU 'arm.fmu' \(causality: output\)", id="causality"),
    pytest.param(("plant.ports.qd", ["qd", "qdd"]), r"plant.ports.qd: expected 1 variable "
                 r"names", id="port-size"),
    pytest.param(("plant.ports", None), r"plant.ports: required with 'fmu'", id="no-ports"),
    pytest.param(("plant.fmi_version", 3), r"plant.fmi_version: only for built-in and URDF plants",
                 id="version"),
    pytest.param(("plant.parameters.mass", 2.0), r"plant.parameters.mass: FMU 'arm.fmu' has "
                 r"no parameter 'mass'", id="unknown-parameter"),
    pytest.param(("plant.record", ["tau"]), r"plant.record\[0\]: FMU 'arm.fmu' has no "
                 r"output 'tau'", id="record"),
]


@pytest.mark.parametrize(("change", "match"), BAD_MODEL)
def test_bad_model_file_mapping(tmp_path, third_party, change, match):
    _set(change)(third_party)
    path = _write(tmp_path, third_party)
    with pytest.raises(ExperimentError, match=rf"^{re.escape(str(path))}: {match}"):
        load_experiment(path)


def test_unknown_builtin_parameter_is_caught_before_running(tmp_path, paper_dict):
    paper_dict["plant"]["parameters"]["mass"] = 1.0
    e = load_experiment(_write(tmp_path, paper_dict))
    with pytest.raises(ExperimentError, match=r"plant.parameters.mass: FMU 'Link1DOF' has no "
                       "parameter 'mass'"):
        run_controller(e, 0)


def test_parameter_refused_by_the_model_fails_the_run(tmp_path, paper_dict):
    paper_dict["plant"]["parameters"]["m"] = -1.0
    run = run_controller(load_experiment(_write(tmp_path, paper_dict)), 0)
    assert run.status == "failed" and run.failure.time == 0.0
    assert "m = -1 refused" in run.failure.cause
    assert len(run.recording) == 0


def test_initial_state_from_parameters(tmp_path, paper_dict):
    paper_dict["plant"]["initial_state"] = "parameters"
    paper_dict["plant"]["parameters"].update(q_start=0.6, qd_start=-1.0)
    run = run_controller(load_experiment(_write(tmp_path, paper_dict)), 0)
    s = run.recording.signals
    assert s["q"][0, 0] == 0.6 and s["q_d"][0, 0] == 0.5  # q_d(0) = a/2 t_cross^2


# -- trajectories -------------------------------------------------------------------------

def test_table_trajectory_relative_to_the_experiment(tmp_path, paper_dict):
    (tmp_path / "data").mkdir()
    t = np.linspace(0.0, 2.0, 201)
    q = 0.5 * (t - 1.0) ** 2  # the paper ramp, tabulated
    np.savetxt(tmp_path / "data" / "ref.csv", np.column_stack([t, q]), delimiter=",",
               header="t,q", comments="")
    paper_dict["trajectory"] = {"type": "table", "file": "data/ref.csv"}
    e = load_experiment(_write(tmp_path, paper_dict))
    traj = e.trajectory.build()
    q_d, qd_d, qdd_d = traj.sample(0.5)
    assert_allclose([q_d[0], qd_d[0], qdd_d[0]], [0.125, -0.5, 1.0], rtol=1e-9)
    assert traj.events(2.0) == [(pytest.approx(1.0, abs=1e-9), 0)]
    assert run_controller(e, 1).metrics.max_abs_error_deg[0] <= 0.0015  # TDCIM


def test_table_trajectory_errors(tmp_path, paper_dict):
    paper_dict["trajectory"] = {"type": "table", "file": "missing.csv"}
    path = _write(tmp_path, paper_dict)
    with pytest.raises(ExperimentError, match=r"trajectory.file: no such file '.*missing.csv'"):
        load_experiment(path)


def test_polynomial_trajectory(tmp_path, paper_dict):
    # q_d = 0.5 - t + 0.5 t^2: the paper ramp again
    paper_dict["trajectory"] = {"type": "polynomial", "coefficients": [[0.5, -1.0, 0.5]]}
    e = load_experiment(_write(tmp_path, paper_dict))
    traj = e.trajectory.build()
    assert_allclose(np.concatenate(traj.sample(1.0)), [0.0, 0.0, 1.0], atol=1e-15)
    assert traj.events(2.0) == [(1.0, 0)]  # a crossing exactly on the 1 ms grid
    assert run_controller(e, 0).metrics.max_abs_error_deg[0] == pytest.approx(0.021, rel=0.1)
    paper_dict["trajectory"]["coefficients"] = [["a"]]
    with pytest.raises(ExperimentError, match=r"trajectory.coefficients\[0\]\[0\]: Input "
                       "should be a valid number"):
        load_experiment(_write(tmp_path, paper_dict))
