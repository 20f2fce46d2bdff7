"""Where the points of a sweep run: local worker processes or a Dask cluster.

Both backends have the same interface: ``map(fn, items)`` submits ``fn(item)`` for every
item and yields a :class:`Done` as each call completes (in completion order). A call
that raises, or whose worker dies, yields a :class:`Done` with ``error`` set instead of
stopping the others. A backend starts its workers on first use and keeps them until
:meth:`Backend.close` (or the end of a ``with`` block), so repeated ``map`` calls (a
tuning loop) reuse them. ``fn`` must be a module-level function, items picklable.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import shutil
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tdcim_cosim.errors import UserError
from tdcim_cosim.tempdirs import make_temp_dir


@dataclass(frozen=True)
class Done:
    """One completed call.

    Attributes
    ----------
    index : int
        position of the item in ``items``
    value : Any
        what ``fn`` returned (None on error)
    error : str or None
        ``ExceptionType: message`` when the call raised or its worker died
    """

    index: int
    value: Any = None
    error: str | None = None


class Backend(ABC):
    """Runs ``fn(item)`` calls in worker processes."""

    @property
    @abstractmethod
    def workers(self) -> int:
        """Number of worker processes (that run one call at a time each)."""

    @abstractmethod
    def map(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Done]:
        """Submit ``fn(item)`` for all items; yield a :class:`Done` per call as it ends."""

    @abstractmethod
    def close(self) -> None:
        """Stop the workers (a later ``map`` starts new ones)."""

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _describe(err: BaseException) -> str:
    return f"{type(err).__name__}: {err}"


class LocalBackend(Backend):
    """A pool of ``workers`` local processes (``forkserver`` start where available, else
    ``spawn``: a clean interpreter per worker, each with its own FMU instance).

    A worker that dies (a point that kills its process) is replaced: the pool is made
    anew and the calls that had not ended are submitted again — those that were not
    running when it died as before, those that were (the suspects) afterwards, one at a
    time, so that the one that kills its worker again is the only call in error ("its
    worker process died") and every other call is computed. When the consumer stops
    early (Ctrl-C), the workers are killed at once rather than waited for.

    Parameters
    ----------
    workers : int
        number of processes (>= 1)
    """

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"workers: expected >= 1, got {workers}")
        self._workers = workers
        self._pool: ProcessPoolExecutor | None = None

    @property
    def workers(self) -> int:
        return self._workers

    def _executor(self) -> ProcessPoolExecutor:
        if self._pool is None:
            method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() \
                else "spawn"
            self._pool = ProcessPoolExecutor(max_workers=self._workers,
                                             mp_context=multiprocessing.get_context(method))
        return self._pool

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Done]:
        items = list(items)
        started = make_temp_dir("sweep")  # a file per call that has started
        queue, suspects = list(range(len(items))), []
        finished = False
        try:
            while queue or suspects:
                if queue:
                    batch, queue, alone = queue, [], False
                else:
                    batch, alone = [suspects.pop(0)], True
                lost = yield from self._run(fn, items, batch, started)
                if alone and lost:  # it killed its worker again, computed alone
                    yield Done(lost[0], None, "RuntimeError: its worker process died while "
                               "computing it")
                    continue
                running = [i for i in lost if (started / str(i)).exists()] or lost
                queue += [i for i in lost if i not in running]
                suspects += running
                for i in running:
                    (started / str(i)).unlink(missing_ok=True)
            finished = True
        finally:
            if not finished:
                self._kill()
            shutil.rmtree(started, ignore_errors=True)

    def _run(self, fn: Callable[[Any], Any], items: list[Any], batch: list[int],
             started: Path) -> Iterator[Done]:
        """Submit ``batch``; yield its calls as they end; return those lost to a dead
        worker (the pool is then closed)."""
        pool = self._executor()
        futures = {pool.submit(_tracked, fn, items[i], started / str(i)): i for i in batch}
        lost = []
        for future in as_completed(futures):
            err = future.exception()
            if isinstance(err, BrokenProcessPool):
                lost.append(futures[future])
                continue
            yield Done(futures[future], None if err else future.result(),
                       None if err is None else _describe(err))
        if lost:
            self._kill()
        return lost

    def _kill(self) -> None:
        """Stop the workers now (SIGKILL), without waiting for their calls."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        for process in list(getattr(pool, "_processes", {}).values()):
            with contextlib.suppress(Exception):
                process.kill()
        pool.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __repr__(self) -> str:
        return f"LocalBackend(workers={self._workers})"


def _tracked(fn: Callable[[Any], Any], item: Any, flag: Path) -> Any:
    """``fn(item)``, with ``flag`` created while it runs (to tell the calls in progress
    when a worker dies)."""
    flag.touch()
    result = fn(item)
    flag.unlink(missing_ok=True)
    return result


CONNECT_TIMEOUT = 10
"""Seconds to reach a Dask scheduler before giving up."""


class DaskBackend(Backend):
    """Dask distributed: an existing scheduler at ``address``, or a local cluster of
    ``n_workers`` processes with one thread each when ``address`` is None.

    Parameters
    ----------
    address : str, optional
        scheduler address (``tcp://host:8786``); the workers must have this package
    n_workers : int, optional
        local cluster size (default: the number of cores)
    """

    def __init__(self, address: str | None = None, n_workers: int | None = None) -> None:
        if address is not None and n_workers is not None:
            raise ValueError("give either a scheduler address or n_workers, not both")
        if n_workers is not None and n_workers < 1:
            raise ValueError(f"n_workers: expected >= 1, got {n_workers}")
        self.address = address
        self.n_workers = n_workers
        self._client = None
        self._cluster = None

    def _connect(self):
        if self._client is None:
            from distributed import Client, LocalCluster

            if self.address is None:
                self._cluster = LocalCluster(
                    n_workers=self.n_workers or os.cpu_count() or 1, threads_per_worker=1,
                    processes=True, dashboard_address=None, silence_logs=logging.WARNING)
                self._client = Client(self._cluster)
            else:
                try:
                    self._client = Client(self.address, timeout=CONNECT_TIMEOUT)
                except (OSError, TimeoutError) as err:
                    raise UserError(f"--scheduler {self.address}: cannot reach the Dask "
                                    f"scheduler within {CONNECT_TIMEOUT} s "
                                    f"({type(err).__name__}: {err})") from None
        return self._client

    @property
    def workers(self) -> int:
        if self._client is None:
            return self.n_workers or (os.cpu_count() or 1) if self.address is None else 0
        return len(self._client.nthreads())

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Done]:
        from distributed import as_completed as dask_completed

        client = self._connect()
        items = list(items)
        if not items:
            return
        futures = client.map(fn, items, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for future in dask_completed(futures):
                i = index[future.key]
                if future.status == "error":
                    yield Done(i, None, _describe(future.exception()))
                else:
                    yield Done(i, future.result())
                future.release()
        finally:
            client.cancel([f for f in futures if not f.done()])

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def __repr__(self) -> str:
        where = self.address or f"local cluster, {self.workers} workers"
        return f"DaskBackend({where})"
