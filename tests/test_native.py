"""The native executor (tdcim_cosim.master.native) against the Python loop: the same bits
on every shipped experiment (FMI 2 and 3, the Drive component under Gauss-Seidel and
Jacobi), with the controller FMUs (direct feedthrough), on a diverging run and on an FMU
error (same stop, cause and recording), for every built-in law and estimator; what cannot
run compiled runs in Python under ``auto`` and is refused under ``native``, with the
reason."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from foreign_fmus import shared_layer_fmu

from tdcim_cosim.controllers.base import DiscreteController
from tdcim_cosim.experiment.controller_slaves import open_controller_fmu
from tdcim_cosim.experiment.runner import (
    RunResult,
    describe_system,
    open_fmu,
    run_controller,
    run_in_process,
)
from tdcim_cosim.experiment.schema import Experiment, load_experiment
from tdcim_cosim.experiment.trajectories import PaperRamp
from tdcim_cosim.master import native as native_loop
from tdcim_cosim.master.blocks import TrajectoryBlock
from tdcim_cosim.master.execution import Execution, ExecutionResult
from tdcim_cosim.master.native import NativeUnavailableError
from tdcim_cosim.master.observers import Recorder
from tdcim_cosim.paths import EXPERIMENTS

SHIPPED = sorted(p.name for p in EXPERIMENTS.glob("*.yaml"))
DURATION = 0.6  # [s] of each run: enough for stick/slip and the drive's lag to show


def _short(e: Experiment, fmi_version: int, **changes) -> Experiment:
    """``e`` shortened, on FMI ``fmi_version`` (plant and components)."""
    plant = e.plant.model_copy(update={"fmi_version": fmi_version})
    components = [c.model_copy(update={"fmi_version": fmi_version}) for c in e.components]
    return e.model_copy(update={"plant": plant, "components": components,
                                "duration": DURATION, **changes})


def _both(e: Experiment, index: int) -> tuple[RunResult, RunResult]:
    """(Python run, native run) of controller ``index``."""
    return tuple(run_controller(e.model_copy(update={"execution": mode}), index)
                 for mode in ("python", "native"))


def assert_same_bits(python: RunResult, native: RunResult) -> None:
    assert native.executor == "native" and python.executor == "python"
    assert (native.status, native.failure) == (python.status, python.failure)
    a, b = python.recording, native.recording
    assert a.time.tobytes() == b.time.tobytes()
    assert a.signals.keys() == b.signals.keys()
    for name in a.signals:
        assert a.signals[name].tobytes() == b.signals[name].tobytes(), name


@pytest.mark.parametrize("fmi_version", [2, 3], ids=["FMI2", "FMI3"])
@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_experiments_give_the_same_bits(name, fmi_version):
    e = _short(load_experiment(EXPERIMENTS / name), fmi_version)
    for index in range(len(e.controllers)):
        assert_same_bits(*_both(e, index))


@pytest.mark.parametrize("fmi_version", [2, 3], ids=["FMI2", "FMI3"])
def test_a_diverging_jacobi_run_stops_at_the_same_point_with_the_same_cause(fmi_version):
    e = _short(load_experiment(EXPERIMENTS / "drive_link1dof.yaml"), fmi_version,
               algorithm="jacobi", duration=1.0)
    python, native = _both(e, 1)  # TDCIM diverges near 0.81 s under Jacobi
    assert python.status == "failed" and "diverged" in python.failure.cause
    assert 0.7 < python.failure.time < 1.0
    assert_same_bits(python, native)


LAWS = [
    ("tdc", {"Mbar": 1.0, "acceleration": "position_difference"}),
    ("tdc", {"Mbar": 1.0, "filter_time_constant": 0.004}),
    ("tdcim", {"Mbar": 0.5, "form": "compact"}),
    ("tdcim", {"Mbar": 0.5, "acceleration": "plant"}),
    ("tdcim", {"Mbar": 0.5, "period": 0.002}),
    ("pd", {"Mbar": 1.0}),
    ("pid", {"Mbar": 1.0, "KI": 50.0}),
]


@pytest.mark.parametrize(("class_", "params"), LAWS,
                         ids=[f"{c}-{'-'.join(p)}" for c, p in LAWS])
def test_every_builtin_law_gives_the_same_bits(class_, params):
    e = _short(_with_controller(class_, params), 2)
    python, native = _both(e, 0)
    assert python.status == "ok"
    assert_same_bits(python, native)


def _with_controller(class_: str, params: dict) -> Experiment:
    """The 1-DOF paper experiment with one controller ``class_``."""
    data = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml").model_dump(by_alias=True)
    data["controllers"] = [{"label": "C", "class": class_, "params": params}]
    return Experiment.model_validate(data)


def test_velocity_from_the_angles_when_the_plant_gives_none():
    base = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml")
    data = base.model_dump(by_alias=True)
    data["plant"]["ports"] = {"tau": ["tau"], "q": ["q"]}
    e = _short(Experiment.model_validate(data), 3)
    assert "qd" not in e.plant.port_map.mapping()
    assert_same_bits(*_both(e, 0))


class Scaled(DiscreteController):
    """A user controller (Python code): tau = -q."""

    def reset(self) -> None:
        pass

    def step(self, sample):
        return -sample.q


def _user_controller_experiment() -> Experiment:
    return _short(_with_controller(f"{__name__}:Scaled", {}), 2, duration=0.05)


def test_auto_runs_python_code_in_python_and_says_why():
    run = run_controller(_user_controller_experiment(), 0)
    assert run.status == "ok"
    assert run.executor == "python"
    assert run.executor_reason == "auto: controller Scaled is Python code"


def test_auto_runs_the_builtin_controllers_natively():
    e = _short(load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml"), 2, duration=0.05)
    run = run_controller(e, 0)
    assert (run.executor, run.executor_reason) == (
        "native", "auto: every part of the system runs compiled")


def test_native_refuses_python_code_with_the_reason():
    e = _user_controller_experiment().model_copy(update={"execution": "native"})
    with pytest.raises(NativeUnavailableError,
                       match=r"^execution: native: controller Scaled is Python code; use "
                             r"'auto' or 'python'$"):
        run_controller(e, 0)


def test_native_reports_progress_as_the_python_loop_does():
    e = _short(load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml"), 2)
    calls = {}
    in_process = e.process.model_copy(update={"isolated": False})  # the executor's own calls
    for mode in ("python", "native"):
        calls[mode] = []
        run_controller(e.model_copy(update={"execution": mode, "process": in_process}), 0,
                       progress=calls[mode].append)
    assert calls["python"] == calls["native"] == [500, 100]


def _with_controller_fmu(e: Experiment, index: int, fmi_version: int) -> Experiment:
    """``e`` with only its controller ``index``, as the built-in controller FMU."""
    spec = e.controllers[index].model_copy(update={"fmu": "builtin",
                                                   "fmi_version": fmi_version})
    return e.model_copy(update={"controllers": [spec]})


CONTROLLER_FMU_CASES = [
    ("paper_1dof_coulomb.yaml", {}),          # Link1DOF
    ("paper_2dof_circle.yaml", {}),           # Scara2DOF
    ("drive_link1dof.yaml", {}),              # the Drive between ctrl and plant, Gauss-Seidel
    ("drive_link1dof.yaml", {"algorithm": "jacobi"}),
]


@pytest.mark.parametrize("fmi_version", [2, 3], ids=["FMI2", "FMI3"])
@pytest.mark.parametrize(("name", "changes"), CONTROLLER_FMU_CASES,
                         ids=["Link1DOF", "Scara2DOF", "drive-gauss-seidel", "drive-jacobi"])
def test_controller_fmus_with_feedthrough_run_natively_with_the_same_bits(name, changes,
                                                                          fmi_version):
    """The TDC and TDCIM controller FMUs (direct feedthrough: inputs set and torque got
    at t_k with the blocks) run compiled under ``auto``, bit for bit as in Python."""
    e = _short(load_experiment(EXPERIMENTS / name), fmi_version, **changes)
    for index in range(len(e.controllers)):
        with_fmu = _with_controller_fmu(e, index, fmi_version)
        python = run_controller(with_fmu.model_copy(update={"execution": "python"}), 0)
        native = run_controller(with_fmu, 0)
        assert (native.executor_reason, python.status) == (
            "auto: every part of the system runs compiled", "ok")
        assert_same_bits(python, native)


FMU_LAWS = [(c, p) for c, p in LAWS if "period" not in p]  # an FMU samples every step


@pytest.mark.parametrize(("class_", "params"), FMU_LAWS,
                         ids=[f"{c}-{'-'.join(p)}" for c, p in FMU_LAWS])
def test_every_builtin_law_as_controller_fmu_gives_the_same_bits(class_, params):
    e = _with_controller_fmu(_short(_with_controller(class_, params), 3), 0, 3)
    python, native = _both(e, 0)
    assert python.status == "ok"
    assert_same_bits(python, native)


def _execute(e: Experiment, mode: str, scaling: dict
             ) -> tuple[ExecutionResult, dict[str, np.ndarray]]:
    """(outcome, recorded signals) of ``e`` with its controller FMU, ``scaling`` on the
    FMU's ports, run in ``mode``."""
    spec = e.controllers[0]
    with open_fmu(e.plant) as plant, open_controller_fmu(spec, e.plant.n) as ctrl:
        description = describe_system(e, plant, e.trajectory.build(), ctrl, spec=spec)
        description.slaves["ctrl"].scaling = scaling
        with description.build(stop_time=e.duration) as system:
            recorder = Recorder(system, {"tau": "ctrl.tau", "q": "plant.q",
                                         "q_d": "ctrl.q_d", "q_ctrl": "ctrl.q"})
            outcome = Execution(system, step=e.step, observers=[recorder],
                                mode=mode).run(e.n_steps)
    return outcome, recorder.recording().signals


def test_a_feedthrough_slave_with_converted_ports_gives_the_same_bits():
    """Gains and offsets on the controller FMU's inputs and output (set: (x - offset) /
    scale, get: scale y + offset, into and out of the FMU) run compiled, bit for bit."""
    e = _with_controller_fmu(_short(load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml"),
                                    2, duration=0.2), 1, 2)
    scaling = {"q_d": [(1.0, 0.125)], "q": [(1.0, 0.125)], "qd": [(0.5, 0.0)],
               "tau": [(0.75, 0.01)]}
    (python, a), (native, b) = (_execute(e, mode, scaling) for mode in ("python", "native"))
    assert (python.status, python.executor, native.executor) == ("ok", "python", "native")
    assert a.keys() == b.keys()
    for name in a:
        assert np.array_equal(a[name], b[name]), name
    unscaled = _execute(e, "native", {})[1]
    assert not np.array_equal(a["tau"], unscaled["tau"])  # the conversions did something
    assert np.array_equal(a["q_d"], unscaled["q_d"])      # master side: SI values


@pytest.fixture(scope="module")
def dc_motor(tmp_path_factory) -> Path:
    """DCMotor (FMI 2.0 CS, tests/fmus): v [V], w [rad/s] in, tau [N.m] out."""
    return shared_layer_fmu("DCMotor", 2, tmp_path_factory.mktemp("dc-motor"))


def _motor_experiment(dc_motor: Path, fmi_version: int, **changes) -> Experiment:
    """The 1-DOF paper experiment with the DC motor between controller and link (motor ->
    plant -> motor: a loop of FMU -> FMU connections, broken at motor.w <- plant.qd)."""
    data = load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml").model_dump(by_alias=True)
    data["components"] = [{"name": "motor", "fmu": str(dc_motor), "ports": {
        "v": [{"name": "v", "unit": "N.m", "gain": 2.0}], "w": ["w"], "tau": ["tau"]}}]
    data["connections"] = ["motor.v <- ctrl.tau", "motor.w <- plant.qd",
                           "plant.tau <- motor.tau"]
    e = Experiment.model_validate(data)
    plant = e.plant.model_copy(update={"fmi_version": fmi_version})
    return e.model_copy(update={"plant": plant, "duration": 0.3, **changes})


@pytest.mark.parametrize("fmi_version", [2, 3], ids=["FMI2", "FMI3"])
def test_controller_fmus_with_a_broken_loop_of_fmus_run_natively_with_the_same_bits(
        dc_motor, fmi_version):
    """Controller FMU -> motor -> plant, the plant's speed back to the motor (loop broken,
    one step of delay there): Gauss-Seidel upstream motor, feedthrough ctrl, natively."""
    e = _motor_experiment(dc_motor, fmi_version)
    for index in range(len(e.controllers)):
        with_fmu = _with_controller_fmu(e, index, fmi_version)
        python = run_controller(with_fmu.model_copy(update={"execution": "python"}), 0)
        native = run_controller(with_fmu, 0)
        assert python.delayed == ("motor.w <- plant.qd",)
        assert native.executor_reason == "auto: every part of the system runs compiled"
        assert_same_bits(python, native)


@pytest.mark.parametrize("fmi_version", [2, 3], ids=["FMI2", "FMI3"])
def test_an_iterated_loop_runs_natively_with_the_same_bits(dc_motor, fmi_version):
    """loop_break: iterate: the loop's FMUs (motor, plant) kept (FMU states), stepped and
    set back until the plant's speed converges — in C as in Python: same bits, same
    iterations; with the block or the controller FMU (outside the loop: stepped once per
    step, after the loop) alike."""
    e = _motor_experiment(dc_motor, fmi_version, loop_break="iterate")
    for index in range(len(e.controllers)):
        runs = {}
        for name, variant in (("block", e.model_copy(update={"controllers": [
                e.controllers[index]]})), ("fmu", _with_controller_fmu(e, index, fmi_version))):
            python = run_controller(variant.model_copy(update={"execution": "python"}), 0)
            native = run_controller(variant, 0)
            assert native.executor_reason == "auto: every part of the system runs compiled"
            assert native.iterated == ("motor.w <- plant.qd",) and native.iterations > 1.0
            assert native.iterations == python.iterations
            assert_same_bits(python, native)
            runs[name] = native
        for signal, values in runs["block"].recording.signals.items():
            assert np.array_equal(runs["fmu"].recording.signals[signal], values), signal


def test_an_iterated_loop_that_does_not_converge_stops_alike_in_both_loops(dc_motor):
    """A back-EMF loop gain k^2 h / (R J) = 2.5 per step (k = 50 N.m/A): the fixed-point
    iteration diverges; both loops stop at t = 0 with the same cause."""
    e = _motor_experiment(dc_motor, 3, loop_break="iterate")
    components = [e.components[0].model_copy(update={"parameters": {"k": 50.0}})]
    e = _with_controller_fmu(e.model_copy(update={"components": components}), 0, 3)
    python, native = _both(e, 0)
    assert python.status == "failed" and python.failure.time == 0.0
    assert python.failure.cause.startswith(
        "loop_break: iterate: the loop broken at motor.w <- plant.qd did not converge in 50 "
        "iterations at t = 0 s (last relative change ")
    assert_same_bits(python, native)


class _NaNFrom:
    """A trajectory that is ``trajectory`` until ``t_nan`` [s], NaN from then on."""

    def __init__(self, trajectory, t_nan: float) -> None:
        self.trajectory, self.t_nan, self.n = trajectory, t_nan, trajectory.n

    def __getattr__(self, name: str):
        return getattr(self.trajectory, name)

    def sample_times(self, t):
        nan = (np.asarray(t) >= self.t_nan)[:, None]
        return tuple(np.where(nan, np.nan, v) for v in self.trajectory.sample_times(t))


@pytest.mark.parametrize(("fmi_version", "function"), [(2, "fmi2SetReal"),
                                                       (3, "fmi3SetFloat64")])
def test_an_error_of_the_controller_fmu_stops_alike_in_both_loops(fmi_version, function,
                                                                   monkeypatch):
    """The controller FMU refuses a NaN reference (set at t_k, with the blocks): both
    loops stop at that point with the same cause, naming the function and the time,
    and keep the same rows."""
    e = _with_controller_fmu(_short(load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml"),
                                    fmi_version, duration=0.05), 0, fmi_version)
    build = type(e.trajectory).build
    monkeypatch.setattr(type(e.trajectory), "build",
                        lambda self: _NaNFrom(build(self), 0.0195))
    with open_fmu(e.plant) as plant:
        python, native = (run_in_process(e.model_copy(update={"execution": mode}), 0,
                                         model=plant) for mode in ("python", "native"))
    assert python.status == "failed"
    assert python.failure.time == pytest.approx(0.02)
    assert python.failure.cause.startswith(f"FMU 'ctrl': {function} returned Error at "
                                           "t = 0.02 s; FMU log: ")
    assert "q_d[1] = nan refused: not a finite number" in python.failure.cause
    assert len(python.recording) == 20
    assert_same_bits(python, native)


def test_the_reference_kept_between_runs_follows_the_trajectory_s_data():
    """The rows sampled ahead are reused only for a trajectory with the same data on the
    same grid: one changed in place, another of equal data, another grid."""
    trajectory = PaperRamp(acceleration=1.0, t_cross=1.0)
    block = TrajectoryBlock("ref", trajectory)
    first = native_loop._kept_rows(block, 2501, 0.0, 1e-3)
    assert native_loop._kept_rows(block, 2501, 0.0, 1e-3) is first
    assert native_loop._kept_rows(TrajectoryBlock("ref", PaperRamp(acceleration=1.0)), 2501, 0.0,
                             1e-3) is first  # equal data: the same rows
    trajectory.acceleration[0] = 2.0  # changed in place
    changed = native_loop._kept_rows(block, 2501, 0.0, 1e-3)
    assert np.array_equal(changed, native_loop._reference_rows(block, 2501, 0.0, 1e-3))
    assert not np.array_equal(changed, first)
    other_grid = native_loop._kept_rows(block, 2501, 0.0, 2e-3)
    assert np.array_equal(other_grid, native_loop._reference_rows(block, 2501, 0.0, 2e-3))
    assert not np.array_equal(other_grid[:, 0], changed[:, 0])
    assert native_loop._same_data(-0.0, -0.0) and not native_loop._same_data(0.0, -0.0)
