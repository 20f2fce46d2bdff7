"""Evaluating points of a sweep: the API that ``sweep`` (and ``tune``) build on.

:func:`evaluate` prepares every point (overrides applied and validated, key derived),
takes what the store already holds, reads the files the rest open (:func:`plan`), runs
them on a backend and stores each result as it arrives (:func:`execute`), so a sweep that
is stopped, or loses its cluster, keeps what it computed. Points that diverge or fail are
results like any other; a point whose configuration is invalid, or whose worker crashed,
gets status ``error`` and is not stored, so a rerun tries it again. Nor is a point stored
whose run was ended by a crash of its FMU or by a limit (a ``contained`` failure: it is
``failed`` with the cause, and a rerun tries it again). Ctrl-C (KeyboardInterrupt) ends
the evaluation with :class:`EvaluationInterrupted`, which holds the results: the points
done so far, and the others as ``error`` "not computed: interrupted"
(:attr:`PointResult.interrupted`).
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from tdcim_cosim import __version__
from tdcim_cosim.experiment.fmubuild import sources_fixed
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.machine import usable_cpus
from tdcim_cosim.progress import Bar
from tdcim_cosim.sweep.backends import Backend, Done, LocalBackend
from tdcim_cosim.sweep.files import FileBundle, PointTask, pack
from tdcim_cosim.sweep.points import PreparedPoint, Preparer, result_data
from tdcim_cosim.sweep.store import PointStore
from tdcim_cosim.sweep.worker import run_points

log = logging.getLogger(__name__)

PointStatus = Literal["ok", "failed", "error"]
NOT_COMPUTED = "not computed: interrupted"


@dataclass(frozen=True)
class PointResult:
    """The outcome of one point.

    Attributes
    ----------
    overrides : dict
        key path -> value, as asked for
    key : str
        store key (see :func:`tdcim_cosim.sweep.points.point_key`)
    status : {'ok', 'failed', 'error'}
        'failed' when a run diverged or the FMU failed; 'error' when the configuration
        is invalid or the worker crashed
    runs : list of dict
        per run, the summary.json entry: label, controller, params, status,
        the metrics of :data:`tdcim_cosim.experiment.metrics.METRICS` (per joint),
        points, failure (None or {time [s], cause})
    error : str or None
        the cause of an 'error'
    reused : bool
        taken from the store, not computed now
    """

    overrides: dict[str, Any]
    key: str
    status: PointStatus
    runs: list[dict[str, Any]] = field(default_factory=list)
    error: str | None = None
    reused: bool = False

    @property
    def contained(self) -> bool:
        """A run of the point was ended by a crash of its FMU or a limit."""
        return any((r.get("failure") or {}).get("contained") for r in self.runs)

    @property
    def interrupted(self) -> bool:
        """The point was not computed because the evaluation was interrupted."""
        return self.status == "error" and self.error == NOT_COMPUTED


@dataclass(frozen=True)
class Plan:
    """The points of an :func:`evaluate` call, prepared: from here on no file of the
    experiment is read again (the files the runs open are in ``bundle``).

    Attributes
    ----------
    prepared : list of PreparedPoint
        one per point, in order
    found : dict of str to PointResult
        by key: the points in error and those the store holds
    todo : list of PreparedPoint
        the distinct points to compute
    tasks : list of PointTask
        what the workers get for them
    bundle : FileBundle
        the content of their files
    store : PointStore or None
    """

    prepared: list[PreparedPoint]
    found: dict[str, PointResult]
    todo: list[PreparedPoint]
    tasks: list[PointTask]
    bundle: FileBundle
    store: PointStore | None


def evaluate(base: Experiment, points: Sequence[Mapping[str, Any]], *,
             backend: Backend | None = None, store: Path | None = None,
             progress: bool = True) -> list[PointResult]:
    """Run the points (each a full co-simulation of ``base`` with overrides).

    Parameters
    ----------
    base : Experiment
        the experiment the overrides apply to
    points : sequence of mapping
        key path -> value per point (see :mod:`tdcim_cosim.sweep.overrides`)
    backend : Backend, optional
        where to run (default: a :class:`LocalBackend` with one worker per core, closed
        at the end; a given backend is left open for reuse)
    store : Path, optional
        folder of the point store: stored points are reused, new ones stored
    progress : bool
        a progress bar and a line on reuse on stderr

    Returns
    -------
    list of PointResult
        in the order of ``points``
    """
    if backend is not None:
        backend.start(run_points)  # the workers start while the points are prepared
    return execute(plan(base, points, store=store), backend=backend, progress=progress)


def plan(base: Experiment, points: Sequence[Mapping[str, Any]], *,
         store: Path | None = None) -> Plan:
    """Prepare the points, take what the store holds and read the files of the rest
    (the first half of :func:`evaluate`)."""
    with sources_fixed():  # the built-in FMUs' sources are checked once, not per point
        preparer = Preparer(base)
        prepared = [preparer.prepare(p) for p in points]
        point_store = PointStore(store) if store is not None else None
        found = _known_results(prepared, point_store)
        todo = list({p.key: p for p in prepared if p.key not in found}.values())
        bundle = FileBundle()
        tasks = [pack(p.experiment, bundle, preparer.files(p.experiment)) for p in todo]
    return Plan(prepared, found, todo, tasks, bundle, point_store)


def execute(plan: Plan, *, backend: Backend | None = None,
            progress: bool = True) -> list[PointResult]:
    """Compute the points of ``plan`` still to do (the second half of :func:`evaluate`,
    which says what the arguments are); each result is stored as it arrives."""
    found = dict(plan.found)
    if progress and plan.store is not None:
        reused = sum(r.reused for r in found.values())
        log.info("sweep: %d distinct points: %d reused from %s, %d to compute",
                 len(found) + len(plan.todo), reused, plan.store.folder, len(plan.todo))
    if plan.todo:
        computed: dict[str, PointResult] = {}
        try:
            _compute(plan, backend, progress, done=len(found), results=computed)
        except KeyboardInterrupt:
            found.update(computed)
            raise EvaluationInterrupted(_in_order(plan.prepared, found)) from None
        found.update(computed)
    return _in_order(plan.prepared, found)


class EvaluationInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`evaluate`; ``results`` as evaluate returns them, the points
    not computed in error :data:`NOT_COMPUTED`."""

    def __init__(self, results: list[PointResult]) -> None:
        super().__init__("interrupted")
        self.results = results


def _in_order(prepared: list[PreparedPoint], found: dict[str, PointResult]
              ) -> list[PointResult]:
    missing = PointResult({}, "", "error", [], NOT_COMPUTED)
    return [replace(found.get(p.key, replace(missing, key=p.key)), overrides=p.overrides)
            for p in prepared]


def _known_results(prepared: list[PreparedPoint], store: PointStore | None
                   ) -> dict[str, PointResult]:
    """Invalid points (errors) and points the store holds, by key."""
    found: dict[str, PointResult] = {}
    for p in prepared:
        if p.experiment is None:
            found[p.key] = PointResult(p.overrides, p.key, "error", [], p.error)
        elif store is not None and p.key not in found:
            record = store.load(p.key)
            if record is not None:
                found[p.key] = PointResult(p.overrides, p.key, record["status"],
                                           record["runs"], None, reused=True)
    return found


BATCH = 8
"""Most points sent to a local worker at once (fewer, larger messages; a batch is split
into single points when its worker dies)."""
GUIDED_SHARE = 2
"""A batch of :func:`guided_batches` is 1 / (GUIDED_SHARE x workers) of the points left."""
GUIDED_SMALLEST = 2
"""Fewest points in a batch of :func:`guided_batches` (fewer when workers would idle)."""
GUIDED_LARGEST = 32
"""Most points in a batch of :func:`guided_batches`: a batch's results arrive (and are
stored) when it ends, so this bounds what a Ctrl-C or a lost worker costs again."""


def batches(n_points: int, workers: int) -> list[list[int]]:
    """The point indices 0 ... n_points - 1 in batches of at most :data:`BATCH`, small
    enough that every worker gets about four (the last ones end together)."""
    size = max(1, min(BATCH, n_points // (4 * max(workers, 1))))
    return [list(range(i, min(i + size, n_points))) for i in range(0, n_points, size)]


def guided_batches(n_points: int, workers: int) -> list[list[int]]:
    """The point indices 0 ... n_points - 1 in batches that shrink (guided scheduling):
    each a share of the points still left (:data:`GUIDED_SHARE`), so that few calls go
    through a scheduler, which costs a round trip each (300 points, 2 workers: 19 calls of
    32, ..., 27, 21, ... 1 points), and the last ones, small, end together."""
    out, start, workers = [], 0, max(workers, 1)
    while start < n_points:
        left = n_points - start
        share = -(-left // (GUIDED_SHARE * workers))  # (rounded up)
        size = min(GUIDED_LARGEST, max(min(GUIDED_SMALLEST, -(-left // workers)), share))
        out.append(list(range(start, min(start + size, n_points))))
        start += size
    return out


def _compute(plan: Plan, backend: Backend | None, progress: bool, *, done: int,
             results: dict[str, PointResult]) -> None:
    """Run the points in batches, adding each result to ``results`` as it arrives; the
    points of a batch whose worker died (or that failed as a whole) are run again one by
    one, so that only the point at fault is in error."""
    own = backend is None
    if backend is None:
        backend = LocalBackend(min(usable_cpus(), len(plan.todo)))
    try:
        with _Progress(done + len(plan.todo), done, enabled=progress) as bar:
            split = guided_batches if backend.few_calls else batches
            todo = split(len(plan.todo), backend.workers)
            while todo:
                again = []
                tasks = [[plan.tasks[i] for i in batch] for batch in todo]
                for outcome in backend.map(run_points, tasks, bundle=plan.bundle):
                    batch = todo[outcome.index]
                    if outcome.error is not None and len(batch) > 1:
                        again += [[i] for i in batch]
                        continue
                    values = outcome.value or [(None, outcome.error)] * len(batch)
                    for i, (value, error) in zip(batch, values, strict=True):
                        _arrived(plan, plan.todo[i], Done(i, value, error), results, bar)
                todo = again
    finally:
        if own:
            backend.close()


def _arrived(plan: Plan, point: PreparedPoint, outcome: Done,
             results: dict[str, PointResult], bar: _Progress) -> None:
    """Store (unless in error or contained) and count a point's outcome."""
    result = _result(point, outcome)
    if plan.store is not None and result.status != "error" and not result.contained:
        plan.store.save(point.key, _record(point, result))
    results[point.key] = result
    bar.add(result)


def _result(point: PreparedPoint, outcome: Done) -> PointResult:
    if outcome.error is not None:
        return PointResult(point.overrides, point.key, "error", [], outcome.error)
    runs = outcome.value
    statuses = {r["status"] for r in runs}
    if "interrupted" in statuses:
        return PointResult(point.overrides, point.key, "error", runs, NOT_COMPUTED)
    return PointResult(point.overrides, point.key, "failed" if statuses - {"ok"} else "ok",
                       runs)


def _record(point: PreparedPoint, result: PointResult) -> dict[str, Any]:
    """What the store keeps of a point: enough to read it without the sweep file."""
    return {"overrides": result.overrides, "status": result.status, "runs": result.runs,
            "version": __version__, "experiment": result_data(point.experiment)}


class _Progress:
    """tqdm bar on stderr: points done, failed, errors, remaining."""

    def __init__(self, total: int, initial: int, *, enabled: bool) -> None:
        self._bar = Bar(total=total, initial=initial, unit="point", desc="sweep",
                         file=sys.stderr, disable=None if enabled else True,
                         dynamic_ncols=True)  # None: off when stderr is not a terminal
        self._counts = {"failed": 0, "error": 0}

    def add(self, result: PointResult) -> None:
        if result.status in self._counts:
            self._counts[result.status] += 1
        self._bar.update(1)
        remaining = self._bar.total - self._bar.n
        self._bar.set_postfix_str(f"failed {self._counts['failed']}, errors "
                                  f"{self._counts['error']}, remaining {remaining}")

    def __enter__(self) -> _Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self._bar.close()
