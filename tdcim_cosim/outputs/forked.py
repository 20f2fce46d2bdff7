"""Independent tasks (the figures of a results folder) shared out between this process and
forked helper processes, one per further CPU, so that they are done side by side.

Each task is done once and its result (small, picklable: the file written) comes back in
order. A helper does its share, then sends back the results of the tasks it finished and
their warnings (issued again here, as if the tasks had run here); a task it did not
finish (it raised, the helper crashed, was killed or did not answer in time) is done
again here, so that it fails here as it would without helpers, with its own error and
traceback. Ctrl-C reaches the helpers too (same process group); whatever way this
process leaves, its helpers are killed and reaped first (no zombie), and a helper dies
with this process (``PR_SET_PDEATHSIG``).
"""

from __future__ import annotations

import contextlib
import gc
import os
import pickle
import select
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

from tdcim_cosim.experiment.isolation import die_with, kill_process, reap_process
from tdcim_cosim.interrupts import deferred_interrupt

R = TypeVar("R")

PATIENCE = 30.0
"""Seconds a helper may take beyond this process's own share before its tasks are done
here instead (a helper that hangs)."""


@dataclass
class _Helper:
    pid: int
    pipe: int  # read end: the pickled {task index: (result, warnings)} of what it did


def do_all(tasks: Sequence[Callable[[], R]], costs: Sequence[float]) -> list[R]:
    """``[task() for task in tasks]``, the tasks shared out by their ``costs`` (relative
    times) between this process and forked helpers (none where fork is not available,
    one CPU or one task)."""
    groups = _groups(costs, min(len(tasks), _cpus()) if hasattr(os, "fork") else 1) or [[]]
    results: dict[int, R] = {}
    helpers: list[_Helper] = []
    try:
        for group in groups[1:]:
            with deferred_interrupt():  # a helper forked is a helper ended
                helper = _fork(tasks, group)
            if helper is None:  # no fork (no memory, no process left): done here
                break
            helpers.append(helper)
        start = time.monotonic()
        results.update((i, tasks[i]()) for i in groups[0])
        patience = PATIENCE + 10 * (time.monotonic() - start)
        for helper in helpers:
            for i, (value, caught) in _collect(helper, patience).items():
                results[i] = value
                for message, category in caught:  # the helper's warnings, issued here
                    warnings.warn(message, category, stacklevel=2)
    finally:
        for helper in helpers:
            _end(helper)
    return [results[i] if i in results else tasks[i]() for i in range(len(tasks))]


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _groups(costs: Sequence[float], n: int) -> list[list[int]]:
    """Task indices in ``n`` groups of about equal cost (the costliest first, each to the
    group with the least so far); no empty group; each group in task order."""
    groups: list[list[int]] = [[] for _ in range(max(1, n))]
    totals = [0.0] * len(groups)
    for i in sorted(range(len(costs)), key=lambda i: -costs[i]):
        g = totals.index(min(totals))
        groups[g].append(i)
        totals[g] += costs[i]
    return [sorted(g) for g in groups if g]


def _fork(tasks: Sequence[Callable[[], R]], group: list[int]) -> _Helper | None:
    """A helper doing ``group``, None if none could be forked."""
    for stream in (sys.stdout, sys.stderr):  # nothing buffered is written twice
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        read, write = os.pipe()
    except OSError:
        return None
    gc.freeze()  # the helper's collector leaves the inherited objects (and pages) alone
    try:
        pid = os.fork()
    except OSError:
        pid = -1
    if pid == 0:  # the helper: never returns
        os.close(read)
        _serve(tasks, group, write)
    gc.unfreeze()
    os.close(write)
    if pid < 0:
        os.close(read)
        return None
    return _Helper(pid, read)


def _serve(tasks: Sequence[Callable[[], R]], group: list[int], pipe: int) -> None:
    try:
        die_with(os.getppid())
        done = {}
        for i in group:
            with warnings.catch_warnings(record=True) as caught:
                try:
                    value = tasks[i]()
                except BaseException:  # noqa: BLE001 -- done again (and raised) by the parent
                    break
            done[i] = (value, [(w.message, w.category) for w in caught])
        data = _pickled(done)
        while data:
            data = data[os.write(pipe, data):]
    finally:
        os._exit(0)  # no atexit handler, no flush of the parent's buffers


def _pickled(done: dict) -> bytes:
    """``done`` pickled; warnings that do not pickle as their text."""
    try:
        return pickle.dumps(done)
    except Exception:  # noqa: BLE001 -- a warning's message or category
        return pickle.dumps({i: (value, [(str(m), UserWarning) for m, _ in caught])
                             for i, (value, caught) in done.items()})


def _collect(helper: _Helper, patience: float) -> dict:
    """The results the helper sent, {} if it sent none within ``patience`` s."""
    parts, deadline = [], time.monotonic() + patience
    try:
        while select.select([helper.pipe], [], [], max(0.0, deadline - time.monotonic()))[0]:
            part = os.read(helper.pipe, 1 << 16)
            if not part:
                return pickle.loads(b"".join(parts))
            parts.append(part)
    except (OSError, pickle.UnpicklingError, EOFError, ValueError):
        pass
    return {}


def _end(helper: _Helper) -> None:
    with contextlib.suppress(OSError):
        os.close(helper.pipe)
    kill_process(helper.pid)
    reap_process(helper.pid)
