"""Where the points of a sweep run: local worker processes or a Dask cluster.

Both backends have the same interface: ``map(fn, items)`` submits ``fn(item)`` for every
item and yields a :class:`Done` as each call completes (in completion order). A call
that raises, or whose worker dies, yields a :class:`Done` with ``error`` set instead of
stopping the others. A backend starts its workers on first use and keeps them until
:meth:`Backend.close` (or the end of a ``with`` block), so repeated ``map`` calls (a
tuning loop) reuse them. ``fn`` must be a module-level function, items picklable.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from tdcim_cosim.errors import UserError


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

    def _executor(self, preload: str) -> ProcessPoolExecutor:
        """The pool; under forkserver the server imports ``preload`` (the module of the
        function mapped) once, and every worker forked from it starts with it imported
        (no second of imports per worker)."""
        if self._pool is None:
            if "forkserver" in multiprocessing.get_all_start_methods():
                context = multiprocessing.get_context("forkserver")
                context.set_forkserver_preload([preload])  # before the server starts
            else:
                context = multiprocessing.get_context("spawn")
            self._pool = ProcessPoolExecutor(max_workers=self._workers, mp_context=context)
        return self._pool

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Done]:
        pool = self._executor(fn.__module__)
        futures: dict[Future, int] = {pool.submit(fn, item): i for i, item in enumerate(items)}
        broken = False
        try:
            for future in as_completed(futures):
                err = future.exception()
                if isinstance(err, BrokenProcessPool):
                    broken = True
                    err = RuntimeError(f"a worker process died ({err})")
                yield Done(futures[future], None if err else future.result(),
                           None if err is None else _describe(err))
        finally:
            for future in futures:
                future.cancel()
            if broken:
                self.close()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __repr__(self) -> str:
        return f"LocalBackend(workers={self._workers})"


def _require_distributed() -> None:
    """Raise UserError when Dask distributed (the ``dask`` extra) is not installed."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise UserError("Dask is not installed (--dask-local, --scheduler and DaskBackend "
                        "need it): pip install 'tdcim-cosim[dask]'") from None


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
        _require_distributed()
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
                self._client = Client(self.address)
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
