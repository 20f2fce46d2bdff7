"""Exceptions that carry a message meant for the user."""

from __future__ import annotations

import reprlib
import textwrap

_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 80
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 6
_REPR.maxlevel = 3


def short_repr(value: object) -> str:
    """``repr(value)`` cut to a bounded length (at most a few hundred characters, however
    large or deeply nested the value), for messages that quote user input."""
    text = _REPR.repr(value)
    return text if len(text) <= 300 else text[:297] + "..."


def describe(err: BaseException, limit: int | None = None) -> str:
    """An error as ``ExceptionType: message``; the message shortened to ``limit``
    characters (whitespace collapsed, ``...`` at the cut) when one is given."""
    message = str(err) if limit is None else textwrap.shorten(str(err), limit,
                                                              placeholder="...")
    return f"{type(err).__name__}: {message}"


class UserError(Exception):
    """Bad input from the user (file, key, variable): the CLI prints it as one line."""


class ExperimentError(UserError):
    """An experiment file is invalid; the message names the file and the key path."""


class FMUError(UserError):
    """An FMU cannot be used (missing, invalid, no binary, bad mapping); names the FMU."""


class BuildError(UserError):
    """Building an FMU from its C sources failed; says what to install or what failed."""


class SimulationError(Exception):
    """A simulation stopped: FMU error status or divergence. Carries time and cause."""

    def __init__(self, message: str, *, time: float | None = None, cause: str = "") -> None:
        super().__init__(message)
        self.time = time
        self.cause = cause or message


class BlockError(SimulationError):
    """A block's code (a controller or a reference trajectory) raised or returned values
    of the wrong shape during a run; the cause names the block, the class and where."""
