"""``tdcim-cosim probe``: inertia, friction and delay of a plant, from its FMU alone."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "probe"
HELP = ("identify what TDC needs to know about the plant before choosing Mbar, from short "
        "open-loop runs of its FMU at the reference's start: inertia M(q0), break-away "
        "and Coulomb torques, input-to-output delay; print a table, write probe.json "
        "(used by tune and stability when the plant publishes no M(q))")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("experiment", type=Path, metavar="EXPERIMENT.yaml")
    parser.add_argument("-o", "--output", type=Path, metavar="PROBE.json",
                        help="where to write (default results/<experiment name>-probe/"
                             "probe.json, where tune and stability look for it)")
    parser.add_argument("--max-torque", type=float, default=100.0, metavar="N.m",
                        help="largest torque of the break-away ramps (default 100)")


def run(args: argparse.Namespace) -> int:
    from tdcim_cosim.analysis.probe import default_probe_path, format_probe, probe_plant
    from tdcim_cosim.experiment.schema import load_experiment

    experiment = load_experiment(args.experiment)
    result = probe_plant(experiment, max_torque=args.max_torque)
    path = result.write(args.output or default_probe_path(experiment))
    print(format_probe(result, experiment.plant.n))
    print(f"written: {path}")
    return 0
