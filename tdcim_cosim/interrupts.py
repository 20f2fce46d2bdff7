"""Ctrl-C and SIGTERM: one way to stop a command, and a way to finish a write first.

A command treats SIGTERM like Ctrl-C (:func:`terminate_as_interrupt`): both raise
KeyboardInterrupt in the main thread, so the same clean-up runs (children killed,
finished runs written, exit 130). :func:`deferred_interrupt` holds such a signal back
while a short, essential write completes, and raises it afterwards.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """In the block, SIGTERM raises KeyboardInterrupt in the main thread as Ctrl-C does
    (and Ctrl-C does, even if the shell started the process with it ignored)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _raise_interrupt),
                signal.SIGINT: signal.signal(signal.SIGINT, signal.default_int_handler)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


@contextmanager
def deferred_interrupt() -> Iterator[None]:
    """Run the block to its end despite Ctrl-C/SIGTERM, then raise KeyboardInterrupt if
    one came (outside the main thread the block runs unprotected)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: received.append(signum))
                for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if received:
        raise KeyboardInterrupt(f"signal {signal.Signals(received[0]).name}")
