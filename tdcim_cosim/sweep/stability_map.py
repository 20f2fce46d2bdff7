"""Stability maps: the largest Mbar/M for which a controller stayed bounded.

From a sweep (:func:`stability_limits`), or found precisely by bisection with the engine
(:func:`bisect_limits`), and compared with the scalar limits of NOTES.md "Stability":
TDC Mbar < 2 M with any estimator; TDCIM Mbar < 4/3 M with the velocity difference or
the plant's acceleration, Mbar < 2/3 M with the double position difference.

A *curve* is one controller label under fixed values of the other swept keys (e.g. one
estimator, one friction level). Along it the parameter is assumed stable below a limit
and unstable above: the limit is bracketed by the largest bounded value below the first
value that failed, and that failed value.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.machine import usable_cpus
from tdcim_cosim.sweep.backends import Backend, LocalBackend
from tdcim_cosim.sweep.engine import PointResult, evaluate
from tdcim_cosim.sweep.overrides import SELECT, apply_overrides
from tdcim_cosim.sweep.table import varying_columns

DEFAULT_ESTIMATOR = "velocity_difference"
THEORY: dict[tuple[str, str], float] = {
    ("tdc", "velocity_difference"): 2.0,
    ("tdc", "position_difference"): 2.0,
    ("tdc", "plant"): 2.0,
    ("tdcim", "velocity_difference"): 4.0 / 3.0,
    ("tdcim", "position_difference"): 2.0 / 3.0,
    ("tdcim", "plant"): 4.0 / 3.0,
}
"""(controller class, acceleration estimator) -> largest stable Mbar/M, frictionless 1-DOF."""

CONTROLLER_PARAM = re.compile(r"^controllers\[(?:\d+|\*)\]\.params\.(\w+)$")
"""A swept controller parameter's key path; group 1 is the parameter's name."""


def theoretical_limit(controller: str, acceleration: str | None) -> float | None:
    """Largest stable Mbar/M for a built-in controller class and estimator; None if unknown."""
    name = controller.rsplit(":", 1)[-1].lower()
    return THEORY.get((name, acceleration or DEFAULT_ESTIMATOR))


@dataclass(frozen=True)
class StabilityLimit:
    """The stability limit of one curve, as a ratio parameter / inertia.

    Attributes
    ----------
    label : str
        controller label
    controller : str
        controller class spec
    acceleration : str
        acceleration estimator in use
    group : dict
        the other swept key paths and their values on this curve
    bounded : float or None
        largest tested ratio below the first failure that stayed bounded (None when the
        smallest one failed)
    unbounded : float or None
        smallest tested ratio that failed (None when none did)
    theory : float or None
        the theoretical limit, when known
    linear : float or None
        the largest stable ratio of the discrete closed loop on the frictionless plant with
        this curve's gains, estimator and sample period (:mod:`tdcim_cosim.analysis.linear`);
        None when not computed or not a TDC/TDCIM
    """

    label: str
    controller: str
    acceleration: str
    group: dict[str, Any] = field(default_factory=dict)
    bounded: float | None = None
    unbounded: float | None = None
    theory: float | None = None
    linear: float | None = None

    @property
    def limit(self) -> float | None:
        """Estimate of the limit: the middle of the bracket (its known end if open)."""
        if self.bounded is None or self.unbounded is None:
            return self.bounded if self.unbounded is None else self.unbounded
        return 0.5 * (self.bounded + self.unbounded)

    @property
    def relative_error(self) -> float | None:
        """(limit - theory) / theory, when both are known."""
        if self.limit is None or self.theory is None:
            return None
        return (self.limit - self.theory) / self.theory


EdgePrediction = Callable[[str, dict[str, Any], float, float], "float | None"]
"""(controller class, params, step L [s], inertia M [kg.m2]) -> predicted largest stable
Mbar/M, or None: e.g. :func:`tdcim_cosim.analysis.linear_check.linear_edge` (the analysis
layer builds on the sweep, so it is passed in, not imported here)."""


def predicted_edges(base: Experiment, parameter: str, points: Sequence[Mapping[str, Any]], *,
                    inertia: float = 1.0) -> list[tuple[str, dict[str, Any], float, float]]:
    """The arguments :func:`stability_limits` will call ``predict`` with, known before
    the points run (to compute them meanwhile): per controller and distinct setting of
    the other controller parameters swept and of ``step`` — up to the controller's own
    ``parameter`` value, which a prediction of the edge over it does not use."""
    settings = {json.dumps({k: v for k, v in p.items() if k != parameter and (
        k == "step" or k.startswith("controllers"))}, sort_keys=True, default=str)
        for p in points}
    out = []
    for setting in settings:
        overrides = json.loads(setting)
        try:
            experiment = apply_overrides(base, overrides)
        except UserError:  # the points say so when they run
            continue
        out += [(c.kind, dict(c.params), experiment.step, inertia)
                for c in experiment.controllers]
    return out


def stability_limits(results: Sequence[PointResult], parameter: str, *,
                     inertia: float = 1.0, step: float | None = None,
                     predict: EdgePrediction | None = None) -> list[StabilityLimit]:
    """The limit of each curve of a sweep.

    Parameters
    ----------
    results : sequence of PointResult
        a sweep over ``parameter`` (points in error are ignored)
    parameter : str
        the swept key path (``controllers[*].params.Mbar``); for a controller parameter
        the value each run used is read from its params
    inertia : float
        M [kg.m2]: ratios are parameter / inertia
    step : float, optional
        the experiment's step L [s] (a swept ``step`` overrides it)
    predict : callable, optional
        with ``step``: each curve's ``linear`` limit is ``predict(controller, params, L,
        inertia)``

    Returns
    -------
    list of StabilityLimit
        one per curve, in order of first appearance
    """
    others = [c for c in varying_columns(results) if c != parameter]
    curves: dict[str, tuple[dict[str, Any], list[tuple[float, bool]]]] = {}
    for r in results:
        if r.status == "error":
            continue
        group = {c: r.overrides.get(c) for c in others}
        for run in r.runs:
            key = json.dumps([run["label"], group], sort_keys=True, default=str)
            if key not in curves:
                identity = _identity(run, group)
                if predict is not None and step is not None:
                    identity["linear"] = predict(run["controller"], run.get("params") or {},
                                                 float(r.overrides.get("step", step)),
                                                 inertia)
                curves[key] = (identity, [])
            curves[key][1].append((_value(r, run, parameter) / inertia, run["status"] == "ok"))
    return [_limit(identity, samples) for identity, samples in curves.values()]


def _identity(run: dict[str, Any], group: dict[str, Any]) -> dict[str, Any]:
    acceleration = (run.get("params") or {}).get("acceleration", DEFAULT_ESTIMATOR)
    return {"label": run["label"], "controller": run["controller"],
            "acceleration": acceleration, "group": group,
            "theory": theoretical_limit(run["controller"], acceleration)}


def _value(result: PointResult, run: dict[str, Any], parameter: str) -> float:
    m = CONTROLLER_PARAM.match(parameter)
    if m and m[1] in (run.get("params") or {}):
        return float(run["params"][m[1]])
    return float(result.overrides[parameter])


def _limit(identity: dict[str, Any], samples: list[tuple[float, bool]]) -> StabilityLimit:
    bounded = unbounded = None
    for x, ok in sorted(samples):
        if not ok:
            unbounded = x
            break
        bounded = x
    return StabilityLimit(**identity, bounded=bounded, unbounded=unbounded)


def bisect_limits(base: Experiment, parameter: str, curves: Sequence[Mapping[str, Any]], *,
                  low: float, high: float, rel_tol: float = 0.01, inertia: float = 1.0,
                  backend: Backend | None = None, store: Path | None = None,
                  progress: bool = False) -> list[StabilityLimit]:
    """Find the limit of each controller of each curve by bisection on ``parameter``.

    Each iteration evaluates one point per open bracket, all at once on the backend.

    Parameters
    ----------
    base : Experiment
        the experiment (its divergence bounds decide what "bounded" is)
    parameter : str
        key path of the bisected value (``controllers[*].params.Mbar``)
    curves : sequence of mapping
        fixed overrides per curve (``{"controllers[*].params.acceleration": "plant"}``);
        every controller of the curve (or of its ``controllers`` selection) is bisected
    low, high : float
        the search range of the parameter
    rel_tol : float
        stop when a bracket is narrower than ``rel_tol`` times its upper end
    inertia : float
        M [kg.m2]: results are ratios parameter / inertia
    backend, store, progress
        as :func:`tdcim_cosim.sweep.engine.evaluate`

    Returns
    -------
    list of StabilityLimit
        per curve, per controller
    """
    own = backend is None
    backend = backend or LocalBackend(usable_cpus())
    try:
        run = _Evaluator(base, parameter, backend, store, progress)
        brackets = run.initial(curves, low, high)
        while any(b.open(rel_tol) for b in brackets):
            open_ = [b for b in brackets if b.open(rel_tol)]
            for b, ok in zip(open_, run.probe(open_), strict=True):
                b.narrow(ok)
    finally:
        if own:
            backend.close()
    return [b.result(inertia) for b in brackets]


@dataclass
class _Bracket:
    """low stayed bounded, high did not (either may be None: outside the range)."""

    curve: dict[str, Any]
    identity: dict[str, Any]
    low: float | None
    high: float | None

    def open(self, rel_tol: float) -> bool:
        return (self.low is not None and self.high is not None
                and self.high - self.low > rel_tol * self.high)

    @property
    def middle(self) -> float:
        return 0.5 * (self.low + self.high)

    def narrow(self, ok: bool) -> None:
        if ok:
            self.low = self.middle
        else:
            self.high = self.middle

    def result(self, inertia: float) -> StabilityLimit:
        def ratio(x: float | None) -> float | None:
            return None if x is None else x / inertia

        return StabilityLimit(**self.identity, bounded=ratio(self.low),
                              unbounded=ratio(self.high))


@dataclass
class _Evaluator:
    base: Experiment
    parameter: str
    backend: Backend
    store: Path | None
    progress: bool

    def _evaluate(self, points: list[dict[str, Any]]) -> list[PointResult]:
        return evaluate(self.base, points, backend=self.backend, store=self.store,
                        progress=self.progress)

    def initial(self, curves: Sequence[Mapping[str, Any]], low: float, high: float
                ) -> list[_Bracket]:
        """Both ends of the range for every curve; a bracket per curve and controller."""
        points = [{**c, self.parameter: x} for c in curves for x in (low, high)]
        results = self._evaluate(points)
        brackets = []
        for i, curve in enumerate(curves):
            at_low, at_high = results[2 * i], results[2 * i + 1]
            for run_low, run_high in zip(_runs(at_low), _runs(at_high), strict=True):
                brackets.append(_Bracket(
                    {**curve, SELECT: [run_low["label"]]}, _identity(run_low, dict(curve)),
                    low if run_low["status"] == "ok" else None,
                    high if run_high["status"] != "ok" else None))
        for b in brackets:  # the whole range bounded, or not even its low end
            if b.low is None:
                b.high = low
            elif b.high is None:
                b.low = high
        return brackets

    def probe(self, brackets: list[_Bracket]) -> list[bool]:
        """Whether each bracket's controller stays bounded at the bracket's middle."""
        results = self._evaluate([{**b.curve, self.parameter: b.middle} for b in brackets])
        return [_runs(r)[0]["status"] == "ok" for r in results]


def _runs(result: PointResult) -> list[dict[str, Any]]:
    if result.status == "error":
        raise RuntimeError(f"point {result.overrides} could not run: {result.error}")
    return result.runs
