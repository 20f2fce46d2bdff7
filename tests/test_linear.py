"""The linear analysis with python-control: closed forms of the edges, Theorem 1's poles,
margins against poles, and the edges against simulations of the shipped stability map."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tdcim_cosim.analysis import linear
from tdcim_cosim.analysis.stability import theorem1
from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.paths import EXPERIMENTS
from tdcim_cosim.sweep.backends import LocalBackend
from tdcim_cosim.sweep.engine import evaluate
from tests.cli_helpers import cli

CASES = [("tdc", "velocity_difference", 2.0), ("tdc", "position_difference", 2.0),
         ("tdc", "plant", 2.0), ("tdcim", "velocity_difference", 4 / 3),
         ("tdcim", "position_difference", 2 / 3), ("tdcim", "plant", 4 / 3)]
IDS = [f"{c}-{a}" for c, a, _ in CASES]


@pytest.mark.parametrize(("controller", "acceleration", "closed_form"), CASES, ids=IDS)
@pytest.mark.parametrize("M", [1.0, 2.5], ids=["M1", "M2.5"])
def test_tde_loop_edges_equal_the_closed_forms(controller, acceleration, closed_form, M):
    loop = linear.Loop(controller, M=M, Mbar=M, acceleration=acceleration)
    edge = linear.edge(loop, which=linear.tde_loop, tol=1e-9)
    assert edge == pytest.approx(closed_form, abs=1e-6)
    assert linear.theoretical_edge(controller, acceleration) == pytest.approx(closed_form)


@pytest.mark.parametrize("ratio", [0.3, 0.9, 1.2])
def test_tdcim_tde_poles_are_theorem1s_a_and_b(ratio):
    poles = linear.tde_loop(linear.Loop("tdcim", M=1.0, Mbar=ratio)).poles()
    assert len(poles) == 2
    point = theorem1(np.array([[1.0]]), np.array([ratio]))
    assert sorted(np.abs(poles)) == pytest.approx(sorted([point.norm_A, point.norm_B]),
                                                  abs=1e-9)


def test_tdcim_position_difference_poles_are_the_roots_of_notes_cubic():
    r = 0.5
    poles = linear.tde_loop(linear.Loop("tdcim", M=1.0, Mbar=r,
                                        acceleration="position_difference")).poles()
    cubic = np.roots([1.0, -(2 - r), 1 + r / 2, -r / 2])  # NOTES.md "Stability"
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(cubic), atol=1e-9)


def test_tdc_tde_pole_is_one_minus_the_ratio():
    poles = linear.tde_loop(linear.Loop("tdc", M=2.0, Mbar=0.5)).poles()
    np.testing.assert_allclose(poles, [1 - 0.25], atol=1e-12)


@pytest.mark.parametrize(("controller", "acceleration", "closed_form"), CASES, ids=IDS)
def test_gain_margin_times_mbar_is_the_closed_loop_edge(controller, acceleration, closed_form):
    loop = linear.Loop(controller, M=1.0, Mbar=0.5, acceleration=acceleration)
    low, high = linear.stable_range(loop, tol=1e-9)
    margins = linear.margins(loop)
    assert margins.gain_margin * loop.ratio == pytest.approx(high, abs=1e-6)
    assert margins.lower_gain_margin * loop.ratio == pytest.approx(low, abs=1e-6)
    assert 0 < margins.phase_margin < 90
    # KD L and KP L^2 move the whole loop's edge a little below the TDE loop's
    assert closed_form - 0.05 < high < closed_form


def test_whole_loop_edge_tends_to_the_closed_form_with_small_gains():
    loop = linear.Loop("tdc", M=1.0, Mbar=1.0, KD=0.2, KP=0.01)
    assert linear.edge(loop, tol=1e-9) == pytest.approx(2.0 - 0.2 * 1e-3, abs=1e-5)


def test_sensitivity_is_small_at_low_frequency_and_tdcim_rejects_more():
    omega = np.array([1.0, 10.0])
    s_tdc, ps_tdc = linear.sensitivity(linear.Loop("tdc", M=1.0, Mbar=1.0), omega)
    s_tdcim, ps_tdcim = linear.sensitivity(linear.Loop("tdcim", M=1.0, Mbar=1.0), omega)
    assert np.all(s_tdc < 0.01) and np.all(s_tdcim < s_tdc)
    assert np.all(ps_tdcim < ps_tdc)


# -- against simulation: the shipped map's grid ------------------------------------------

GRID = 0.05  # the Mbar step of experiments/stability_map_1dof.yaml (M = 1)


@pytest.fixture(scope="module")
def backend():
    with LocalBackend(2) as local:
        yield local


@pytest.fixture(scope="module")
def shipped_map():
    return load_experiment(EXPERIMENTS / "stability_map_1dof.yaml")


@pytest.mark.parametrize(("label", "acceleration"),
                         [("TDC", "velocity_difference"), ("TDCIM", "velocity_difference"),
                          ("TDC", "position_difference"), ("TDCIM", "position_difference")],
                         ids=["TDC-vel", "TDCIM-vel", "TDC-pos", "TDCIM-pos"])
def test_linear_edge_lies_in_the_simulated_grid_bracket(shipped_map, backend, label,
                                                       acceleration):
    """The grid point below the linear edge stays bounded in the co-simulation, the one
    above it diverges: the linear edge is within a grid step of the simulated edge."""
    spec = next(c for c in shipped_map.controllers if c.label == label)
    loop = linear.Loop(spec.class_, M=1.0, Mbar=1.0, KD=spec.params["KD"],
                       KP=spec.params["KP"], L=shipped_map.step, acceleration=acceleration)
    edge = linear.edge(loop, tol=1e-7)
    below = round(math.floor(edge / GRID) * GRID, 10)
    points = [{"controllers[*].params.acceleration": acceleration,
               "controllers[*].params.Mbar": x, "controllers": [label]}
              for x in (below, below + GRID)]
    results = evaluate(shipped_map, points, backend=backend, progress=False)
    statuses = [r.runs[0]["status"] for r in results]
    assert statuses == ["ok", "failed"], (edge, below, statuses)


# -- the command line ----------------------------------------------------------------------


def test_cli_stability_linear_prints_edges_margins_and_plots(tmp_path):
    png, out = tmp_path / "sensitivity.png", tmp_path / "linear.json"
    r = cli("stability", "--linear", EXPERIMENTS / "paper_1dof_coulomb.yaml",
            "--sensitivity", png, "--json", out)
    assert r.returncode == 0, r.stderr
    assert "stable for 0.004988 < Mbar/M < 1.980198" in r.stdout
    assert "TDE loop alone: Mbar/M < 1.333333" in r.stdout
    assert png.stat().st_size > 10_000
    data = {d["label"]: d for d in json.loads(out.read_text())}
    assert data["TDCIM"]["ratio"] == pytest.approx(0.5)
    assert data["TDCIM"]["gain_margin"] * 0.5 == pytest.approx(
        data["TDCIM"]["stable_range"][1], abs=1e-6)


def test_cli_stability_linear_refuses_a_2dof_plant():
    r = cli("stability", "--linear", EXPERIMENTS / "paper_2dof_circle.yaml")
    assert r.returncode == 2
    assert "--linear: the linear analysis is of a 1-DOF plant" in r.stderr
    assert "Traceback" not in r.stderr
