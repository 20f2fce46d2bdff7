"""The paper's 2-DOF experiment (section 4.2) on the Scara2DOF FMU: Table IV, no chattering,
Theorem 1 against simulation, and the tune / stability commands."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml
from cli_helpers import cli

from tdcim_cosim.analysis.stability_check import check_experiment
from tdcim_cosim.experiment.runner import run_controller, run_experiment
from tdcim_cosim.experiment.schema import experiment_from_dict, load_experiment
from tdcim_cosim.outputs.results import write_results
from tdcim_cosim.paths import EXPERIMENTS

CIRCLE_YAML = EXPERIMENTS / "paper_2dof_circle.yaml"


@pytest.fixture(scope="module")
def circle_dict() -> dict:
    return yaml.safe_load(CIRCLE_YAML.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def circle_run():
    return run_experiment(load_experiment(CIRCLE_YAML))


@pytest.fixture(scope="module")
def circle_outdir(circle_run, tmp_path_factory):
    return write_results(circle_run, tmp_path_factory.mktemp("circle") / "out")


def test_tdcim_max_error_is_at_most_10_percent_of_tdc_on_both_joints(circle_run):
    tdc, tdcim = circle_run.runs
    assert (tdc.label, tdcim.label) == ("TDC", "TDCIM")
    assert tdc.status == tdcim.status == "ok"
    ratio = np.array(tdcim.metrics.max_abs_error_deg) / np.array(tdc.metrics.max_abs_error_deg)
    assert np.all(ratio <= 0.10), f"TDCIM/TDC = {100 * ratio} %"
    # The TDC error is the friction effect the paper shows (Table IV: 0.13, 0.19 deg on
    # hardware): clearly above a numerical floor.
    assert min(tdc.metrics.max_abs_error_deg) > 0.01


def test_tdcim_adds_no_chattering(circle_run):
    tdc, tdcim = circle_run.runs
    variation = np.array(tdcim.metrics.torque_variation) / np.array(tdc.metrics.torque_variation)
    assert np.all(variation <= 1.5), f"total variation TDCIM/TDC = {variation}"


def test_errors_peak_just_after_the_reference_velocity_crosses_zero(circle_run):
    crossings = circle_run.events
    assert {j for _, j in crossings} == {0, 1}
    for run in circle_run.runs:
        for j, t_max in enumerate(run.metrics.t_max_error):
            after = [t_max - t for t, i in crossings if i == j and t <= t_max]
            assert after and min(after) < 0.25, (run.label, j, t_max, crossings)


def test_outputs_have_table_iv_fig12_and_fig13(circle_outdir):
    outdir = circle_outdir
    report = (outdir / "report.md").read_text()
    assert "as the paper's Table IV" in report
    assert "| 1 |" in report and "| 2 |" in report
    assert "Reference velocity crosses zero" in report
    for name in ("joints.png", "xy.png", "error.png", "torque.png"):
        assert (outdir / name).stat().st_size > 10_000, name
    summary = json.loads((outdir / "summary.json").read_text())
    assert [r["label"] for r in summary["runs"]] == ["TDC", "TDCIM"]
    assert len(summary["runs"][0]["torque_chattering"]) == 2
    header = (outdir / "TDC.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["time", "q_d[1]", "q_d[2]"] and header[-2:] == ["x", "y"]
    units = summary["runs"][0]["units"]
    assert list(units) == header and units["x"] == units["y"] == "m"  # the FMU's unit


def test_theorem1_holds_for_the_shipped_mbar():
    checks = {c.label: c for c in check_experiment(load_experiment(CIRCLE_YAML))}
    assert checks["TDCIM"].condition == "theorem1" and checks["TDCIM"].holds
    assert checks["TDC"].condition == "tdc" and checks["TDC"].holds
    assert checks["TDCIM"].worst_norm < 0.9


def test_an_mbar_that_theorem1_rejects_by_a_wide_margin_diverges(circle_dict):
    data = copy.deepcopy(circle_dict)
    data["controllers"] = [{"label": "TDCIM-large", "class": "tdcim",
                            "params": {"Mbar": [5.0, 1.0], "KD": 20.0, "KP": 100.0}}]
    data["duration"] = 1.0
    experiment = experiment_from_dict(data, source=CIRCLE_YAML)
    (check,) = check_experiment(experiment, interval=0.05)
    assert not check.holds and check.worst_norm > 1.5
    run = run_controller(experiment, 0)
    assert run.status == "failed"
    assert run.failure.time < 1.0
    assert len(run.recording.time) > 0  # what was computed before the stop is kept


def test_stability_command_reports_the_worst_point(tmp_path):
    out = tmp_path / "stability.json"
    proc = cli("stability", CIRCLE_YAML, "--json", out, "--strict", timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "Theorem 1" in proc.stdout and "holds" in proc.stdout
    data = json.loads(out.read_text())
    assert [d["label"] for d in data] == ["TDC", "TDCIM"]
    assert all(d["holds"] for d in data)
    proc = cli("stability", CIRCLE_YAML, "--json", out, timeout=300)
    assert proc.returncode == 2 and "exists" in proc.stderr


def test_tune_finds_an_admissible_mbar_and_writes_a_new_experiment(tmp_path, circle_dict):
    data = copy.deepcopy(circle_dict)
    data["duration"] = 1.5  # the first zero-velocity crossing (joint 2) is at 1.08 s
    data["outputs"] = {"plots": ["error"]}
    source = tmp_path / "short.yaml"
    source.write_text(yaml.safe_dump(data, sort_keys=False))
    new = tmp_path / "tuned.yaml"
    args = ("tune", source, "-o", tmp_path / "tune", "--controllers", "TDCIM", "--grid", "3",
            "--span", "0.3", "0.9", "--no-refine", "--workers", "2", "--write-experiment", new,
            "-q")
    proc = cli(*args, timeout=300)
    assert proc.returncode == 0, proc.stderr
    result = json.loads((tmp_path / "tune" / "tune.json").read_text())
    (tuned,) = result["controllers"]
    grid = np.array(tuned["coarse"]["objective_deg"], dtype=float)
    verdict = np.array(tuned["coarse"]["verdict"])
    assert grid.shape == (3, 3) and (verdict == "ok").any()
    best = np.nanmin(np.where(verdict == "ok", grid, np.nan))
    assert tuned["best_objective_deg"] == pytest.approx(best)
    assert (tmp_path / "tune" / "landscape_TDCIM.png").exists()
    written = load_experiment(new)
    assert written.controllers[1].params["Mbar"] == tuned["best_Mbar"]
    assert written.controllers[0].params == load_experiment(source).controllers[0].params
    again = cli(*args, timeout=300)  # resumes from the stored points; refuses to overwrite NEW.yaml
    assert again.returncode == 2 and "exists" in again.stderr
