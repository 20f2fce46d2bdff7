"""Progress bars on stderr: tqdm's, without its monitor thread.

tqdm starts a thread with its first bar that lives as long as the process (it refreshes
bars that stall). A process that runs a thread does not fork its sweep's workers
(:mod:`tdcim_cosim.sweep.backends`): one sweep's bar would cost the next sweep of a
script its forked workers. These bars start none; they are redrawn at every update that
comes :attr:`~tqdm.tqdm.mininterval` after the last, which is what the thread was for.
"""

from __future__ import annotations

from typing import Any

from tqdm import tqdm


class Bar(tqdm):
    """A tqdm bar (same arguments) that starts no monitor thread."""

    monitor_interval = 0

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("miniters", 1)
        super().__init__(*args, **kwargs)
