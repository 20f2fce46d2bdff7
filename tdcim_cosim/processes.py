"""Processes forked by this one, and the messages between them: used by the FMUs'
isolation children (:mod:`tdcim_cosim.experiment.isolation`) and the figures' helpers
(:mod:`tdcim_cosim.outputs.forked`). Standard library only, so that a command can fork
a helper before it imports anything heavy.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import pickle
import signal
import warnings


def send_message(fd: int, message, *, pickled: bool = False) -> None:
    """``message`` (pickled here unless ``pickled``) on a pipe or socket, its length
    first (see :func:`receive_message`)."""
    data = message if pickled else pickle.dumps(message)
    data = len(data).to_bytes(8, "little") + data
    while data:
        data = data[os.write(fd, data):]


def receive_message(fd: int):
    """The next message :func:`send_message` sent on ``fd``, unpickled; None at end of
    file."""
    head = _read_exactly(fd, 8)
    if head is None:
        return None
    data = _read_exactly(fd, int.from_bytes(head, "little"))
    return None if data is None else pickle.loads(data)


def _read_exactly(fd: int, n: int) -> bytes | None:
    parts, left = [], n
    while left:
        part = os.read(fd, left)
        if not part:
            return None
        parts.append(part)
        left -= len(part)
    return b"".join(parts)


def die_with(parent: int) -> None:
    """Have the kernel kill this process when its parent ends (Linux)."""
    with contextlib.suppress(Exception):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent ended before that
        os._exit(70)


def kill_process(pid: int) -> None:
    """SIGKILL to process ``pid`` (nothing if it is gone)."""
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)


def reap_process(pid: int) -> int:
    """Wait for child ``pid`` to end (killing it on Ctrl-C meanwhile); its wait status."""
    while True:
        try:
            return os.waitpid(pid, 0)[1]
        except InterruptedError:
            continue
        except KeyboardInterrupt:  # while reaping: kill and reap
            kill_process(pid)
        except ChildProcessError:
            return 0


def reissue(caught: list[tuple], *, stacklevel: int = 2) -> None:
    """Issue here the warnings (message, category) a child caught."""
    for message, category in caught:
        warnings.warn(message, category, stacklevel=stacklevel + 1)
