"""The FMUs' own logging: whether slaves are instantiated with ``loggingOn`` and which log
categories they enable, and where their messages go.

A debugging switch for the whole process (and the worker processes it starts), read from
the environment variable ``TDCIM_COSIM_FMU_LOG`` when a slave is instantiated: unset or
empty = off; ``all`` = ``loggingOn`` with the FMU's default categories; otherwise a
comma-separated list of categories passed to ``fmi2SetDebugLogging`` /
``fmi3SetDebugLogging``. ``tdcim-cosim --fmu-log[=CATEGORIES]`` sets it. Every message an
FMU logs goes to the :mod:`logging` logger ``tdcim_cosim.fmu`` at level DEBUG, whatever
its status (which the message names): an FMU's error already reaches the user in the
exception the slave raises, with its last messages, so it is not logged twice by default.
"""

from __future__ import annotations

import logging
import os

FMU_LOG_ENV = "TDCIM_COSIM_FMU_LOG"
FMU_LOGGER = "tdcim_cosim.fmu"
logger = logging.getLogger(FMU_LOGGER)


def fmu_log_setting() -> tuple[bool, list[str]]:
    """(loggingOn, categories) from ``TDCIM_COSIM_FMU_LOG``; categories empty = the FMU's
    default set."""
    value = os.environ.get(FMU_LOG_ENV, "").strip()
    if not value or value.lower() in ("0", "off", "false", "no"):
        return False, []
    if value.lower() in ("1", "all", "on", "true", "yes"):
        return True, []
    return True, [c.strip() for c in value.split(",") if c.strip()]


def emit(instance: str, status_name: str, category: str, text: str) -> None:
    """Pass one FMU log message to the ``tdcim_cosim.fmu`` logger."""
    if logger.isEnabledFor(logging.DEBUG):
        logger.debug("FMU %s [%s] %s: %s", instance, status_name, category, text)
