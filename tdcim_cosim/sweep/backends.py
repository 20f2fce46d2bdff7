"""Where the points of a sweep run: local worker processes or a Dask cluster.

Both backends have the same interface: ``map(fn, items, bundle=...)`` puts the bundle's
files on the workers (see :mod:`tdcim_cosim.sweep.files`), submits ``fn(item)`` for every
item and yields a :class:`Done` as each call completes (in completion order). A call
that raises, or whose worker dies, yields a :class:`Done` with ``error`` set instead of
stopping the others. A backend starts its workers on first use and keeps them until
:meth:`Backend.close` (or the end of a ``with`` block), so repeated ``map`` calls (a
tuning loop) reuse them. ``fn`` must be a module-level function, items picklable.

Local worker processes read the bundle from a temporary folder of the client's machine.
Dask workers get it through a worker plugin (:mod:`tdcim_cosim.sweep.dask_files`), also
those that join later; a point whose Dask worker dies is resubmitted by the scheduler to
another worker, up to its ``distributed.scheduler.allowed-failures`` times (default 3),
then reported with the cause. The scheduler counts a death against every task assigned to
that worker, also those only queued there; with ``worker-saturation`` 1.0 (one task per
thread, as the local cluster is started) only the point it was running pays for it. A
lost scheduler ends the points not yet computed with an error saying so.

The local cluster is started with Dask's background work slowed down (:data:`LOCAL_CLUSTER`):
idle, its default ticks, monitors and statistical profiler take about a sixth of a CPU
(the scheduler and the nannies 7 %, each worker 5 %), which on a small machine the
points' runs would otherwise give up. Its workers are forked from a ``forkserver``
(where there is one) started as the backend is made: the server imports Dask and the
sweep's worker once, while this process imports Dask, and the workers start with them
imported (spawned, each would import them itself, for a second or more). As with Dask's
own ``forkserver`` method, the variables of ``distributed.nanny.pre-spawn-environ``
(``OMP_NUM_THREADS=1`` and so on) reach the workers after numpy is imported: set them in
the shell to have numpy's thread pools follow them. Its workers leave Ctrl-C to this
process (:mod:`tdcim_cosim.sweep.dask_worker`), which stops the sweep and closes them.
"""

from __future__ import annotations

import contextlib
import gc
import importlib
import logging
import multiprocessing
import os
import shutil
import signal
import tempfile
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tdcim_cosim import __version__
from tdcim_cosim.errors import UserError, describe
from tdcim_cosim.machine import usable_cpus
from tdcim_cosim.sweep.files import FileBundle, install, missing_modules, pack_module, use_cache
from tdcim_cosim.tempdirs import make_temp_dir

SATURATION = "distributed.scheduler.worker-saturation"
LOCAL_CLUSTER = {
    SATURATION: 1.0,  # see the module docstring
    "distributed.admin.tick.interval": "1s",  # (20 ms) the event loops' liveness check
    "distributed.admin.system-monitor.interval": "2s",  # (500 ms) dashboard statistics
    "distributed.worker.profile.enabled": False,  # (every 10 ms) for the dashboard
    "distributed.worker.memory.monitor-interval": "500ms",  # (100 ms) the nannies' check
}
"""Dask settings of the local cluster (its defaults in brackets): idle, it then takes 3 % of
a CPU instead of 17 % (two workers); there is no dashboard to feed."""
WORKER_MODULE = "tdcim_cosim.sweep.worker"
"""The module of the function the workers of a sweep run
(:func:`~tdcim_cosim.sweep.worker.run_points`)."""
log = logging.getLogger(__name__)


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

    few_calls = False
    """Whether each call costs a round trip through a scheduler before the worker has
    its next one (Dask): the engine then sends fewer, larger batches of points."""

    @property
    @abstractmethod
    def workers(self) -> int:
        """Number of worker processes (that run one call at a time each)."""

    @abstractmethod
    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *,
            bundle: FileBundle | None = None) -> Iterator[Done]:
        """Put ``bundle`` on the workers, submit ``fn(item)`` for all items; yield a
        :class:`Done` per call as it ends."""

    def start(self, fn: Callable[[Any], Any]) -> None:  # noqa: B027 -- optional
        """Start the workers for ``fn`` now, in the background (the caller prepares the
        points meanwhile); ``map`` would start them otherwise."""

    @property
    def description(self) -> str:
        """Where the points run, with the number of workers (for summaries)."""
        return f"{self!r}"

    @abstractmethod
    def close(self) -> None:
        """Stop the workers (a later ``map`` starts new ones)."""

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LocalBackend(Backend):
    """A pool of ``workers`` local processes, each with its own FMU instances, forked from
    this process as they start, with its modules imported. A process that runs more than
    one thread (a notebook's kernel) is not forked: its workers come from a ``forkserver``
    started as the backend is made, which imports the sweep's worker for all of them while
    this process goes on (where there is none, spawned: a clean interpreter per worker,
    which imports it itself).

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
        self._files: Path | None = None  # the workers' file cache, a temporary folder
        self._starting: threading.Thread | None = None
        # a process that runs threads now (a notebook's) will not fork its workers: its
        # forkserver starts now, to import while this process goes on
        self._server = None if _can_fork_here() else _server_context()

    @property
    def workers(self) -> int:
        return self._workers

    def _executor(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._files = Path(tempfile.mkdtemp(prefix="tdcim-sweep-files-"))
            forked = _can_fork_here()
            if forked:
                importlib.import_module(WORKER_MODULE)  # once, here, for all the workers
            context = multiprocessing.get_context("fork") if forked else self._server_context()
            self._pool = ProcessPoolExecutor(max_workers=self._workers, mp_context=context,
                                             initializer=_start_worker,
                                             initargs=(self._files,))
            if forked:  # forked now, while this process runs one thread
                with _frozen_objects():
                    _submit_each(self._pool, self._workers)
        return self._pool

    def _server_context(self) -> multiprocessing.context.BaseContext:
        if self._server is None:
            self._server = _server_context()
        return self._server

    def start(self, fn: Callable[[Any], Any]) -> None:
        if self._pool is None and _can_fork_here():
            self._executor()  # the workers forked now: milliseconds
            return
        # in a thread: the first worker waits for the forkserver's imports (a second)
        self._starting = threading.Thread(target=self._start, daemon=True,
                                          name="start the workers")
        self._starting.start()

    def _start(self) -> None:
        _submit_each(self._executor(), self._workers)

    def _started(self) -> None:
        """Wait for :meth:`start` (if called) to have made the pool."""
        if self._starting is not None:
            self._starting.join()
            self._starting = None

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *,
            bundle: FileBundle | None = None) -> Iterator[Done]:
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
                lost = yield from self._run(fn, items, batch, started, bundle)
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
             started: Path, bundle: FileBundle | None) -> Iterator[Done]:
        """Submit ``batch``; yield its calls as they end; return those lost to a dead
        worker (the pool is then closed)."""
        self._started()
        pool = self._executor()
        if bundle is not None:
            install(bundle.files, self._files)
        futures = {pool.submit(_tracked, fn, items[i], started / str(i)): i for i in batch}
        lost = []
        for future in as_completed(futures):
            err = future.exception()
            if isinstance(err, BrokenProcessPool):
                lost.append(futures[future])
                continue
            yield Done(futures[future], None if err else future.result(),
                       None if err is None else describe(err))
        if lost:
            self._kill()
        return lost

    def _kill(self) -> None:
        """Stop the workers now (SIGKILL), without waiting for their calls."""
        self._started()
        pool, self._pool = self._pool, None
        if pool is None:
            return
        for process in list(getattr(pool, "_processes", {}).values()):
            with contextlib.suppress(Exception):
                process.kill()
        pool.shutdown(wait=True, cancel_futures=True)
        if self._files is not None:
            shutil.rmtree(self._files, ignore_errors=True)
            self._files = None

    def close(self) -> None:
        self._started()
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        if self._files is not None:
            shutil.rmtree(self._files, ignore_errors=True)
            self._files = None

    @property
    def description(self) -> str:
        return f"local processes, {self._workers} worker{'s' * (self._workers > 1)}"

    def __repr__(self) -> str:
        return f"LocalBackend(workers={self._workers})"


def _can_fork_here() -> bool:
    """Whether the workers may be forked from this process now: where fork is, while it
    runs one thread (a fork copies the calling thread alone, and with it any lock that
    another thread holds).

    Forked, a worker starts with this process's modules, which a sweep's command or script
    has imported by then; from the forkserver, it waits for the server's imports (a
    second of CPU here, once per sweep)."""
    return "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1


def _server_context() -> multiprocessing.context.BaseContext:
    """A ``forkserver`` that imports the worker module (``spawn`` where there is none)."""
    return forkserver([WORKER_MODULE]) or multiprocessing.get_context("spawn")


def _submit_each(pool: ProcessPoolExecutor, workers: int) -> None:
    """A call per worker: the pool starts its processes (all at once when forked)."""
    for _ in range(workers):
        pool.submit(os.getpid)


@contextlib.contextmanager
def _frozen_objects() -> Iterator[None]:
    """This process's objects moved out of the collector's reach while workers are forked:
    a worker's collections then leave them (and so their pages) alone."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def _start_worker(files: Path) -> None:
    """A worker's initialiser: its file cache, and the signal handlers of a new process,
    which a forked worker would otherwise inherit from this one (Ctrl-C raises
    KeyboardInterrupt, SIGTERM ends it)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    use_cache(files)


def forkserver(preload: list[str]) -> multiprocessing.context.BaseContext | None:
    """The ``forkserver`` context, its server started now (None where there is none).

    The server imports the modules ``preload`` as it starts, in the background, and every
    worker forked from it starts with them imported (not a second or more of imports per
    worker). It is one per process: a server already running keeps what it imported.
    """
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return None
    from multiprocessing import forkserver as server

    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(preload)
    server.ensure_running()
    return context


def _tracked(fn: Callable[[Any], Any], item: Any, flag: Path) -> Any:
    """``fn(item)``, with ``flag`` created while it runs (to tell the calls in progress
    when a worker dies)."""
    flag.touch()
    result = fn(item)
    flag.unlink(missing_ok=True)
    return result


def _require_distributed() -> None:
    """Raise UserError when Dask distributed (the ``dask`` extra) is not installed."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise UserError("Dask is not installed (--dask-local, --scheduler and DaskBackend "
                        "need it): pip install 'tdcim-cosim[dask]'") from None


CONNECT_TIMEOUT = 10
"""Seconds to reach a Dask scheduler before giving up."""


def _client_of(address: str):
    """A Dask client of the scheduler at ``address``, reached within CONNECT_TIMEOUT s.

    A client that a scheduler answers out of turn (distributed's ``assert msg[0]["op"] ==
    "stream-start"``, seen while a worker joined) connects again.

    Raises
    ------
    UserError
        naming the scheduler, when it cannot be reached in time
    """
    from distributed import Client

    deadline = time.monotonic() + CONNECT_TIMEOUT
    while True:
        try:
            return Client(address, timeout=CONNECT_TIMEOUT)
        except AssertionError as err:  # answered out of turn
            if time.monotonic() < deadline:
                time.sleep(0.2)
                continue
            error = err
        except (OSError, TimeoutError) as err:
            error = err
        raise UserError(f"--scheduler {address}: cannot reach the Dask scheduler within "
                        f"{CONNECT_TIMEOUT} s ({describe(error)})") from None


class DaskBackend(Backend):
    """Dask distributed: an existing scheduler at ``address``, or a local cluster of
    ``n_workers`` processes with one thread each when ``address`` is None.

    The workers need this package (same version) and its dependencies, nothing else: the
    points' files travel with the points. Controller modules given by import path must
    be installed on the workers too, unless ``ship_code`` sends their source.

    Parameters
    ----------
    address : str, optional
        scheduler address (``tcp://host:8786``)
    n_workers : int, optional
        local cluster size (default: the number of cores)
    ship_code : bool
        send the source of the controller modules named by import path (their top-level
        module or package) to the workers, which import it from there
    """

    few_calls = True  # one task per worker thread at a time (worker-saturation 1.0)

    def __init__(self, address: str | None = None, n_workers: int | None = None, *,
                 ship_code: bool = False) -> None:
        if address is not None and n_workers is not None:
            raise ValueError("give either a scheduler address or n_workers, not both")
        if n_workers is not None and n_workers < 1:
            raise ValueError(f"n_workers: expected >= 1, got {n_workers}")
        self._context = None  # the forkserver of a local cluster's workers
        if address is None:  # started first: it imports for them while this imports Dask
            self._context = forkserver(["distributed", WORKER_MODULE])
        _require_distributed()
        self.address = address
        self.n_workers = n_workers
        self.ship_code = ship_code
        self._client = None
        self._cluster = None
        self._plugins: set[str] = set()  # names of the file plugins registered
        self._seen = 0  # most workers seen at once
        self._starting: threading.Thread | None = None
        self._start_error: BaseException | None = None

    def start(self, fn: Callable[[Any], Any]) -> None:
        # a local cluster, in a thread: it takes seconds to start, a worker a second to
        # import the module of ``fn``; the caller prepares the points meanwhile (a
        # scheduler's address is contacted only when there is something to compute)
        if self.address is not None:
            return
        self._starting = threading.Thread(target=self._start, args=(fn.__module__,),
                                          daemon=True, name="start the Dask workers")
        self._starting.start()

    def _start(self, module: str) -> None:
        try:
            # imported on the workers before their first point (a module that cannot be
            # imported is said by the points themselves)
            self._connect().run(missing_modules, [module])
        except BaseException as err:  # noqa: BLE001 -- logged by the caller's thread
            self._start_error = err

    def _started(self) -> None:
        """Wait for :meth:`start` (if called): the local cluster started, or what stopped
        it logged (connecting again raises it)."""
        if self._starting is not None:
            self._starting.join()
            self._starting = None
        err, self._start_error = self._start_error, None
        if err is not None:
            log.debug("starting the Dask workers: %s", describe(err))

    def _connect(self):
        if self._client is None:
            from distributed import Client, LocalCluster

            if self.address is None:
                import dask

                with dask.config.set(self._local_cluster()):
                    self._cluster = LocalCluster(
                        n_workers=self.n_workers or usable_cpus(), threads_per_worker=1,
                        processes=True, dashboard_address=None, silence_logs=logging.WARNING)
                self._client = Client(self._cluster)
            else:
                self._client = _client_of(self.address)
        return self._client

    def _local_cluster(self) -> dict[str, Any]:
        """The Dask settings of the local cluster: :data:`LOCAL_CLUSTER`, its workers set
        up by :mod:`~tdcim_cosim.sweep.dask_worker` and forked from the forkserver started
        by ``__init__``."""
        import dask
        import distributed.utils

        preload = [*dask.config.get("distributed.worker.preload", []), __package__ +
                   ".dask_worker"]  # see that module
        settings = {**LOCAL_CLUSTER, "distributed.worker.preload": preload}
        if self._context is None:
            return settings

        # Dask would set the server's imports (its own and pandas's) in this process;
        # they are set and imported by the server already (a private flag: if it goes,
        # this process only imports more than it needs)
        distributed.utils._forkserver_preload_set = True
        return {**settings, "distributed.worker.multiprocessing-method": "forkserver"}

    @property
    def workers(self) -> int:
        if threading.current_thread() is not self._starting:
            self._started()
        if self._client is None:
            return self.n_workers or usable_cpus() if self.address is None else 0
        return self._count_workers()

    def _count_workers(self) -> int:
        try:
            count = len(self._client.nthreads())
        except OSError:  # the scheduler is gone
            count = 0
        self._seen = max(self._seen, count)
        return count

    @property
    def description(self) -> str:
        where = f"Dask scheduler {self.address}" if self.address else "Dask local cluster"
        if self._client is None and self.address is not None:
            return f"{where} (not contacted: nothing to compute)"
        if self._client is not None:
            self._count_workers()
        workers = self._seen or self.workers
        return f"{where}, {workers} worker{'s' * (workers != 1)}"

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *,
            bundle: FileBundle | None = None) -> Iterator[Done]:
        from distributed import as_completed as dask_completed

        self._started()
        client = self._connect()
        items = list(items)
        if not items:
            return
        if bundle is not None:
            self._ship(client, bundle)
        self._count_workers()
        futures = client.map(fn, items, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for future in dask_completed(futures):
                yield self._done(index[future.key], future)
                future.release()
        finally:
            if client.status == "running":
                client.cancel([f for f in futures if not f.done()])
                self._count_workers()

    def _done(self, i: int, future) -> Done:
        from distributed.comm.core import CommClosedError
        from distributed.scheduler import KilledWorker

        if future.status == "finished":
            try:
                return Done(i, future.result())
            except (CommClosedError, OSError):  # computed, but the scheduler went away
                return Done(i, None, self._lost())
            except Exception as err:  # noqa: BLE001 -- lost on the way: say how
                return Done(i, None, describe(err))
        if future.status == "error":
            err = future.exception()
            if isinstance(err, KilledWorker):
                return Done(i, None, _killed(err))
            return Done(i, None, describe(err))
        return Done(i, None, self._lost())

    def _lost(self) -> str:
        return (f"SchedulerLost: the point was not computed: the Dask scheduler "
                f"{self.address or '(local cluster)'} was lost (client "
                f"{self._client.status}); rerun to compute it")

    def _ship(self, client, bundle: FileBundle) -> None:
        """Register the bundle's plugin (once) and check the controller modules."""
        from tdcim_cosim.sweep.dask_files import ShippedFiles

        modules = sorted(bundle.modules)
        code = dict(pack_module(m) for m in modules) if self.ship_code else {}
        plugin = ShippedFiles(bundle.files, code)
        if plugin.name not in self._plugins:
            try:
                client.register_plugin(plugin, name=plugin.name)
            except RuntimeError as err:  # from ShippedFiles.setup: names the worker
                raise UserError(str(err)) from None
            except Exception as err:  # noqa: BLE001 -- e.g. a worker cannot unpickle it
                raise UserError(f"the workers cannot install the sweep's files "
                                f"({type(err).__name__}: {err}); is tdcim-cosim "
                                f"{__version__} installed on every worker?") from None
            self._plugins.add(plugin.name)
        if modules and not self.ship_code:
            _check_modules(client.run(missing_modules, modules))

    def close(self) -> None:
        self._started()
        if self._client is not None:
            for name in self._plugins if self._client.status == "running" else ():
                with contextlib.suppress(OSError, ValueError):  # dropped by the scheduler
                    self._client.unregister_worker_plugin(name)
            self._plugins.clear()
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def __repr__(self) -> str:
        where = self.address or f"local cluster, {self.workers} workers"
        return f"DaskBackend({where})"


def _killed(err: BaseException) -> str:
    """The cause of a point whose workers died: how often, the last one, the bound."""
    return (f"WorkerDied: {err.allowed_failures + 1} worker(s) died while running the point "
            f"(the last {err.last_worker.address}); the scheduler resubmits a point up to "
            f"distributed.scheduler.allowed-failures = {err.allowed_failures} times")


def _check_modules(missing: dict[str, dict[str, str]]) -> None:
    """Raise a UserError naming a controller module and the workers that lack it."""
    lacking = {w: m for w, m in missing.items() if m}
    if not lacking:
        return
    worker, modules = next(iter(lacking.items()))
    module, why = next(iter(modules.items()))
    others = f" (and {len(lacking) - 1} other worker(s))" if len(lacking) > 1 else ""
    raise UserError(f"controller module {module!r} cannot be imported on worker {worker}"
                    f"{others}: {why}; install it on the workers, or ship it with "
                    "--ship-code (DaskBackend(ship_code=True))")
