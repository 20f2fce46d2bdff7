"""Observers: called at every communication point t_k, after the blocks have been evaluated.

At the call for step k the system holds a consistent snapshot at t_k: the slaves'
outputs at t_k, the reference at t_k and the inputs (torques) computed at t_k and held
over [t_k, t_k+1).

* :class:`Recorder` stores chosen ports into a preallocated table, one row per point,
  copying each underlying buffer (not each port) once per point.
* :class:`DivergenceGuard` stops the run (raises :class:`DivergenceError`) on NaN/Inf or on a
  value beyond a bound; given the recorder, it checks the row the recorder has just
  assembled instead of gathering the ports again.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.errors import SimulationError
from tdcim_cosim.master.system import System


class Observer(Protocol):
    """What the execution calls."""

    def start(self, n_points: int) -> None:
        """A run of at most ``n_points`` communication points begins."""

    def observe(self, k: int, t: float) -> None:
        """Communication point k at time t [s]."""


@dataclass(frozen=True)
class Recording:
    """Recorded time series.

    Attributes
    ----------
    time : ndarray, shape (m,)
        communication points t_k [s]
    signals : dict of str to ndarray, shape (m, size)
        recorded port values, by signal name
    """

    time: NDArray[np.float64]
    signals: dict[str, NDArray[np.float64]]

    def __len__(self) -> int:
        return self.time.size


class Recorder:
    """Records ports of a system at every communication point.

    Parameters
    ----------
    system : System
        the running system
    signals : mapping of str to str
        signal name -> port (``{"q": "plant.q", "tau": "ctrl.tau"}``)
    storage : callable, optional
        ``storage(n_points, n_columns, columns)`` -> (time array, shape (n_points,); table,
        shape (n_points, n_columns); an int64 slot counting the recorded rows): where the
        recording is kept, e.g. memory another process can read after this one died
        (:mod:`tdcim_cosim.experiment.isolation`); default: private arrays
    """

    def __init__(self, system: System, signals: Mapping[str, str], *,
                 storage: Storage | None = None, every: int = 1) -> None:
        # Ports are often views of a few shared buffers (a slave's outputs of one type,
        # the reference's three outputs): the row holds each such buffer whole, so that a
        # point costs one copy per buffer; a signal's columns are where its port lies.
        self._sources: list[NDArray[np.float64]] = []
        offsets: dict[int, int] = {}  # id of a buffer in _sources -> its first column
        self._columns: dict[str, slice] = {}
        self._port_columns: dict[str, slice] = {}
        start = 0
        for name, ref in signals.items():
            port = system.port(ref)
            buffer, offset = _buffer_of(port)
            if id(buffer) not in offsets:
                offsets[id(buffer)] = start
                self._sources.append(buffer)
                start += buffer.size
            first = offsets[id(buffer)] + offset
            self._columns[name] = slice(first, first + port.size)
            self._port_columns.setdefault(ref, self._columns[name])
        self._time = np.zeros(0)
        self._table = np.zeros((0, start))
        self._n = 0
        self.use_storage(storage)
        self._rows = memoryview(bytearray(8)).cast("q")
        self.every = every
        self._last = 0
        if every > 1:
            self.observe = self._observe_every  # type: ignore[method-assign]

    def use_storage(self, storage: Storage | None) -> None:
        """Keep the tables of the next runs in ``storage`` (see the class; None: private
        arrays)."""
        self._storage = storage or _private_storage

    def columns(self, ref: str) -> slice | None:
        """The columns of a row that hold port ``ref`` (``"plant.q"``), None if not recorded."""
        return self._port_columns.get(ref)

    def start(self, n_points: int) -> None:
        self._last = n_points - 1
        rows = recorded_points(n_points - 1, self.every)
        self._time, self._table, self._rows = self._storage(rows, self._table.shape[1],
                                                            dict(self._columns))
        self._n = self._rows[0] = 0

    def observe(self, k: int, t: float) -> None:
        np.concatenate(self._sources, out=self._table[k])  # one row, one call
        self._time[k] = t
        self._n = self._rows[0] = k + 1  # last: a row counts once it is complete

    def _observe_every(self, k: int, t: float) -> None:
        """observe with ``every`` > 1: points k = 0, every, 2 every, ... and the last."""
        if k % self.every and k != self._last:
            return
        row = self._n
        np.concatenate(self._sources, out=self._table[row])
        self._time[row] = t
        self._n = self._rows[0] = row + 1


    def recording(self) -> Recording:
        """What was recorded so far (the first k + 1 points): views into the run's table,
        no copy (the memory of a recording is the table's: 8 bytes per recorded buffer
        value and point, plus the time)."""
        n = self._n
        return Recording(self._time[:n], {name: self._table[:n, cols]
                                          for name, cols in self._columns.items()})


def recorded_points(n_steps: int, every: int = 1) -> int:
    """Rows a :class:`Recorder` with ``every`` records of a run of ``n_steps`` steps."""
    return n_steps // every + 1 + (1 if n_steps % every else 0)


Storage = Callable[[int, int, dict[str, slice]],
                   tuple[NDArray[np.float64], NDArray[np.float64], memoryview]]
"""Where a :class:`Recorder` keeps its table (see its ``storage`` parameter)."""


def _private_storage(n_points: int, n_columns: int, columns: dict[str, slice]
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64], memoryview]:
    # a new table per run (a recording of the last run keeps its own); not filled: the
    # rows not reached are never shown and, for a long run, never touched
    return (np.empty(n_points), np.empty((n_points, n_columns)),
            memoryview(bytearray(8)).cast("q"))


class DivergenceError(SimulationError):
    """A run left its bounds (or produced NaN/Inf)."""


@dataclass(frozen=True)
class Bound:
    """``max |port value| < limit``; a limit of inf checks only for NaN/Inf.

    Attributes
    ----------
    what : str
        name used in the cause, e.g. ``'|q|'`` or ``'joint error |q_d - q|'``
    limit : float
        the bound, in the port's unit
    unit : str
        that unit, for the message
    """

    what: str
    limit: float
    unit: str = ""


class DivergenceGuard:
    """Raises :class:`DivergenceError` at the first communication point where a bound is broken.

    Parameters
    ----------
    system : System
        the running system
    bounds : mapping of str to Bound
        port (``"plant.q"``) -> bound on its absolute values
    errors : mapping of tuple (str, str) to Bound
        (reference port, measured port) -> bound on the absolute difference
    recorder : Recorder, optional
        a recorder that records every port checked and comes before the guard in the
        observers: the guard then reads the row it has just recorded
    """

    def __init__(self, system: System, *, bounds: Mapping[str, Bound] | None = None,
                 errors: Mapping[tuple[str, str], Bound] | None = None,
                 recorder: Recorder | None = None) -> None:
        bounds, errors = dict(bounds or {}), dict(errors or {})
        ports = list(dict.fromkeys([*bounds, *(p for pair in errors for p in pair)]))
        if recorder is not None and all(recorder.columns(p) is not None for p in ports):
            self._recorder: Recorder | None = recorder
            columns = {p: recorder.columns(p) for p in ports}
        else:  # gather the ports into a buffer of its own
            self._recorder = None
            self._sources = [system.port(p) for p in ports]
            columns, start = {}, 0
            for p, src in zip(ports, self._sources, strict=True):
                columns[p], start = slice(start, start + src.size), start + src.size
            self._buffer = np.zeros(start)

        self._ports_columns = columns
        self.set_bounds(bounds, errors)

    def set_bounds(self, bounds: Mapping[str, Bound],
                   errors: Mapping[tuple[str, str], Bound]) -> None:
        """Check these bounds from the next point on: the same ports as the guard was made
        for (other limits; a run after another on a system restarted).

        Raises
        ------
        ValueError
            for a port the guard was not made for
        """
        columns = self._ports_columns
        unknown = [p for p in [*bounds, *(p for pair in errors for p in pair)]
                   if p not in columns]
        if unknown:
            raise ValueError(f"DivergenceGuard: made without port {unknown[0]!r}")

        def indices(p: str) -> range:
            return range(columns[p].start, columns[p].stop)

        # Plain Python floats of one row: for a few joints this is several times faster
        # than numpy calls on arrays of size n.
        self._single = [(i, b.limit, b) for p, b in bounds.items() for i in indices(p)]
        self._pairs = [(i, j, b.limit, b) for (a, m), b in errors.items()
                       for i, j in zip(indices(a), indices(m), strict=True)]

    def start(self, n_points: int) -> None:
        pass

    def observe(self, k: int, t: float) -> None:
        recorder = self._recorder
        if recorder is None:
            np.concatenate(self._sources, out=self._buffer)
            x = self._buffer.tolist()
        elif recorder._n == k + 1:
            x = recorder._table[k].tolist()
        else:
            raise RuntimeError("DivergenceGuard: its Recorder must come before it in the "
                               "observers")
        for i, limit, bound in self._single:
            if not -limit < x[i] < limit:  # NaN compares False: caught here too
                self._stop(t, bound, abs(x[i]))
        for i, j, limit, bound in self._pairs:
            if not -limit < x[i] - x[j] < limit:
                self._stop(t, bound, abs(x[i] - x[j]))

    @staticmethod
    def _stop(t: float, bound: Bound, value: float) -> None:
        if np.isfinite(value):
            cause = (f"diverged: {bound.what} = {value:.4g} {bound.unit} reached the bound "
                     f"{bound.limit:g} {bound.unit}").replace("  ", " ")
        else:
            cause = f"diverged: {bound.what} is {value} (not finite)"
        raise DivergenceError(f"{cause} at t = {t:.6g} s", time=t, cause=cause)


_MAX_SHARED = 256  # a port is recorded through a shared buffer of at most this many values


def _buffer_of(port: NDArray[np.float64]) -> tuple[NDArray[np.float64], int]:
    """(buffer, offset): the largest contiguous 1-D float array (of at most _MAX_SHARED
    values) that ``port`` is a slice of, and where the port starts in it; the port itself
    and 0 if there is none."""
    buffer = port
    while (isinstance(buffer.base, np.ndarray) and buffer.base.ndim == 1
           and buffer.base.dtype == port.dtype and buffer.base.flags.c_contiguous
           and buffer.base.size <= _MAX_SHARED):
        buffer = buffer.base
    if buffer is port or port.ndim != 1 or not port.flags.c_contiguous:
        return port, 0
    offset, rest = divmod(port.ctypes.data - buffer.ctypes.data, port.itemsize)
    if rest or not 0 <= offset <= buffer.size - port.size:
        return port, 0
    return buffer, offset
