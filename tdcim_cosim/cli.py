"""Command line ``tdcim-cosim``: one sub-command per module in :mod:`tdcim_cosim.commands`.

Each command module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and
``run(args) -> int``; at module level it imports only what its arguments need, and the
heavy modules (fmpy, scipy, matplotlib, the runner) inside ``run``, so that ``--help``
and ``list`` start fast (``benchmarks/bench_cli_start.py``). Errors meant for the user
are :class:`tdcim_cosim.errors.UserError` and are printed as one line, without a
traceback. Diagnostics go through :mod:`logging` (logger ``tdcim_cosim``) to stderr:
``-v`` shows debug messages, ``-q`` only warnings and errors; ``--fmu-log`` turns on the
FMUs' own logging (``loggingOn``; ``--fmu-log-categories`` for only some categories),
shown under the logger ``tdcim_cosim.fmu``.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import logging
import os
import pkgutil
import sys
import warnings

from tdcim_cosim import __version__, commands
from tdcim_cosim.errors import UserError
from tdcim_cosim.interrupts import terminate_as_interrupt
from tdcim_cosim.master.fmu_log import FMU_LOG_ENV, FMU_LOGGER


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
    verbosity = parser.add_mutually_exclusive_group()
    verbosity.add_argument("-v", "--verbose", dest="log_verbose", action="store_true",
                           help="show debug messages")
    verbosity.add_argument("-q", "--quiet", dest="log_quiet", action="store_true",
                           help="only warnings and errors (and a command's own -q)")
    parser.add_argument("--fmu-log", action="store_true",
                        help="turn on the FMUs' own logging (loggingOn) for the runs of "
                        "this process and show their messages (logger tdcim_cosim.fmu)")
    parser.add_argument("--fmu-log-categories", metavar="CATEGORIES",
                        help="with --fmu-log implied: only these comma-separated log "
                        "categories of the FMUs' modelDescription (e.g. logCalls,"
                        "logStatusError), through fmi2/fmi3SetDebugLogging")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in _command_modules():
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def _warning_printer(command: str):
    """Warnings as one line ``tdcim-cosim COMMAND: warning: ...``, without Python's
    ``file.py:line: Category:`` prefix and source line."""
    def show(message, category, filename, lineno, file=None, line=None) -> None:
        print(f"tdcim-cosim {command}: warning: {message}", file=file or sys.stderr)

    return show


class _Stderr(logging.StreamHandler):
    """A handler writing to whatever ``sys.stderr`` is when a message is emitted."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:
        pass


def configure_logging(*, verbose: bool = False, quiet: bool = False,
                      fmu_log: str | None = None) -> None:
    """Messages of the ``tdcim_cosim`` loggers to stderr: INFO and above by default,
    DEBUG with ``verbose``, WARNING with ``quiet``; the FMUs' messages when ``fmu_log``
    (``'all'`` or comma-separated categories) is given."""
    root = logging.getLogger("tdcim_cosim")
    if not any(isinstance(h, _Stderr) for h in root.handlers):
        handler = _Stderr()
        handler.setFormatter(logging.Formatter("%(message)s"))
        root.addHandler(handler)
    root.setLevel(logging.DEBUG if verbose else logging.WARNING if quiet else logging.INFO)
    root.propagate = False
    if fmu_log:
        os.environ[FMU_LOG_ENV] = fmu_log
        logging.getLogger(FMU_LOGGER).setLevel(logging.DEBUG)


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:  # while importing the commands
        print("tdcim-cosim: interrupted", file=sys.stderr)
        return 130
    warnings.showwarning = _warning_printer(args.command)
    fmu_log = args.fmu_log_categories or ("all" if args.fmu_log else None)
    configure_logging(verbose=args.log_verbose, quiet=args.log_quiet, fmu_log=fmu_log)
    if args.log_quiet and hasattr(args, "quiet"):
        args.quiet = True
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


def entry() -> None:
    """The ``tdcim-cosim`` program: :func:`main`, then exit without the collector's last
    passes over every object left (0.2-0.3 s once matplotlib is loaded; ``gc.freeze``
    keeps them from it, the memory goes back with the process; atexit handlers run)."""
    status = main()
    gc.freeze()
    sys.exit(status)


if __name__ == "__main__":
    entry()
