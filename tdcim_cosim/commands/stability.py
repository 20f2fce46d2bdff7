"""``tdcim-cosim stability``: the paper's sufficient stability condition along the reference."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from tdcim_cosim.analysis.stability_check import ControllerCheck, check_experiment
from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment.schema import load_experiment

NAME = "stability"
HELP = ("evaluate Theorem 1 (TDCIM) and ||I - M^-1 Mbar|| < 1 (TDC) along the reference, "
        "with M(q) from the plant FMU; report the worst point")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("experiment", type=Path, metavar="EXPERIMENT.yaml")
    parser.add_argument("--interval", type=float, default=0.02, metavar="SECONDS",
                        help="sampling interval along the reference [s] (default 0.02)")
    parser.add_argument("--mass-matrix", nargs="+", metavar="NAME",
                        help="the plant's n*n output variables holding M(q), row-major "
                        "(built-in plants: known)")
    parser.add_argument("--json", type=Path, metavar="FILE",
                        help="also write the result as JSON (refuses to overwrite)")
    parser.add_argument("--strict", action="store_true",
                        help="exit with status 1 when a condition does not hold")


def run(args: argparse.Namespace) -> int:
    if not args.interval > 0:
        raise UserError(f"--interval: expected a positive number of seconds, got {args.interval}")
    if args.json is not None and args.json.exists():
        raise UserError(f"{args.json} exists; choose another --json file")
    experiment = load_experiment(args.experiment)
    checks = check_experiment(experiment, interval=args.interval, mass_matrix=args.mass_matrix)
    if not checks:
        print(f"{experiment.name}: no TDC or TDCIM controller to check")
        return 0
    for check in checks:
        print(_describe(check))
    if args.json is not None:
        args.json.write_text(json.dumps([_as_dict(c) for c in checks], indent=2) + "\n")
    return 1 if args.strict and not all(c.holds for c in checks) else 0


def _describe(check: ControllerCheck) -> str:
    mbar = ", ".join(f"{v:g}" for v in check.Mbar)
    if check.condition == "theorem1":
        worst = check.report.worst
        what = (f"Theorem 1: max(||A'||, ||B'||) = {check.worst_norm:.4f} at t = "
                f"{check.t_worst:.3f} s (||A'|| = {worst.norm_A:.4f}, ||B'|| = "
                f"{worst.norm_B:.4f}, eig(Omega) = [{_fmt(worst.lambdas)}])")
    else:
        what = f"||I - M^-1 Mbar|| = {check.worst_norm:.4f} at t = {check.t_worst:.3f} s"
    verdict = "holds" if check.holds else "DOES NOT HOLD"
    return f"{check.label:>12}  Mbar = [{mbar}]  {what}  -> {verdict}"


def _fmt(values: np.ndarray) -> str:
    return ", ".join(f"{v:.4f}" for v in values)


def _as_dict(check: ControllerCheck) -> dict:
    return {
        "label": check.label, "condition": check.condition, "Mbar": check.Mbar.tolist(),
        "holds": check.holds, "worst_norm": check.worst_norm, "t_worst": check.t_worst,
        "times": check.report.times.tolist(),
        "norm_A": [p.norm_A for p in check.report.points],
        "norm_B": [p.norm_B for p in check.report.points],
        "norm_tdc": [p.norm_tdc for p in check.report.points],
    }
