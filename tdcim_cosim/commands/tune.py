"""``tdcim-cosim tune``: grid search of each controller's diagonal Mbar (paper Table III)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tdcim_cosim import __version__
from tdcim_cosim.commands.run import add_process_arguments, with_process_options
from tdcim_cosim.commands.sweep import add_backend_arguments, make_backend
from tdcim_cosim.errors import UserError

NAME = "tune"
HELP = ("tune each controller's diagonal Mbar to minimise the maximum tracking errors "
        "(grid search on the sweep engine; resumable); write the landscape and, with "
        "--write-experiment, a new experiment file")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("experiment", type=Path, metavar="EXPERIMENT.yaml")
    parser.add_argument("-o", "--outdir", type=Path, metavar="OUTDIR",
                        help="tuning folder (default: results/<experiment name>-tune); "
                             "rerunning into it reuses the computed points")
    parser.add_argument("--controllers", nargs="+", metavar="LABEL",
                        help="labels of the controllers to tune (default: all with an Mbar)")
    parser.add_argument("--grid", type=int, default=9, metavar="N",
                        help="values per joint in each grid (default 9)")
    parser.add_argument("--span", type=float, nargs=2, default=(0.0625, 2.0),
                        metavar=("LOW", "HIGH"),
                        help="coarse grid from LOW to HIGH times each joint's inertia M_ii "
                             "(mean along the reference; default 0.0625 2)")
    parser.add_argument("--no-refine", action="store_true",
                        help="skip the finer grid around the best coarse point")
    parser.add_argument("--max-chattering", type=float, default=2.0, metavar="X",
                        help="largest admissible torque chattering index: total variation "
                             "of the torque over that of its 20 ms moving average (default 2)")
    parser.add_argument("--write-experiment", type=Path, metavar="NEW.yaml",
                        help="write a copy of the experiment with the tuned Mbar")
    add_backend_arguments(parser)
    add_process_arguments(parser)
    parser.add_argument("--force", action="store_true",
                        help="start afresh (empties OUTDIR, even of this tuning) and "
                             "replace NEW.yaml")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from tdcim_cosim.analysis.tuning import tune
    from tdcim_cosim.analysis.tuning_outputs import (
        rounded,
        write_tune_outputs,
        write_tuned_experiment,
    )
    from tdcim_cosim.experiment.schema import load_experiment
    from tdcim_cosim.outputs.folders import OutdirLock
    from tdcim_cosim.sweep.points import point_key
    from tdcim_cosim.sweep.store import claim_outdir

    if args.write_experiment is not None and args.write_experiment.exists() and not args.force:
        raise UserError(f"{args.write_experiment} exists; use --force to replace it")
    backend = make_backend(args)  # a missing Dask is said before any work
    experiment = with_process_options(load_experiment(args.experiment), args)
    outdir = args.outdir or Path("results") / f"{experiment.name}-tune"
    settings = {"grid": args.grid, "span": list(args.span), "refine": not args.no_refine,
                "max_chattering": args.max_chattering, "controllers": args.controllers}
    identity = {"id": f"tune-{point_key(experiment)}", "experiment": experiment.name,
                "source": str(args.experiment), "version": __version__}
    with OutdirLock(outdir, "tune"):
        claim_outdir(outdir, identity, force=args.force, kind="tune", keep=(args.experiment,))
        with backend:
            results = tune(experiment, labels=args.controllers, grid=args.grid,
                           span=tuple(args.span), refine=not args.no_refine,
                           max_chattering=args.max_chattering, backend=backend,
                           store=outdir, progress=not args.quiet)
        write_tune_outputs(outdir, experiment, results, settings=settings)
    for r in results:
        print(f"{r.label:>12}  best Mbar = {rounded(r.best_Mbar)}  "
              f"sum of max |e| = {r.best_objective:.4g} deg  (start {r.start_Mbar.tolist()})")
    print(f"results: {outdir}")
    if args.write_experiment is not None:
        path = write_tuned_experiment(args.experiment, args.write_experiment, results,
                                      force=args.force)
        print(f"tuned experiment: {path}")
    failed = [r.label for r in results if not r.best_objective < float("inf")]
    if failed:
        print(f"tdcim-cosim tune: no admissible Mbar found for {failed}", file=sys.stderr)
        return 1
    return 0
