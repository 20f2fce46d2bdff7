"""``tdcim-cosim run``: run an experiment file and write its results folder."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tdcim_cosim.experiment.runner import ExperimentResult
    from tdcim_cosim.experiment.schema import Experiment
    from tdcim_cosim.outputs.forked import Standby

NAME = "run"
HELP = ("run an experiment (every controller on the plant) and write CSVs, summary.json, "
        "plots and report.md")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("experiment", type=Path, metavar="EXPERIMENT.yaml",
                        help="experiment file (see 'tdcim-cosim list' for the shipped ones)")
    parser.add_argument("-o", "--outdir", type=Path, metavar="OUTDIR",
                        help="results folder (default: results/<experiment name>)")
    parser.add_argument("--force", action="store_true",
                        help="replace the results folder if it exists (only a folder written by "
                             "tdcim-cosim)")
    add_process_arguments(parser)
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress bar and no per-run lines")


def add_process_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that override the experiment's ``process`` section."""
    parser.add_argument("--timeout", type=_seconds, metavar="S",
                        help="wall-clock limit of each run [s] (experiment: process.timeout)")
    parser.add_argument("--call-timeout", type=_seconds, metavar="S",
                        help="limit of a single FMI call [s] (default 30; experiment: "
                             "process.call_timeout)")
    parser.add_argument("--no-isolation", action="store_true",
                        help="run the FMUs in this process (no crash containment, limits "
                             "or hard Ctrl-C; for debuggers and profilers)")


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return value


def with_process_options(experiment: Experiment, args: argparse.Namespace) -> Experiment:
    """``experiment`` with its ``process`` section changed as the options say."""
    changes = {}
    if args.timeout is not None:
        changes["timeout"] = args.timeout
    if args.call_timeout is not None:
        changes["call_timeout"] = args.call_timeout
    if args.no_isolation:
        changes["isolated"] = False
    if not changes:
        return experiment
    changed = experiment.model_copy(update={
        "process": experiment.process.model_copy(update=changes)})
    changed._source = experiment.source
    return changed


def run(args: argparse.Namespace) -> int:
    from tdcim_cosim.outputs import preload

    # forked first: it imports matplotlib while this process imports the runner
    with preload.standby() as plotter:
        return _run(args, plotter)


def _run(args: argparse.Namespace, plotter: Standby) -> int:
    from tdcim_cosim.experiment.runner import check_memory, run_experiment
    from tdcim_cosim.experiment.schema import load_experiment
    from tdcim_cosim.outputs.folders import OutdirLock
    from tdcim_cosim.outputs.results import check_outdir, write_results

    experiment = with_process_options(load_experiment(args.experiment), args)
    if not experiment.outputs.plots:
        plotter.close()
    outdir = args.outdir or Path("results") / experiment.name
    # refused before spending time on the runs; locked until written
    check_outdir(outdir, force=args.force, experiment_file=args.experiment)
    need = check_memory(experiment)
    if not args.quiet:
        print(f"memory: {len(experiment.controllers)} run(s) recording {need} each")
    with OutdirLock(outdir, "run"):
        with _progress_bar(experiment, args.quiet) as update:
            result = run_experiment(experiment, progress=update)
        write_results(result, outdir, force=args.force)
    if not args.quiet:
        _print_runs(result, outdir)
    return _exit_status(result, outdir)


@contextmanager
def _progress_bar(experiment: Experiment, quiet: bool) -> Iterator[Callable | None]:
    """A tqdm bar's ``update`` on a terminal, else None (and tqdm not imported)."""
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from tdcim_cosim.progress import Bar

    total = experiment.n_steps * len(experiment.controllers)
    with Bar(total=total, unit="step", desc=experiment.name, file=sys.stderr,
             leave=False) as bar:
        yield bar.update


def _print_runs(result: ExperimentResult, outdir: Path) -> None:
    from tdcim_cosim.experiment.joints import shown

    for run in result.runs:
        units = shown(run.joint_types)[0]
        unit = units[0] if len(set(units)) == 1 else None
        errors = ", ".join(f"{e:.4g}" + ("" if unit else f" {u}")
                           for e, u in zip(run.metrics.max_abs_error_deg, units, strict=True))
        times = ", ".join(f"{t:.3f}" for t in run.metrics.t_max_error)
        suffix = f" {unit}" if unit else ""
        print(f"{run.label:>12}  {run.status:<11}  max |e| = [{errors}]{suffix} at t = "
              f"[{times}] s")
    print(f"results: {outdir}")


def _exit_status(result: ExperimentResult, outdir: Path) -> int:
    stopped = [r for r in result.runs if r.failure is not None]
    if not stopped:
        return 0
    run = stopped[0]
    print(f"tdcim-cosim run: run {run.label!r} {run.status} at t = {run.failure.time:.6g} s: "
          f"{run.failure.cause} (recorded data written to {outdir})", file=sys.stderr)
    return 130 if result.status == "interrupted" else 1
