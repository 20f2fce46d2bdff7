"""Sweeps: spec validation, overrides, the engine on both backends, the store, the CLI.

Real FMUs, real worker processes and a real local Dask cluster; short runs (1-2 s of
simulated time) and coarse grids keep the file under a minute and a half on 2 cores.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from sweep_helpers import link_experiment

from tdcim_cosim import cli
from tdcim_cosim.analysis.linear_check import linear_edge
from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.sweep.backends import DaskBackend, LocalBackend
from tdcim_cosim.sweep.engine import evaluate
from tdcim_cosim.sweep.outputs import write_outputs
from tdcim_cosim.sweep.overrides import apply_overrides
from tdcim_cosim.sweep.points import expand, load_sweep
from tdcim_cosim.sweep.spec import parse_sweep
from tdcim_cosim.sweep.stability_map import bisect_limits, stability_limits
from tdcim_cosim.sweep.store import PointStore

MBAR = "controllers[*].params.Mbar"
ACCEL = "controllers[*].params.acceleration"


@pytest.fixture(scope="module")
def base_dict() -> dict:
    """Frictionless 1-DOF link, TDC and TDCIM, 1 s, divergence bounds (no sweep)."""
    return link_experiment("sweep_test", 1.0)


@pytest.fixture(scope="module")
def base(base_dict):
    return experiment_from_dict(copy.deepcopy(base_dict))


@pytest.fixture(scope="module")
def local():
    with LocalBackend(2) as backend:
        yield backend


COARSE = [{MBAR: m} for m in (0.6, 1.3, 1.4, 1.9, 2.1)]


@pytest.fixture(scope="module")
def coarse_local(base, local):
    return evaluate(base, COARSE, backend=local, progress=False)


# -- stability map --------------------------------------------------------------------


@pytest.fixture(scope="module")
def bisected(base_dict, local):
    experiment = experiment_from_dict({**copy.deepcopy(base_dict), "duration": 2.0})
    curves = [{ACCEL: a} for a in ("velocity_difference", "position_difference")]
    limits = bisect_limits(experiment, MBAR, curves, low=0.05, high=2.5, rel_tol=0.01,
                           backend=local)
    return {(lim.label, lim.acceleration): lim for lim in limits}


@pytest.mark.parametrize(
    ("label", "acceleration", "theory"),
    [("TDC", "velocity_difference", 2.0), ("TDCIM", "velocity_difference", 4 / 3),
     ("TDC", "position_difference", 2.0), ("TDCIM", "position_difference", 2 / 3)],
    ids=["TDC-vel", "TDCIM-vel", "TDC-pos", "TDCIM-pos"],
)
def test_bisection_finds_the_theoretical_limits_within_5_percent(bisected, label,
                                                                  acceleration, theory):
    lim = bisected[(label, acceleration)]
    assert lim.theory == pytest.approx(theory)
    assert lim.bounded < lim.unbounded <= lim.bounded * 1.011
    assert abs(lim.relative_error) < 0.05, lim


def test_stability_limits_of_a_coarse_sweep(coarse_local):
    limits = {lim.label: lim for lim in stability_limits(coarse_local, MBAR)}
    assert (limits["TDC"].bounded, limits["TDC"].unbounded) == (1.9, 2.1)
    assert (limits["TDCIM"].bounded, limits["TDCIM"].unbounded) == (1.3, 1.4)
    assert limits["TDCIM"].theory == pytest.approx(4 / 3)


# -- backends -------------------------------------------------------------------------


def test_local_processes_and_dask_give_identical_metrics(base, coarse_local):
    with DaskBackend(n_workers=2) as dask:
        on_dask = evaluate(base, COARSE, backend=dask, progress=False)
    assert [r.key for r in on_dask] == [r.key for r in coarse_local]
    assert [r.status for r in on_dask] == [r.status for r in coarse_local]
    assert [r.runs for r in on_dask] == [r.runs for r in coarse_local]  # exact equality
    assert {r.status for r in coarse_local} == {"ok", "failed"}


def test_points_with_a_component_run_as_whole_experiments_do(local):
    """The drive experiment (plant and drive FMUs) swept over Mbar and the drive's
    current-loop time constant: each point's metrics are those of its experiment run
    alone (the worker keeps both FMUs and restarts the system of the point before)."""
    from tdcim_cosim.experiment.runner import run_experiment
    from tdcim_cosim.experiment.schema import load_experiment
    from tdcim_cosim.paths import EXPERIMENTS

    drive = load_experiment(EXPERIMENTS / "drive_link1dof.yaml")
    drive = drive.model_copy(update={"duration": 0.5})
    points = [{MBAR: m, "components[0].parameters.T_i.value": t_i}
              for m in (0.8, 1.2) for t_i in (0.5, 2.0)]  # ms
    swept = evaluate(drive, points, backend=local, progress=False)
    for point, result in zip(points, swept, strict=True):
        alone = run_experiment(apply_overrides(drive, point))
        assert [r["max_abs_error_deg"] for r in result.runs] == [
            r.metrics.max_abs_error_deg for r in alone.runs]
    assert len({json.dumps(r.runs[1]["max_abs_error_deg"]) for r in swept}) == 4


def test_invalid_point_is_an_error_and_does_not_stop_the_others(base, local):
    results = evaluate(base, [{MBAR: 0.5}, {"controllers[0].params.Mbar": -1.0}],
                       backend=local, progress=False)
    assert [r.status for r in results] == ["ok", "error"]
    assert results[1].error.startswith("controllers[0].params.Mbar: expected positive")


# -- store and resume -----------------------------------------------------------------


def test_rerun_computes_only_the_missing_points(base, local, tmp_path, coarse_local):
    evaluate(base, COARSE[1:3], backend=local, store=tmp_path, progress=False)
    results = evaluate(base, COARSE, backend=local, store=tmp_path, progress=False)
    assert [r.reused for r in results] == [False, True, True, False, False]
    assert [r.runs for r in results] == [r.runs for r in coarse_local]
    assert len(PointStore(tmp_path).done_keys()) == len(COARSE)


def test_stray_temp_file_and_truncated_json_do_not_count_as_done(base, local, tmp_path):
    points = COARSE[:3]
    first = evaluate(base, points, backend=local, store=tmp_path, progress=False)
    store = PointStore(tmp_path)
    truncated, wrong_key, _ = (store.path(r.key) for r in first)
    truncated.write_text(truncated.read_text()[:50])
    record = json.loads(wrong_key.read_text())
    wrong_key.write_text(json.dumps({**record, "key": "0" * 64}))
    (store.folder / f".{first[2].key}.abc.tmp").write_text("{")
    (store.folder / f"{'f' * 64}.json").write_text("")
    assert store.done_keys() == {first[2].key}
    again = evaluate(base, points, backend=local, store=tmp_path, progress=False)
    assert [r.reused for r in again] == [False, False, True]
    assert [r.runs for r in again] == [r.runs for r in first]
    assert store.load(first[0].key)["runs"] == first[0].runs


def _write_sweep(path: Path, base_dict: dict, sweep: dict) -> Path:
    path.write_text(yaml.safe_dump({**base_dict, "sweep": sweep}), encoding="utf-8")
    return path


def _valid_files(outdir: Path) -> int:
    return len(PointStore(outdir).done_keys())


def test_killed_cli_sweep_resumes_with_the_missing_points(base_dict, tmp_path, capsys):
    sweep = {"grid": {MBAR: {"start": 0.1, "stop": 2.4, "step": 0.1}}}  # 24 points
    exp = _write_sweep(tmp_path / "exp.yaml", base_dict, sweep)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "tdcim_cosim.cli", "sweep", str(exp), "-o",
                             str(out), "--workers", "1", "-q"], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while _valid_files(out) < 3 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the CLI and its worker processes
        proc.wait()
    stored = _valid_files(out)
    assert 3 <= stored < 24, "the sweep should have been killed part-way"
    assert cli.main(["sweep", str(exp), "-o", str(out), "--workers", "2"]) == 0
    err = capsys.readouterr().err
    assert f"24 distinct points: {stored} reused" in err
    assert f"{24 - stored} to compute" in err
    with open(out / "points.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 48 and {"max_abs_error_deg_1", "failure_cause"} <= set(rows[0])
    assert (out / "sweep.md").is_file() and list(out.glob("curves_*.png"))

    other = _write_sweep(tmp_path / "other.yaml", base_dict, {"grid": {MBAR: [0.5]}})
    assert cli.main(["sweep", str(other), "-o", str(out), "-q"]) == 2
    assert "holds another sweep" in capsys.readouterr().err


# -- outputs --------------------------------------------------------------------------


def test_outputs_curves_heatmap_and_stability_map(base, local, coarse_local, tmp_path):
    spec = parse_sweep({"grid": {MBAR: [0.6, 1.3, 1.4, 1.9, 2.1]},
                        "plots": [{"x": MBAR}], "stability_map": {"parameter": MBAR}})
    outputs = write_outputs(tmp_path, base, spec, coarse_local, predict=linear_edge)
    assert {p.name for p in outputs.plots} == {
        "curves_max_abs_error_deg_vs_controllers.params.Mbar.png", "stability_map.png"}
    assert "| TDCIM | velocity_difference |  | 1.3 | 1.4 | 1.333 | 1.329 |" \
        in outputs.report.read_text()  # theory, then the linear closed loop
    spec2 = parse_sweep({"grid": {MBAR: [0.6, 2.1], "trajectory.acceleration": [0.5, 1.0]}})
    points = expand(spec2)
    results = evaluate(base, points, backend=local, progress=False)
    names = {p.name for p in write_outputs(tmp_path, base, spec2, results).plots}
    assert "heatmap_max_abs_error_deg_controllers.params.Mbar_trajectory.acceleration_TDC.png" \
        in names


def test_a_sweeps_figures_are_drawn_side_by_side_as_each_alone(base, coarse_local, tmp_path,
                                                               monkeypatch):
    """With two CPUs the curves are drawn here and the stability map by a forked helper
    (outputs.forked.do_all); each PNG has the pixels of the figure drawn alone."""
    from PIL import Image

    from tdcim_cosim.outputs import forked
    from tdcim_cosim.sweep import outputs, plots

    monkeypatch.setattr(forked, "usable_cpus", lambda: 2)
    for folder in ("together", "alone"):
        (tmp_path / folder).mkdir()

    def recorded(name, draw):
        def call(*args, **kwargs):
            path = draw(*args, **kwargs)
            (tmp_path / f"{name}.pid").write_text(str(os.getpid()))
            return path
        return call

    monkeypatch.setattr(outputs, "plot_curves", recorded("curves", plots.plot_curves))
    monkeypatch.setattr(outputs, "plot_stability_map",
                        recorded("map", plots.plot_stability_map))
    spec = parse_sweep({"grid": {MBAR: [0.6, 1.3, 1.4, 1.9, 2.1]},
                        "plots": [{"x": MBAR}], "stability_map": {"parameter": MBAR}})
    together = write_outputs(tmp_path / "together", base, spec, coarse_local,
                             predict=linear_edge)
    drawn_by = {name: int((tmp_path / f"{name}.pid").read_text()) for name in ("curves", "map")}
    assert drawn_by["curves"] == os.getpid() != drawn_by["map"]
    monkeypatch.setattr(forked, "usable_cpus", lambda: 1)
    alone = write_outputs(tmp_path / "alone", base, spec, coarse_local, predict=linear_edge)
    assert [p.name for p in together.plots] == [p.name for p in alone.plots] == [
        "curves_max_abs_error_deg_vs_controllers.params.Mbar.png", "stability_map.png"]
    for a, b in zip(together.plots, alone.plots, strict=True):
        assert np.array_equal(np.asarray(Image.open(a)), np.asarray(Image.open(b))), a.name
    assert int((tmp_path / "map.pid").read_text()) == os.getpid()


def test_the_sweep_command_has_its_linear_edges_from_a_helper(base_dict, tmp_path):
    """python-control (seconds to import) is imported by a helper on standby while the
    points run, not by the command (where a thread would hold its GIL): the command's
    process never imports it, and the map's linear edges are those computed here."""
    path = _write_sweep(tmp_path / "map.yaml", base_dict, {
        "grid": {MBAR: [1.3, 1.4]}, "stability_map": {"parameter": MBAR}})
    script = ("import sys; from tdcim_cosim import cli; code = cli.main(['sweep', "
              f"{str(path)!r}, '-o', {str(tmp_path / 'out')!r}, '-q', '--workers', '1']); "
              "print(code, 'control' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=300, check=True)
    assert out.stdout.split() == ["0", "False"], out
    linear = _linear_ratios(tmp_path / "out")
    assert linear == {"TDC": pytest.approx(linear_edge("tdc", {}, 0.001, 1.0), abs=1e-12),
                      "TDCIM": pytest.approx(linear_edge("tdcim", {}, 0.001, 1.0),
                                             abs=1e-12)}
    assert round(linear["TDCIM"], 3) == 1.329


def _linear_ratios(outdir: Path) -> dict[str, float]:
    with open(outdir / "stability_map.csv", newline="") as f:
        return {r["label"]: float(r["linear_ratio"]) for r in csv.DictReader(f)}


@pytest.mark.parametrize("kept", ["as written", "of another version", "broken",
                                  "a folder"])
def test_a_sweep_run_again_in_its_folder_takes_its_linear_edges_from_there(
        base_dict, tmp_path, monkeypatch, kept):
    """The first run writes linear_edges.json; a second one into the same folder forks
    no helper for them (python-control neither imported nor asked) when the file is as
    the first run wrote it, and computes them again, then rewrites the file, when it was
    written with another package version or is broken; a place where the file cannot be
    written (a folder of that name) costs the edges, not the sweep. The edges are the
    same."""
    from tdcim_cosim.outputs import forked
    from tdcim_cosim.sweep import linear_edges

    standbys = []
    real_init = forked.Standby.__init__

    def counted(self, modules):
        standbys.append(tuple(modules))
        real_init(self, modules)

    monkeypatch.setattr(forked.Standby, "__init__", counted)
    path = _write_sweep(tmp_path / "map.yaml", base_dict, {
        "grid": {MBAR: [1.3, 1.4]}, "stability_map": {"parameter": MBAR}})
    command = ["sweep", str(path), "-o", str(tmp_path / "out"), "-q", "--workers", "1"]
    assert cli.main(command) == 0
    assert standbys == [(linear_edges.LINEAR_CHECK,)]
    kept_file = tmp_path / "out" / linear_edges.FILE
    first = json.loads(kept_file.read_text())
    assert first["stamp"] == linear_edges.stamp() and len(first["edges"]) == 2
    if kept == "of another version":
        kept_file.write_text(json.dumps({**first, "stamp": {**first["stamp"],
                                                             "version": "0.0.1"}}))
    elif kept == "broken":
        kept_file.write_text(kept_file.read_text()[:40])
    elif kept == "a folder":
        kept_file.unlink()
        kept_file.mkdir()
    standbys.clear()
    assert cli.main(command) == 0  # every point reused
    assert standbys == ([] if kept == "as written" else [(linear_edges.LINEAR_CHECK,)])
    assert kept_file.is_dir() if kept == "a folder" else \
        json.loads(kept_file.read_text()) == first
    assert _linear_ratios(tmp_path / "out") == {
        "TDC": pytest.approx(linear_edge("tdc", {}, 0.001, 1.0), abs=1e-12),
        "TDCIM": pytest.approx(linear_edge("tdcim", {}, 0.001, 1.0), abs=1e-12)}


def _children_ended(pid: int) -> bool:
    """A child of ``pid`` has ended and waits to be reaped: the map's helper on standby,
    which ends once it has sent its edges (the workers end with the sweep)."""
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as f:
            for child in f.read().split():
                with contextlib.suppress(FileNotFoundError), \
                        open(f"/proc/{child}/stat") as s:
                    if s.read().rsplit(")", 1)[1].split()[0] == "Z":
                        return True
    return False


def test_an_interrupted_sweep_keeps_the_linear_edges_computed_by_then(base_dict, tmp_path):
    """Ctrl-C once the helper has sent the map's linear edges (python-control imported,
    the edges computed, seconds): the sweep stops with exit 130 and keeps them beside its
    points, where a sweep run again reads them (as
    test_a_sweep_run_again_in_its_folder_takes_its_linear_edges_from_there checks: no
    helper)."""
    from tdcim_cosim.sweep import linear_edges

    path = _write_sweep(tmp_path / "map.yaml", {**base_dict, "duration": 10.0}, {
        "grid": {MBAR: {"start": 0.3, "stop": 1.2, "step": 0.003}},  # 301 stable points
        "stability_map": {"parameter": MBAR}})
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "tdcim_cosim.cli", "sweep", str(path),
                             "-o", str(out), "--workers", "1", "-q"], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while proc.poll() is None and not _children_ended(proc.pid) \
                and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before its helper sent the edges"
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err
    assert "interrupted;" in err and "of 301 points done" in err
    kept = json.loads((out / linear_edges.FILE).read_text())
    assert kept["stamp"] == linear_edges.stamp()
    assert sorted(linear_edges.read(out).values()) == pytest.approx(
        sorted([linear_edge("tdc", {}, 0.001, 1.0), linear_edge("tdcim", {}, 0.001, 1.0)]),
        abs=1e-12)


# -- overrides and spec validation ------------------------------------------------------


def test_overrides_by_key_path(base):
    e = apply_overrides(base, {MBAR: 0.7, "controllers[1].params.acceleration": "plant",
                               "plant.parameters.tau_c": 2.0, "step": 0.002,
                               "controllers": ["TDCIM"]})
    assert [c.label for c in e.controllers] == ["TDCIM"]
    assert e.controllers[0].params == {"Mbar": 0.7, "KD": 20.0, "KP": 100.0,
                                       "acceleration": "plant"}
    assert (e.plant.parameters["tau_c"], e.step) == (2.0, 0.002)
    assert base.controllers[0].params["Mbar"] == 1.0  # the base is not changed


def test_expand_grid_zip_random():
    spec = parse_sweep({"grid": {"a": [1, 2], "b": {"start": 0.1, "stop": 0.3, "step": 0.1}},
                        "zip": {"c": [1, 2], "d": [3, 4]},
                        "random": {"n": 3, "seed": 7, "params": {"e": {"loguniform": [1, 10]}}}})
    points = expand(spec)
    assert len(points) == 2 * 3 * 2 * 3
    assert [p["b"] for p in points[:18:6]] == [0.1, 0.2, 0.3]
    assert {(p["c"], p["d"]) for p in points} == {(1, 3), (2, 4)}
    assert all(1 <= p["e"] <= 10 for p in points)
    assert expand(spec) == points  # the seed makes it reproducible


BAD = {
    "bad-value": ({"grid": {"controllers[1].params.Mbar": [1.0, -1]}},
                  r"sweep\.grid\.controllers\[1\]\.params\.Mbar: item 1 \(-1\): "
                  r"controllers\[1\]\.params\.Mbar: expected positive"),
    "no-such-index": ({"grid": {"controllers[5].params.Mbar": [1.0]}},
                      r"sweep\.grid\.controllers\[5\]\.params\.Mbar: item 0 .*no index 5"),
    "unknown-plant-parameter": ({"grid": {"plant.parameters.bogus": [1.0]}},
                                r"sweep\.grid\.plant\.parameters\.bogus: item 0 .*no parameter"),
    "zip-lengths": ({"zip": {MBAR: [1, 2], "step": [0.001]}},
                    r"sweep\.zip: expected lists of equal length"),
    "loguniform": ({"random": {"n": 2, "params": {"step": {"loguniform": [-1, 1]}}}},
                   r"sweep\.random\.params\.step\.loguniform\[0\]: Input should be greater"),
    "unknown-section": ({"grdi": {MBAR: [1]}}, r"sweep\.grdi: unknown key"),
    "range": ({"grid": {MBAR: {"start": 1, "stop": 2, "step": 0.5, "num": 3}}},
              r"sweep\.grid\.controllers\[\*\]\.params\.Mbar: expected exactly one of"),
    "plot-axis": ({"grid": {MBAR: [1]}, "plots": [{"x": "step"}]},
                  r"sweep\.plots\[0\]\.x: 'step' is not a swept key path"),
    "label": ({"grid": {MBAR: [1]}, "controllers": ["PID"]},
              r"sweep\.controllers: controllers: no controller labelled 'PID'"),
    "empty": ({}, r"sweep\.grid: expected at least one of"),
}


@pytest.mark.parametrize(("sweep", "match"), BAD.values(), ids=BAD.keys())
def test_bad_sweep_sections_name_the_key_path(base_dict, tmp_path, sweep, match):
    path = _write_sweep(tmp_path / "bad.yaml", base_dict, sweep)
    with pytest.raises(ExperimentError, match=rf"bad\.yaml: {match}"):
        load_sweep(path)


def test_missing_sweep_section(base_dict, tmp_path):
    path = tmp_path / "plain.yaml"
    path.write_text(yaml.safe_dump(base_dict))
    with pytest.raises(ExperimentError, match=r"plain\.yaml: sweep: required key is missing"):
        load_sweep(path)


def test_shipped_stability_map_experiment_is_valid():
    from tdcim_cosim.paths import EXPERIMENTS

    experiment, spec = load_sweep(EXPERIMENTS / "stability_map_1dof.yaml")
    points = expand(spec)
    assert len(points) == 50 * 3 * 2
    assert sorted({p[MBAR] for p in points})[:2] == [0.05, 0.1]
    assert max(p[MBAR] for p in points) == 2.5
    assert experiment.divergence.max_abs_tau is not None


def test_a_batch_of_points_in_one_child_equals_each_point_run_alone(tmp_path, monkeypatch):
    """The shipped map's points, stable and diverging (sweep.worker.run_points: their
    runs in one isolation child) give the summary entries of each point with each run in
    a child of its own (run_point)."""
    from tdcim_cosim.paths import EXPERIMENTS
    from tdcim_cosim.sweep import files
    from tdcim_cosim.sweep.engine import plan
    from tdcim_cosim.sweep.worker import run_point, run_points

    map_base, spec = load_sweep(EXPERIMENTS / "stability_map_1dof.yaml")
    chosen = [20, 26, 39, 76, 112, 150, 250]  # ok; TDCIM diverges; both; ...
    points = plan(map_base, [expand(spec)[i] for i in chosen])
    monkeypatch.setattr(files, "_cache", tmp_path)  # this process as a worker
    files.install(points.bundle.files, tmp_path)
    tasks = points.tasks
    batch = run_points(tasks)
    alone = [run_point(task) for task in tasks]
    assert [entries for entries, _ in batch] == alone
    assert {r["status"] for entries in alone for r in entries} == {"ok", "failed"}
    assert [r["points"] for r in alone[2]] == [346, 9]  # Mbar = 2: both diverge


def test_failed_runs_are_crosses_in_a_strip_above_the_curves(base, coarse_local):
    """A curve's failed runs are crosses at their Mbar in a strip of their own above the
    curves (a row per curve with failures, its colour), never among the curves' points."""
    from tdcim_cosim.sweep.plots import curves_figure
    from tdcim_cosim.sweep.table import point_rows

    rows = point_rows(coarse_local)
    fig = curves_figure(rows, MBAR, metric="max_abs_error_deg", experiment=base)
    strip, ax = fig.axes
    colour = {line.get_label(): line.get_color() for line in ax.get_lines()}
    crosses = [(list(line.get_xdata()), list(line.get_ydata()), line.get_color())
               for line in strip.get_lines()]
    assert crosses == [([2.1], [0], colour["TDC"]),
                       ([1.4, 1.9, 2.1], [1, 1, 1], colour["TDCIM"])]
    assert {label: list(line.get_xdata()) for label, line in
            zip(colour, ax.get_lines(), strict=True)} == {"TDC": [0.6, 1.3, 1.4, 1.9],
                                                          "TDCIM": [0.6, 1.3]}
    assert all(line.get_marker() == "." for line in ax.get_lines())
    fig.canvas.draw()
    assert strip.get_window_extent().y0 > ax.get_window_extent().y1  # above, apart
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(curves_figure(ok, MBAR, metric="max_abs_error_deg", experiment=base).axes) == 1


def test_no_two_of_twelve_curves_look_alike(base):
    from tdcim_cosim.sweep.plots import curves_figure

    rows = [{MBAR: m, "label": f"C{i}", "status": "ok", "max_abs_error_deg_1": m * (i + 1)}
            for i in range(12) for m in (0.5, 1.0)]
    fig = curves_figure(rows, MBAR, metric="max_abs_error_deg", experiment=base)
    looks = [(line.get_color(), line.get_linestyle()) for line in fig.axes[0].get_lines()]
    assert len(looks) == 12 and len(set(looks)) == 12, looks
