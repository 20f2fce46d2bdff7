"""Independent tasks (the figures of a results folder) shared out between this process and
forked helper processes, one per further CPU, so that they are done side by side; and a
helper forked ahead of a call (:class:`Standby`), which imports what the call needs
while this process does something else.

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
import importlib
import os
import pickle
import pkgutil
import select
import socket
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

from tdcim_cosim.interrupts import deferred_interrupt
from tdcim_cosim.machine import usable_cpus
from tdcim_cosim.processes import (
    die_with,
    kill_process,
    reap_process,
    receive_message,
    reissue,
    send_message,
)

R = TypeVar("R")

PATIENCE = 30.0
"""Seconds a helper may take beyond this process's own share before its tasks are done
here instead (a helper that hangs)."""


@dataclass
class _Helper:
    pid: int
    pipe: int  # its answers: the pickled {task index: (result, warnings)} of what it did


def do_all(tasks: Sequence[Callable[[], R]], costs: Sequence[float]) -> list[R]:
    """``[task() for task in tasks]``, the tasks shared out by their ``costs`` (relative
    times) between this process and forked helpers (none where fork is not available,
    one CPU or one task)."""
    groups = _groups(costs, min(len(tasks), usable_cpus()) if hasattr(os, "fork") else 1) or [[]]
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
                reissue(caught)  # the helper's warnings, issued here
    finally:
        for helper in helpers:
            _end(helper)
    return [results[i] if i in results else tasks[i]() for i in range(len(tasks))]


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


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):  # nothing buffered is written twice
        with contextlib.suppress(Exception):
            stream.flush()


def _fork(tasks: Sequence[Callable[[], R]], group: list[int]) -> _Helper | None:
    """A helper doing ``group``, None if none could be forked."""
    _flush()
    try:
        read, write = os.pipe()
    except OSError:
        return None
    frozen = gc.get_freeze_count()  # a helper on standby froze its imports: they stay so
    gc.freeze()  # the helper's collector leaves the inherited objects (and pages) alone
    try:
        pid = os.fork()
    except OSError:
        pid = -1
    if pid == 0:  # the helper: never returns
        os.close(read)
        _serve(tasks, group, write)
    if not frozen:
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


class Standby:
    """A helper process forked now that imports ``modules`` at once, on a CPU of its own,
    then waits for the one call :meth:`call` (or :meth:`send`, ahead of :meth:`result`)
    sends it (its arguments pickled through a socket, its result and warnings sent back
    the same way); the warnings of the imports are not shown (the call's are).

    A call the helper does not answer (its arguments do not pickle, it raised, crashed
    or was killed) is made again here, so that it fails here as it would without the
    helper, with its own error and traceback. The helper is waited for as long as it
    lives: it stands in for this process, which has nothing else to do meanwhile (a
    helper the call forks itself, :func:`do_all`, has its patience). It dies with this
    process and is killed and reaped by :meth:`close` (or at the end of a ``with``
    block); none is forked where fork is not available.
    """

    def __init__(self, modules: Sequence[str]) -> None:
        self._helper: _Helper | None = None
        self._call: tuple[str, tuple] | None = None  # sent, its result not yet taken
        if hasattr(os, "fork"):
            with deferred_interrupt():  # a helper forked is a helper ended
                self._helper = _fork_standby(tuple(modules))

    @property
    def pid(self) -> int | None:
        """The helper's process id; None when there is none (none forked, or used)."""
        return self._helper.pid if self._helper is not None else None

    def call(self, target: str, *args: object) -> object:
        """``function(*args)``, ``target`` naming the function (``"module:name"``): made
        by the helper (which ends then), else here."""
        self.send(target, *args)
        return self.result()

    def send(self, target: str, *args: object) -> None:
        """Send the call now (the helper makes it once its imports are done, while this
        process goes on); :meth:`result` gets its value."""
        self._call = (target, args)
        if self._helper is not None and not _send_call(self._helper, target, args):
            self.close()  # (made here by result)

    def result(self) -> object:
        """The value of the call :meth:`send` sent: made by the helper (which ends then),
        else here."""
        (target, args), self._call = self._call, None
        answered, value = self._take(wait=True)
        return value if answered else pkgutil.resolve_name(target)(*args)

    def sent_result(self, default: object = None) -> object:
        """The value of the call :meth:`send` sent if the helper has answered already,
        else ``default`` at once, the call not made here (for a process that is stopping:
        Ctrl-C ends a helper still at work). The helper is ended either way."""
        self._call = None
        answered, value = self._take(wait=False)
        return value if answered else default

    def _take(self, *, wait: bool) -> tuple[bool, object]:
        """(True, the value the helper sent) or (False, None) when it sent none (or, unless
        ``wait``, none yet); the helper is ended, its warnings issued here."""
        helper, self._helper = self._helper, None
        if helper is None:
            return False, None
        try:
            ready = wait or select.select([helper.pipe], [], [], 0)[0]
            answer = _answer(helper) if ready else None
        finally:
            _end(helper)
        if answer is None:
            return False, None
        value, caught = answer
        reissue(caught)  # the helper's warnings, issued here
        return True, value

    def close(self) -> None:
        """Kill and reap the helper if it has not been used."""
        helper, self._helper = self._helper, None
        if helper is not None:
            _end(helper)

    def __enter__(self) -> Standby:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _fork_standby(modules: tuple[str, ...]) -> _Helper | None:
    _flush()
    try:
        here, there = socket.socketpair()
    except OSError:
        return None
    gc.freeze()
    try:
        pid = os.fork()
    except OSError:
        pid = -1
    if pid == 0:  # the helper: never returns
        here.close()
        _stand_by(modules, there)
    gc.unfreeze()
    there.close()
    if pid < 0:
        here.close()
        return None
    return _Helper(pid, here.detach())


def _stand_by(modules: tuple[str, ...], sock: socket.socket) -> None:
    try:
        die_with(os.getppid())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for name in modules:
                with contextlib.suppress(Exception):  # imported (and raised) again by the call
                    importlib.import_module(name)
        gc.freeze()  # the collector leaves what was imported alone from now on
        target, args = receive_message(sock.fileno())
        with warnings.catch_warnings(record=True) as caught:
            value = pkgutil.resolve_name(target)(*args)
        send_message(sock.fileno(), _pickled({0: (value, [(w.message, w.category)
                                                          for w in caught])}), pickled=True)
    finally:
        os._exit(0)  # no atexit handler, no flush of the parent's buffers


def _send_call(helper: _Helper, target: str, args: tuple) -> bool:
    """Send ``helper`` its call; False if it could not be sent."""
    try:
        request = pickle.dumps((target, args), protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:  # noqa: BLE001 -- what does not pickle is done here
        return False
    try:
        send_message(helper.pipe, request, pickled=True)
    except OSError:
        return False
    return True


def _answer(helper: _Helper) -> tuple | None:
    """(value, warnings) of the call made by ``helper``; None if it did not answer."""
    try:
        answer = receive_message(helper.pipe)
        return None if answer is None else answer[0]
    except (OSError, pickle.UnpicklingError, EOFError, ValueError, KeyError):
        return None
