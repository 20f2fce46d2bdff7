"""The figures drawn by a helper process that imported the plotting modules (matplotlib,
0.3 s) while the simulation ran.

:func:`standby` forks the helper as soon as a command may draw (``run``, before it
imports the runner and loads the experiment; closed if the experiment has no plots): it
imports :data:`MODULES` on a CPU of its own, so the import takes no time from this
process (an import in a thread here would: it holds the GIL that
this process needs to collect the runs and write the CSVs). :func:`draw` then has the
helper draw (:class:`tdcim_cosim.outputs.forked.Standby`: what it does not answer is done
here); without a helper on standby it draws here.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from tdcim_cosim.outputs.forked import Standby

if TYPE_CHECKING:
    from tdcim_cosim.experiment.runner import ExperimentResult

MODULES = ("tdcim_cosim.outputs.plots",)
WRITE_PLOTS = "tdcim_cosim.outputs.plots:write_plots"

_standby: Standby | None = None


@contextmanager
def standby() -> Iterator[Standby]:
    """In the block, a helper that imports :data:`MODULES` now and draws at the next
    :func:`draw`; killed and reaped when the block ends."""
    global _standby
    helper = _standby = Standby(MODULES)
    try:
        yield helper
    finally:
        _standby = None
        helper.close()


SEND_LIMIT = 256 * 1024**2
"""Bytes of recordings up to which the runs are sent to the helper on standby; beyond,
the figures are drawn here (the helpers forked then share the runs' memory): the helper
would hold a pickled copy and its unpickled arrays, twice the recordings, to save the
0.3-0.5 s of an import that a run of that size does not notice."""


def draw(result: ExperimentResult, folder: Path, names: Sequence[str]) -> list[Path]:
    """:func:`tdcim_cosim.outputs.plots.write_plots`, made by the helper on standby if
    there is one and the recordings are at most :data:`SEND_LIMIT`."""
    if _standby is not None and recorded_bytes(result) <= SEND_LIMIT:
        return _standby.call(WRITE_PLOTS, result, folder, list(names))
    if _standby is not None:
        _standby.close()
    from tdcim_cosim.outputs.plots import write_plots

    return write_plots(result, folder, names)


def recorded_bytes(result: ExperimentResult) -> int:
    """Bytes of the runs' recordings (time and signals)."""
    return sum(run.recording.time.nbytes + sum(v.nbytes for v in
                                               run.recording.signals.values())
               for run in result.runs)
