"""``tdcim-cosim export``: an experiment's system for one controller as an SSP package."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "export"
HELP = ("write the system of an experiment with one controller (plant, components, the "
        "reference as a table FMU, the controller FMU) as an SSP 1.0 package")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("experiment", type=Path, metavar="EXPERIMENT.yaml")
    parser.add_argument("--label", required=True,
                        help="the controller to export (its label in the experiment)")
    parser.add_argument("--ssp", type=Path, required=True, metavar="OUT.ssp",
                        help="the package to write")
    parser.add_argument("--fmi-version", type=int, choices=(2, 3), default=None,
                        help="FMI version of the built-in FMUs (default: the plant's)")
    parser.add_argument("--force", action="store_true", help="replace an existing package")


def run(args: argparse.Namespace) -> int:
    from tdcim_cosim.experiment.schema import load_experiment
    from tdcim_cosim.experiment.ssp_export import export_ssp

    experiment = load_experiment(args.experiment)
    out = export_ssp(experiment, args.label, args.ssp, fmi_version=args.fmi_version,
                     force=args.force)
    print(out)
    return 0
