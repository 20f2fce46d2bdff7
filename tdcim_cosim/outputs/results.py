"""Writing an experiment's results folder: CSV per run, summary.json, PNG plots, report.md.

The folder is written under a temporary name next to its destination and renamed at the
end, so that an interrupted write never leaves a folder that looks complete. An existing
folder is replaced only with ``force``, and only when it is ours
(:mod:`tdcim_cosim.outputs.folders`). A folder that cannot be written does not lose the
runs: they go to a folder in the temporary directory, and the error says where. Runs that
failed are written too (what was recorded up to the failure), and ``summary.json`` says so.
"""

from __future__ import annotations

import functools
import json
import os
import re
import shutil
import tempfile
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tdcim_cosim.errors import UserError, describe
from tdcim_cosim.experiment import run_table
from tdcim_cosim.experiment.metrics import METRICS, joint_units
from tdcim_cosim.experiment.runner import ExperimentResult, RunResult
from tdcim_cosim.interrupts import deferred_interrupt
from tdcim_cosim.master.slave import VALIDATION_FILE, validation_problems
from tdcim_cosim.outputs import folders


def check_outdir(outdir: Path, *, force: bool = False, experiment_file: Path | None = None
                 ) -> None:
    """Raise UserError when ``outdir`` exists and ``force`` is not set, or when ``force``
    may not replace it (see :func:`tdcim_cosim.outputs.folders.check_replaceable`)."""
    keep = (experiment_file,) if experiment_file is not None else ()
    folders.check_outdir(outdir, force=force, keep=keep)


def write_results(result: ExperimentResult, outdir: Path, *, force: bool = False) -> Path:
    """Write all outputs of ``result`` into ``outdir`` (atomically); returns ``outdir``.

    The CSVs and summary.json are written even through Ctrl-C (which is raised after
    them, with the folder in place); plots and the report are left out when interrupted,
    and, with a warning saying why, when writing them fails other than for the disk.

    Raises
    ------
    UserError
        when ``outdir`` exists and ``force`` is not set or may not replace it, or when it
        cannot be written (the runs are then written to a folder in the temporary
        directory, which the message names)
    """
    check_outdir(outdir, force=force, experiment_file=result.experiment.source)
    try:
        outdir.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{outdir.name}.partial-", dir=outdir.parent))
    except OSError as err:
        _rescue(result, outdir, err)
    interrupted = None
    try:
        tmp.chmod(0o777 & ~_umask())
        try:
            with deferred_interrupt():  # raised at the end, the data written
                _write_data(result, tmp)
        except KeyboardInterrupt as err:  # keep the data, put the folder in place, stop
            interrupted = err
        if interrupted is None:
            try:
                _write_documents(result, tmp)
            except KeyboardInterrupt as err:  # keep the data written so far, then stop
                interrupted = err
            except OSError:  # a full disk, a lost folder: as when writing the data
                raise
            except Exception as err:  # noqa: BLE001 -- a failing document costs no data
                warnings.warn(f"the report and figures were not all written "
                              f"({describe(err, 200)}); the data is written", stacklevel=1)
        with deferred_interrupt():
            _replace(tmp, outdir, keep=(result.experiment.source,) if
                     result.experiment.source is not None else ())
    except OSError as err:
        shutil.rmtree(tmp, ignore_errors=True)
        _rescue(result, outdir, err)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if interrupted is not None:
        raise interrupted
    return outdir


def _rescue(result: ExperimentResult, outdir: Path, err: OSError) -> None:
    """Write the data of ``result`` to a new folder in the temporary directory, then
    raise the UserError saying why ``outdir`` could not be written and where they are."""
    why = f"cannot write results folder {str(outdir)!r}: {err.strerror or err}"
    try:
        rescue = Path(tempfile.mkdtemp(prefix=f"tdcim-cosim-{outdir.name}-"))
        _write_data(result, rescue)
    except OSError as again:
        raise UserError(f"{why}; nor into the temporary directory "
                        f"({again.strerror or again}): the computed runs are lost") from None
    raise UserError(f"{why}; the computed runs (CSVs, summary.json) were written to "
                    f"{rescue} instead") from None


def _write_data(result: ExperimentResult, folder: Path) -> None:
    """The marker, the CSVs and summary.json."""
    folders.mark(folder, "run")
    outputs = result.experiment.outputs
    csv_names = _csv_names(result.runs)
    if outputs.csv:
        _write_csvs(result.runs, [folder / name for name in csv_names])
    _write_validation(result, folder)
    if outputs.mat:
        for run, name in zip(result.runs, csv_names, strict=True):
            write_mat(run, folder / f"{name[:-4]}.mat")
    summary = summary_dict(result, csv_names if outputs.csv else None)
    (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")


def _write_documents(result: ExperimentResult, folder: Path) -> None:
    """The plots and report.md."""
    from tdcim_cosim.outputs.report import render_report

    outputs = result.experiment.outputs
    csv_names = _csv_names(result.runs)
    plots = []
    if outputs.plots and result.runs:  # matplotlib only when there is something to plot
        from tdcim_cosim.outputs import preload

        plots = preload.draw(result, folder, outputs.plots)
    if outputs.report:
        text = render_report(result, plots=plots, csv_files=csv_names if outputs.csv else ())
        (folder / "report.md").write_text(text, encoding="utf-8")


def _write_validation(result: ExperimentResult, folder: Path) -> None:
    """``validation.txt``: every validation problem of the FMU files run with
    ``strict: false`` (the warning shows only the first few)."""
    e = result.experiment
    lines = []
    for where, section in [("plant", e.plant)] + [(f"components[{c.name}]", c)
                                                  for c in e.components]:
        if section.fmu is None or section.strict:
            continue
        problems = validation_problems(Path(section.fmu))
        lines += [f"{where}: {section.fmu}: {len(problems)} problem(s)"]
        lines += [f"  - {p}" for p in problems]
    if lines:
        (folder / VALIDATION_FILE).write_text("\n".join(lines) + "\n", encoding="utf-8")


def _replace(tmp: Path, outdir: Path, *, keep: tuple[Path, ...] = ()) -> None:
    if not outdir.exists():
        tmp.rename(outdir)
        return
    folders.check_replaceable(outdir, keep=keep)  # checked again: time has passed
    old = outdir.with_name(f".{outdir.name}.old-{os.getpid()}")
    outdir.rename(old)
    tmp.rename(outdir)
    shutil.rmtree(old, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _csv_names(runs: list[RunResult]) -> list[str]:
    names: list[str] = []
    for run in runs:
        base = re.sub(r"[^A-Za-z0-9_.-]+", "_", run.label).strip("._") or "run"
        name, i = f"{base}.csv", 2
        while name in names or name == "summary.json":
            name, i = f"{base}_{i}.csv", i + 1
        names.append(name)
    return names


def write_csv(run: RunResult, path: Path) -> Path:
    """Write a run's time series as CSV in the FMI cross-check layout that
    ``fmpy.util.read_csv`` reads: a header line of plain names, ``time`` first, then one
    row per point (columns of :mod:`tdcim_cosim.experiment.run_table`; their units are
    in summary.json)."""
    header, table = run_table.columns(run)
    row = ",".join(["%.10g"] * table.shape[1])  # np.savetxt's text, from Python floats
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(header) + "\n")
        for start in range(0, table.shape[0], CSV_ROWS):  # in bounded memory
            rows = table[start:start + CSV_ROWS].tolist()
            f.write("\n".join([row % tuple(r) for r in rows]) + "\n")
    return path


CSV_ROWS = 50_000
"""Rows of a CSV formatted at once."""
SIDE_BY_SIDE_ROWS = 200_000
"""Rows of all the runs' CSVs from which they are written side by side, by this process
and forked helpers (:func:`tdcim_cosim.outputs.forked.do_all`): each takes about 10 µs a
row, longer than its run took to simulate."""


def _write_csvs(runs: Sequence[RunResult], paths: Sequence[Path]) -> None:
    """:func:`write_csv` of each run, side by side when they are long."""
    tasks = [functools.partial(write_csv, run, path) for run, path in zip(runs, paths,
                                                                           strict=True)]
    rows = [len(run.recording) for run in runs]
    if sum(rows) < SIDE_BY_SIDE_ROWS:
        for task in tasks:
            task()
        return
    from tdcim_cosim.outputs.forked import do_all

    do_all(tasks, rows)


def metric_units(types: Sequence[str]) -> dict[str, list[str]]:
    """The unit of each joint's figure of each metric (deg or mm, N.m or N)."""
    return {name: joint_units(name, types) for name in METRICS}


def write_mat(run: RunResult, path: Path) -> Path:
    """Write a run's time series as a MATLAB 5 .mat file (scipy): one variable per signal,
    shape (m, k) (``time``, ``q_d``, ..., names made valid MATLAB identifiers), and a
    struct ``units`` with the unit of each."""
    from scipy.io import savemat

    data: dict[str, Any] = {}
    units: dict[str, str] = {}
    for sig in run_table.signals(run):
        name = _mat_name(sig.name, data)
        data[name] = sig.values
        units[name] = ", ".join(u or "" for u in sig.column_units()) if isinstance(
            sig.unit, list) else sig.unit or ""
    savemat(path, {**data, "units": units, "label": run.label}, do_compression=True)
    return path


def _mat_name(name: str, taken: dict[str, Any]) -> str:
    base = re.sub(r"\W+", "_", name).strip("_") or "signal"
    base = base if base[0].isalpha() else f"s_{base}"
    candidate, i = base, 2
    while candidate in taken or candidate in ("units", "label"):
        candidate, i = f"{base}_{i}", i + 1
    return candidate


def summary_dict(result: ExperimentResult, csv_names: list[str] | None = None) -> dict[str, Any]:
    """What summary.json holds: the experiment, its setup and one entry per run."""
    e = result.experiment
    runs = []
    for i, run in enumerate(result.runs):
        entry: dict[str, Any] = {"label": run.label, "controller": run.controller,
                                 "params": e.controllers[i].params, "status": run.status,
                                 **run.metrics.as_dict(), "points": len(run.recording),
                                 "executor": run.executor}
        if run.failure is not None:
            entry["failure"] = {"time": run.failure.time, "cause": run.failure.cause}
            if run.failure.contained:
                entry["failure"]["contained"] = True
        if run.notes:
            entry["notes"] = list(run.notes)
        if run.delayed:
            entry["delayed_connections"] = list(run.delayed)
        if run.iterated:
            entry["iterated_connections"] = list(run.iterated)
            entry["loop_iterations_per_step"] = round(run.iterations, 3)
        if csv_names is not None:
            entry["csv"] = csv_names[i]
        entry["units"] = run_table.units(run)  # of the CSV's columns, in their order
        entry["metric_units"] = metric_units(run.joint_types)
        runs.append(entry)
    return {
        "experiment": e.name,
        "description": e.description,
        "source": str(e.source) if e.source is not None else None,
        "status": result.status,
        "plant": {"name": e.plant.label, "fmi_version": e.plant.version if e.plant.builtin
                  else None, "parameters": e.plant.parameters},
        "step": e.step,
        "start_time": e.start_time,
        "duration": e.duration,
        "events": [{"time": t, "joint": j + 1} for t, j in result.events],
        "metric_units": {name: m.unit for name, m in METRICS.items()},
        "runs": runs,
    }
