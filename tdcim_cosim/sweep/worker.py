"""What a worker process does for one point: run every controller of its experiment.

The plant's FMU is loaded once per process and kept (one FMU instance per process, a
fresh slave per run), so that a point costs its simulations and little else.
"""

from __future__ import annotations

import atexit
from pathlib import Path
from typing import Any

from tdcim_cosim.experiment.fmu_checks import check_plant_variables
from tdcim_cosim.experiment.runner import (
    ExperimentResult,
    component_models,
    fmu_source,
    run_controller,
)
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.outputs.results import summary_dict

_MODELS: dict[tuple[Path, tuple[tuple[str, Any], ...]], FMUModel] = {}


def run_point(experiment: Experiment) -> list[dict[str, Any]]:
    """Run the controllers of ``experiment``; their summary.json entries.

    Returns
    -------
    list of dict
        per run: label, controller, params, status ('ok', 'failed', 'interrupted'),
        max_abs_error_deg, rms_error_deg, max_abs_torque, t_max_error (lists, one per
        joint; None for non-finite), points (recorded samples) and failure (None or
        ``{time [s], cause}``)
    """
    model = _model(experiment)
    check_plant_variables(experiment.plant, model.variables, source=experiment.source)
    runs = []
    with component_models(experiment) as components:  # once for all the point's runs
        for index in range(len(experiment.controllers)):
            runs.append(run_controller(experiment, index, model=model,
                                       components=components))
            if runs[-1].status == "interrupted":
                break
    entries = summary_dict(ExperimentResult(experiment, runs))["runs"]
    return [{"failure": None, **entry} for entry in entries]


def _model(experiment: Experiment) -> FMUModel:
    """The plant's FMU, loaded as a run loads it, kept per file and load options."""
    path, options = fmu_source(experiment.plant)
    key = (path, tuple(sorted(options.items())))
    if key not in _MODELS:
        _MODELS[key] = FMUModel(path, **options)
    return _MODELS[key]


@atexit.register
def _close_models() -> None:
    for model in _MODELS.values():
        model.close()
    _MODELS.clear()
