"""The Python API (``import tdcim_cosim as tc``): lazy names, experiments from files and
dicts, runs and sweeps as NumPy structured arrays and pandas DataFrames."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml

import tdcim_cosim as tc
from tdcim_cosim.errors import UserError
from tdcim_cosim.paths import EXPERIMENTS

PAPER = EXPERIMENTS / "paper_1dof_coulomb.yaml"
MBAR = "controllers[*].params.Mbar"


def test_import_is_lazy():
    code = ("import sys, tdcim_cosim; "
            "print(sorted(m for m in ('numpy', 'pydantic', 'fmpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
    assert {"load_experiment", "run_experiment", "run_sweep", "Experiment"} <= set(dir(tc))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        tc.nope  # noqa: B018


def test_experiment_from_dict_equals_the_loaded_file():
    data = yaml.safe_load(PAPER.read_text())
    from_dict = tc.Experiment.from_dict(data)
    loaded = tc.load_experiment(PAPER)
    assert from_dict.model_dump() == loaded.model_dump()
    assert tc.load_experiment("paper_1dof_coulomb").model_dump() == loaded.model_dump()


@pytest.fixture(scope="module")
def paper():
    return tc.run_experiment(PAPER)


def test_run_experiment_gives_the_paper_figures_as_arrays(paper):
    tdc, tdcim = paper["TDC"], paper["TDCIM"]
    assert tdc.metrics.max_abs_error_deg[0] == pytest.approx(0.02114, abs=5e-6)
    assert tdcim.metrics.max_abs_error_deg[0] == pytest.approx(0.001221, abs=5e-7)
    arr = tdcim.to_array()
    assert arr.shape == (2001,) and arr.dtype.names[0] == "time"
    assert np.abs(arr["e_deg"]).max() == pytest.approx(tdcim.metrics.max_abs_error_deg[0],
                                                        rel=1e-12)
    assert tdcim.column_units["e_deg"] == "deg"
    with pytest.raises(KeyError, match=r"no run labelled 'PID'; runs: \['TDC', 'TDCIM'\]"):
        paper["PID"]


def test_dataframe_has_a_time_index_and_units(paper):
    df = paper["TDC"].to_dataframe()
    assert df.index.name == "time" and df.index[-1] == pytest.approx(2.0)
    assert df.attrs["units"]["tau"] == "N.m" and df.attrs["label"] == "TDC"
    assert df["e_deg"].abs().idxmax() == pytest.approx(paper["TDC"].metrics.t_max_error[0])


def test_run_experiment_from_a_dict_writes_the_results_folder(tmp_path):
    data = yaml.safe_load(PAPER.read_text())
    data.update(duration=0.05, outputs={"plots": [], "report": False})
    result = tc.run_experiment(data, outdir=tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert [r["label"] for r in summary["runs"]] == [r.label for r in result.runs]
    with pytest.raises(UserError, match="already exists"):
        tc.run_experiment(data, outdir=tmp_path / "out")


def test_run_sweep_rows_as_array_and_dataframe():
    sweep = tc.run_sweep(EXPERIMENTS / "stability_map_1dof.yaml",
                         points=[{MBAR: 0.5}, {MBAR: 1.5}], workers=2)
    arr = sweep.to_array()
    assert arr.shape == (4,)
    assert list(arr["label"]) == ["TDC", "TDCIM", "TDC", "TDCIM"]
    assert list(arr["status"]) == ["ok", "ok", "ok", "failed"]  # TDCIM past 4/3
    assert arr[MBAR].dtype == np.float64 and list(arr[MBAR]) == [0.5, 0.5, 1.5, 1.5]
    df = sweep.to_dataframe()
    assert df.attrs["units"]["max_abs_error_deg_1"] == "deg"
    assert df["max_abs_error_deg_1"].tolist() == pytest.approx(arr["max_abs_error_deg_1"])
