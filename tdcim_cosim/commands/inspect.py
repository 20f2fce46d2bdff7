"""``tdcim-cosim inspect``: what an FMU offers, and a port-mapping skeleton for it."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "inspect"
HELP = ("show an FMU's FMI version, interfaces, platforms, capabilities, variables (with "
        "units) and validation problems, without instantiating it")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("fmu", type=Path, metavar="FMU", help="the .fmu file")
    parser.add_argument("--mapping", action="store_true",
                        help="print a plant section with a guessed port mapping (YAML)")


def run(args: argparse.Namespace) -> int:
    from tdcim_cosim.master.inspection import format_info, inspect_fmu, mapping_skeleton

    info = inspect_fmu(args.fmu)
    print(mapping_skeleton(info) if args.mapping else format_info(info))
    return 0
