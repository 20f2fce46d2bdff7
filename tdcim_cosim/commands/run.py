"""``tdcim-cosim run``: run an experiment file and write its results folder."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm

from tdcim_cosim.experiment.runner import ExperimentResult, run_experiment
from tdcim_cosim.experiment.schema import load_experiment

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
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress bar and no per-run lines")


def run(args: argparse.Namespace) -> int:
    experiment = load_experiment(args.experiment)
    outdir = args.outdir or Path("results") / experiment.name
    total = experiment.n_steps * len(experiment.controllers)
    with tqdm(total=total, unit="step", desc=experiment.name, file=sys.stderr, leave=False,
              disable=args.quiet or not sys.stderr.isatty()) as bar:
        result = run_experiment(experiment, outdir, force=args.force, progress=bar.update)
    if not args.quiet:
        _print_runs(result)
    return _exit_status(result)


def _print_runs(result: ExperimentResult) -> None:
    for run in result.runs:
        errors = ", ".join(f"{e:.4g}" for e in run.metrics.max_abs_error_deg)
        times = ", ".join(f"{t:.3f}" for t in run.metrics.t_max_error)
        print(f"{run.label:>12}  {run.status:<11}  max |e| = [{errors}] deg at t = [{times}] s")
    print(f"results: {result.outdir}")


def _exit_status(result: ExperimentResult) -> int:
    stopped = [r for r in result.runs if r.failure is not None]
    if not stopped:
        return 0
    run = stopped[0]
    print(f"tdcim-cosim run: run {run.label!r} {run.status} at t = {run.failure.time:.6g} s: "
          f"{run.failure.cause} (recorded data written to {result.outdir})", file=sys.stderr)
    return 130 if result.status == "interrupted" else 1
