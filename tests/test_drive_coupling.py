"""FMU -> FMU connections: controller -> Drive FMU -> Link1DOF under Gauss-Seidel (the
default) and Jacobi, on the real FMUs; the shipped drive experiment; loops refused."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tdcim_cosim.experiment.runner import run_experiment
from tdcim_cosim.experiment.schema import Experiment, load_experiment
from tdcim_cosim.master.system import SystemDescriptionError
from tdcim_cosim.outputs.results import write_results
from tdcim_cosim.paths import EXPERIMENTS

DRIVE = EXPERIMENTS / "drive_link1dof.yaml"


@pytest.fixture(scope="module")
def drive_experiment() -> Experiment:
    return load_experiment(DRIVE)


def _variant(e: Experiment, *, algorithm: str = "gauss_seidel", drive: dict | None = None,
             direct: bool = False, **changes) -> Experiment:
    """The drive experiment with another algorithm / drive parameters, or (``direct``)
    without the drive: the controller's torque into the plant."""
    if direct:
        return e.model_copy(update={"components": [], "connections": [], **changes})
    components = [c.model_copy(update={"parameters": {**c.parameters, **(drive or {})}})
                  for c in e.components]
    return e.model_copy(update={"algorithm": algorithm, "components": components, **changes})


def _runs(e: Experiment) -> dict:
    return {r.label: r for r in run_experiment(e).runs}


@pytest.fixture(scope="module")
def direct(drive_experiment) -> dict:
    return _runs(_variant(drive_experiment, direct=True))


PASS_THROUGH = {"T_i": 0.0, "tau_max": 1e6}  # no lag, no saturation in reach


def test_gauss_seidel_through_a_pass_through_drive_is_the_direct_connection(
        drive_experiment, direct):
    runs = _runs(_variant(drive_experiment, drive=PASS_THROUGH))
    for label in ("TDC", "TDCIM"):
        assert runs[label].status == direct[label].status == "ok"
        assert_allclose(runs[label].metrics.max_abs_error_deg,
                        direct[label].metrics.max_abs_error_deg, rtol=1e-9, atol=0)
        s, d = runs[label].recording.signals, direct[label].recording.signals
        assert_allclose(s["q"], d["q"], rtol=0, atol=0)
        # the torque held over [t_k, t_k+1) is the command at t_k (the last point, with
        # no step after it, keeps the last step's)
        assert_allclose(s["tau"][:-1], d["tau"][:-1], rtol=0, atol=0)
        assert_allclose(s["tau_cmd"], d["tau"], rtol=0, atol=0)


def test_jacobi_through_a_pass_through_drive_has_a_step_of_delay(drive_experiment, direct):
    """The same drive under Jacobi: the plant gets the command of the step before, which
    without the drive's 50 N.m limit destabilises both controllers."""
    runs = _runs(_variant(drive_experiment, algorithm="jacobi", drive=PASS_THROUGH))
    for label in ("TDC", "TDCIM"):
        s = runs[label].recording.signals
        assert_allclose(s["tau"][1:], np.clip(s["tau_cmd"][:-1], -1e6, 1e6),  # a step late
                        rtol=0, atol=0)
        assert runs[label].status == "failed"
        assert "diverged: joint error" in runs[label].failure.cause
        assert (runs[label].metrics.max_abs_error_deg[0]
                > 100 * direct[label].metrics.max_abs_error_deg[0])
    assert runs["TDCIM"].failure.time < runs["TDC"].failure.time


def test_gauss_seidel_forwards_the_drive_output_at_the_end_of_the_step(drive_experiment):
    """Lag T_i: the plant's torque over [t_k, t_k+1) is drive.tau(t_k+1), and the drive
    output follows the exact discretisation of the lag with the command held."""
    T_i = 5e-4
    s = _runs(_variant(drive_experiment, drive={"T_i": T_i}))["TDC"].recording.signals
    drive = s["drive.tau"]
    assert_allclose(s["tau"][:-1], drive[1:], rtol=0, atol=0)
    u = np.clip(s["tau_cmd"][:-1], -50.0, 50.0)
    gain = 1 - np.exp(-1e-3 / T_i)
    assert_allclose(drive[1:] - drive[:-1], gain * (u - drive[:-1]), rtol=0, atol=1e-9)


def test_shipped_drive_experiment_both_bounded_and_reported(drive_experiment, direct,
                                                            tmp_path):
    """The figures quoted in the experiment's description (and so in the report)."""
    result = run_experiment(drive_experiment)
    outdir = write_results(result, tmp_path / "out")
    runs = {r.label: r for r in result.runs}
    assert result.status == "ok"
    errors = {label: r.metrics.max_abs_error_deg[0] for label, r in runs.items()}
    assert errors["TDC"] == pytest.approx(0.02114, abs=5e-6)
    assert errors["TDCIM"] == pytest.approx(0.00127, abs=5e-6)
    # the lag changes TDC's error by < 1e-5, and raises TDCIM's by about 4 %
    assert errors["TDC"] == pytest.approx(direct["TDC"].metrics.max_abs_error_deg[0],
                                          rel=1e-5)
    ratio = errors["TDCIM"] / direct["TDCIM"].metrics.max_abs_error_deg[0]
    assert 1.03 < ratio < 1.05
    report = (outdir / "report.md").read_text()
    assert "| TDC | `tdc` | ok | 0.02114 |" in report
    assert "| TDCIM | `tdcim` | ok | 0.001268 |" in report
    assert "0.0211 deg" in report and "0.00127 deg" in report
    assert "FMU -> FMU connections: Gauss-Seidel" in report


def test_drive_experiment_under_jacobi_loses_tdcim(drive_experiment):
    runs = _runs(_variant(drive_experiment, algorithm="jacobi"))
    assert runs["TDC"].status == "ok"
    assert runs["TDCIM"].status == "failed"
    assert runs["TDCIM"].failure.time == pytest.approx(0.81, abs=0.01)


def test_loop_between_plant_and_drive_is_refused(drive_experiment):
    """plant.tau <- drive.tau, drive.tau_cmd <- plant.tau_f: no order for Gauss-Seidel."""
    loop = ["plant.tau <- drive.tau", "drive.tau_cmd <- plant.tau_f"]
    e = _variant(drive_experiment, connections=loop)
    with pytest.raises(SystemDescriptionError, match=(
            r"^loop of FMU -> FMU connections (plant -> drive -> plant|drive -> plant -> "
            r"drive) \(.*plant.tau <- drive.tau.*drive.tau_cmd <- plant.tau_f.*\): "
            r"Gauss-Seidel")):
        run_experiment(e)
    runs = _runs(_variant(drive_experiment, algorithm="jacobi", connections=loop))
    assert {r.status for r in runs.values()} <= {"ok", "failed"}
    # Jacobi runs the loop (a step of delay on each connection): well past t = 1 s
    assert all(len(r.recording) > 1000 for r in runs.values()), {
        label: len(r.recording) for label, r in runs.items()}
