"""FMUs as exporting tools write them (OpenModelica, Dymola, Simulink, ...): the habits of
each tool, in small FMUs of our own (tests/fmus/, see foreign_fmus.py), run end to end
through ``tdcim-cosim``."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
import yaml
from cli_helpers import cli
from foreign_fmus import shared_layer_fmu

DURATION = 2.0


@pytest.fixture(scope="session")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("tool-fmus")


@pytest.fixture(scope="session")
def om_link(work) -> Path:
    """OMLink, FMI 2.0 CS: rad as <BaseUnit/>, rad/s as s-1, N.m.s/rad without rad."""
    return shared_layer_fmu("OMLink", 2, work)


OM_PLANT = {
    "parameters": {"J": 1.0, "tau_c": 5.0, "d": {"value": 0.1, "unit": "N.m.s/rad"}},
    "ports": {"tau": ["M_A"], "q": ["phiA"], "qd": ["wA"]},
    "start": {"q": ["phi_start"], "qd": ["w_start"]},
}


def write_experiment(folder: Path, paper: dict, fmu: Path, plant: dict, **changes) -> Path:
    """The paper experiment on ``fmu`` with the plant section ``plant``, as a YAML file."""
    data = copy.deepcopy(paper)
    data["plant"] = {"fmu": str(fmu), **copy.deepcopy(plant)}
    data["duration"] = DURATION
    data["outputs"] = {"plots": [], "csv": True, "report": True}
    data.update(changes)
    path = folder / f"{data['name']}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def run_ok(path: Path, outdir: Path, *args: str) -> tuple[dict, str]:
    """``tdcim-cosim run`` that must succeed: (summary.json, stderr)."""
    done = cli("run", path, "-o", outdir, "--force", *args)
    assert done.returncode == 0, done.stderr
    return json.loads((outdir / "summary.json").read_text()), done.stderr


def max_errors(summary: dict) -> dict[str, float]:
    return {r["label"]: r["max_abs_error_deg"][0] for r in summary["runs"]}


# -- 1. the radian as dimensionless ------------------------------------------------------


def test_dimensionless_radian_runs(tmp_path, paper_dict, om_link):
    """OpenModelica's units (rad [1], rad/s [s-1], N.m.s/rad [kg.m2.s-1]) are accepted for
    ports and parameters; the run tracks as the paper plant does (friction 5 N.m)."""
    path = write_experiment(tmp_path, paper_dict, om_link, OM_PLANT)
    summary, stderr = run_ok(path, tmp_path / "out")
    errors = max_errors(summary)
    assert errors["TDCIM"] < errors["TDC"] < 0.1, errors
    assert "no unit" not in stderr


@pytest.mark.parametrize(("port", "item", "message"), [
    ("q", {"name": "phiA", "unit": "N.m"},
     r"'N.m' \[kg.m2.s-2\].*cannot be converted to the port's 'rad'"),
    ("q", {"name": "phiA", "unit": "m"}, r"'m' \[m\].*cannot be converted to the port's 'rad'"),
    ("tau", {"name": "M_A", "unit": "rad"}, r"'rad' \[1\].*cannot be converted.*'N.m'"),
], ids=["torque-into-angle", "metres-into-radians", "angle-into-torque"])
def test_real_unit_mismatch_refused(tmp_path, paper_dict, om_link, port, item, message):
    plant = copy.deepcopy(OM_PLANT)
    plant["ports"][port] = [item]
    plant["joint_types"] = ["revolute"]  # else a position in m makes the joint prismatic
    path = write_experiment(tmp_path, paper_dict, om_link, plant)
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode != 0
    assert re.search(message, done.stderr), done.stderr


def test_parameter_unit_mismatch_refused(tmp_path, paper_dict, om_link):
    """A damping given in N.m does not fit the FMU's N.m.s/rad [kg.m2.s-1]; the message
    names the unit as the FMU does."""
    plant = copy.deepcopy(OM_PLANT)
    plant["parameters"]["d"] = {"value": 0.1, "unit": "N.m"}
    path = write_experiment(tmp_path, paper_dict, om_link, plant)
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode == 2
    assert "parameter 'd'" in done.stderr and "'N.m.s/rad'" in done.stderr, done.stderr


# -- 3. sign, gain and offset on a port; 2. the initial state applied or warned --------


@pytest.fixture(scope="session")
def dymola_link(work) -> Path:
    """DymolaLink, FMI 2.0 CS: states phi, w as locals (initial exact, phi starts at 0.5
    rad), reset on entering Initialization Mode; the input f is the reaction torque."""
    return shared_layer_fmu("DymolaLink", 2, work)


DYMOLA_PLANT = {
    "parameters": {"J": 1.0, "tau_c": 5.0},
    "ports": {"tau": [{"name": "f", "gain": -1}], "q": ["angle"], "qd": ["speed"]},
    "start": {"q": ["phi"], "qd": ["w"]},
}


def test_reaction_torque_with_gain_and_states_set_in_initialization(tmp_path, paper_dict,
                                                                     dymola_link):
    """gain -1 turns the controller's torque into the plant's reaction torque; the states
    (locals, reset on entering Initialization Mode) are set there: the plant starts at
    the reference and tracks as the paper plant does (TDC 0.021 deg, TDCIM smaller)."""
    path = write_experiment(tmp_path, paper_dict, dymola_link, DYMOLA_PLANT)
    summary, stderr = run_ok(path, tmp_path / "out")
    errors = max_errors(summary)
    assert errors["TDCIM"] < errors["TDC"] < 0.03, errors
    assert "does not start at the reference" not in stderr
    assert all("notes" not in r for r in summary["runs"])


def test_without_gain_the_loop_diverges(tmp_path, paper_dict, dymola_link):
    plant = copy.deepcopy(DYMOLA_PLANT)
    plant["ports"]["tau"] = ["f"]
    path = write_experiment(tmp_path, paper_dict, dymola_link, plant)
    done = cli("run", path, "-o", tmp_path / "out", "--force")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert [r["status"] for r in summary["runs"]] == ["failed", "failed"], done.stderr


def test_offset_on_an_output(tmp_path, paper_dict, dymola_link):
    """An offset of 0.5 rad on q: the plant at phi = 0.5 rad looks as if at 0 (the
    start is left to the FMU), and the runs track."""
    plant = copy.deepcopy(DYMOLA_PLANT)
    del plant["start"]
    plant["ports"]["q"] = [{"name": "angle", "offset": -0.5}]
    plant["ports"].pop("qd")
    paper_dict["trajectory"]["t_cross"] = 0.0  # qd_d(0) = 0: the plant starts at rest
    path = write_experiment(tmp_path, paper_dict, dymola_link, plant)
    summary, stderr = run_ok(path, tmp_path / "out")
    assert "does not start at the reference" not in stderr
    assert max(max_errors(summary).values()) < 0.05


def test_initial_state_not_applied_is_warned(tmp_path, paper_dict, dymola_link):
    """No start variables named: the plant starts 0.5 rad off; a warning names the joint,
    the values and the fix; summary.json and the report say so."""
    plant = copy.deepcopy(DYMOLA_PLANT)
    del plant["start"]
    paper_dict["trajectory"]["q0"] = -0.5  # q_d(0) = 0, the FMU's phi starts at 0.5 rad
    path = write_experiment(tmp_path, paper_dict, dymola_link, plant)
    summary, stderr = run_ok(path, tmp_path / "out")
    assert "joint 1: q(t0) = 28.65 deg, the reference 0 deg" in stderr, stderr
    assert "qd(t0) = 0 deg/s, the reference -57.3 deg/s" in stderr
    assert "plant.start" in stderr and "phi, w" in stderr
    assert stderr.count("does not start at the reference") == 1
    assert summary["runs"][0]["notes"][0].startswith("joint 1: q(t0) = 28.65 deg")
    report = (tmp_path / "out" / "report.md").read_text()
    assert "from reference **not reached**" in report


def test_initial_state_check_error(tmp_path, paper_dict, dymola_link):
    plant = copy.deepcopy(DYMOLA_PLANT)
    del plant["start"]
    plant["initial_state_check"] = "error"
    paper_dict["trajectory"]["q0"] = -0.5
    path = write_experiment(tmp_path, paper_dict, dymola_link, plant)
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode == 2
    assert "error:" in done.stderr and "joint 1: q(t0) = 28.65 deg" in done.stderr
    assert "Traceback" not in done.stderr


# -- 9. quiet, useful validation output ------------------------------------------------


@pytest.fixture(scope="session")
def invalid_om_link(work, om_link) -> Path:
    """OMLink with five validation problems (units used but not defined)."""
    import zipfile

    from foreign_fmus import rewritten

    with zipfile.ZipFile(om_link) as zf:
        xml = zf.read("modelDescription.xml").decode()
    for name in ("1", "s", "kg.m2", "N.m.s/rad"):
        xml = xml.replace(f'<Unit name="{name}">', f'<Unit name="{name}-x">', 1)
    return rewritten(om_link, work / "OMLinkInvalid.fmu",
                     replace={"modelDescription.xml": xml.encode()})


def test_strict_false_one_warning_line_and_a_file(tmp_path, paper_dict, invalid_om_link):
    plant = {**OM_PLANT, "strict": False}
    path = write_experiment(tmp_path, paper_dict, invalid_om_link, plant)
    summary, stderr = run_ok(path, tmp_path / "out")
    lines = [line for line in stderr.splitlines() if "validation" in line]
    assert len(lines) == 1, stderr
    assert lines[0].startswith("tdcim-cosim run: warning: FMU ")
    assert re.search(r"validation: (\d+) problems \(going on, strict: false\): .*; \.\.\.; "
                     r"the full list: validation.txt in the results folder", lines[0])
    n = int(re.search(r"validation: (\d+) problems", lines[0])[1])
    assert n > 3
    listed = (tmp_path / "out" / "validation.txt").read_text().splitlines()
    assert listed[0].endswith(f"{n} problem(s)") and len(listed) == n + 1
    assert ".py:" not in stderr and "FMUWarning" not in stderr


def test_strict_error_counts_the_problems_first(tmp_path, paper_dict, invalid_om_link):
    path = write_experiment(tmp_path, paper_dict, invalid_om_link, OM_PLANT)
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode == 2
    first, *rest = done.stderr.splitlines()
    assert re.search(r"fails validation \((\d+) problems: .*; \.\.\.\); if they are harmless, "
                     r"set 'strict: false' for it in the experiment file to go on$", first)
    assert len(rest) == int(re.search(r"\((\d+) problems", first)[1])
    assert all(line.startswith("  - ") for line in rest)


# -- 8. inspect --mapping finds the ports --------------------------------------------


@pytest.mark.parametrize("fixture", ["om_link", "dymola_link"], ids=["OpenModelica", "Dymola"])
def test_mapping_found_by_units_and_start(request, fixture):
    """By declared units (no quantity): M_A [N.m], phiA [rad] (dimensionless), wA [rad/s];
    never an element of the rotation matrix R[i,j]; start: from start parameters, or
    from states settable before initialization (Dymola's locals)."""
    fmu = request.getfixturevalue(fixture)
    done = cli("inspect", fmu, "--mapping")
    assert done.returncode == 0, done.stderr
    plant = yaml.safe_load(done.stdout)["plant"]
    expected = {"om_link": ({"tau": ["M_A"], "q": ["phiA"], "qd": ["wA"]},
                            {"q": ["phi_start"], "qd": ["w_start"]}),
                "dymola_link": ({"tau": ["f"], "q": ["angle"], "qd": ["speed"]},
                                {"q": ["phi"], "qd": ["w"]})}[fixture]
    assert (plant["ports"], plant["start"]) == expected
    assert "R[" not in done.stdout


def test_pasted_mapping_runs(tmp_path, paper_dict, om_link):
    """The skeleton, pasted as the plant section, runs: TDCIM better than TDC."""
    plant = yaml.safe_load(cli("inspect", om_link, "--mapping").stdout)["plant"]
    plant["parameters"] = {"tau_c": 5.0}
    path = write_experiment(tmp_path, paper_dict, Path(plant.pop("fmu")), plant)
    summary, _ = run_ok(path, tmp_path / "out")
    errors = max_errors(summary)
    assert errors["TDCIM"] < errors["TDC"] < 0.03


def test_mapping_writes_no_unit_on_a_unitless_variable(work, om_link):
    import zipfile

    from foreign_fmus import rewritten

    with zipfile.ZipFile(om_link) as zf:
        xml = zf.read("modelDescription.xml").decode()
    xml = re.sub(r'(name="phiA".*?)<Real declaredType="Modelica.Units.SI.Angle" ?/>',
                 r"\1<Real/>", xml, count=1, flags=re.S)
    fmu = rewritten(om_link, work / "OMLinkNoUnit.fmu", replace={"modelDescription.xml":
                                                                 xml.encode()})
    done = cli("inspect", fmu, "--mapping")
    plant = yaml.safe_load(done.stdout)["plant"]
    assert plant["ports"]["q"] == ["phiA"]
    assert "# no unit declared for phiA: state it" in done.stdout


# -- 12. FMI 1.0 ----------------------------------------------------------------------


FMI1_DESCRIPTION = b"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="1.0" modelName="Old" modelIdentifier="Old"
  guid="{00000000-0000-0000-0000-000000000001}" numberOfContinuousStates="0"
  numberOfEventIndicators="0">
  <ModelVariables>
    <ScalarVariable name="tau" valueReference="0" causality="input"><Real/></ScalarVariable>
  </ModelVariables>
  <Implementation><CoSimulation_StandAlone><Capabilities/></CoSimulation_StandAlone>
  </Implementation>
</fmiModelDescription>
"""


def test_fmi1_said_not_supported(tmp_path, paper_dict):
    import zipfile

    fmu = tmp_path / "Old.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.writestr("modelDescription.xml", FMI1_DESCRIPTION)
    done = cli("inspect", fmu)
    assert done.returncode == 0, done.stderr
    assert "FMI         1.0: not supported by tdcim-cosim" in done.stdout
    done = cli("inspect", fmu, "--mapping")
    assert done.returncode == 2 and "FMI 1.0 is not supported" in done.stderr
    path = write_experiment(tmp_path, paper_dict, fmu, {"ports": {"tau": ["tau"],
                                                                  "q": ["tau"]}})
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode == 2
    assert "FMI 1.0 is not supported (2.0 or 3.0 expected)" in done.stderr, done.stderr


# -- 12. smaller: a controller beside the experiment, units of components and CSV ------


DRIVE_YAML = Path(__file__).parent.parent / "experiments" / "drive_link1dof.yaml"


def test_controller_module_beside_the_experiment(tmp_path, paper_dict):
    (tmp_path / "mycontrol.py").write_text(
        "from tdcim_cosim.controllers.tdc import TDC\n\n\nclass MyTDC(TDC):\n"
        "    \"\"\"TDC under another name.\"\"\"\n", encoding="utf-8")
    data = copy.deepcopy(paper_dict)
    data["controllers"] = [{"label": "mine", "class": "mycontrol:MyTDC",
                            "params": {"Mbar": 1.0, "KD": 20.0, "KP": 100.0}}]
    data["duration"] = 1.2
    data["outputs"] = {"plots": [], "csv": False, "report": False}
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    summary, _ = run_ok(path, tmp_path / "out")  # run from the project root
    assert summary["runs"][0]["status"] == "ok"
    assert summary["runs"][0]["max_abs_error_deg"][0] < 0.03
    data["controllers"][0]["class"] = "notthere:MyTDC"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    done = cli("run", path, "-o", tmp_path / "out2")
    assert done.returncode == 2
    assert f"put notthere.py beside the experiment file, in {tmp_path}" in done.stderr


def test_columns_of_commanded_and_component_torques_have_units(tmp_path):
    data = yaml.safe_load(DRIVE_YAML.read_text())
    data["duration"] = 0.1
    data["outputs"] = {"plots": [], "csv": True, "report": False}
    path = tmp_path / "drive.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    summary, _ = run_ok(path, tmp_path / "out")
    header = (tmp_path / "out" / summary["runs"][0]["csv"]).read_text().splitlines()[0]
    units = summary["runs"][0]["units"]  # of the CSV's columns
    for column in ("tau_cmd", "drive.tau_cmd", "drive.tau"):
        assert column in header.split(",") and units[column] == "N.m", (header, units)


def test_component_port_without_a_unit_warns(tmp_path):
    import zipfile

    from foreign_fmus import rewritten

    from tdcim_cosim.experiment.fmubuild import builtin_fmu

    drive = builtin_fmu("Drive", 2)
    with zipfile.ZipFile(drive) as zf:
        xml = zf.read("modelDescription.xml").decode()
    xml = re.sub(r'(name="tau_cmd".*?)<Real start="0" declaredType="Torque" ?/>',
                 r'\1<Real start="0"/>', xml, count=1, flags=re.S)
    fmu = rewritten(drive, tmp_path / "DriveNoUnit.fmu", replace={"modelDescription.xml":
                                                                  xml.encode()})
    data = yaml.safe_load(DRIVE_YAML.read_text())
    data["components"][0] = {**data["components"][0], "fmu": str(fmu)}
    del data["components"][0]["builtin"]
    data["duration"] = 0.1
    data["outputs"] = {"plots": [], "csv": False, "report": False}
    path = tmp_path / "drive.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    _, stderr = run_ok(path, tmp_path / "out")
    assert ("warning: drive.tau_cmd: FMU 'Drive' variable 'tau_cmd' has no unit; its values "
            "pass unconverted") in stderr, stderr


# -- 7. probe; 6. tune and stability on a third-party plant ----------------------------


EXPERIMENTS = Path(__file__).parent.parent / "experiments"


def probe(path: Path, cwd: Path) -> dict:
    done = cli("probe", path, cwd=cwd)
    assert done.returncode == 0, done.stderr
    return json.loads((cwd / "results" / f"{yaml.safe_load(path.read_text())['name']}-probe"
                       / "probe.json").read_text())


def test_probe_link1dof(tmp_path):
    """Link1DOF of the paper: M = m l^2 = 1 kg.m2, Coulomb = break-away = 5 N.m, no delay."""
    found = probe(EXPERIMENTS / "paper_1dof_coulomb.yaml", tmp_path)
    assert found["inertia"][0][0] == pytest.approx(1.0, rel=0.01)
    assert found["coulomb"][0] == pytest.approx(5.0, rel=0.05)
    assert found["breakaway"][0] == pytest.approx(5.0, rel=0.01)
    assert found["delay_steps"] == [0] and found["notes"] == []


def test_probe_scara_against_its_published_mass_matrix(tmp_path):
    """Scara2DOF: M(q0) within 1 % of the M[i,j] the FMU publishes (off-diagonal too),
    Coulomb 19 and 9 N.m within 5 %, break-away 1.2 times that."""
    import numpy as np

    from tdcim_cosim.analysis.mass_matrix import mass_matrices
    from tdcim_cosim.experiment.schema import load_experiment

    path = EXPERIMENTS / "paper_2dof_circle.yaml"
    found = probe(path, tmp_path)
    experiment = load_experiment(path)
    true = mass_matrices(experiment, np.array([experiment.start_time]))[0]
    M = np.array(found["inertia"])
    assert np.abs(M - true).max() <= 0.01 * np.abs(true).max()
    for j in range(2):
        assert M[j, j] == pytest.approx(true[j, j], rel=0.01)
    assert found["coulomb"] == pytest.approx([19.0, 9.0], rel=0.05)
    assert found["breakaway"] == pytest.approx([22.8, 10.8], rel=0.01)
    assert found["delay_steps"] == [0, 0]


@pytest.fixture(scope="session")
def euler_link(work) -> Path:
    """EulerLink, FMI 2.0 CS: one explicit Euler step per communication step."""
    return shared_layer_fmu("EulerLink", 2, work)


@pytest.mark.parametrize("lag", [0, 1], ids=["euler", "euler-output-lag"])
def test_probe_delay_of_a_fixed_step_explicit_solver(tmp_path, paper_dict, euler_link, lag):
    plant = {"parameters": {"output_lag": lag, "w_s": 0.001},
             "ports": {"tau": ["tau"], "q": ["q"], "qd": ["qd"]}}
    path = write_experiment(tmp_path, paper_dict, euler_link, plant)
    done = cli("probe", path, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    found = json.loads((tmp_path / "results" / "paper_1dof_coulomb-probe" / "probe.json")
                       .read_text())
    assert found["delay_steps"] == [1 + lag]
    assert found["inertia"][0][0] == pytest.approx(1.0, rel=0.01)
    assert found["coulomb"][0] == pytest.approx(5.0, rel=0.05)
    assert f"responds {1 + lag} communication step(s) after the torque" in done.stdout
    assert "TDCIM assumes no such delay" in done.stdout
    assert "export the plant with a model-exchange interface" in done.stdout


def om_experiment(tmp_path: Path, paper_dict: dict, om_link: Path, **plant) -> Path:
    """OMLink with J = 2 kg.m2 (so M is not the default 1)."""
    section = copy.deepcopy(OM_PLANT)
    section["parameters"]["J"] = 2.0
    section.update(plant)
    return write_experiment(tmp_path, paper_dict, om_link, section)


def test_stability_on_a_third_party_plant(tmp_path, paper_dict, om_link):
    """No M(q) published: estimated (and said so); with probe.json, taken from it; with
    plant.inertia, from the experiment; TDC's ||I - M^-1 Mbar|| the same each time."""
    path = om_experiment(tmp_path, paper_dict, om_link)
    estimated = cli("stability", path, cwd=tmp_path)
    assert estimated.returncode == 0, estimated.stderr
    assert "M estimated from the FMU by torque pulses" in estimated.stderr
    assert "--mass-matrix" not in estimated.stderr
    assert cli("probe", path, cwd=tmp_path).returncode == 0
    probed = cli("stability", path, cwd=tmp_path)
    assert "probe.json (constant along the reference)" in probed.stderr
    given = cli("stability", om_experiment(tmp_path, paper_dict, om_link, inertia=2.0),
                cwd=tmp_path)
    assert given.returncode == 0 and "warning" not in given.stderr, given.stderr
    tdc = [float(re.search(r"TDC  Mbar = \[1\]  \|\|I - M\^-1 Mbar\|\| = (\S+)", d.stdout)[1])
           for d in (estimated, probed, given)]
    assert tdc == pytest.approx([0.5] * 3, abs=2e-4), tdc  # 1 - Mbar / M, M = 2 kg.m2


def test_tune_on_a_third_party_plant(tmp_path, paper_dict, om_link):
    path = om_experiment(tmp_path, paper_dict, om_link, inertia=2.0)
    done = cli("tune", path, "--grid", "3", "--no-refine", "-q", cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr
    assert re.search(r"TDCIM  best Mbar = \[[\d.]+\]", done.stdout)


def test_plant_inertia_checked(tmp_path, paper_dict, om_link):
    path = om_experiment(tmp_path, paper_dict, om_link, inertia=[[1.0, 0.0]])
    done = cli("stability", path, cwd=tmp_path)
    assert done.returncode == 2
    assert "plant.inertia: expected a positive number, 1 numbers (the diagonal) or a 1 x 1" \
        in done.stderr


# -- 5. a drive that needs the plant's motion: a loop under Gauss-Seidel --------------


@pytest.fixture(scope="session")
def dc_motor(work) -> Path:
    """DCMotor, FMI 2.0 CS: v [V], w [rad/s] in, tau [N.m] out; R = 1 Ohm, k = 0.5 N.m/A,
    L = 0.1 mH."""
    return shared_layer_fmu("DCMotor", 2, work)


def motor_experiment(tmp_path: Path, paper: dict, dc_motor: Path, **changes) -> Path:
    """The paper experiment with the DC motor between controller and link: the torque
    command scaled to a voltage (R / k = 2 V per N.m), the link's speed fed back."""
    data = copy.deepcopy(paper)
    data["components"] = [{"name": "motor", "fmu": str(dc_motor), "ports": {
        "v": [{"name": "v", "unit": "N.m", "gain": 2.0}], "w": ["w"], "tau": ["tau"]}}]
    data["connections"] = ["motor.v <- ctrl.tau", "motor.w <- plant.qd",
                           "plant.tau <- motor.tau"]
    data["outputs"] = {"plots": [], "csv": True, "report": True}
    data.update(changes)
    path = tmp_path / "motor.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def test_dc_motor_loop_broken_at_the_measured_speed(tmp_path, paper_dict, dc_motor):
    """motor -> plant -> motor: broken automatically at motor.w <- plant.qd (said in the
    report and summary.json); TDC and TDCIM stay close to the ideal drive (TDC 0.0211 deg,
    TDCIM 0.00122 deg): the back-EMF acts as a viscous friction k^2/R that TDE absorbs."""
    summary, stderr = run_ok(motor_experiment(tmp_path, paper_dict, dc_motor), tmp_path / "out")
    assert "declares" not in stderr  # the gain turns N.m into V
    assert [r["delayed_connections"] for r in summary["runs"]] == [["motor.w <- plant.qd"]] * 2
    report = (tmp_path / "out" / "report.md").read_text()
    assert "broken at `motor.w <- plant.qd`" in report
    errors = max_errors(summary)
    assert errors["TDC"] == pytest.approx(0.02114, rel=0.02), errors  # seen: 0.02128
    assert errors["TDCIM"] == pytest.approx(0.001221, rel=0.05), errors  # seen: 0.001220
    units = summary["runs"][0]["units"]
    assert units["motor.v"] == "N.m" and units["motor.tau"] == "N.m" and units["motor.w"] \
        == "rad/s"


def test_dc_motor_loop_named_or_refused(tmp_path, paper_dict, dc_motor):
    """Broken at the torque instead (named): the plant's torque one step late, which the
    time-delay estimate does not tolerate: both runs diverge; none: refused."""
    path = motor_experiment(tmp_path, paper_dict, dc_motor, loop_break="plant.tau <- motor.tau")
    done = cli("run", path, "-o", tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert [r["delayed_connections"] for r in summary["runs"]] == [["plant.tau <- motor.tau"]] * 2
    assert [r["status"] for r in summary["runs"]] == ["failed", "failed"], done.stderr
    path = motor_experiment(tmp_path, paper_dict, dc_motor, loop_break="none")
    done = cli("run", path, "-o", tmp_path / "out2")
    assert done.returncode == 2
    assert "loop of FMU -> FMU connections" in done.stderr and "loop_break: auto" in done.stderr
    path = motor_experiment(tmp_path, paper_dict, dc_motor, loop_break="motor.w <- ctrl.tau")
    done = cli("run", path, "-o", tmp_path / "out3")
    assert done.returncode == 2 and "loop_break: 'motor.w <- ctrl.tau' is not one of" \
        in done.stderr


# -- 10. FMI 3.0 arrays ------------------------------------------------------------------


@pytest.fixture(scope="session")
def array_link(work) -> Path:
    """ForeignLink (FMI 3.0) with arrays as FMI 3.0 tools write them: an input u [2], a
    parameter K [n] sized by the structural parameter n."""
    import zipfile

    from foreign_fmus import rewritten

    fmu = shared_layer_fmu("ForeignLink", 3, work)
    with zipfile.ZipFile(fmu) as zf:
        xml = zf.read("modelDescription.xml").decode()
    arrays = ('<UInt64 name="n" valueReference="20" causality="structuralParameter" '
              'variability="fixed" start="2"/>'
              '<Float64 name="u" valueReference="21" causality="input" '
              'variability="continuous" start="0 0"><Dimension start="2"/></Float64>'
              '<Float64 name="K" valueReference="22" causality="parameter" variability="fixed" '
              'start="1 1"><Dimension valueReference="20"/></Float64>')
    xml = xml.replace("</ModelVariables>", arrays + "</ModelVariables>")
    return rewritten(fmu, work / "ArrayLink.fmu", replace={"modelDescription.xml":
                                                           xml.encode()})


ARRAY_PLANT = {"strict": False, "ports": {"tau": ["joint.torque"], "q": ["joint.angle"]}}


def test_inspect_shows_array_dimensions(array_link):
    done = cli("inspect", array_link)
    assert done.returncode == 0, done.stderr
    rows = {line.split()[0]: line for line in done.stdout.splitlines()
            if line.startswith("  ") and len(line.split()) > 3}
    assert rows["u"].rstrip().endswith("[2]") and rows["K"].rstrip().endswith("[n]")
    assert "structuralParameter" in rows["n"]
    assert "u" not in yaml.safe_load(cli("inspect", array_link, "--mapping").stdout)[
        "plant"]["ports"].get("tau", [])


@pytest.mark.parametrize(("change", "message"), [
    ({"ports": {"tau": ["u"], "q": ["joint.angle"]}},
     r"plant.ports.tau\[0\]: 'u' of FMU .* is an FMI 3.0 array \[2\]: array variables "
     r"cannot be mapped yet"),
    ({"ports": {"tau": ["u[1]"], "q": ["joint.angle"]}},
     r"has no variable 'u\[1\]'; 'u' is an FMI 3.0 array \[2\], whose elements cannot be "
     r"mapped one by one yet"),
    ({"parameters": {"n": 3}}, r"plant.parameters.n: 'n' of FMU .* is a structural "
                               r"parameter .* does not enter Configuration Mode"),
    ({"parameters": {"K": [2.0, 2.0]}}, r"plant.parameters.K: 'K' .* is an FMI 3.0 array "
                                        r"\[n\] sized by a structural parameter: only "
                                        r"arrays of fixed dimensions can be set"),
], ids=["array-input", "array-element", "structural-parameter", "array-parameter"])
def test_arrays_refused_when_the_experiment_is_loaded(tmp_path, paper_dict, array_link,
                                                      change, message):
    path = write_experiment(tmp_path, paper_dict, array_link, {**ARRAY_PLANT, **change})
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert re.search(message, done.stderr), done.stderr


# -- 4. prismatic joints ---------------------------------------------------------------


@pytest.fixture(scope="session")
def slider_link(work) -> Path:
    """SliderLink, FMI 2.0 CS: force F [N] in, x [m], v [m/s] out; m = 2 kg, F_c = 3 N."""
    return shared_layer_fmu("SliderLink", 2, work)


@pytest.fixture(scope="session")
def turn_slide(work) -> Path:
    """TurnSlide, FMI 2.0 CS: a revolute joint (N.m, rad) and a prismatic one (N, mm)."""
    return shared_layer_fmu("TurnSlide", 2, work)


def test_prismatic_joint_in_its_units(tmp_path, paper_dict, slider_link):
    """A prismatic joint: metrics, CSV, report and the run line in mm / N / m; summary.json
    says the unit of each figure; the figures match the CSV's error."""
    import numpy as np

    plant = {"ports": {"tau": ["F"], "q": ["x"], "qd": ["v"]},
             "start": {"q": ["x_start"], "qd": ["v_start"]}}
    paper_dict["trajectory"]["acceleration"] = 0.1  # m/s2
    paper_dict["controllers"][0]["params"]["Mbar"] = 2.0  # kg
    paper_dict["controllers"][1]["params"]["Mbar"] = 1.0
    path = write_experiment(tmp_path, paper_dict, slider_link, plant, outputs={
        "plots": ["error", "joints"], "csv": True, "report": True})
    done = cli("run", path, "-o", tmp_path / "out", "--force")
    assert done.returncode == 0, done.stderr
    assert re.search(r"TDC  ok +max \|e\| = \[[\d.]+\] mm", done.stdout), done.stdout
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    run = summary["runs"][0]
    assert run["metric_units"]["max_abs_error_deg"] == ["mm"]
    assert run["metric_units"]["max_abs_torque"] == ["N"]
    assert {k: run["units"][k] for k in ("q", "qd", "e", "e_deg", "tau")} == {
        "q": "m", "qd": "m/s", "e": "m", "e_deg": "mm", "tau": "N"}
    table = np.genfromtxt(tmp_path / "out" / run["csv"], delimiter=",", names=True)
    assert np.abs(table["e"]).max() * 1e3 == pytest.approx(run["max_abs_error_deg"][0])
    errors = max_errors(summary)
    assert errors["TDCIM"] < errors["TDC"] < 0.2  # mm
    report = (tmp_path / "out" / "report.md").read_text()
    assert r"max \|e\| [mm]" in report and r"max \|tau\| [N]" in report
    assert (tmp_path / "out" / "joints.png").is_file()


def test_revolute_and_prismatic_mixed(tmp_path, paper_dict, turn_slide):
    """Joint 1 revolute (deg, N.m), joint 2 prismatic in mm in the FMU (converted to m; the
    errors shown in mm, the force in N)."""
    plant = {"ports": {"tau": ["tau", "F"], "q": ["phi", "x"], "qd": ["w", "v"]}}
    paper_dict["trajectory"] = {"type": "paper_ramp", "acceleration": [1.0, 0.1],
                                "t_cross": 1.0}
    paper_dict["controllers"][0]["params"]["Mbar"] = [1.0, 2.0]
    paper_dict["controllers"][1]["params"]["Mbar"] = [0.5, 1.0]
    summary, stderr = run_ok(write_experiment(tmp_path, paper_dict, turn_slide, plant),
                             tmp_path / "out")
    assert "does not start at the reference" not in stderr
    run = summary["runs"][0]
    assert run["metric_units"]["max_abs_error_deg"] == ["deg", "mm"]
    assert run["metric_units"]["max_abs_torque"] == ["N.m", "N"]
    assert (run["units"]["q[1]"], run["units"]["q[2]"]) == ("rad", "m")
    for r in summary["runs"]:
        assert r["max_abs_error_deg"][0] < 0.03 and r["max_abs_error_deg"][1] < 0.2
    report = (tmp_path / "out" / "report.md").read_text()
    assert r"max \|e\| [deg] j1 | max \|e\| [mm] j2" in report


def test_joints_stated_for_a_unitless_position(tmp_path, paper_dict, slider_link):
    """A position without a unit is a prismatic joint only when the experiment says so:
    plant.joint_types: [prismatic] (the unit then assumed m, with a warning)."""
    import zipfile

    from foreign_fmus import rewritten

    with zipfile.ZipFile(slider_link) as zf:
        xml = zf.read("modelDescription.xml").decode()
    xml = xml.replace('quantity="Position" unit="m"', "")
    fmu = rewritten(slider_link, tmp_path / "NoUnit.fmu", replace={"modelDescription.xml":
                                                                   xml.encode()})
    plant = {"ports": {"tau": ["F"], "q": ["x"], "qd": ["v"]}, "joint_types": ["prismatic"],
             "start": {"q": ["x_start"], "qd": ["v_start"]}}
    paper_dict["trajectory"]["acceleration"] = 0.1
    summary, stderr = run_ok(write_experiment(tmp_path, paper_dict, fmu, plant),
                             tmp_path / "out")
    assert "'x' has no unit; assumed to be in 'm'" in stderr
    assert summary["runs"][0]["metric_units"]["max_abs_error_deg"] == ["mm"]


def test_mapping_of_a_prismatic_joint(slider_link):
    """No rotary variable: the force, position and velocity are found by quantity, and
    the start parameters of the same units."""
    done = cli("inspect", slider_link, "--mapping")
    plant = yaml.safe_load(done.stdout)["plant"]
    assert plant["ports"] == {"tau": ["F"], "q": ["x"], "qd": ["v"]}
    assert plant["start"] == {"q": ["x_start"], "qd": ["v_start"]}


def _q_of(outdir: Path, label: str):
    """Time and q of run ``label`` from its CSV."""
    import numpy as np
    summary = json.loads((outdir / "summary.json").read_text())
    csv = next(r["csv"] for r in summary["runs"] if r["label"] == label)
    data = np.genfromtxt(outdir / csv, delimiter=",", names=True)
    return data["time"], data["q"]


def test_dc_motor_loop_iterated(tmp_path, paper_dict, dc_motor):
    """loop_break: iterate (DCMotor and Link1DOF get and set their FMU states): no delay at
    motor.w <- plant.qd, said in the report and summary.json; the plant's motion is closer
    to that under the ideal drive (no motor) than with the one-step-delayed break."""
    import numpy as np
    iterated, _ = run_ok(motor_experiment(tmp_path, paper_dict, dc_motor, loop_break="iterate"),
                         tmp_path / "it")
    run_ok(motor_experiment(tmp_path, paper_dict, dc_motor), tmp_path / "delayed")
    ideal = copy.deepcopy(paper_dict)
    ideal["outputs"] = {"plots": [], "csv": True, "report": False}
    (tmp_path / "ideal.yaml").write_text(yaml.safe_dump(ideal), encoding="utf-8")
    run_ok(tmp_path / "ideal.yaml", tmp_path / "ideal")
    for run in iterated["runs"]:
        assert run["iterated_connections"] == ["motor.w <- plant.qd"]
        assert "delayed_connections" not in run
        assert 1.0 < run["loop_iterations_per_step"] < 10.0
    assert "broken at `motor.w <- plant.qd` and iterated" in (tmp_path / "it" / "report.md") \
        .read_text()
    for label in ("TDC",):  # TDCIM: both 6.06e-07 rad, equal to the CSV's digits
        _, q_ideal = _q_of(tmp_path / "ideal", label)
        gaps = {name: float(np.max(np.abs(_q_of(tmp_path / name, label)[1] - q_ideal)))
                for name in ("it", "delayed")}
        print(label, gaps)  # seen: TDC 8.596e-06 < 8.605e-06 rad (the rest is the back-EMF)
        assert gaps["it"] < gaps["delayed"], (label, gaps)
    # no delay: the speed the motor used over [t_k, t_k+1] is the plant's qd at t_k+1
    for name, shift in (("it", 1), ("delayed", 0)):
        data = np.genfromtxt(tmp_path / name / "TDCIM.csv", delimiter=",", names=True)
        np.testing.assert_allclose(data["motorw"][:-1], data["qd"][shift:len(data) - 1 + shift],
                                   rtol=1e-9, atol=1e-12)


def test_dc_motor_loop_iterate_needs_fmu_states(tmp_path, paper_dict, work):
    """An FMU of the loop without canGetAndSetFMUstate: a one-line error naming it."""
    import zipfile

    from foreign_fmus import rewritten

    fmu = shared_layer_fmu("DCMotor", 2, work)
    with zipfile.ZipFile(fmu) as zf:
        xml = zf.read("modelDescription.xml").decode()
    plain = rewritten(fmu, tmp_path / "PlainMotor.fmu", replace={"modelDescription.xml": xml
                      .replace(' canGetAndSetFMUstate="true"', "").encode()})
    done = cli("run", motor_experiment(tmp_path, paper_dict, plain, loop_break="iterate"),
               "-o", tmp_path / "out")
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert re.search(r"loop_break: iterate: FMU 'motor' \(.*PlainMotor.fmu\) cannot get and "
                     r"set its state", done.stderr), done.stderr


def test_mapping_of_mixed_revolute_and_prismatic_joints(tmp_path, paper_dict, turn_slide):
    """TurnSlide: both joints' ports proposed (the revolute one's and the prismatic one's),
    in the FMU's order; the mapping pasted runs."""
    done = cli("inspect", turn_slide, "--mapping")
    assert done.returncode == 0, done.stderr
    plant = yaml.safe_load(done.stdout)["plant"]
    assert plant["ports"] == {"tau": ["tau", "F"], "q": ["phi", "x"], "qd": ["w", "v"]}
    paper_dict["trajectory"] = {"type": "paper_ramp", "acceleration": [1.0, 0.1],
                                "t_cross": 1.0}
    paper_dict["controllers"][0]["params"]["Mbar"] = [1.0, 2.0]
    paper_dict["controllers"][1]["params"]["Mbar"] = [0.5, 1.0]
    plant.pop("fmu")
    summary, _ = run_ok(write_experiment(tmp_path, paper_dict, turn_slide, plant),
                        tmp_path / "out")
    assert summary["runs"][0]["metric_units"]["max_abs_error_deg"] == ["deg", "mm"]


@pytest.fixture(scope="session")
def array_parameter_link(work) -> Path:
    """ArrayLink, FMI 3.0 CS: ForeignLink with J = m[1] + m[2] + m[3] [kg.m2], m [3] kg
    an array parameter (start 1 1 1)."""
    return shared_layer_fmu("ArrayLink", 3, work)


FOREIGN_PORTS = {"ports": {"tau": ["joint.torque"], "q": ["joint.angle"],
                           "qd": ["joint.speed"]},
                 "start": {"q": ["angle0"], "qd": ["speed0"]}}


def test_array_parameter_set_whole_or_by_element(tmp_path, paper_dict, work,
                                                 array_parameter_link):
    """m: [0.2, 0.3, 0.5] makes J = 1 kg.m2: the runs equal ForeignLink's with its inertia
    1 (the same equations); by element the same; the start m (J = 3) differs."""
    foreign = shared_layer_fmu("ForeignLink", 3, work)
    reference, _ = run_ok(write_experiment(tmp_path, paper_dict, foreign, FOREIGN_PORTS,
                                           name="foreign"), tmp_path / "foreign")
    cases = {"whole": {"m": [0.2, 0.3, 0.5]},
             "elements": {"m[1]": 0.2, "m[2]": 0.3, "m[3]": 0.5}, "start": {}}
    errors = {}
    for label, parameters in cases.items():
        plant = {**FOREIGN_PORTS, "parameters": parameters}
        summary, _ = run_ok(write_experiment(tmp_path, paper_dict, array_parameter_link, plant,
                                             name=label), tmp_path / label)
        errors[label] = max_errors(summary)
    assert errors["whole"] == errors["elements"] == max_errors(reference), errors
    assert errors["start"]["TDC"] != pytest.approx(errors["whole"]["TDC"], rel=0.01), errors
    report = (tmp_path / "whole" / "report.md").read_text()
    assert "m = [0.2, 0.3, 0.5]" in report


@pytest.mark.parametrize(("parameters", "message"), [
    ({"m": [1.0, 2.0]}, r"plant.parameters.m: 'm' of FMU .* is an FMI 3.0 array \[3\]: "
                        r"expected a list of 3 numbers \(or one element m\[i\], i = 1..3\), "
                        r"got 2"),
    ({"m": 1.0}, r"expected a list of 3 numbers .* got 1"),
    ({"m[4]": 1.0}, r"plant.parameters.m\[4\]: 'm\[4\]': 'm' .* an element is set by a "
                    r"plain number, m\[i\] with i = 1..3"),
    ({"coulomb": [1.0, 2.0]}, r"plant.parameters.coulomb: 'coulomb' of FMU .* is a scalar"),
], ids=["short", "scalar-for-array", "element-out-of-range", "list-for-scalar"])
def test_array_parameter_refused(tmp_path, paper_dict, array_parameter_link, parameters,
                                 message):
    plant = {**FOREIGN_PORTS, "parameters": parameters}
    done = cli("run", write_experiment(tmp_path, paper_dict, array_parameter_link, plant),
               "-o", tmp_path / "out")
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert re.search(message, done.stderr), done.stderr


def test_dc_motor_loop_iteration_that_does_not_converge(tmp_path, paper_dict, dc_motor):
    """A back-EMF loop gain k^2 h / (R J) = 2.5 per step (k = 50 N.m/A): the fixed-point
    iteration diverges; the run fails at t = 0 saying so, and what was computed is kept."""
    path = motor_experiment(tmp_path, paper_dict, dc_motor, loop_break="iterate")
    data = yaml.safe_load(path.read_text())
    data["components"][0]["parameters"] = {"k": 50.0}
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode != 0 and "Traceback" not in done.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    for run in summary["runs"]:
        assert run["status"] == "failed"
        assert re.search(r"loop_break: iterate: the loop broken at motor.w <- plant.qd did not "
                         r"converge in 50 iterations at t = 0 s", run["failure"]["cause"]), run
