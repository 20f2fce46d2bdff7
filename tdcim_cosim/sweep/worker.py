"""What a worker process does for one point: run every controller of its experiment.

A point arrives as a :class:`~tdcim_cosim.sweep.files.PointTask`; its files are opened
from the worker's cache, where the backend installed them (see
:mod:`tdcim_cosim.sweep.files`). The FMUs of the plant and the components are loaded
once per process and kept, so that the runs of all the worker's points go to one
isolation child, which restarts the system of the run before
(:mod:`tdcim_cosim.experiment.reuse`): a point costs its simulations and little else.
"""

from __future__ import annotations

import atexit
from dataclasses import replace
from pathlib import Path
from typing import Any

from tdcim_cosim.errors import describe
from tdcim_cosim.experiment.fmu_checks import check_component_variables, check_plant_variables
from tdcim_cosim.experiment.runner import (
    ExperimentResult,
    fmu_options,
    fmu_source,
    load_before_fork,
    open_fmu,
    run_controller,
)
from tdcim_cosim.experiment.schema import Component, Plant
from tdcim_cosim.master import calls
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.outputs.results import summary_dict
from tdcim_cosim.sweep.files import PLANT, PointTask, import_controllers, localise

_MODELS: dict[tuple[Path, tuple[tuple[str, Any], ...]], FMUModel] = {}


def run_point(task: PointTask) -> list[dict[str, Any]]:
    """Run the controllers of the task's experiment; their summary.json entries.

    Returns
    -------
    list of dict
        per run: label, controller, params, status ('ok', 'failed', 'interrupted'),
        the metrics of :data:`tdcim_cosim.experiment.metrics.METRICS` (lists, one per
        joint; None for non-finite), points (recorded samples) and failure (None or
        ``{time [s], cause}``)

    Raises
    ------
    FileNotFoundError, ModuleNotFoundError, RuntimeError
        naming the worker, when it lacks a file, a controller module or the client's
        version of the package
    """
    experiment, paths = localise(task)
    import_controllers(experiment)
    model = _model(experiment.plant, paths[PLANT])
    check_plant_variables(experiment.plant, model.variables, source=experiment.source)
    models = {}
    for c in experiment.components:
        models[c.name] = _model(c, paths[f"components.{c.name}"])
        check_component_variables(c, models[c.name].variables, source=experiment.source)
    runs = []
    for index in range(len(experiment.controllers)):
        calls.BOARD.begin_run()  # the run's limits count from here (in a batch's child)
        runs.append(run_controller(experiment, index, model=model, components=models,
                                   values=False))  # the metrics are the child's
        if runs[-1].status == "interrupted":
            break
    entries = summary_dict(ExperimentResult(experiment, runs))["runs"]
    return [{"failure": None, **entry} for entry in entries]


Outcome = tuple[list[dict[str, Any]] | None, str | None]


def run_points(tasks: list[PointTask]) -> list[Outcome]:
    """:func:`run_point` of each task, one after another (a batch of points sent to a
    worker at once); per task (summary entries, None) or, when it raised, (None, the
    error as ``ExceptionType: message``).

    Isolated points with the same limits go to the isolation child together
    (:func:`~tdcim_cosim.experiment.isolation.run_batch`), which runs their runs in its
    own process: one round trip per batch, not per run. From a point whose child crashed
    or reached a limit on, the points are run as usual, each run in the child on its own,
    so that the crash or limit is reported exactly as for a single run (that point is
    computed twice).
    """
    done = _run_batched(tasks) if _batchable(tasks) else []
    for task in tasks[len(done):]:
        try:
            done.append((run_point(task), None))
        except Exception as err:  # noqa: BLE001 -- the point's error, the others go on
            done.append((None, describe(err)))
    return done


def _batchable(tasks: list[PointTask]) -> bool:
    processes = {t.experiment.process for t in tasks}
    return len(tasks) > 1 and len(processes) == 1 and processes.pop().isolated


def _run_batched(tasks: list[PointTask]) -> list[Outcome]:
    """The points in one isolation child, as far as it got (see :func:`run_points`)."""
    from tdcim_cosim.experiment.isolation import Limits, run_batch

    models = []
    for task in tasks:  # loaded here: the child shares them, and the next batch's child
        experiment, paths = localise(task)
        models.append(_model(experiment.plant, paths[PLANT]))
        models += [_model(c, paths[f"components.{c.name}"]) for c in experiment.components]
    models = list(dict.fromkeys(models))
    load_before_fork(tasks[0].experiment, models)
    key = (_point_in_child, *models)
    p = tasks[0].experiment.process
    done = run_batch(_point_in_child, tasks, key=key,
                     limits=Limits(p.timeout, p.call_timeout, p.memory))
    return [(value, None if error is None else describe(error)) for value, error in done]


def _point_in_child(shared: None, task: PointTask, storage: Any, progress: Any
                    ) -> list[dict[str, Any]]:
    """:func:`run_point` in the isolation child, its runs in this process."""
    experiment = task.experiment
    process = experiment.process.model_copy(update={"isolated": False})
    return run_point(replace(task, experiment=experiment.model_copy(
        update={"process": process})))


def _model(section: Plant | Component, path: Path | None = None) -> FMUModel:
    """The FMU of a plant or component (from ``path``, else the section's file), loaded
    as a run loads it, kept per file and load options: the same FMU objects for every
    point of the worker (and so one isolation child, whose instances are reused)."""
    path = path or fmu_source(section)[0]
    options = fmu_options(section)
    key = (path, tuple(sorted(options.items())))
    if key not in _MODELS:
        _MODELS[key] = open_fmu(section, path)
    return _MODELS[key]


@atexit.register
def _close_models() -> None:
    for model in _MODELS.values():
        model.close()
    _MODELS.clear()
