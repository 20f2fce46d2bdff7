"""Results other tools read: the CSV in the FMI cross-check layout (``fmpy.util.read_csv``),
units in summary.json, MAT files (``scipy.io.loadmat``), and the same table from Python."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from fmpy.util import read_csv
from scipy.io import loadmat

from tdcim_cosim.experiment.runner import run_experiment
from tdcim_cosim.experiment.schema import experiment_from_dict
from tdcim_cosim.outputs.results import write_results
from tdcim_cosim.paths import EXPERIMENTS


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The paper's 1-DOF experiment cut to 0.2 s, written with CSV and MAT."""
    data = yaml.safe_load((EXPERIMENTS / "paper_1dof_coulomb.yaml").read_text())
    data.update(duration=0.2, outputs={"plots": [], "report": False, "csv": True,
                                       "mat": True})
    result = run_experiment(experiment_from_dict(data))
    out = write_results(result, tmp_path_factory.mktemp("formats") / "out")
    return result, out


def test_fmpy_read_csv_reads_our_csv_by_variable_name(written):
    result, out = written
    traj = read_csv(out / "TDC.csv", variable_names=["q", "tau", "e_deg"])
    assert traj.dtype.names == ("time", "q", "tau", "e_deg")
    run = result.runs[0]
    np.testing.assert_allclose(traj["time"], run.recording.time, rtol=1e-9)
    np.testing.assert_allclose(traj["q"], run.recording.signals["q"][:, 0], rtol=1e-9,
                               atol=1e-12)
    assert abs(traj["e_deg"]).max() == pytest.approx(run.metrics.max_abs_error_deg[0],
                                                     rel=1e-8)


def test_summary_json_gives_the_unit_of_every_csv_column(written):
    _, out = written
    header = (out / "TDC.csv").read_text().splitlines()[0].split(",")
    run = json.loads((out / "summary.json").read_text())["runs"][0]
    assert list(run["units"]) == header
    assert run["units"] == {"time": "s", "q_d": "rad", "qd_d": "rad/s", "q": "rad",
                            "qd": "rad/s", "e": "rad", "e_deg": "deg", "tau": "N.m",
                            "tau_f": "N.m", "mode": "-"}


def test_mat_file_holds_the_same_signals_with_units(written):
    result, out = written
    mat = loadmat(out / "TDCIM.mat", simplify_cells=True)
    run = result.runs[1]
    assert mat["label"] == "TDCIM"
    np.testing.assert_array_equal(mat["time"], run.recording.time)
    np.testing.assert_array_equal(mat["tau"], run.recording.signals["tau"][:, 0])
    np.testing.assert_array_equal(mat["e_deg"],
                                  np.rad2deg(run.recording.signals["q_d"][:, 0]
                                             - run.recording.signals["q"][:, 0]))
    assert mat["units"]["tau"] == "N.m" and mat["units"]["time"] == "s"


def test_mat_is_off_by_default(tmp_path):
    data = yaml.safe_load((EXPERIMENTS / "paper_1dof_coulomb.yaml").read_text())
    data.update(duration=0.01, outputs={"plots": [], "report": False})
    out = write_results(run_experiment(experiment_from_dict(data)), tmp_path / "out")
    assert not list(out.glob("*.mat")) and (out / "TDC.csv").is_file()


def test_structured_array_and_dataframe_match_the_csv(written):
    result, out = written
    run = result.runs[0]
    arr = run.to_array()
    from_csv = read_csv(out / "TDC.csv")
    assert arr.dtype.names == from_csv.dtype.names
    for name in arr.dtype.names:
        np.testing.assert_allclose(arr[name], from_csv[name], rtol=1e-9, atol=1e-12)
    df = run.to_dataframe()
    assert df.index.name == "time" and list(df.columns) == list(arr.dtype.names[1:])
    np.testing.assert_array_equal(df["tau"].to_numpy(), arr["tau"])
    assert df.attrs["units"]["tau"] == "N.m" and df.attrs["units"]["time"] == "s"
    assert run.column_units == df.attrs["units"]


def test_two_joint_columns_are_named_as_fmi_arrays(tmp_path):
    data = yaml.safe_load((EXPERIMENTS / "paper_2dof_circle.yaml").read_text())
    data.update(duration=0.02, outputs={"plots": [], "report": False})
    result = run_experiment(experiment_from_dict(data))
    out = write_results(result, tmp_path / "out")
    traj = read_csv(out / "TDC.csv", variable_names=["q[1]", "q[2]", "tau[2]", "x"])
    np.testing.assert_allclose(traj["q[2]"], result.runs[0].recording.signals["q"][:, 1],
                               rtol=1e-9, atol=1e-12)
    units = json.loads((out / "summary.json").read_text())["runs"][0]["units"]
    assert units["q[1]"] == "rad" and units["tau[2]"] == "N.m" and units["x"] == "m"


def _with_recording(run, time, signals):
    import dataclasses

    from tdcim_cosim.master.observers import Recording

    return dataclasses.replace(run, recording=Recording(time, signals))


@pytest.mark.parametrize("m", [0, 1, 50_001], ids=["empty", "one-row", "chunks"])
def test_the_csv_is_the_text_numpy_savetxt_writes(written, tmp_path, monkeypatch, m):
    """Every value as ``%.10g`` (NaN, inf, -0 included), in chunks of rows that join up
    exactly, for no row, one row and more than a chunk."""
    from tdcim_cosim.experiment import run_table
    from tdcim_cosim.outputs import results

    monkeypatch.setattr(results, "CSV_ROWS", 20_000)  # 50 001 rows: three chunks
    run = written[0].runs[0]
    rng = np.random.default_rng(m)
    signals = {k: rng.standard_normal((m, v.shape[1])) * 10.0 ** rng.integers(-9, 4, (m, 1))
               for k, v in run.recording.signals.items()}
    if m > 10:
        signals["q"][3, 0], signals["tau"][4, 0], signals["qd"][5, 0] = np.nan, -np.inf, -0.0
    run = _with_recording(run, np.arange(m) * 1e-3, signals)
    ours = results.write_csv(run, tmp_path / "ours.csv")
    header, table = run_table.columns(run)
    np.savetxt(tmp_path / "numpy.csv", table, delimiter=",", header=",".join(header),
               comments="", fmt="%.10g")
    assert ours.read_bytes() == (tmp_path / "numpy.csv").read_bytes()


def test_long_runs_csvs_are_written_side_by_side_as_one_by_one(written, tmp_path,
                                                              monkeypatch):
    from tdcim_cosim.outputs import forked, results

    result, _ = written
    runs = [_with_recording(run, np.linspace(0, 1, 30_000),
                            {k: np.repeat(v, 150, axis=0)[:30_000]
                             for k, v in run.recording.signals.items()})
            for run in result.runs]
    paths = [tmp_path / "alone" / f"{run.label}.csv" for run in runs]
    paths[0].parent.mkdir()
    results._write_csvs(runs, paths)
    shared = []
    monkeypatch.setattr(results, "SIDE_BY_SIDE_ROWS", 50_000)  # 60 000 rows: side by side
    monkeypatch.setattr(forked, "usable_cpus", lambda: 2)
    ours = forked.do_all
    monkeypatch.setattr(forked, "do_all", lambda tasks, costs: shared.append(costs) or
                        ours(tasks, costs))
    (tmp_path / "shared").mkdir()
    results._write_csvs(runs, [tmp_path / "shared" / p.name for p in paths])
    assert shared == [[30_000, 30_000]]
    for p in paths:
        assert (tmp_path / "shared" / p.name).read_bytes() == p.read_bytes(), p.name
