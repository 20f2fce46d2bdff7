"""``tdcim-cosim sweep``: run the points of an experiment's ``sweep`` section, resumably."""

from __future__ import annotations

import argparse
import logging
import sys
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from tdcim_cosim import __version__
from tdcim_cosim.commands.run import add_process_arguments, with_process_options
from tdcim_cosim.errors import UserError
from tdcim_cosim.machine import usable_cpus

if TYPE_CHECKING:
    from tdcim_cosim.sweep.backends import Backend
    from tdcim_cosim.sweep.engine import PointResult

log = logging.getLogger(__name__)

NAME = "sweep"
MAX_ERRORS = 20  # points in error listed on stderr
HELP = ("run an experiment over the grid/zip/random points of its 'sweep' section (resumable) "
        "and write points.csv, plots and sweep.md")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("experiment", type=Path, metavar="EXPERIMENT.yaml",
                        help="experiment file with a 'sweep' section")
    parser.add_argument("-o", "--outdir", type=Path, metavar="OUTDIR",
                        help="sweep folder (default: results/<experiment name>-sweep); "
                             "rerunning into it computes only the missing points")
    add_backend_arguments(parser)
    add_process_arguments(parser)
    parser.add_argument("--force", action="store_true",
                        help="empty OUTDIR first if it holds anything but this sweep (only a "
                             "folder written by tdcim-cosim)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def add_backend_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that choose where points run (read by :func:`make_backend`)."""
    parser.add_argument("--workers", type=int, metavar="N",
                        help=f"local worker processes (default: {usable_cpus()}, the CPUs "
                             "this process may use)")
    dask = parser.add_mutually_exclusive_group()
    dask.add_argument("--scheduler", metavar="ADDRESS",
                      help="run on an existing Dask cluster (tcp://host:8786)")
    dask.add_argument("--dask-local", type=int, metavar="N",
                      help="run on a local Dask cluster of N worker processes")
    parser.add_argument("--ship-code", action="store_true",
                        help="Dask: send the source of the controller modules named by "
                             "import path to the workers (runs that code there)")


def make_backend(args: argparse.Namespace) -> Backend:
    """The backend asked for on the command line."""
    from tdcim_cosim.sweep.backends import DaskBackend, LocalBackend

    if args.workers is not None and (args.scheduler or args.dask_local):
        raise UserError("--workers is for local processes; with Dask the cluster sets them")
    if args.ship_code and not (args.scheduler or args.dask_local):
        raise UserError("--ship-code is for Dask workers (--scheduler or --dask-local); "
                        "local processes import the controllers as the client does")
    cpus = usable_cpus()
    for option, value in (("--workers", args.workers), ("--dask-local", args.dask_local)):
        if value is None:
            continue
        if value < 1:
            raise UserError(f"{option}: expected at least 1, got {value}")
        if value > cpus:
            warnings.warn(f"{option} {value}: more than the {cpus} CPU{'s' * (cpus > 1)} "
                          f"this process may use; the points run no faster than on {cpus}, "
                          "and each worker holds its own FMU instances in memory",
                          stacklevel=1)
    if args.scheduler:
        return DaskBackend(address=args.scheduler, ship_code=args.ship_code)
    if args.dask_local:
        return DaskBackend(n_workers=args.dask_local, ship_code=args.ship_code)
    return LocalBackend(args.workers or cpus)


def run(args: argparse.Namespace) -> int:
    # options checked, a missing Dask said, before any work; and the workers' imports
    # begin (see LocalBackend, DaskBackend) while this process makes its own, matplotlib's
    # for the figures among them
    backend = make_backend(args)
    from tdcim_cosim.experiment.runner import check_memory
    from tdcim_cosim.interrupts import deferred_interrupt
    from tdcim_cosim.outputs.folders import OutdirLock
    from tdcim_cosim.sweep import linear_edges
    from tdcim_cosim.sweep.engine import EvaluationInterrupted, evaluate
    from tdcim_cosim.sweep.outputs import write_outputs
    from tdcim_cosim.sweep.points import expand, load_sweep, sweep_id
    from tdcim_cosim.sweep.store import claim_outdir
    from tdcim_cosim.sweep.table import point_rows, write_csv

    experiment, spec = load_sweep(args.experiment)
    experiment = with_process_options(experiment, args)
    points = expand(spec)
    outdir = args.outdir or Path("results") / f"{experiment.name}-sweep"
    known = {} if args.force else linear_edges.read(outdir)  # from a run into it before
    with linear_edges.meanwhile(experiment, spec, points, known) as predict:
        identity = {"id": sweep_id(experiment, spec), "experiment": experiment.name,
                    "source": str(args.experiment), "points": len(points),
                    "version": __version__}
        with OutdirLock(outdir, "sweep"):
            resumed = claim_outdir(outdir, identity, force=args.force,
                                   keep=(args.experiment,))
            if resumed and not args.quiet:
                log.info("sweep: resuming %s", outdir)
            start = time.perf_counter()
            interrupted = False
            with backend:
                check_memory(experiment, runs_at_once=max(backend.workers, 1))
                try:
                    results = evaluate(experiment, points, backend=backend, store=outdir,
                                       progress=not args.quiet)
                except EvaluationInterrupted as stop:  # write what was computed, then stop
                    results, interrupted = stop.results, True
                seconds = time.perf_counter() - start
                where = f"{backend.description}; {throughput(results, seconds)}"
            with deferred_interrupt():
                if interrupted:  # the table only: the figures come with the complete sweep
                    write_csv(point_rows(results), outdir / "points.csv")
                    if predict is not None:  # and the linear edges known by now
                        predict.take_sent()
                        linear_edges.keep(outdir, predict, known)
                else:
                    outputs = write_outputs(outdir, experiment, spec, results,
                                            backend=where, predict=predict)
                    if predict is not None:
                        linear_edges.keep(outdir, predict, known)
    _print_contained(results)
    if interrupted:
        done = sum(not r.interrupted for r in results)
        print(f"tdcim-cosim sweep: interrupted; {done} of {len(results)} points done, "
              f"written to {outdir} (rerun to compute the others)", file=sys.stderr)
        return 130
    if not args.quiet:
        _print_summary(results, seconds, outdir, where)
        for lim in outputs.limits:
            print(f"  {lim.label:>8} {lim.acceleration:<20} {_group(lim.group)}bounded up to "
                  f"{_num(lim.bounded)}, unbounded from {_num(lim.unbounded)} "
                  f"(theory {_num(lim.theory)}, linear {_num(lim.linear)})")
    else:
        _print_errors(results)
    return 1 if any(r.status == "error" for r in results) else 0


def _print_contained(results: list[PointResult]) -> None:
    """On stderr: the runs whose FMU crashed or hit a limit, with their point."""
    for r in results:
        for run in r.runs if r.contained else ():
            failure = run.get("failure") or {}
            if failure.get("contained"):
                log.error("  run %r failed at %s: %s", run["label"], r.overrides,
                          failure["cause"])


def throughput(results: list[PointResult], seconds: float) -> str:
    """``12.3 points/s (240 computed in 19.5 s)``: the points computed now per second."""
    computed = sum(not r.reused and r.status != "error" for r in results)
    return (f"{computed / seconds if seconds > 0 else 0.0:.2f} points/s ({computed} "
            f"computed in {seconds:.1f} s)")


def _print_summary(results: list[PointResult], seconds: float, outdir: Path,
                   where: str) -> None:
    counts = {s: sum(r.status == s for r in results) for s in ("ok", "failed", "error")}
    reused = sum(r.reused for r in results)
    print(f"{len(results)} points ({reused} reused, {len(results) - reused} computed) in "
          f"{seconds:.1f} s: {counts['ok']} ok, {counts['failed']} with a failed run, "
          f"{counts['error']} in error")
    print(f"backend: {where}")
    _print_errors(results)
    print(f"results: {outdir}")


def _print_errors(results: list[PointResult]) -> None:
    """On stderr: the points in error (at most MAX_ERRORS)."""
    errors = [r for r in results if r.status == "error"]
    for r in errors[:MAX_ERRORS]:
        log.error("  error at %s: %s", r.overrides, r.error)
    if len(errors) > MAX_ERRORS:
        log.error("  ... and %d more points in error (see sweep.md)", len(errors) - MAX_ERRORS)


def _group(group: dict) -> str:
    shown = {k.rsplit(".", 1)[-1]: v for k, v in group.items()
             if not k.endswith(".acceleration")}
    return "".join(f"{k} = {v}, " for k, v in shown.items())


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.4g}"
