"""``tdcim-cosim stability``: the paper's sufficient stability condition along the reference."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

from tdcim_cosim.errors import UserError

if TYPE_CHECKING:
    import numpy as np

    from tdcim_cosim.analysis.linear_check import LinearCheck
    from tdcim_cosim.analysis.stability_check import ControllerCheck
    from tdcim_cosim.experiment.schema import Experiment

NAME = "stability"
HELP = ("evaluate Theorem 1 (TDCIM) and ||I - M^-1 Mbar|| < 1 (TDC) along the reference, "
        "with M(q) from the plant FMU; report the worst point; --linear: the exact edge and "
        "margins of the discrete closed loop on the frictionless plant (python-control)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("experiment", type=Path, metavar="EXPERIMENT.yaml")
    parser.add_argument("--interval", type=float, default=0.02, metavar="SECONDS",
                        help="sampling interval along the reference [s] (default 0.02)")
    parser.add_argument("--mass-matrix", nargs="+", metavar="NAME",
                        help="the plant's n*n output variables holding M(q), row-major "
                        "(built-in plants: known)")
    parser.add_argument("--json", type=Path, metavar="FILE",
                        help="also write the result as JSON (refuses to overwrite)")
    parser.add_argument("--linear", action="store_true",
                        help="1-DOF plants: the discrete closed loop of each TDC/TDCIM "
                        "controller on the frictionless plant in z (python-control): its "
                        "stable range of Mbar/M, gain and phase margins, and the closed-form "
                        "edge of the TDE loop alone")
    parser.add_argument("--sensitivity", type=Path, metavar="PNG",
                        help="with --linear: plot the closed-loop frequency response |S| and "
                        "|P S| of the controllers (refuses to overwrite)")
    parser.add_argument("--mbar", type=float, metavar="RATIO",
                        help="with --linear: analyse at this Mbar/M instead of each "
                        "controller's own Mbar")
    parser.add_argument("--strict", action="store_true",
                        help="exit with status 1 when a condition does not hold")


def run(args: argparse.Namespace) -> int:
    if not args.interval > 0:
        raise UserError(f"--interval: expected a positive number of seconds, got {args.interval}")
    if args.json is not None and args.json.exists():
        raise UserError(f"{args.json} exists; choose another --json file")
    from tdcim_cosim.analysis.stability_check import check_experiment
    from tdcim_cosim.experiment.schema import load_experiment

    experiment = load_experiment(args.experiment)
    if args.linear:
        return _run_linear(args, experiment)
    if args.sensitivity is not None or args.mbar is not None:
        raise UserError("--sensitivity and --mbar go with --linear")
    checks = check_experiment(experiment, interval=args.interval, mass_matrix=args.mass_matrix)
    if not checks:
        print(f"{experiment.name}: no TDC or TDCIM controller to check")
        return 0
    for check in checks:
        print(_describe(check))
    if args.json is not None:
        args.json.write_text(json.dumps([_as_dict(c) for c in checks], indent=2) + "\n")
    return 1 if args.strict and not all(c.holds for c in checks) else 0


def _run_linear(args: argparse.Namespace, experiment: Experiment) -> int:
    from tdcim_cosim.analysis.linear_check import check_linear

    if args.mbar is not None and not args.mbar > 0:
        raise UserError(f"--mbar: expected a positive Mbar/M, got {args.mbar}")
    if args.sensitivity is not None and args.sensitivity.exists():
        raise UserError(f"{args.sensitivity} exists; choose another --sensitivity file")
    checks = check_linear(experiment, interval=args.interval, mass_matrix=args.mass_matrix,
                          ratio=args.mbar)
    if not checks:
        print(f"{experiment.name}: no TDC or TDCIM controller to analyse")
        return 0
    for check in checks:
        print(_describe_linear(check))
    if experiment.components:
        names = ", ".join(c.name for c in experiment.components)
        print(f"(the linear loop is the controller on the plant alone: the components "
              f"({names}) are not in it)")
    if args.sensitivity is not None:
        from tdcim_cosim.analysis.linear_plots import plot_sensitivity

        plot_sensitivity([(c.label, c.loop) for c in checks], args.sensitivity,
                         title=f"{experiment.name}: closed-loop frequency response "
                               "(frictionless plant)")
        print(f"wrote {args.sensitivity}")
    if args.json is not None:
        args.json.write_text(json.dumps([_linear_dict(c) for c in checks], indent=2) + "\n")
    return 1 if args.strict and not all(c.stable for c in checks) else 0


def _describe_linear(check: LinearCheck) -> str:
    loop, m = check.loop, check.margins
    low, high = check.stable_range
    verdict = "stable" if check.stable else "UNSTABLE"
    return (f"{check.label:>12}  Mbar/M = {loop.ratio:.6g} (M = {loop.M:g} kg.m2, "
            f"{loop.acceleration}, KD = {loop.KD:g}, KP = {loop.KP:g}, L = {loop.L:g} s): "
            f"{verdict}; stable for {low:.6f} < Mbar/M < {high:.6f}; gain margin "
            f"{m.gain_margin:.4f} (at {m.phase_crossover:.1f} rad/s), "
            f"lower {m.lower_gain_margin:.4g}, "
            f"phase margin {m.phase_margin:.2f} deg (at {m.gain_crossover:.1f} rad/s); "
            f"TDE loop alone: Mbar/M < {check.tde_edge:.6f}")


def _linear_dict(check: LinearCheck) -> dict:
    loop, m = check.loop, check.margins
    return {"label": check.label, "controller": loop.controller, "M": loop.M,
            "Mbar": loop.Mbar, "ratio": loop.ratio, "KD": loop.KD, "KP": loop.KP, "L": loop.L,
            "acceleration": loop.acceleration,
            "filter_time_constant": loop.filter_time_constant, "stable": check.stable,
            "stable_range": list(check.stable_range), "tde_edge": check.tde_edge,
            "gain_margin": m.gain_margin, "lower_gain_margin": m.lower_gain_margin,
            "phase_margin_deg": m.phase_margin, "phase_crossover": m.phase_crossover,
            "gain_crossover": m.gain_crossover}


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
