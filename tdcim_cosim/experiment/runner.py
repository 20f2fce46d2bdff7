"""The run pipeline: experiment -> system -> execution -> results.

:func:`run_experiment` runs every controller of an experiment on a fresh instance of the
plant and returns an :class:`ExperimentResult`, which
:func:`tdcim_cosim.outputs.results.write_results` writes. :func:`run_controller` is one
run — one point of a parameter sweep is one call of it on an experiment changed with
``model_copy``.

The system of one run::

    ref  (TrajectoryBlock)   q_d, qd_d, qdd_d ──> ctrl
    plant (FMU slave)        q, qd[, qdd]      ──> ctrl
    ctrl (ControllerBlock)   tau               ──> plant.tau

An experiment's ``components`` are further FMU slaves and its ``connections`` are added
to this wiring; a default connection whose target they already feed is left out
(``plant.tau <- drive.tau`` replaces ``plant.tau <- ctrl.tau``). FMU -> FMU connections
follow the experiment's ``algorithm`` (Gauss–Seidel unless ``jacobi``, see
:mod:`tdcim_cosim.master.system`). All ports are in SI on the master's side; the slaves convert
from their FMUs' units.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from tdcim_cosim.errors import ExperimentError, SimulationError
from tdcim_cosim.experiment import run_table
from tdcim_cosim.experiment.controller_slaves import (
    open_controller_fmu,
    ports_of,
    slave_parameters,
)
from tdcim_cosim.experiment.fmu_checks import check_component_variables, check_plant_variables
from tdcim_cosim.experiment.initial_state import check_initial_state
from tdcim_cosim.experiment.joints import block_units, effort_units, port_units, shown
from tdcim_cosim.experiment.metrics import TrackingMetrics, tracking_metrics
from tdcim_cosim.experiment.reuse import RunTemplate, reusable, template_key
from tdcim_cosim.experiment.reuse import keep as keep_template
from tdcim_cosim.experiment.reuse import start as start_system
from tdcim_cosim.experiment.reuse import take as take_template
from tdcim_cosim.experiment.schema import Component, Experiment, Plant, parameter_items
from tdcim_cosim.experiment.trajectories import Trajectory
from tdcim_cosim.machine import available_memory
from tdcim_cosim.master.blocks import ControllerBlock, TrajectoryBlock
from tdcim_cosim.master.execution import Execution, Failure, Status
from tdcim_cosim.master.observers import (
    Bound,
    DivergenceGuard,
    Recorder,
    Recording,
    Storage,
    recorded_points,
)
from tdcim_cosim.master.portunits import parameter_value
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.master.system import Connection, System, SystemDescription
from tdcim_cosim.master.units import KNOWN_UNITS, convert

Progress = Callable[[int], object]


@dataclass(frozen=True)
class RunResult:
    """One controller's run.

    Attributes
    ----------
    label : str
        the run's label (``TDC``)
    controller : str
        the controller class spec (``tdc``, ``mypkg.ctrl:MyController``)
    status : {'ok', 'failed', 'interrupted'}
    failure : Failure or None
        time and cause when the run stopped early
    recording : Recording
        signals ``q_d``, ``qd_d``, ``q``, ``tau`` and, where the plant outputs them,
        ``qd``, ``tau_f``, ``mode`` and the extra recorded outputs; shape (m, n)
    metrics : TrackingMetrics
        error and torque figures
    units : dict of str to str
        unit of each extra recorded plant output (the FMU's unit; values as the FMU
        gives them), where the FMU declares one
    notes : tuple of str
        what the user should know about the run (a plant that did not start at the
        reference, see :mod:`tdcim_cosim.experiment.initial_state`)
    delayed : tuple of str
        the FMU -> FMU connections at which Gauss–Seidel broke a loop: fed at t_k, one
        communication step of delay (``loop_break``)
    iterated : tuple of str
        ``loop_break: iterate``: the connections at which the loop was broken and iterated
        to convergence at every step (no delay)
    iterations : float
        ``loop_break: iterate``: iterations per communication step, on average
    joints : tuple of str
        ``revolute`` or ``prismatic`` per joint: the metrics' error figures are in deg
        for a revolute joint, in mm for a prismatic one (and torques in N.m or N)
    executor : {'native', 'python'}
        the loop that ran (see :class:`~tdcim_cosim.master.execution.Execution`)
    executor_reason : str
        why that one, e.g. ``auto: controller MyController is Python code``
    """

    label: str
    controller: str
    status: Status
    failure: Failure | None
    recording: Recording
    metrics: TrackingMetrics
    units: dict[str, str] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    delayed: tuple[str, ...] = ()
    joints: tuple[str, ...] = ()
    iterated: tuple[str, ...] = ()
    iterations: float = 0.0

    @property
    def joint_types(self) -> tuple[str, ...]:
        """``revolute`` or ``prismatic`` per joint (revolute when not known)."""
        n = self.recording.signals["q"].shape[1]
        return self.joints or ("revolute",) * n
    executor: str = "python"
    executor_reason: str = ""

    def to_array(self) -> np.ndarray:
        """The time series as a NumPy structured array, one field per column of the run's
        CSV (:mod:`tdcim_cosim.experiment.run_table`)."""
        return run_table.to_array(self)

    def to_dataframe(self) -> Any:
        """The time series as a pandas DataFrame indexed by time [s], with the units in
        ``df.attrs["units"]`` (needs pandas)."""
        return run_table.to_dataframe(self)

    @property
    def column_units(self) -> dict[str, str | None]:
        """Unit of each column of :meth:`to_array` (``{"time": "s", "q": "rad", ...}``)."""
        return run_table.units(self)


@dataclass(frozen=True)
class ExperimentResult:
    """All runs of an experiment.

    Attributes
    ----------
    experiment : Experiment
    runs : list of RunResult
        in the order of ``experiment.controllers`` (stops after an interrupted run)
    events : list of (float, int)
        zero-velocity crossings (t [s], joint) of the reference
    """

    experiment: Experiment
    runs: list[RunResult]
    events: list[tuple[float, int]] = field(default_factory=list)

    def __getitem__(self, label: str) -> RunResult:
        """The run labelled ``label``; KeyError naming the labels there are."""
        for run in self.runs:
            if run.label == label:
                return run
        raise KeyError(f"no run labelled {label!r}; runs: {[r.label for r in self.runs]}")

    @property
    def status(self) -> Status:
        """'interrupted' or 'failed' if any run was, else 'ok'."""
        statuses = {r.status for r in self.runs}
        for s in ("interrupted", "failed"):
            if s in statuses:
                return s
        return "ok"


def run_experiment(experiment: Experiment, *, progress: Progress | None = None
                   ) -> ExperimentResult:
    """Run every controller of ``experiment``, each on a fresh instance of the plant.

    Parameters
    ----------
    experiment : Experiment
        a validated experiment
    progress : callable, optional
        called with the number of steps just done (e.g. ``tqdm.update``)

    Raises
    ------
    ExperimentError, FMUError, BuildError
        when the plant cannot be provided or does not match the experiment, or a run's
        recording does not fit in memory (see :func:`check_memory`)
    """
    check_memory(experiment, runs_at_once=len(experiment.controllers))  # all are kept
    runs: list[RunResult] = []
    with plant_model(experiment) as model, component_models(experiment) as components, \
            _isolation_child(experiment):
        for index in range(len(experiment.controllers)):
            run = run_controller(experiment, index, model=model, components=components,
                                 progress=progress)
            runs.append(run)
            if run.status == "interrupted":
                break
    t_end = experiment.start_time + experiment.duration
    events = experiment.trajectory.build().events(t_end)
    return ExperimentResult(experiment, runs, events=events)


@contextmanager
def _isolation_child(experiment: Experiment) -> Iterator[None]:
    """The runs of an experiment share one child process (forked again only after a
    crash), ended with the experiment."""
    try:
        yield
    finally:
        if experiment.process.isolated:
            from tdcim_cosim.experiment.isolation import close

            close()


@contextmanager
def plant_model(experiment: Experiment) -> Iterator[FMUModel]:
    """The plant's FMU (built first for a built-in plant), checked against the experiment."""
    model = open_fmu(experiment.plant)
    try:
        check_plant_variables(experiment.plant, model.variables, source=experiment.source)
        yield model
    finally:
        model.close()


@contextmanager
def component_models(experiment: Experiment) -> Iterator[dict[str, FMUModel]]:
    """The FMUs of the experiment's components (built-ins built first), by name."""
    with ExitStack() as stack:
        models = {}
        for c in experiment.components:
            models[c.name] = stack.enter_context(open_fmu(c))
            check_component_variables(c, models[c.name].variables, source=experiment.source)
        yield models


def fmu_source(section: Plant | Component) -> tuple[Path, dict[str, Any]]:
    """(FMU file, keyword arguments of :class:`FMUModel`) of a plant or component: a
    built-in or a URDF plant is built first (cached; not validated again); a file keeps
    the section's ``interface`` and ``strict``."""
    if section.builtin is not None:
        from tdcim_cosim.experiment.fmubuild import builtin_fmu

        return builtin_fmu(section.builtin, section.version), fmu_options(section)
    if getattr(section, "urdf", None) is not None:
        from tdcim_cosim.experiment.fmubuild import urdf_fmu

        return (urdf_fmu(section.chain(), section.arm_options(), section.version),
                fmu_options(section))
    return Path(section.fmu), fmu_options(section)


def fmu_options(section: Plant | Component) -> dict[str, Any]:
    """Keyword arguments of :class:`FMUModel` for the FMU of a plant or component."""
    if section.builtin is not None or getattr(section, "urdf", None) is not None:
        return {"validate": False}
    return {"interface": section.interface, "strict": section.strict}


def open_fmu(section: Plant | Component, path: Path | None = None) -> FMUModel:
    """The FMU of a plant or component section, loaded as :func:`fmu_source` says
    (from ``path`` instead of the section's file when given)."""
    return FMUModel(path or fmu_source(section)[0], **fmu_options(section))


def run_controller(experiment: Experiment, index: int, *, model: FMUModel | None = None,
                   components: dict[str, FMUModel] | None = None,
                   progress: Progress | None = None, values: bool = True) -> RunResult:
    """Run controller ``experiment.controllers[index]`` on a fresh plant instance.

    With ``experiment.process.isolated`` (the default) the run executes in a child
    process (:mod:`tdcim_cosim.experiment.isolation`): a crash or hang of an FMU, a
    limit of ``experiment.process`` or Ctrl-C ends it as ``failed``/``interrupted`` with
    what it recorded, and the caller goes on.

    Parameters
    ----------
    experiment : Experiment
        a validated experiment
    index : int
        which controller
    model : FMUModel, optional
        the plant FMU, if already loaded (see :func:`plant_model`)
    components : dict of str to FMUModel, optional
        the components' FMUs, if already loaded (see :func:`component_models`)
    progress : callable, optional
        called with the number of steps just done
    values : bool
        the recording with the signals' values; if false (a run isolated), only its
        times and the signals' shapes (NaN views: see
        :func:`~tdcim_cosim.experiment.isolation.run_isolated`): for a caller that needs
        the metrics and the number of points, not the time series (a sweep point)
    """
    if model is None:
        with plant_model(experiment) as m:
            return run_controller(experiment, index, model=m, components=components,
                                  progress=progress, values=values)
    if components is None and experiment.components:
        with component_models(experiment) as c:
            return run_controller(experiment, index, model=model, components=c,
                                  progress=progress, values=values)
    if not experiment.process.isolated:
        return run_in_process(experiment, index, model=model, components=components,
                              progress=progress)
    return _run_isolated(experiment, index, model, components or {}, progress, values)


def _run_isolated(experiment: Experiment, index: int, model: FMUModel,
                  components: dict[str, FMUModel], progress: Progress | None,
                  values: bool = True) -> RunResult:
    from tdcim_cosim.experiment.isolation import Limits, run_isolated

    load_before_fork(experiment, [model, *components.values()])
    spec = experiment.controllers[index]
    p = experiment.process
    n = experiment.plant.n

    def target(shared, job, storage, child_progress):  # in the child: its FMUs, forked
        return replace(run_in_process(shared, job, model=model, components=components,
                                      progress=child_progress, storage=storage),
                       recording=None)  # the parent reads it from the storage

    def stopped(status, failure, recording):
        return _result(spec, status, failure, recording, _extra_units(experiment, model))

    key = (model, *(x for item in components.items() for x in item))
    return run_isolated(target, index, key=key, shared=experiment,
                        limits=Limits(p.timeout, p.call_timeout, p.memory),
                        progress=progress, stopped=stopped,
                        empty_signals={"q_d": n, "qd_d": n, "q": n, "tau": n}, values=values)


def load_before_fork(experiment: Experiment, models: Sequence[FMUModel]) -> None:
    """Load here, once, what each child process forked from here to run the experiment
    would otherwise load itself: the FMUs extracted, our compiled loop."""
    for m in models:
        m.unzip_dir  # noqa: B018 -- extracts it
    if experiment.execution != "python":
        from tdcim_cosim.master.native import library

        with contextlib.suppress(Exception):  # not available: the child says why
            library()


def run_in_process(experiment: Experiment, index: int, *, model: FMUModel,
                   components: dict[str, FMUModel] | None = None,
                   progress: Progress | None = None, storage: Storage | None = None
                   ) -> RunResult:
    """:func:`run_controller` in this process, the FMUs loaded; ``storage`` for the
    recorder (see :class:`~tdcim_cosim.master.observers.Recorder`)."""
    spec = experiment.controllers[index]
    if spec.fmu is not None:
        with open_controller_fmu(spec, experiment.plant.n) as ctrl_model:
            return _run(experiment, spec, model, components, progress, ctrl_model, storage)
    return _run(experiment, spec, model, components, progress, storage=storage)


def _run(experiment: Experiment, spec, model: FMUModel, components, progress,
         ctrl_model: FMUModel | None = None, storage: Storage | None = None) -> RunResult:
    # The same path for the first run of a structure and the next: the template (kept
    # by reuse, else made here) gets this run's values, its system is restarted or
    # built, its observers and execution made if missing, then given this run's values.
    trajectory = experiment.trajectory.build()
    controller = ctrl_model if ctrl_model is not None else spec.make(experiment.plant.n)
    reuse = reusable(experiment, controller_fmu=ctrl_model is not None)
    key = _key(experiment, spec, model, components, trajectory, controller) if reuse else None
    template = take_template(key) or _template(experiment, spec, model, components,
                                               trajectory, controller, key)
    description = template.description
    derived = template.derived
    start = set_run_values(description, experiment, model, trajectory, controller,
                           components=components, spec=spec, memo=derived)
    try:
        system = start_system(experiment, template)
    except SimulationError as err:  # the FMU refused a parameter or failed to initialise
        return _result(spec, "failed", Failure(experiment.start_time, err.cause),
                       _empty_recording(derived["signals"], description),
                       _extra_units(experiment, model),
                       joints=experiment.plant.joint_kinds)
    if "units" not in derived:  # the components' once the system is built
        derived["units"] = _extra_units(experiment, model, description)
    outcome = None
    try:
        notes = []
        if start is not None:  # the plant started from the reference: checked
            notes = check_initial_state(experiment, system, model, *start)
        execution = _execution(template, experiment, system, storage, progress)
        outcome = execution.run(experiment.n_steps)
    finally:
        keep_template(template,
                      ended_well=outcome is not None and outcome.status != "interrupted")
    breaks = tuple(str(c) for c in system.breaks)
    steps, iterations = system.iterations
    return _result(spec, outcome.status, outcome.failure, template.recorder.recording(),
                   derived["units"], notes,
                   () if system.iterate else breaks, joints=experiment.plant.joint_kinds,
                   executor=outcome.executor, executor_reason=outcome.reason,
                   iterated=breaks if system.iterate else (),
                   iterations=iterations / steps if steps else 0.0)


def _key(experiment: Experiment, spec, model: FMUModel, components, trajectory,
         controller) -> tuple:
    """The template key of a run (:func:`~tdcim_cosim.experiment.reuse.template_key`)."""
    models = (model, *((components or {}).get(c.name) for c in experiment.components))
    if isinstance(controller, FMUModel):
        return template_key(experiment, spec, (*models, controller), (trajectory.n,))
    return template_key(experiment, spec, models, (trajectory.n, controller.n))


def _template(experiment: Experiment, spec, model: FMUModel, components, trajectory,
              controller, key: tuple | None) -> RunTemplate:
    """A new template: the run's description and what is derived from it once."""
    derived: dict = {}
    description = describe_system(experiment, model, trajectory, controller,
                                  components=components, spec=spec, memo=derived)
    derived["signals"] = _signals(experiment, description)
    return RunTemplate(key, description, derived)


def _execution(template: RunTemplate, experiment: Experiment, system: System,
               storage: Storage | None, progress: Progress | None) -> Execution:
    """The template's execution of ``system`` (with its recorder and guard, made for the
    first run on it), given this run's storage, bounds, step, start time and progress."""
    if template.execution is None:
        every = experiment.outputs.record_every
        recorder = Recorder(system, template.derived["signals"], every=every)
        guard = _guard(experiment, system, recorder if every == 1 else None)
        template.recorder, template.guard = recorder, guard
        template.execution = Execution(system, step=experiment.step,
                                       start_time=experiment.start_time,
                                       observers=[recorder, guard],
                                       mode=experiment.execution)
        template.derived["divergence"] = experiment.divergence  # the guard's bounds
    template.recorder.use_storage(storage)
    if template.derived["divergence"] != experiment.divergence:
        template.guard.set_bounds(*_bounds(experiment, system))
        template.derived["divergence"] = experiment.divergence
    template.execution.configure(step=experiment.step, start_time=experiment.start_time,
                                 progress=progress)
    return template.execution


def _extra_units(experiment: Experiment, model: FMUModel,
                 description: SystemDescription | None = None) -> dict[str, str]:
    """Unit of each extra recorded signal that has one: a plant output as the FMU declares
    it (``x`` -> ``m``), ``tau_cmd`` [N.m], a component port in its master-side (SI) unit
    (``drive.tau`` -> ``N.m``) once the system is built."""
    units = {name: model.variables[name].unit for name in experiment.plant.recorded_outputs}
    efforts = set(effort_units(experiment.plant.joint_kinds))
    units["tau_cmd"] = efforts.pop() if len(efforts) == 1 else None
    resolved = description.resolved_units if description is not None else {}
    for ref, resolved_port in resolved.items():
        if ref.element != "plant" and resolved_port.unit is not None:
            units[str(ref)] = resolved_port.unit.name
    return {name: unit for name, unit in units.items() if unit}


def describe_system(experiment: Experiment, model: FMUModel, trajectory: Trajectory,
                    controller, *, components: dict[str, FMUModel] | None = None,
                    spec=None, memo: dict | None = None) -> SystemDescription:
    """The system description of one run: reference, controller, plant, the components
    and the connections (see the module docstring). ``controller`` is a Python controller
    or, for an entry ``spec`` with ``fmu``, the controller FMU (slave ``ctrl``);
    ``memo`` as :func:`set_run_values`'s."""
    plant = experiment.plant
    port_map, types = plant.port_map, plant.joint_kinds
    ports = port_map.mapping()
    recorded = {f"rec{j}": [name] for j, name in enumerate(plant.recorded_outputs)}
    description = SystemDescription()
    description.add_slave("plant", model, ports={**ports, **recorded},
                          units=port_map.units(), scaling=port_map.scaling(),
                          port_units=_plant_port_units(types, ports))
    for c in experiment.components:
        description.add_slave(c.name, (components or {})[c.name], ports=c.mapping(),
                              units=c.units(), scaling=c.scaling())
    blocks = block_units(types)
    description.add_block(TrajectoryBlock("ref", trajectory), units=blocks)
    if isinstance(controller, FMUModel):
        _add_controller_slave(description, experiment, controller, spec)
    else:
        description.add_block(ControllerBlock("ctrl", controller, velocity="qd" in ports,
                                              acceleration="qdd" in ports), units=blocks)
    for text in experiment.connections:
        description.connect(text)
    targets = {c.target for c in description.connections}
    for text in _default_connections(ports):
        if Connection.parse(text).target not in targets:
            description.connect(text)
    set_run_values(description, experiment, model, trajectory, controller,
                   components=components, spec=spec, memo=memo)
    return description


def set_run_values(description: SystemDescription, experiment: Experiment, model: FMUModel,
                   trajectory: Trajectory, controller, *,
                   components: dict[str, FMUModel] | None = None, spec=None,
                   memo: dict | None = None) -> tuple[Sequence[float], Sequence[float]] | None:
    """Set on a description of :func:`describe_system` what differs between runs of one
    structure: the slaves' parameters (the plant's start state from the reference where
    asked), the reference's trajectory and the controller (a Python controller on block
    ``ctrl``; a controller FMU's parameters). Returns the reference's (q_d, qd_d) at the
    start time that the plant starts from, None where it does not.

    ``memo`` (of the runs of one template: the same FMUs and sections but their
    parameters) keeps the slaves' parameters of the values they were computed from (as
    written, to the bit), for the next run with the same."""
    slaves, blocks = description.slaves, description.blocks
    plant = experiment.plant
    q_d = qd_d = None
    if plant.initial_state == "from_reference":
        q_d, qd_d, _ = trajectory.sample(experiment.start_time)
    slaves["plant"].parameters = _memo(
        memo, ("plant", repr(plant.parameters), _bits(q_d), _bits(qd_d)),
        lambda: _parameters(model, plant.parameters) if q_d is None
        else plant_parameters_at(experiment, model, q_d, qd_d))
    for c in experiment.components:
        slaves[c.name].parameters = _memo(
            memo, (c.name, repr(c.parameters)),
            lambda c=c: _parameters((components or {})[c.name], c.parameters))
    blocks["ref"].trajectory = trajectory
    if isinstance(controller, FMUModel):
        slaves["ctrl"].parameters = _controller_parameters(experiment, controller, spec)
    else:
        blocks["ctrl"].controller = controller
    return None if q_d is None else (q_d, qd_d)


def _plant_port_units(types: Sequence[str], ports: dict[str, list[str]]
                      ) -> dict[str, str | list[str]]:
    """The SI unit of each plant port: one for all joints of one type (``rad``), else one
    per joint (``["rad", "m"]``)."""
    out: dict[str, str | list[str]] = {}
    for port in ports:
        units = port_units(types, port)
        if units is not None:
            out[port] = units[0] if len(set(units)) == 1 else units
    return out


def _add_controller_slave(description: SystemDescription, experiment: Experiment,
                          model: FMUModel, spec) -> None:
    """The controller FMU of entry ``spec`` as slave ``ctrl`` (direct feedthrough)."""
    plant_ports = experiment.plant.port_map.mapping()
    n, velocity = experiment.plant.n, "qd" in plant_ports
    ports = ports_of(spec, model, n, velocity=velocity, acceleration="qdd" in plant_ports)
    units = {p: [v.unit for v in names] for p, names in (spec.ports or {}).items()}
    description.add_slave("ctrl", model, ports=ports, units=units,
                          port_units={p: u for p, u in block_units(
                              experiment.plant.joint_kinds).items() if p in ports},
                          feedthrough=spec.feedthrough)


def _bits(x) -> bytes | None:
    return None if x is None else np.asarray(x, dtype=float).tobytes()


def _memo(memo: dict | None, key: tuple, make: Callable[[], Any]) -> Any:
    """``make()``, or the value kept in ``memo`` for ``key`` (the last one per
    ``key[0]``) when it was made for the same key."""
    if memo is None:
        return make()
    slot = ("parameters", key[0])
    last = memo.get(slot)
    if last is None or last[0] != key:
        last = memo[slot] = (key, make())
    return last[1]


def _controller_parameters(experiment: Experiment, model: FMUModel, spec
                           ) -> dict[str, float | int | bool]:
    """The parameters of the controller FMU of entry ``spec``."""
    if not spec.builtin_fmu:
        return _parameters(model, spec.params)
    return slave_parameters(spec, experiment.plant.n,
                            velocity="qd" in experiment.plant.port_map.mapping(),
                            step=experiment.step)


def _default_connections(ports: dict[str, list[str]]) -> list[str]:
    texts = [f"ctrl.{port} <- ref.{port}" for port in ("q_d", "qd_d", "qdd_d")]
    texts += [f"ctrl.{port} <- plant.{port}" for port in ("q", "qd", "qdd") if port in ports]
    return [*texts, "plant.tau <- ctrl.tau"]


def _parameters(model: FMUModel, parameters: dict) -> dict[str, float | int | bool]:
    """Parameter values in the FMU's units (values given with a unit converted)."""
    return {name: value if unit is None else parameter_value(model, name, value, unit)
            for name, value, unit in parameter_items(parameters)}


def _plant_parameters(experiment: Experiment, model: FMUModel,
                      trajectory: Trajectory) -> dict[str, float | int | bool]:
    """The plant's parameters, with the start state from the reference at t0 if asked for
    (see :func:`plant_parameters_at`)."""
    if experiment.plant.initial_state != "from_reference":
        return _parameters(model, experiment.plant.parameters)
    q_d, qd_d, _ = trajectory.sample(experiment.start_time)
    return plant_parameters_at(experiment, model, q_d, qd_d)


def plant_parameters_at(experiment: Experiment, model: FMUModel, q: Sequence[float],
                        qd: Sequence[float]) -> dict[str, float | int | bool]:
    """The plant's parameters with its start position/velocity parameters (``plant.start``,
    default q_start/qd_start) set to q [rad or m], qd [rad/s or m/s], converted to their
    units, where the plant has them."""
    plant = experiment.plant
    parameters = _parameters(model, plant.parameters)
    types = plant.joint_kinds
    for names, units, values, port in zip(plant.start_names, plant.start_units, (q, qd),
                                          ("q", "qd"), strict=True):
        if names and all(name in model.variables for name in names):
            si = port_units(types, port)
            for name, unit, v, s in zip(names, units, values, si, strict=True):
                parameters[name] = _start_value(model, name, float(v), s, unit)
    return parameters


def _start_value(model: FMUModel, name: str, value: float, si: str, unit: str | None) -> float:
    """``value`` [si] in the unit of start parameter ``name`` (stated, else the FMU's)."""
    target = model.units.resolve(unit or model.variables[name].unit)
    if target is None:
        return value
    try:
        return convert(value, KNOWN_UNITS[si], target)
    except ValueError as err:
        raise ExperimentError(f"plant.start: start value {name!r} of FMU "
                              f"{model.model_name!r}: {err} (the joint's position is in "
                              f"{si}: plant.joint_types)") from None


def _signals(experiment: Experiment, description: SystemDescription) -> dict[str, str]:
    """Recorded signal name -> port: the plant's, the commanded torque ``tau_cmd`` when
    it does not go to the plant directly, and every component port as ``name.port``."""
    ports = description.slaves["plant"].ports
    signals = {"q_d": "ref.q_d", "qd_d": "ref.qd_d", "q": "plant.q", "tau": "plant.tau"}
    if Connection.parse("plant.tau <- ctrl.tau") not in description.connections:
        signals["tau_cmd"] = "ctrl.tau"
    for name in ("qd", "tau_f", "mode"):
        if name in ports:
            signals[name] = f"plant.{name}"
    for j, name in enumerate(experiment.plant.recorded_outputs):
        signals[name] = f"plant.rec{j}"
    for c in experiment.components:
        for port in c.ports:
            signals[f"{c.name}.{port}"] = f"{c.name}.{port}"
    return signals


def _guard(experiment: Experiment, system: System, recorder: Recorder | None
           ) -> DivergenceGuard:
    bounds, errors = _bounds(experiment, system)
    return DivergenceGuard(system, bounds=bounds, errors=errors, recorder=recorder)


def _bounds(experiment: Experiment, system: System
            ) -> tuple[dict[str, Bound], dict[tuple[str, str], Bound]]:
    """The divergence bounds of a run: (port -> bound, (reference, measured) -> bound)."""
    d = experiment.divergence
    inf = float("inf")

    def bound(what: str, limit: float | None, unit: str) -> Bound:
        return Bound(what, inf if limit is None else limit, unit)

    bounds = {"plant.q": bound("|q|", d.max_abs_q, "rad"),
              "plant.tau": bound("|tau|", d.max_abs_tau, "N.m")}
    if system.has_port("plant.qd"):
        bounds["plant.qd"] = bound("|qd|", d.max_abs_qd, "rad/s")
    errors = {("ref.q_d", "plant.q"): bound("joint error |q_d - q|", d.max_abs_error, "rad")}
    return bounds, errors


def _empty_recording(signals: dict[str, str], description: SystemDescription) -> Recording:
    def size(ref: str) -> int:
        element, _, port = ref.partition(".")
        if element in description.slaves:
            return len(description.slaves[element].ports[port])
        block = description.blocks[element]
        return {**block.inputs, **block.outputs}[port].size

    return Recording(np.zeros(0), {name: np.zeros((0, size(ref)))
                                   for name, ref in signals.items()})


def _result(spec, status: Status, failure: Failure | None, recording: Recording,
            units: dict[str, str], notes: Sequence[str] = (),
            delayed: tuple[str, ...] = (), *, joints: Sequence[str] = (),
            **run: Any) -> RunResult:
    """The RunResult of a run, its metrics computed; ``run``: its further fields
    (``executor``, ``iterated``, ...)."""
    s = recording.signals
    scale = shown(joints)[1] if joints else None
    metrics = tracking_metrics(recording.time, s["q_d"], s["q"], s["tau"], scale=scale)
    return RunResult(spec.label, spec.kind, status, failure, recording, metrics, units,
                     tuple(notes), delayed, tuple(joints), **run)


@dataclass(frozen=True)
class MemoryNeed:
    """What one run of an experiment records, estimated before it runs.

    Attributes
    ----------
    points : int
        recorded communication points
    values : int
        values per point (time, the ports; an upper estimate)
    """

    points: int
    values: int

    @property
    def bytes(self) -> int:
        """Memory of a run's recording [bytes], twice the table (the recording and the
        copy made for its result)."""
        return 2 * 8 * self.points * self.values

    def __str__(self) -> str:
        return f"{self.points} points x {self.values} values, about {_size(self.bytes)}"


def memory_need(experiment: Experiment) -> MemoryNeed:
    """The recording of one run of ``experiment`` (see :class:`MemoryNeed`)."""
    plant = experiment.plant
    values = 1 + sum(len(names) for names in plant.port_map.mapping().values())
    values += 2 * plant.n + len(plant.recorded_outputs)  # q_d, qd_d; extra outputs
    values += sum(len(names) for c in experiment.components for names in c.mapping().values())
    values += plant.n if experiment.components else 0  # tau_cmd
    return MemoryNeed(recorded_points(experiment.n_steps, experiment.outputs.record_every),
                      values)


def check_memory(experiment: Experiment, *, runs_at_once: int = 1) -> MemoryNeed:
    """The memory need of a run; ExperimentError when ``runs_at_once`` runs of it do not
    fit in the memory available, naming the estimate and the option that fixes it."""
    need = memory_need(experiment)
    available = available_memory()
    if need.bytes * runs_at_once > available:
        every = -(-need.bytes * runs_at_once * 2 // available)  # to use half of it
        where = experiment.source or "<experiment>"
        raise ExperimentError(
            f"{where}: duration / step: a run records {need}"
            f"{f' ({runs_at_once} at once)' if runs_at_once > 1 else ''}, more than the "
            f"{_size(available)} of memory available; record every k-th step with "
            f"'outputs: {{record_every: {every}}}' (or shorten duration, lengthen step)")
    return need


def _size(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return ""
