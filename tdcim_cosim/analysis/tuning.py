"""Tuning the diagonal Mbar of a controller, as the paper did for Table III.

For each controller, a grid search over the diagonal entries of Mbar minimises the
objective: the sum over joints of each joint's maximum tracking error [deg] (so every
entry of Mbar is tuned for its own joint's error, not only the joint with the largest
error). A candidate is admissible when

- its run stays bounded (a diverged or failed run is marked ``diverged``),
- the paper's sufficient stability condition holds along the reference with the
  plant's M(q) (Theorem 1 for TDCIM, ||I - M^-1 Mbar|| < 1 for TDC; else ``condition``),
- its torque does not chatter: the chattering index (``torque_chattering`` of
  :mod:`tdcim_cosim.experiment.metrics`) stays at most ``max_chattering`` on every joint
  (else ``chattering``). On hardware, an Mbar at the edge of stability shows as
  vibration long before it diverges; tuning for the error alone would pick it.

The grid is geometric,
``grid`` values per joint from ``span[0]`` to ``span[1]`` times the joint's inertia M_ii
(its mean along the reference, from the plant FMU): the natural scale of Mbar, since TDC
is stable up to about 2 M and TDCIM up to about 4/3 M. The result does not depend on the
Mbar written in the experiment file. A second, finer grid of the same size around the
best point follows (``refine``). Each candidate is a full co-simulation run on the sweep engine
(:func:`tdcim_cosim.sweep.engine.evaluate`), so candidates run in parallel and a
rerun into the same folder reuses the points already computed.

Up to two joints the grid is full (grid^n points). Beyond, the search scales with n
(grid (n + 1) points): first a shared scale s on every joint's mean inertia (Mbar =
s M_ii, s on the geometric grid over ``span``), then each joint in turn over its own
grid with the others at the best so far (one pass of coordinate search). Each stage
keeps the best admissible point found so far.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.analysis.stability import along
from tdcim_cosim.analysis.stability_check import (
    Condition,
    condition_holds,
    condition_of,
    reference_masses,
)
from tdcim_cosim.controllers.base import as_diagonal
from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.sweep.backends import Backend
from tdcim_cosim.sweep.engine import PointResult, evaluate

MAX_TUNED_JOINTS = 2
CONDITION_INTERVAL = 0.05
"""Sampling interval [s] of the reference for the stability condition."""


@dataclass(frozen=True)
class Landscape:
    """The objective over one grid.

    Attributes
    ----------
    axes : list of ndarray
        the Mbar values tried per joint [kg.m2]
    objective : ndarray, shape (len(axes[0]), ..., len(axes[n-1]))
        sum over joints of the maximum tracking error [deg]; inf where the run failed
    verdict : ndarray of str, same shape
        'ok', 'diverged', 'condition' or 'chattering' (see the module docstring)
    """

    axes: list[NDArray[np.float64]]
    objective: NDArray[np.float64]
    verdict: NDArray[np.str_]
    points: NDArray[np.float64] | None = None
    label: str = ""

    @property
    def admissible(self) -> NDArray[np.bool_]:
        return self.verdict == "ok"

    @property
    def best_index(self) -> tuple[int, ...]:
        masked = np.where(self.admissible, self.objective, np.inf)
        return tuple(int(i) for i in np.unravel_index(np.argmin(masked), masked.shape))

    @property
    def best_Mbar(self) -> NDArray[np.float64]:
        if self.points is not None:
            return np.array(self.points[self.best_index])
        return np.array([axis[i] for axis, i in zip(self.axes, self.best_index, strict=True)])

    @property
    def best_objective(self) -> float:
        """The objective at the best admissible point; inf when none is admissible."""
        index = self.best_index
        return float(self.objective[index]) if self.admissible[index] else np.inf


@dataclass(frozen=True)
class TuneResult:
    """The tuning of one controller: the coarse and refined landscapes and the best Mbar."""

    label: str
    index: int
    start_Mbar: NDArray[np.float64]
    coarse: Landscape
    fine: Landscape | None
    stages: tuple[Landscape, ...] = ()

    @property
    def landscapes(self) -> list[Landscape]:
        """Every landscape searched, in order."""
        return [self.coarse, *([self.fine] if self.fine is not None else []), *self.stages]

    @property
    def final(self) -> Landscape:
        """The landscape holding the best admissible point (the later one on a tie)."""
        best = self.coarse
        for land in self.landscapes[1:]:
            if land.best_objective <= best.best_objective:
                best = land
        return best

    @property
    def best_Mbar(self) -> NDArray[np.float64]:
        return self.final.best_Mbar

    @property
    def best_objective(self) -> float:
        return self.final.best_objective


def tune(experiment: Experiment, *, labels: Sequence[str] | None = None, grid: int = 9,
         span: tuple[float, float] = (0.0625, 2.0), refine: bool = True,
         max_chattering: float = 2.0, backend: Backend | None = None,
         store: Path | None = None, progress: bool = True) -> list[TuneResult]:
    """Tune Mbar of the controllers ``labels`` (default: every controller with an Mbar)."""
    if grid < 2:
        raise UserError(f"--grid: expected at least 2 values per joint, got {grid}")
    if not 0 < span[0] < span[1]:
        raise UserError(f"--span: expected 0 < low < high, got {span}")
    n = experiment.plant.n
    indices = _indices(experiment, labels)
    times, masses = reference_masses(experiment, CONDITION_INTERVAL)
    search = _Search(experiment, times, masses, max_chattering, backend, store, progress)
    scale = np.mean(np.diagonal(masses, axis1=1, axis2=2), axis=0)  # mean M_ii [kg.m2]
    results = []
    for index in indices:
        spec = experiment.controllers[index]
        start = as_diagonal(spec.params["Mbar"], n, f"controllers[{index}].params.Mbar")
        if n > MAX_TUNED_JOINTS:
            results.append(_tune_scaled(search, index, spec.label, start, scale, grid, span))
            continue
        coarse = search.landscape(index, [m * np.geomspace(*span, grid) for m in scale])
        fine = None
        if refine and np.isfinite(coarse.best_objective):
            ratio = (span[1] / span[0]) ** (1.0 / (grid - 1))
            fine = search.landscape(index, [m * np.geomspace(1 / ratio, ratio, grid)
                                            for m in coarse.best_Mbar])
            if not fine.best_objective <= coarse.best_objective:
                fine = None
        results.append(TuneResult(spec.label, index, start, coarse, fine))
    return results


def _tune_scaled(search: _Search, index: int, label: str, start: NDArray[np.float64],
                 scale: NDArray[np.float64], grid: int, span: tuple[float, float]
                 ) -> TuneResult:
    """Shared scale on the mean M_ii, then one coordinate pass (module docstring)."""
    factors = np.geomspace(*span, grid)
    coarse = search.landscape(index, [factors], np.outer(factors, scale),
                              label="shared scale s (Mbar = s mean M_ii)")
    best, best_objective = coarse.best_Mbar, coarse.best_objective
    stages = []
    for j in range(len(scale) if np.isfinite(best_objective) else 0):
        values = scale[j] * factors
        points = np.repeat(best[None, :], grid, axis=0)
        points[:, j] = values
        land = search.landscape(index, [values], points, label=f"Mbar[{j + 1}] [kg.m2]")
        stages.append(land)
        if land.best_objective <= best_objective:
            best, best_objective = land.best_Mbar, land.best_objective
    return TuneResult(label, index, start, coarse, None, tuple(stages))


def _indices(experiment: Experiment, labels: Sequence[str] | None) -> list[int]:
    known = [c.label for c in experiment.controllers]
    if labels:
        unknown = [label for label in labels if label not in known]
        if unknown:
            raise UserError(f"--controllers: no controller labelled {unknown[0]!r}; "
                            f"the experiment has {known}")
        return [known.index(label) for label in labels]
    return [i for i, c in enumerate(experiment.controllers) if "Mbar" in c.params]


@dataclass(frozen=True)
class _Search:
    experiment: Experiment
    times: NDArray[np.float64]
    masses: NDArray[np.float64]
    max_chattering: float
    backend: Backend | None
    store: Path | None
    progress: bool

    def landscape(self, index: int, axes: list[NDArray[np.float64]],
                  points: NDArray[np.float64] | None = None, label: str = "") -> Landscape:
        """The objective at every point of the grid ``axes`` (whose Mbar are ``points``
        when given, else the grid values themselves)."""
        spec = self.experiment.controllers[index]
        condition = condition_of(spec.class_)
        grid_points = list(np.ndindex(*(len(a) for a in axes)))
        candidates = ([[float(a[i]) for a, i in zip(axes, idx, strict=True)]
                       for idx in grid_points] if points is None else
                      [[float(x) for x in points[idx]] for idx in grid_points])
        sweep_points = [{f"controllers[{index}].params.Mbar": mbar,
                         "controllers": [spec.label]} for mbar in candidates]
        outcomes = evaluate(self.experiment, sweep_points, backend=self.backend, store=self.store,
                            progress=self.progress)
        shape = [len(a) for a in axes]
        objective = np.full(shape, math.inf)
        verdict = np.full(shape, "ok", dtype=object)
        for idx, mbar, outcome in zip(grid_points, candidates, outcomes, strict=True):
            objective[idx] = objective_of(outcome)
            verdict[idx] = self._verdict(outcome, objective[idx], condition, mbar)
        return Landscape(axes, objective, verdict.astype(str), points, label)

    def _verdict(self, outcome: PointResult, objective: float, condition: Condition | None,
                 mbar: list[float]) -> str:
        """'diverged', 'condition' (the sufficient condition fails along the reference),
        'chattering' or 'ok', in that order."""
        if not np.isfinite(objective):
            return "diverged"
        if condition is not None and not condition_holds(
                along(self.times, self.masses, np.array(mbar)), condition):
            return "condition"
        if max(outcome.runs[0]["torque_chattering"]) > self.max_chattering:
            return "chattering"
        return "ok"


def objective_of(outcome: PointResult) -> float:
    """Sum over joints of the maximum tracking error [deg]; inf unless the run was ok."""
    if outcome.status != "ok" or not outcome.runs or outcome.runs[0]["status"] != "ok":
        return math.inf
    return float(sum(outcome.runs[0]["max_abs_error_deg"]))
