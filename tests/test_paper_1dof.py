"""The paper's 1-DOF results (sections 2.1.3, 4.1) and the scalar stability ranges,
from the real Link1DOF FMU through the real master.

Reference figures: TDC (Mbar = 1.0) error bound 0.021 deg near t = 1.1 s (Fig. 3b; eq. 11
gives 2 tau_slip L / Mbar e^-1 / wn = 0.0211 deg); TDCIM (Mbar = 0.5) 0.001 deg (Fig. 9b;
an exact Python plant gives 0.0012 deg).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tdcim_cosim.experiment.runner import run_controller, run_experiment
from tdcim_cosim.experiment.schema import experiment_from_dict, load_experiment
from tdcim_cosim.paths import EXPERIMENTS

PAPER_YAML = EXPERIMENTS / "paper_1dof_coulomb.yaml"

FMI = [pytest.param(2, id="fmi2"), pytest.param(3, id="fmi3")]


def _with(paper_dict, *, fmi_version=2, **plant_parameters):
    paper_dict["plant"]["fmi_version"] = fmi_version
    paper_dict["plant"]["parameters"].update(plant_parameters)
    return paper_dict


@pytest.fixture(scope="module", params=FMI)
def paper_result(request):
    experiment = load_experiment(PAPER_YAML)
    plant = experiment.plant.model_copy(update={"fmi_version": request.param})
    return run_experiment(experiment.model_copy(update={"plant": plant}))


def _run(result, label):
    return next(r for r in result.runs if r.label == label)


def test_tdc_error_bound_as_in_fig_3b(paper_result):
    tdc = _run(paper_result, "TDC")
    assert tdc.status == "ok"
    assert tdc.metrics.max_abs_error_deg[0] == pytest.approx(0.021, rel=0.10)
    # the peak comes 1/wn = 0.1 s after the zero-velocity crossing at t = 1 s
    assert tdc.metrics.t_max_error[0] == pytest.approx(1.1, abs=0.02)


def test_tdcim_error_bound_as_in_fig_9b(paper_result):
    tdcim = _run(paper_result, "TDCIM")
    assert tdcim.status == "ok"
    assert tdcim.metrics.max_abs_error_deg[0] <= 0.0015
    assert tdcim.metrics.t_max_error[0] == pytest.approx(1.0, abs=0.05)


def test_reference_crossing_is_the_event(paper_result):
    assert paper_result.events == [(pytest.approx(1.0), 0)]


@pytest.mark.parametrize("fmi_version", FMI)
def test_tdcim_internal_model_and_compact_forms_give_the_same_torques(paper_dict,
                                                                      fmi_version):
    _with(paper_dict, fmi_version=fmi_version)
    paper_dict["controllers"] = [
        {"label": form, "class": "tdcim", "params": {"Mbar": 0.5, "form": form}}
        for form in ("internal_model", "compact")]
    experiment = experiment_from_dict(paper_dict)
    internal, compact = (run_controller(experiment, i) for i in range(2))
    assert internal.status == compact.status == "ok"
    tau_i, tau_c = internal.recording.signals["tau"], compact.recording.signals["tau"]
    assert tau_i.shape == (experiment.n_steps + 1, 1)
    assert_allclose(tau_i, tau_c, rtol=1e-9, atol=1e-12)
    assert_allclose(internal.recording.signals["q"], compact.recording.signals["q"],
                    rtol=1e-9, atol=1e-12)


# Frictionless (tau_c = 0), so the FMU is linear and, torque held over the step, an exact
# zero-order-hold double integrator. Theory (NOTES.md, Theorem 1, velocity differencing):
# TDC stable for Mbar/M < 2 (simulated ~1.98), TDCIM for Mbar/M < 4/3 (simulated ~1.32).
STABILITY = [
    pytest.param("tdc", 1.9, "ok", id="tdc-1.9-bounded"),
    pytest.param("tdc", 2.1, "failed", id="tdc-2.1-diverges"),
    pytest.param("tdcim", 1.25, "ok", id="tdcim-1.25-bounded"),
    pytest.param("tdcim", 1.45, "failed", id="tdcim-1.45-diverges"),
]


@pytest.mark.parametrize(("controller", "ratio", "status"), STABILITY)
def test_scalar_stability_range(paper_dict, controller, ratio, status):
    _with(paper_dict, tau_c=0.0)
    M = 1.0  # m lc^2 with m = 1 kg, lc = 1 m
    paper_dict["controllers"] = [{"label": "c", "class": controller,
                                  "params": {"Mbar": ratio * M}}]
    paper_dict["divergence"] = {"max_abs_error": 0.1}  # rad
    experiment = experiment_from_dict(paper_dict)
    run = run_controller(experiment, 0)
    assert run.status == status
    e = run.recording.signals["q_d"] - run.recording.signals["q"]
    if status == "ok":
        assert run.failure is None
        assert len(run.recording) == experiment.n_steps + 1
        assert np.max(np.abs(e[-500:])) < 1e-6  # the start-up transient has died out
    else:  # reported, not raised; what was recorded up to the stop is kept
        assert "diverged" in run.failure.cause and "joint error" in run.failure.cause
        assert 0.0 < run.failure.time < experiment.duration
        assert run.recording.time[-1] == pytest.approx(run.failure.time)
        assert abs(e[-1, 0]) >= 0.1 > np.max(np.abs(e[:-1]))
        assert np.all(np.isfinite(run.recording.signals["tau"]))
