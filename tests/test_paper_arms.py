"""The shipped 6- and 7-DOF experiments (URDF plants): TDCIM's maximum error below TDC's
on every joint, both runs bounded, Theorem 1 / the TDC condition evaluated along the
reference with M(q) from the plant FMU; tune's search for more than two joints."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from cli_helpers import cli

from tdcim_cosim.analysis.stability import along
from tdcim_cosim.analysis.stability_check import reference_masses
from tdcim_cosim.controllers.base import as_diagonal
from tdcim_cosim.experiment.runner import run_experiment
from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.paths import EXPERIMENTS

CASES = {"ur5_via_points": 6, "panda_via_points": 7}


@pytest.mark.parametrize("name", sorted(CASES), ids=sorted(CASES))
def test_tdcim_beats_tdc_on_every_joint(name: str) -> None:
    experiment = load_experiment(EXPERIMENTS / f"{name}.yaml")
    assert experiment.plant.n == CASES[name]
    result = run_experiment(experiment)
    runs = {r.label: r for r in result.runs}
    assert [r.status for r in result.runs] == ["ok", "ok"]
    tdc = np.array(runs["TDC"].metrics.max_abs_error_deg)
    tdcim = np.array(runs["TDCIM"].metrics.max_abs_error_deg)
    print(f"{name}: TDC {np.round(tdc, 5)} deg, TDCIM {np.round(tdcim, 5)} deg, "
          f"TDCIM/TDC {np.round(tdcim / tdc, 3)}")
    assert np.all(tdcim < tdc)
    assert np.all(tdc < 5.0)  # deg: bounded, far from the 1 rad divergence bound
    times, masses = reference_masses(experiment, 0.1)
    for c in experiment.controllers:
        check = along(times, masses, as_diagonal(c.params["Mbar"], experiment.plant.n, ""))
        worst = check.worst
        print(f"  {c.label}: Theorem 1 max(||A'||, ||B'||) = "
              f"{max(worst.norm_A, worst.norm_B):.4f}, ||I - M^-1 Mbar|| = "
              f"{max(p.norm_tdc for p in check.points):.4f}")
        assert np.isfinite(worst.norm_A) and np.isfinite(worst.norm_B)
        if c.class_ == "tdcim":  # the tuned TDCIM Mbar meets Theorem 1 on both arms
            assert check.tdcim_holds


def test_tune_scales_with_the_number_of_joints(tmp_path) -> None:
    """Beyond two joints: a shared scale on each joint's inertia, then one pass per joint
    (grid x (n + 1) runs, not grid^n); the best is the best admissible point seen."""
    data = yaml.safe_load((EXPERIMENTS / "ur5_via_points.yaml").read_text())
    data["duration"] = 1.2  # past the first reversals of joints 1, 3, 5
    data["outputs"] = {"plots": ["error"]}
    source = tmp_path / "short.yaml"
    source.write_text(yaml.safe_dump(data, sort_keys=False))
    proc = cli("tune", source, "-o", tmp_path / "tune", "--controllers", "TDCIM", "--grid",
               "3", "--span", "0.15", "0.6", "--no-refine", "--max-chattering", "3",
               "--workers", "2", "-q", timeout=300)
    assert proc.returncode == 0, proc.stderr
    (tuned,) = json.loads((tmp_path / "tune" / "tune.json").read_text())["controllers"]
    lands = [tuned["coarse"], *tuned["stages"]]
    assert len(tuned["stages"]) == 6 and all(len(s["verdict"]) == 3 for s in lands)
    ok = [o for land in lands for o, v in zip(land["objective_deg"], land["verdict"],
                                               strict=True) if v == "ok"]
    assert ok and tuned["best_objective_deg"] == pytest.approx(min(ok))
    assert len(list((tmp_path / "tune" / "points").glob("*.json"))) <= 3 * 7
