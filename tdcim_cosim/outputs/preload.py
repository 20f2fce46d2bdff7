"""The plotting modules (matplotlib, 0.3 s) imported while the simulation runs.

:func:`during_runs` asks for the import in a background thread of this process as soon as
it has forked the child that runs the simulation (:mod:`tdcim_cosim.experiment.isolation`):
from then on this process only waits for the child (in ``select``, without the GIL), so the
import costs no time of its own. Never while a fork is under way: a child forked from a
process that is importing would inherit the import's locks, so each fork first waits for
the import to end (``os.register_at_fork``); the first fork after :func:`during_runs`
starts it. Whoever needs the modules imports them as usual (Python's import lock makes
that wait for the thread); an import that fails in the thread fails again there.
"""

from __future__ import annotations

import os
import threading

MODULES = ("tdcim_cosim.outputs.plots",)

_thread: threading.Thread | None = None
_wanted = False


def during_runs() -> None:
    """Import :data:`MODULES` in a thread after this process's next fork (once)."""
    global _wanted
    _wanted = _thread is None and hasattr(os, "register_at_fork")


def _before_fork() -> None:
    if _thread is not None and _thread.is_alive():
        _thread.join()


def _after_fork_in_parent() -> None:
    global _thread, _wanted
    if _wanted:
        _wanted = False
        _thread = threading.Thread(target=_import, name="tdcim-cosim-preload")
        _thread.start()


def _import() -> None:
    import importlib

    for name in MODULES:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001,S112 -- imported (and raised) again where needed
            continue


if hasattr(os, "register_at_fork"):
    os.register_at_fork(before=_before_fork, after_in_parent=_after_fork_in_parent)
