"""One registry of metrics (experiment/metrics.py METRICS): summary.json, the sweep's
points.csv and ``metric`` choices, the plot labels and report.md all follow it."""

from __future__ import annotations

import copy
import csv
import json
from dataclasses import fields

import pytest
import yaml

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.metrics import METRICS, TrackingMetrics
from tdcim_cosim.experiment.runner import run_experiment
from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.outputs.results import write_results
from tdcim_cosim.paths import EXPERIMENTS
from tdcim_cosim.sweep.backends import LocalBackend
from tdcim_cosim.sweep.engine import evaluate
from tdcim_cosim.sweep.outputs import write_outputs
from tdcim_cosim.sweep.plots import metric_label
from tdcim_cosim.sweep.spec import parse_sweep

MBAR = "controllers[*].params.Mbar"


@pytest.fixture(scope="module")
def short() -> dict:
    data = yaml.safe_load((EXPERIMENTS / "paper_1dof_coulomb.yaml").read_text())
    data.update(duration=0.3, outputs={"plots": [], "report": True})
    return data


def test_tracking_metrics_has_exactly_the_registry():
    assert [f.name for f in fields(TrackingMetrics)] == list(METRICS)
    assert {m.unit for m in METRICS.values()} == {"deg", "s", "N.m", "1"}


def test_summary_and_report_follow_the_registry(short, tmp_path):
    result = run_experiment(experiment_from_dict(copy.deepcopy(short)))
    out = write_results(result, tmp_path / "out")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["metric_units"] == {name: m.unit for name, m in METRICS.items()}
    for run in summary["runs"]:
        assert all(len(run[name]) == 1 for name in METRICS)
    report = (out / "report.md").read_text()
    assert r"| max \|e\| [deg] | rms e [deg] | max \|tau\| [N.m] | at t [s] | TV(tau) [N.m] " \
           "| chattering [1] |" in report


def test_torque_variation_and_chattering_are_sweep_metrics(short, tmp_path):
    base = experiment_from_dict(copy.deepcopy(short))
    spec = parse_sweep({"grid": {MBAR: [0.5, 1.0]}, "metric": "torque_chattering"})
    with LocalBackend(2) as backend:
        results = evaluate(base, [{MBAR: 0.5}, {MBAR: 1.0}], backend=backend,
                           progress=False)
    outputs = write_outputs(tmp_path, base, spec, results)
    with open(outputs.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    direct = run_experiment(base.model_copy(deep=True))  # Mbar as in the file: 1.0, 0.5
    by_point = {(float(r[MBAR]), r["label"]): r for r in rows}
    for run, mbar in zip(direct.runs, (1.0, 0.5), strict=True):
        row = by_point[(mbar, run.label)]
        assert float(row["torque_variation_1"]) == pytest.approx(run.metrics.torque_variation[0])
        assert float(row["torque_chattering_1"]) == pytest.approx(
            run.metrics.torque_chattering[0])
    assert any(p.name.startswith("curves_torque_chattering_vs_") for p in outputs.plots)
    assert metric_label("torque_chattering", None) == "torque_chattering (max over joints) [1]"


def test_unknown_sweep_metric_names_the_registry():
    with pytest.raises(ExperimentError, match="torque_chattering"):
        parse_sweep({"grid": {MBAR: [0.5]}, "metric": "chatter"})
