"""``tdcim-cosim run`` and ``list`` end to end, in a subprocess, on the real FMU."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import pytest
import yaml
from cli_helpers import cli

from tdcim_cosim.paths import EXPERIMENTS

PAPER = EXPERIMENTS / "paper_1dof_coulomb.yaml"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def snapshot(folder: Path) -> dict[str, tuple[int, bytes]]:
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "paper"
    proc = cli("run", PAPER, "-o", out)
    return proc, out


def test_run_writes_all_results(paper_run):
    proc, out = paper_run
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        ".tdcim-cosim", "TDC.csv", "TDCIM.csv", "error.png", "report.md", "summary.json",
        "torque.png"]
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # no temp left
    assert "TDC" in proc.stdout and f"results: {out}" in proc.stdout


def test_summary_fields(paper_run):
    summary = json.loads((paper_run[1] / "summary.json").read_text())
    assert summary["experiment"] == "paper_1dof_coulomb"
    assert summary["status"] == "ok"
    assert summary["events"] == [{"time": 1.0, "joint": 1}]
    runs = {r["label"]: r for r in summary["runs"]}
    assert [r["label"] for r in summary["runs"]][:2] == ["TDC", "TDCIM"]
    for run in summary["runs"]:
        assert run["status"] == "ok" and "failure" not in run
        for key in ("max_abs_error_deg", "rms_error_deg", "max_abs_torque", "t_max_error"):
            assert len(run[key]) == 1 and isinstance(run[key][0], float)
    assert runs["TDC"]["controller"] == "tdc"
    assert runs["TDC"]["max_abs_error_deg"][0] == pytest.approx(0.021, rel=0.1)
    assert runs["TDC"]["t_max_error"][0] == pytest.approx(1.1, abs=0.02)
    assert runs["TDCIM"]["max_abs_error_deg"][0] <= 0.0015


def test_csv_time_series(paper_run):
    with open(paper_run[1] / "TDC.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time", "q_d", "qd_d", "q", "qd", "e", "e_deg", "tau", "tau_f", "mode"]
    assert len(rows) == 1 + 2001
    assert float(rows[1][0]) == 0.0 and float(rows[-1][0]) == pytest.approx(2.0)
    modes = {float(r[9]) for r in rows[1:]}
    assert {-1.0, 1.0} <= modes  # the friction changes direction at the crossing


def test_plots_and_report(paper_run):
    out = paper_run[1]
    for name in ("error.png", "torque.png"):
        data = (out / name).read_bytes()
        assert data.startswith(PNG_SIGNATURE) and len(data) > 10_000
    report = (out / "report.md").read_text()
    assert "![" in report and "(error.png)" in report and "(torque.png)" in report
    assert "| TDC | `tdc` | ok |" in report and "| TDCIM | `tdcim` | ok |" in report


def test_rerun_refuses_and_leaves_the_folder_untouched(paper_run):
    out = paper_run[1]
    before = snapshot(out)
    proc = cli("run", PAPER, "-o", out)
    assert proc.returncode != 0
    assert proc.stderr.strip().count("\n") == 0  # one line
    assert "already exists; use --force" in proc.stderr
    assert snapshot(out) == before


def test_diverging_run_is_written_and_fails(tmp_path):
    data = yaml.safe_load(PAPER.read_text())
    data["name"] = "unstable"
    data["plant"]["parameters"]["tau_c"] = 0.0
    data["controllers"] = [{"label": "TDC_2.1", "class": "tdc", "params": {"Mbar": 2.1}}]
    data["divergence"] = {"max_abs_error": 0.1}
    path = tmp_path / "unstable.yaml"
    path.write_text(yaml.safe_dump(data))
    proc = cli("run", path, "--quiet", cwd=tmp_path)  # default folder results/<name>
    out = tmp_path / "results" / "unstable"
    assert proc.returncode == 1
    assert proc.stderr.startswith("tdcim-cosim run: run 'TDC_2.1' failed at t = ")
    assert "diverged: joint error |q_d - q|" in proc.stderr
    assert "(recorded data written to results/unstable)" in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    run = summary["runs"][0]
    assert summary["status"] == run["status"] == "failed"
    assert 0 < run["failure"]["time"] < 2.0 and "diverged" in run["failure"]["cause"]
    with open(out / "TDC_2.1.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert len(rows) - 1 == run["points"] < 2001
    assert float(rows[-1][0]) == pytest.approx(run["failure"]["time"])
    assert (out / "error.png").exists() and "failed" in (out / "report.md").read_text()


USER_CONTROLLERS = """
import numpy as np
from tdcim_cosim.controllers.base import DiscreteController

class Raises(DiscreteController):
    def reset(self):
        pass

    def step(self, sample):
        if sample.t > 0.5:
            raise ZeroDivisionError("boom")
        return np.zeros(self.n)

class WrongShape(Raises):
    def step(self, sample):
        return np.zeros(3)
"""


def test_user_controller_that_raises_stops_its_run_cleanly(tmp_path):
    """A user controller raising at t = 0.501 s, or returning 3 torques for 1 joint, fails
    its own run with the cause and the place; the other runs and the data recorded so
    far are written."""
    (tmp_path / "userctrl.py").write_text(USER_CONTROLLERS)
    data = yaml.safe_load(PAPER.read_text())
    data.update(name="user", duration=1.0, outputs={"plots": [], "report": False})
    data["controllers"] = [{"label": "RAISES", "class": "userctrl:Raises"},
                           {"label": "SHAPE", "class": "userctrl:WrongShape"},
                           {"label": "TDC", "class": "tdc", "params": {"Mbar": 1.0}}]
    path = tmp_path / "user.yaml"
    path.write_text(yaml.safe_dump(data))
    proc = cli("run", path, "-o", tmp_path / "out", "--quiet", cwd=tmp_path,
               env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert proc.returncode == 1
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("tdcim-cosim run: run 'RAISES' failed at t = 0.501 s: "
                                  "controller Raises: step raised ZeroDivisionError: boom "
                                  "(userctrl.py:11)")
    runs = {r["label"]: r for r in json.loads((tmp_path / "out" / "summary.json").read_text())
            ["runs"]}
    assert runs["RAISES"]["points"] == 501  # t = 0 ... 0.5 s recorded
    assert runs["SHAPE"]["status"] == "failed" and runs["SHAPE"]["failure"] == {
        "time": 0.0, "cause": "controller WrongShape: step returned a torque of shape (3,), "
                              "expected (1,)"}
    assert runs["TDC"]["status"] == "ok" and runs["TDC"]["points"] == 1001
    with open(tmp_path / "out" / "RAISES.csv", newline="") as f:
        assert len(list(csv.reader(f))) == 1 + 501


def test_bad_experiment_is_one_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(PAPER.read_text().replace("duration: 2.0", "duration: 2.0\nstepp: 1"))
    proc = cli("run", path, "-o", tmp_path / "out")
    assert proc.returncode == 2
    assert proc.stderr == (f"tdcim-cosim run: error: {path}: stepp: unknown key 'stepp'; "
                           "did you mean 'step'? (expected one of: name, description, plant, "
                           "controllers, trajectory, step, start_time, duration, divergence, "
                           "outputs, process, sweep, components, connections, algorithm, "
                           "execution, loop_break)\n")
    assert not (tmp_path / "out").exists()


def test_list():
    proc = cli("list")
    assert proc.returncode == 0
    for word in ("Link1DOF", "Scara2DOF", "tdc", "tdcim", "pd", "pid", "paper_ramp",
                 "polynomial", "table", "paper_1dof_coulomb.yaml", "TDC (Mbar = 1.0)"):
        assert word in proc.stdout


def test_force_replaces_the_folder(tmp_path):
    """In-process: write_results with force replaces an existing folder of ours; without,
    refuses (see test_output_folders.py for the folders it never replaces)."""
    from tdcim_cosim.errors import UserError
    from tdcim_cosim.experiment.runner import run_experiment
    from tdcim_cosim.experiment.schema import experiment_from_dict
    from tdcim_cosim.outputs.results import write_results

    data = yaml.safe_load(PAPER.read_text())
    data.update(duration=0.05, outputs={"plots": [], "report": False})
    experiment = experiment_from_dict(data)
    out = tmp_path / "out"
    out.mkdir()
    (out / ".tdcim-cosim").write_text("{}")
    (out / "stale.txt").write_text("old")
    result = run_experiment(experiment)
    with pytest.raises(UserError, match="already exists"):
        write_results(result, out)
    assert sorted(p.name for p in out.iterdir()) == [".tdcim-cosim", "stale.txt"]
    assert write_results(result, out, force=True) == out
    assert sorted(p.name for p in out.iterdir()) == [".tdcim-cosim", "TDC.csv", "TDCIM.csv",
                                                     "summary.json"]
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_parameter_with_unit_plots_and_reports(tmp_path):
    """A plant parameter in the documented ``{value, unit}`` form: the run converts it (the
    same errors as with the SI value), and the plots and the report are written with it."""
    errors = {}
    for name, tau_c in (("unit", {"value": 5000, "unit": "mN.m"}), ("si", 5.0)):
        doc = {"name": name, "plant": {"builtin": "Link1DOF", "parameters": {"tau_c": tau_c}},
               "controllers": [{"label": "TDC", "class": "tdc", "params": {"Mbar": 1.0}}],
               "trajectory": {"type": "paper_ramp"}, "duration": 1.2,
               "outputs": {"plots": ["error", "torque"], "csv": True, "report": True}}
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(doc))
        proc = cli("run", tmp_path / f"{name}.yaml", "-o", tmp_path / name)
        assert proc.returncode == 0, proc.stderr
        assert (tmp_path / name / "error.png").read_bytes()[:8] == PNG_SIGNATURE
        summary = json.loads((tmp_path / name / "summary.json").read_text())
        errors[name] = summary["runs"][0]["max_abs_error_deg"][0]
    assert "tau_c = 5000 mN.m" in (tmp_path / "unit" / "report.md").read_text()
    assert errors["unit"] == pytest.approx(errors["si"], rel=1e-12)
    assert errors["si"] == pytest.approx(0.021, rel=0.1)
