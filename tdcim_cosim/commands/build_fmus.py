"""``tdcim-cosim build-fmus``: write the built-in FMUs as distributable .fmu files."""

from __future__ import annotations

import argparse
from pathlib import Path

from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment import fmubuild

NAME = "build-fmus"
HELP = ("build the built-in FMUs (plants, drive, controllers TDC, TDCIM, PD, PID) from "
        "their C sources into DIR/<2.0|3.0>/<NAME>.fmu")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "names", nargs="*", metavar="NAME",
        help=f"models to build (default: all of {', '.join(fmubuild.BUILTIN_FMUS)})",
    )
    parser.add_argument(
        "--fmi-version", type=int, choices=fmubuild.FMI_VERSIONS, action="append",
        help="FMI version to build, may be repeated (default: 2 and 3)",
    )
    parser.add_argument(
        "--out", type=Path, default=Path("fmus-dist"), metavar="DIR",
        help="output folder (default: ./fmus-dist)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite existing .fmu files")


def run(args: argparse.Namespace) -> int:
    try:
        written = fmubuild.build_fmus(
            args.out,
            fmi_versions=args.fmi_version or fmubuild.FMI_VERSIONS,
            names=args.names or None,
            overwrite=args.force,
        )
    except FileExistsError as err:
        raise UserError(f"{err.filename} exists; use --force to overwrite") from err
    for path in written:
        print(path)
    return 0
