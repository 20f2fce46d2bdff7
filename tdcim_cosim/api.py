"""The Python API, as ``import tdcim_cosim as tc`` exposes it (lazily: see ``__init__``).

::

    import tdcim_cosim as tc

    exp = tc.load_experiment("paper_1dof_coulomb")      # a file, or a shipped name
    result = tc.run_experiment(exp)                     # or a path, or a dict
    tdc = result["TDC"]                                 # RunResult
    arr = tdc.to_array()                                # NumPy structured array
    df = tdc.to_dataframe()                             # pandas, units in df.attrs
    sweep = tc.run_sweep("stability_map_1dof", points=[...], workers=2)
    sweep.to_dataframe()                                # one row per point and run

Experiments come from files (:func:`load_experiment`), from dicts of the same form
(:meth:`Experiment.from_dict`), or from either changed by key path
(``tdcim_cosim.sweep.apply_overrides``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tdcim_cosim.experiment.runner import ExperimentResult, Progress
from tdcim_cosim.experiment.runner import run_experiment as _run
from tdcim_cosim.experiment.schema import Experiment, experiment_from_dict, load_experiment
from tdcim_cosim.sweep.engine import PointResult

ExperimentLike = Experiment | str | Path | Mapping[str, Any]


def as_experiment(experiment: ExperimentLike) -> Experiment:
    """An :class:`Experiment` from an experiment, a file path (or shipped name) or a dict."""
    if isinstance(experiment, Experiment):
        return experiment
    if isinstance(experiment, Mapping):
        return experiment_from_dict(dict(experiment))
    return load_experiment(experiment)


def run_experiment(experiment: ExperimentLike, *, outdir: str | Path | None = None,
                   force: bool = False, progress: Progress | None = None) -> ExperimentResult:
    """Run every controller of an experiment; with ``outdir`` also write its results
    folder (CSV, summary.json, plots, report, as ``tdcim-cosim run``).

    Parameters
    ----------
    experiment : Experiment, path or dict
    outdir : path, optional
        results folder to write; refused when it exists unless ``force``
    force : bool
        replace ``outdir`` (only a folder written by tdcim-cosim)
    progress : callable, optional
        called with the number of steps just done

    Returns
    -------
    ExperimentResult
        ``result["TDC"]`` is the run labelled TDC; ``result.runs`` all of them
    """
    exp = as_experiment(experiment)
    if outdir is None:
        return _run(exp, progress=progress)
    from tdcim_cosim.outputs.folders import OutdirLock
    from tdcim_cosim.outputs.results import check_outdir, write_results

    check_outdir(Path(outdir), force=force, experiment_file=exp.source)  # before the runs
    with OutdirLock(Path(outdir), "run"):  # one writer per folder (outputs.folders)
        result = _run(exp, progress=progress)
        write_results(result, Path(outdir), force=force)
    return result


@dataclass(frozen=True)
class SweepResult:
    """The points of a sweep and their runs' metrics.

    Attributes
    ----------
    experiment : Experiment
        the base experiment
    points : list of PointResult
        one per point, in the order asked for
    """

    experiment: Experiment
    points: list[PointResult]

    def rows(self) -> list[dict[str, Any]]:
        """One dict per point and run: the columns of points.csv."""
        from tdcim_cosim.sweep.table import point_rows

        return point_rows(self.points)

    def to_array(self) -> np.ndarray:
        """The rows as a NumPy structured array: float64 for numeric columns (NaN where a
        run has none), object for the others (labels, statuses, causes)."""
        rows = self.rows()
        names = list(dict.fromkeys(k for row in rows for k in row))
        dtype = [(n, np.float64 if all(_numeric(r.get(n)) for r in rows) else object)
                 for n in names]
        arr = np.empty(len(rows), dtype=dtype)
        for name, kind in dtype:
            values = [r.get(name) for r in rows]
            arr[name] = [np.nan if v is None else v for v in values] \
                if kind is np.float64 else values
        return arr

    def to_dataframe(self) -> Any:
        """The rows as a pandas DataFrame (needs pandas), the metric units in
        ``df.attrs["units"]``."""
        from tdcim_cosim.experiment.run_table import import_pandas
        from tdcim_cosim.sweep.table import METRIC_UNITS

        pd = import_pandas()
        df = pd.DataFrame(self.rows())
        df.attrs["units"] = {c: METRIC_UNITS[m] for c in df.columns for m in METRIC_UNITS
                             if c.startswith(f"{m}_") and c[len(m) + 1:].isdigit()}
        return df


def _numeric(value: Any) -> bool:
    return value is None or (isinstance(value, (int, float)) and not isinstance(value, bool))


def run_sweep(experiment: ExperimentLike, *,
              points: Sequence[Mapping[str, Any]] | None = None, workers: int | None = None,
              store: str | Path | None = None, progress: bool = False) -> SweepResult:
    """Run a sweep on local worker processes.

    Parameters
    ----------
    experiment : Experiment, path or dict
        with a ``sweep`` section, unless ``points`` are given
    points : sequence of mapping, optional
        the points (key path -> value, e.g. ``{"controllers[*].params.Mbar": 0.5}``);
        default: the expansion of the experiment's ``sweep`` section
    workers : int, optional
        local worker processes (default: the CPUs this process may use,
        :func:`tdcim_cosim.machine.usable_cpus`)
    store : path, optional
        folder of the resumable point store (reused points are not run again)
    progress : bool
        show a progress bar
    """
    from tdcim_cosim.machine import usable_cpus
    from tdcim_cosim.sweep.backends import LocalBackend
    from tdcim_cosim.sweep.engine import evaluate
    from tdcim_cosim.sweep.points import expand, sweep_of

    exp = as_experiment(experiment)
    if points is None:
        points = expand(sweep_of(exp))
    with LocalBackend(workers or usable_cpus()) as backend:
        results = evaluate(exp, list(points), backend=backend,
                           store=Path(store) if store is not None else None, progress=progress)
    return SweepResult(exp, results)
