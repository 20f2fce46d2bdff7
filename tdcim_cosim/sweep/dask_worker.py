"""The set-up of the worker processes of a local Dask cluster (a Dask preload, see
:data:`~tdcim_cosim.sweep.backends.LOCAL_CLUSTER`): they leave Ctrl-C to the command.

Ctrl-C in a terminal reaches every process of its group, and so the cluster's workers.
A Dask worker ends on it with a traceback on stderr (and the scheduler warns of the tasks
it lost), while the command, which gets it too, already stops the sweep: it keeps the
points done and closes the cluster, which ends the workers. The runs of a worker's
points still get it (their isolation child restores it) and end as interrupted; the
warning that each task it cancels "ended with CancelledError" is not shown.
"""

from __future__ import annotations

import logging
import signal
from typing import Any


def dask_setup(worker: Any) -> None:
    """Ignore SIGINT in this worker process (called by Dask as the worker starts)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    logging.getLogger("distributed.worker.state_machine").addFilter(_not_cancelled)


def _not_cancelled(record: logging.LogRecord) -> bool:
    """Whether a record is other than a task's "ended with CancelledError" (a sweep that
    stops cancels the tasks still running)."""
    return "ended with CancelledError" not in record.getMessage()
