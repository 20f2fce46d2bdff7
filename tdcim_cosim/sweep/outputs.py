"""What a sweep writes into its folder: ``points.csv``, the figures and ``sweep.md``.

Figures: the ``plots`` of the sweep section, or by default the metric against the first
numeric swept key (a curve per label and per value of the other varying keys) and, when
exactly two numeric keys vary, a heat map per label; ``stability_map.png`` (and
``stability_map.csv``) when the section has a ``stability_map``.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.outputs.forked import do_all
from tdcim_cosim.sweep.engine import PointResult
from tdcim_cosim.sweep.plots import plot_curves, plot_heatmap, plot_stability_map
from tdcim_cosim.sweep.spec import PlotSpec, SweepSpec
from tdcim_cosim.sweep.stability_map import EdgePrediction, StabilityLimit, stability_limits
from tdcim_cosim.sweep.table import point_rows, varying_columns, write_csv

CURVES_COST = 2.0
"""Time to draw a figure of curves, relative to a heat map's or the stability map's (how
:func:`~tdcim_cosim.outputs.forked.do_all` shares them out)."""


@dataclass(frozen=True)
class SweepOutputs:
    """Files written for a sweep.

    Attributes
    ----------
    csv : Path
        points.csv
    plots : list of Path
        PNG figures
    report : Path
        sweep.md
    limits : list of StabilityLimit
        the stability map's limits (empty without a ``stability_map``)
    """

    csv: Path
    plots: list[Path]
    report: Path
    limits: list[StabilityLimit]


def write_outputs(outdir: Path, base: Experiment, spec: SweepSpec,
                  results: Sequence[PointResult], *, backend: str = "",
                  predict: EdgePrediction | None = None) -> SweepOutputs:
    """Write points.csv, the figures and sweep.md into ``outdir``.

    Parameters
    ----------
    outdir : Path
        the sweep folder (exists)
    base : Experiment
        the base experiment
    spec : SweepSpec
        its sweep section
    results : sequence of PointResult
        from :func:`tdcim_cosim.sweep.engine.evaluate`, one per point
    backend : str
        where the points ran, for the report
    predict : callable, optional
        the stability map's predicted edge per curve (``linear`` of each limit), e.g.
        :func:`tdcim_cosim.analysis.linear_check.linear_edge`
    """
    from tdcim_cosim.sweep.report import render_report

    rows = point_rows(results)
    csv = write_csv(rows, outdir / "points.csv")
    specs = plot_specs(spec, results)
    figures = [functools.partial(_plot, p, rows, results, outdir, base, spec) for p in specs]
    costs = [CURVES_COST if p.y is None else len(_labels(rows)) for p in specs]
    limits: list[StabilityLimit] = []
    if spec.stability_map is not None:
        limits = _stability_map(outdir, base, spec, results, predict)
        figures.append(functools.partial(_stability_figure, limits, outdir, base, spec,
                                         results))
        costs.append(1.0)
    plots = [p for group in do_all(figures, costs) for p in group]  # side by side
    report = outdir / "sweep.md"
    report.write_text(render_report(base, spec, results, plots=plots, limits=limits,
                                    backend=backend), encoding="utf-8")
    return SweepOutputs(csv, plots, report, limits)


def plot_specs(spec: SweepSpec, results: Sequence[PointResult]) -> list[PlotSpec]:
    """The figures to draw: the section's ``plots``, else the defaults."""
    if spec.plots is not None:
        return list(spec.plots)
    numeric = [k for k in varying_columns(results) if _numeric(results, k)]
    if not numeric:
        return []
    specs = [PlotSpec(x=numeric[0])]
    if len(numeric) == 2:
        specs.append(PlotSpec(x=numeric[0], y=numeric[1]))
    return specs


def _numeric(results: Sequence[PointResult], key: str) -> bool:
    values = [r.overrides.get(key) for r in results]
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _plot(p: PlotSpec, rows: list[dict[str, Any]], results: Sequence[PointResult],
          outdir: Path, base: Experiment, spec: SweepSpec) -> list[Path]:
    metric = p.metric or spec.metric
    if p.y is None:
        others = [k for k in varying_columns(results) if k != p.x]
        path = outdir / f"curves_{metric}_vs_{_slug(p.x)}.png"
        return [plot_curves(rows, p.x, path, metric=metric, experiment=base, group_by=others,
                            joint=p.joint)]
    return [plot_heatmap(rows, p.x, p.y, label,
                         outdir / f"heatmap_{metric}_{_slug(p.x)}_{_slug(p.y)}_{_slug(label)}"
                                  ".png", metric=metric, experiment=base, joint=p.joint)
            for label in _labels(rows)]


def _labels(rows: list[dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(r["label"] for r in rows if r.get("label") is not None))


def _stability_figure(limits: list[StabilityLimit], outdir: Path, base: Experiment,
                      spec: SweepSpec, results: Sequence[PointResult]) -> list[Path]:
    sm = spec.stability_map
    xs = [float(r.overrides[sm.parameter]) / sm.inertia for r in results
          if isinstance(r.overrides.get(sm.parameter), (int, float))]
    swept = (min(xs), max(xs)) if xs else None
    return [plot_stability_map(limits, outdir / "stability_map.png", experiment=base,
                               series=sm.series, range_=swept)]


def _stability_map(outdir: Path, base: Experiment, spec: SweepSpec,
                   results: Sequence[PointResult], predict: EdgePrediction | None
                   ) -> list[StabilityLimit]:
    """The limits of the stability map, written to stability_map.csv."""
    sm = spec.stability_map
    limits = stability_limits(results, sm.parameter, inertia=sm.inertia, step=base.step,
                              predict=predict)
    rows = [{"label": lim.label, "controller": lim.controller,
             "acceleration": lim.acceleration, **lim.group,
             "bounded_ratio": lim.bounded, "first_unbounded_ratio": lim.unbounded,
             "theory_ratio": lim.theory, "linear_ratio": lim.linear,
             "relative_error": lim.relative_error}
            for lim in limits]
    write_csv(rows, outdir / "stability_map.csv")
    return limits


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text.replace("[*]", "")).strip("._") or "x"
