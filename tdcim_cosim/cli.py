"""Command line ``tdcim-cosim``: one sub-command per module in :mod:`tdcim_cosim.commands`.

Each command module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and
``run(args) -> int``. Errors meant for the user are :class:`tdcim_cosim.errors.UserError`
and are printed as one line, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from tdcim_cosim import __version__, commands
from tdcim_cosim.errors import UserError
from tdcim_cosim.interrupts import terminate_as_interrupt


def _command_modules() -> list:
    names = sorted(m.name for m in pkgutil.iter_modules(commands.__path__))
    return [importlib.import_module(f"{commands.__name__}.{n}") for n in names]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tdcim-cosim",
        description="FMI co-simulation of time-delay control (TDC) and TDC with internal model "
                    "(TDCIM) on robot plants with joint friction.",
        epilog="Start with: tdcim-cosim run experiments/paper_1dof_coulomb.yaml")
    parser.add_argument("--version", action="version", version=f"tdcim-cosim {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in _command_modules():
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:  # while importing the commands
        print("tdcim-cosim: interrupted", file=sys.stderr)
        return 130
    try:
        with terminate_as_interrupt():  # SIGTERM stops a command as Ctrl-C does
            return int(args._run(args) or 0)
    except UserError as err:
        print(f"tdcim-cosim {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"tdcim-cosim {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a reader that stopped (| head)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no flush error
        return 1


if __name__ == "__main__":
    sys.exit(main())
