"""``tdcim-cosim sweep``: run the points of an experiment's ``sweep`` section, resumably."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from tdcim_cosim import __version__
from tdcim_cosim.commands.run import add_process_arguments, with_process_options
from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment.runner import check_memory
from tdcim_cosim.interrupts import deferred_interrupt
from tdcim_cosim.outputs.folders import OutdirLock
from tdcim_cosim.sweep.backends import Backend, DaskBackend, LocalBackend
from tdcim_cosim.sweep.engine import EvaluationInterrupted, PointResult, evaluate
from tdcim_cosim.sweep.outputs import write_outputs
from tdcim_cosim.sweep.points import expand, load_sweep, sweep_id
from tdcim_cosim.sweep.store import claim_outdir
from tdcim_cosim.sweep.table import point_rows, write_csv

NAME = "sweep"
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
                        help=f"local worker processes (default: {os.cpu_count()}, the cores)")
    dask = parser.add_mutually_exclusive_group()
    dask.add_argument("--scheduler", metavar="ADDRESS",
                      help="run on an existing Dask cluster (tcp://host:8786)")
    dask.add_argument("--dask-local", type=int, metavar="N",
                      help="run on a local Dask cluster of N worker processes")


def make_backend(args: argparse.Namespace) -> Backend:
    """The backend asked for on the command line."""
    if args.workers is not None and (args.scheduler or args.dask_local):
        raise UserError("--workers is for local processes; with Dask the cluster sets them")
    for option, value in (("--workers", args.workers), ("--dask-local", args.dask_local)):
        if value is not None and value < 1:
            raise UserError(f"{option}: expected at least 1, got {value}")
    if args.scheduler:
        return DaskBackend(address=args.scheduler)
    if args.dask_local:
        return DaskBackend(n_workers=args.dask_local)
    return LocalBackend(args.workers or os.cpu_count() or 1)


def run(args: argparse.Namespace) -> int:
    experiment, spec = load_sweep(args.experiment)
    experiment = with_process_options(experiment, args)
    points = expand(spec)
    outdir = args.outdir or Path("results") / f"{experiment.name}-sweep"
    identity = {"id": sweep_id(experiment, spec), "experiment": experiment.name,
                "source": str(args.experiment), "points": len(points), "version": __version__}
    with OutdirLock(outdir, "sweep"):
        resumed = claim_outdir(outdir, identity, force=args.force, keep=(args.experiment,))
        if resumed and not args.quiet:
            print(f"sweep: resuming {outdir}", file=sys.stderr)
        start = time.perf_counter()
        interrupted = False
        with make_backend(args) as backend:
            check_memory(experiment, runs_at_once=max(backend.workers, 1))
            try:
                results = evaluate(experiment, points, backend=backend, store=outdir,
                                   progress=not args.quiet)
            except EvaluationInterrupted as stop:  # write what was computed, then stop
                results, interrupted = stop.results, True
            where = repr(backend)
        with deferred_interrupt():
            if interrupted:  # the table only: the figures come with the complete sweep
                write_csv(point_rows(results), outdir / "points.csv")
            else:
                outputs = write_outputs(outdir, experiment, spec, results, backend=where)
    _print_problems(results)
    if not args.quiet and not interrupted:
        _print_summary(results, time.perf_counter() - start, outdir)
        for lim in outputs.limits:
            print(f"  {lim.label:>8} {lim.acceleration:<20} {_group(lim.group)}bounded up to "
                  f"{_num(lim.bounded)}, unbounded from {_num(lim.unbounded)} "
                  f"(theory {_num(lim.theory)})")
    if interrupted:
        done = sum(not r.interrupted for r in results)
        print(f"tdcim-cosim sweep: interrupted; {done} of {len(results)} points done, "
              f"written to {outdir} (rerun to compute the others)", file=sys.stderr)
        return 130
    return 1 if any(r.status == "error" for r in results) else 0


def _print_problems(results: list[PointResult]) -> None:
    """On stderr: the points in error and those whose FMU crashed or hit a limit."""
    for r in results:
        if r.status == "error" and not r.interrupted:
            print(f"  error at {r.overrides}: {r.error}", file=sys.stderr)
        for run in r.runs if r.contained else ():
            failure = run.get("failure") or {}
            if failure.get("contained"):
                print(f"  run {run['label']!r} failed at {r.overrides}: {failure['cause']}",
                      file=sys.stderr)


def _print_summary(results: list[PointResult], seconds: float, outdir: Path) -> None:
    counts = {s: sum(r.status == s for r in results) for s in ("ok", "failed", "error")}
    reused = sum(r.reused for r in results)
    print(f"{len(results)} points ({reused} reused, {len(results) - reused} computed) in "
          f"{seconds:.1f} s: {counts['ok']} ok, {counts['failed']} with a failed run, "
          f"{counts['error']} in error")
    print(f"results: {outdir}")


def _group(group: dict) -> str:
    shown = {k.rsplit(".", 1)[-1]: v for k, v in group.items()
             if not k.endswith(".acceleration")}
    return "".join(f"{k} = {v}, " for k, v in shown.items())


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.4g}"
