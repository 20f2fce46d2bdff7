"""URDF plants from the user's side: ``build-fmus --urdf`` and ``plant: {urdf: ...}``
errors."""

from __future__ import annotations

from pathlib import Path

import fmpy
import pytest
import yaml
from cli_helpers import cli
from fmpy.validation import validate_fmu
from modelica_interface import fmu_interface, parse, public_declarations
from serial_helpers import PRISMATIC_URDF, arm

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.fmubuild import urdf_sources
from tdcim_cosim.experiment.schema import load_experiment


@pytest.fixture
def urdf(tmp_path: Path) -> Path:
    path = tmp_path / "rpr_arm.urdf"
    path.write_text(PRISMATIC_URDF, encoding="utf-8")
    return path


def test_build_fmus_from_urdf_with_a_joints_file(tmp_path: Path, urdf: Path) -> None:
    joints = tmp_path / "joints.yaml"
    joints.write_text(yaml.safe_dump({"joints": {"j2": {"tau_c": 12.0, "peak": 1.4}},
                                      "m_payload": 0.3}), encoding="utf-8")
    out = tmp_path / "dist"
    result = cli("build-fmus", "--urdf", urdf, "--joints", joints, "--out", out,
                 "--model-name", "RPR")
    assert result.returncode == 0, result.stderr
    for version in ("2.0", "3.0"):
        path = out / version / "RPR.fmu"
        assert validate_fmu(str(path)) == []
        md = fmpy.read_model_description(str(path))
        start = {v.name: v.start for v in md.modelVariables}
        assert float(start["tau_c[2]"]) == 12.0 and float(start["peak[2]"]) == 1.4
        assert float(start["tau_c[1]"]) == 1.5  # the URDF's <dynamics friction>
        assert float(start["m_payload"]) == 0.3
        assert fmpy.simulate_fmu(str(path), stop_time=0.05, output_interval=0.01) is not None
    again = cli("build-fmus", "--urdf", urdf, "--out", out, "--model-name", "RPR")
    assert again.returncode != 0 and "exists; use --force" in again.stderr


@pytest.mark.parametrize(("joints", "message"), [
    ({"joints": {"j9": {"tau_c": 1.0}}}, "joints.j9: not a moving joint of the chain"),
    ({"joints": {"j2": {"mu": 1.0}}}, "joints.j2.mu: unknown setting"),
    ({"joints": {"j2": {"peak": 0.5}}}, "joints.j2.peak: expected a number >= 1"),
    ({"colour": "red"}, "colour: unknown key"),
], ids=["joint", "setting", "range", "key"])
def test_bad_joints_file(tmp_path: Path, urdf: Path, joints: dict, message: str) -> None:
    path = tmp_path / "joints.yaml"
    path.write_text(yaml.safe_dump(joints), encoding="utf-8")
    result = cli("build-fmus", "--urdf", urdf, "--joints", path, "--out", tmp_path / "d")
    assert result.returncode != 0
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def _experiment(tmp_path: Path, plant: dict) -> Path:
    data = {"name": "rpr", "plant": plant,
            "controllers": [{"label": "TDC", "class": "tdc", "params": {"Mbar": 0.1}}],
            "trajectory": {"type": "via_points", "joints": [
                {"t": [0, 1], "q": [0, 0.1]}, {"t": [0, 1], "q": [0, 0.2]}]},
            "step": 0.001, "duration": 0.1}
    path = tmp_path / "exp.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_urdf_plant_section(tmp_path: Path, urdf: Path) -> None:
    with pytest.raises(ExperimentError, match=r"plant.joint_types: \['revolute', 'revolute', "
                       r"'revolute'\] contradicts the URDF's joints \['revolute', 'prismatic'"):
        load_experiment(_experiment(tmp_path, {"urdf": urdf.name, "tip": "tcp",
                                               "joint_types": ["revolute"] * 3}))
    e = load_experiment(_experiment(tmp_path, {"urdf": urdf.name, "tip": "tcp",
                                               "locked": {"j2": 0.1}}))
    assert e.plant.n == 2 and e.plant.label == "rpr_arm"
    assert e.plant.recorded_outputs == ["x", "y", "z"]
    with pytest.raises(ExperimentError, match=r"plant.urdf: .*not a moving joint"):
        load_experiment(_experiment(tmp_path, {"urdf": urdf.name,
                                               "joints": {"nope": {"tau_c": 1.0}}}))
    with pytest.raises(ExperimentError, match=r"plant.urdf: .*no such file"):
        load_experiment(_experiment(tmp_path, {"urdf": "missing.urdf"}))
    with pytest.raises(ExperimentError, match=r"plant.tip: only with 'urdf'"):
        load_experiment(_experiment(tmp_path, {"builtin": "Link1DOF", "tip": "tcp"}))


def test_urdf_plant_with_a_prismatic_joint_runs(tmp_path: Path, urdf: Path) -> None:
    """The revolute-prismatic-revolute arm unlocked: joint 2 runs in m and N (its figures
    in mm), joints 1 and 3 in rad and N.m (deg); TDC and TDCIM track it."""
    import json
    data = {"name": "rpr", "plant": {"urdf": urdf.name, "tip": "tcp"},
            "controllers": [
                {"label": "TDC", "class": "tdc", "params": {"Mbar": [0.05, 1.2, 0.0015],
                                                            "KD": 20, "KP": 100}},
                {"label": "TDCIM", "class": "tdcim", "params": {"Mbar": [0.05, 1.2, 0.0015],
                                                                "KD": 20, "KP": 100}}],
            "trajectory": {"type": "via_points", "joints": [
                {"t": [0, 1], "q": [0, 0.3]}, {"t": [0, 1], "q": [0, 0.1]},
                {"t": [0, 1], "q": [0, 0.5]}]},
            "step": 0.001, "duration": 1.0, "outputs": {"plots": [], "csv": True}}
    path = tmp_path / "exp.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert load_experiment(path).plant.joint_kinds == ("revolute", "prismatic", "revolute")
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    for run in summary["runs"]:
        assert run["status"] == "ok"
        assert run["metric_units"]["max_abs_error_deg"] == ["deg", "mm", "deg"]
        assert run["metric_units"]["max_abs_torque"] == ["N.m", "N", "N.m"]
        assert run["units"]["q[2]"] == "m" and run["units"]["q[1]"] == "rad"
        assert max(run["max_abs_error_deg"]) < 0.5
    tdc, tdcim = (r["max_abs_error_deg"] for r in summary["runs"])
    assert all(b < a for a, b in zip(tdc, tdcim, strict=True)), (tdc, tdcim)
    # seen: TDC [0.0374 deg, 0.187 mm, 0.0391 deg], TDCIM [0.00205 deg, 0.0117 mm, 0.00330 deg]


@pytest.mark.parametrize("label", ["ur5", "panda", "rpr"])
def test_generated_modelica_model_declares_the_fmu_interface(label: str) -> None:
    """The .mo beside each URDF FMU parses and declares the FMU's parameters, inputs and
    outputs (names, shapes, types, units of the first element, literal defaults)."""
    a = arm(label)
    folder = urdf_sources(a.chain)
    path = folder / f"{folder.name}.mo"
    tree, errors = parse(path)
    assert errors == []
    model = public_declarations(tree, folder.name)
    fmu = fmu_interface(a.fmu.path)
    assert sorted(set(fmu) ^ set(model)) == []
    for key, f in fmu.items():
        m = model[key]
        unit = m.unit if "," not in str(m.unit) else None
        assert (m.kind, m.base, m.type, m.shape) == (f.kind, f.base, f.type, f.shape), key
        if unit is not None:
            assert unit == f.unit, key
        if f.kind == "parameter":
            assert m.default.replace(" ", "") == f.default.replace(" ", ""), key
