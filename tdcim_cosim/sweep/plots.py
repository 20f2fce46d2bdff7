"""Figures of a sweep (PNG, matplotlib without pyplot).

- :func:`plot_curves`: a metric against one swept key, one curve per controller label
  (and per value of the other varying keys); failed runs are crosses in a strip above.
- :func:`plot_heatmap`: a metric over two swept keys for one label; failed cells crossed.
- :func:`plot_stability_map`: per curve, the largest bounded Mbar/M, with the theory.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure

from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.outputs.plots import save_png
from tdcim_cosim.sweep.points import fmu_variables
from tdcim_cosim.sweep.stability_map import CONTROLLER_PARAM, StabilityLimit
from tdcim_cosim.sweep.table import METRIC_UNITS, metric_value

DPI = 120
FAILED_COLOR = "tab:red"
_TOP_UNITS = {"step": "s", "start_time": "s", "duration": "s",
              "divergence.max_abs_error": "rad", "divergence.max_abs_q": "rad",
              "divergence.max_abs_qd": "rad/s", "divergence.max_abs_tau": "N.m"}
_CONTROLLER_UNITS = {"Mbar": "kg.m2", "KD": "1/s", "KP": "1/s2", "KI": "1/s3",
                     "filter_time_constant": "s", "period": "s"}


def parameter_unit(path: str, experiment: Experiment) -> str | None:
    """The unit of a swept key path where known (FMU units for plant parameters)."""
    if path in _TOP_UNITS:
        return _TOP_UNITS[path]
    m = CONTROLLER_PARAM.match(path)
    if m:
        return _CONTROLLER_UNITS.get(m[1])
    if path.startswith("plant.parameters."):
        try:
            variable = fmu_variables(experiment).get(path.split(".", 2)[2])
        except Exception:  # noqa: BLE001 -- a unit is a nicety, never a reason to fail
            return None
        return getattr(variable, "unit", None)
    return None


def axis_label(path: str, experiment: Experiment) -> str:
    """``path [unit]`` (just ``path`` when the unit is unknown)."""
    unit = parameter_unit(path, experiment)
    return f"{path} [{unit}]" if unit else path


def metric_label(metric: str, joint: int | None) -> str:
    """``max_abs_error_deg (max over joints) [deg]``."""
    which = f"joint {joint}" if joint is not None else "max over joints"
    return f"{metric} ({which}) [{METRIC_UNITS[metric]}]"


def _figure(width: float = 8.0, height: float = 5.0, **subplots: Any) -> tuple[Figure, Any]:
    """A figure of ``width`` x ``height`` [in] and its axes (``Figure.subplots``)."""
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(**subplots)


def _number(value: Any) -> float | None:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) \
        else None


def plot_curves(rows: Sequence[dict[str, Any]], x: str, path: Path, *, metric: str,
                experiment: Experiment, group_by: Sequence[str] = (),
                joint: int | None = None) -> Path:
    """``metric`` against swept key ``x``: a curve per label and per value of ``group_by``
    (:func:`curves_figure`), written to ``path``."""
    return save_png(curves_figure(rows, x, metric=metric, experiment=experiment,
                                  group_by=group_by, joint=joint), path)


def curves_figure(rows: Sequence[dict[str, Any]], x: str, *, metric: str,
                  experiment: Experiment, group_by: Sequence[str] = (),
                  joint: int | None = None) -> Figure:
    """The figure of :func:`plot_curves`. Runs that failed are crosses at their x in a
    strip above the curves, a row per curve with failed runs (in the legend's order and
    the curve's colour), so that they never hide a curve's points."""
    curves = _curves(rows, x, metric, joint, group_by)
    failing = [name for name, points in curves.items() if not all(ok for *_, ok in points)]
    row = {name: i for i, name in enumerate(failing)}  # its row in the strip
    fig, ax, strip = _axes_for(len(failing))
    for i, (name, points) in enumerate(curves.items()):
        points.sort()
        ok = [(a, b) for a, b, good in points if good]
        (line,) = ax.plot(*zip(*ok, strict=True) if ok else ([], []), marker=".", label=name,
                          color=f"C{i % 10}", linestyle=LINE_STYLES[i // 10 % len(LINE_STYLES)])
        bad = [a for a, _, good in points if not good]
        if bad:
            strip.plot(bad, [row[name]] * len(bad), "x", color=line.get_color())
    _log_if_wide(ax, [b for pts in curves.values() for _, b, good in pts if good])
    ax.set_xlabel(axis_label(x, experiment))
    ax.set_ylabel(metric_label(metric, joint))
    (strip or ax).set_title(f"{experiment.name}: {metric}")
    ax.grid(True, alpha=0.3)
    if strip is not None:
        _failed_strip(strip, len(failing))
    if curves:
        ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


LINE_STYLES = ("-", "--", ":", "-.")
"""Line style of the curves of :func:`plot_curves`, a new one every ten curves (the ten
colours of matplotlib's cycle), so that no two curves look alike up to forty."""

STRIP_ROW = 0.14
"""Height of a row of the failed-runs strip of :func:`plot_curves` [in]."""


def _curves(rows: Sequence[dict[str, Any]], x: str, metric: str, joint: int | None,
            group_by: Sequence[str]) -> dict[str, list[tuple[float, float, bool]]]:
    """Curve name -> its (x, metric, run ok) points, in the rows' order."""
    curves: dict[str, list[tuple[float, float, bool]]] = {}
    for row in rows:
        xv = _number(row.get(x))
        if xv is None or row.get("label") is None:
            continue
        name = row["label"] + "".join(f", {short_key(k)} = {_short(row.get(k))}"
                                      for k in group_by)
        curves.setdefault(name, []).append((xv, metric_value(row, metric, joint),
                                            row["status"] == "ok"))
    return curves


def _axes_for(failing: int) -> tuple[Figure, Any, Any]:
    """(figure, curves axes, failed-runs strip above them or None) for ``failing``
    curves with failed runs."""
    if not failing:
        fig, ax = _figure(11.0, 5.5)
        return fig, ax, None
    strip_height = 0.25 + STRIP_ROW * failing
    fig, (strip, ax) = _figure(11.0, 5.5 + strip_height, nrows=2, sharex=True,
                               height_ratios=[strip_height, 5.5])
    return fig, ax, strip


def _failed_strip(strip, rows: int) -> None:
    strip.set_ylim(rows - 0.5, -0.5)  # the first curve on top, as in the legend
    strip.set_yticks([])
    strip.set_ylabel("failed runs\n(legend order)", rotation=0, ha="right", va="center")
    strip.tick_params(axis="x", labelbottom=False)
    strip.grid(True, axis="x", alpha=0.3)


def short_key(path: str) -> str:
    """The last part of a key path: ``tau_c`` for ``plant.parameters.tau_c``."""
    return path.rsplit(".", 1)[-1]


def _log_if_wide(ax, values: list[float]) -> None:
    finite = [v for v in values if math.isfinite(v) and v > 0]
    if finite and max(finite) / min(finite) > 100:
        ax.set_yscale("log")


def _short(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else json.dumps(value) \
        if isinstance(value, (list, dict)) else str(value)


def plot_heatmap(rows: Sequence[dict[str, Any]], x: str, y: str, label: str, path: Path, *,
                 metric: str, experiment: Experiment, joint: int | None = None) -> Path:
    """``metric`` of the runs labelled ``label`` over swept keys ``x`` and ``y``.

    Cells without a result are blank; cells whose run failed are crossed out.
    """
    cells = {(_number(r.get(x)), _number(r.get(y))): r for r in rows if r.get("label") == label}
    xs = sorted({cx for cx, _ in cells if cx is not None})
    ys = sorted({cy for _, cy in cells if cy is not None})
    grid = np.full((len(ys), len(xs)), np.nan)
    failed = []
    for (cx, cy), row in cells.items():
        if cx is None or cy is None:
            continue
        i, j = ys.index(cy), xs.index(cx)
        if row["status"] == "ok":
            grid[i, j] = metric_value(row, metric, joint)
        else:
            failed.append((j, i))
    fig, ax = _figure()
    mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, grid,
                         norm=_norm(grid), shading="flat", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=metric_label(metric, joint))
    if failed:
        ax.plot(*zip(*failed, strict=True), "x", color=FAILED_COLOR, label="failed/diverged")
        ax.legend(fontsize="small", loc="upper right")
    _ticks(ax.set_xticks, xs)
    _ticks(ax.set_yticks, ys)
    ax.set_xlabel(axis_label(x, experiment))
    ax.set_ylabel(axis_label(y, experiment))
    ax.set_title(f"{experiment.name}: {label}, {metric}")
    return save_png(fig, path)


def _ticks(set_ticks, values: list[float], most: int = 12) -> None:
    step = max(1, math.ceil(len(values) / most))
    positions = list(range(0, len(values), step))
    set_ticks(positions, [f"{values[i]:g}" for i in positions])


def _norm(grid: np.ndarray):
    finite = grid[np.isfinite(grid) & (grid > 0)]
    if finite.size and finite.max() / finite.min() > 100:
        return LogNorm(finite.min(), finite.max())
    return Normalize()


def plot_stability_map(limits: Sequence[StabilityLimit], path: Path, *,
                       experiment: Experiment, series: str | None = None,
                       range_: tuple[float, float] | None = None) -> Path:
    """Horizontal bars: the largest bounded ratio per curve, theory as black ticks, the
    linear closed loop's edge (python-control) as diamonds over each bar.

    Parameters
    ----------
    limits : sequence of StabilityLimit
        from :func:`tdcim_cosim.sweep.stability_map.stability_limits`
    series : str, optional
        a key of the limits' groups drawn as side-by-side bars (e.g. the friction level)
    range_ : (float, float), optional
        the swept range of the ratio, shaded
    """
    categories: dict[str, dict[Any, StabilityLimit]] = {}
    for lim in limits:
        rest = {k: v for k, v in lim.group.items() if k != series
                and not k.endswith(".acceleration")}
        name = f"{lim.label} / {lim.acceleration}" + "".join(
            f", {short_key(k)} = {_short(v)}" for k, v in rest.items())
        categories.setdefault(name, {})[lim.group.get(series) if series else None] = lim
    values = sorted({v for c in categories.values() for v in c}, key=_short)
    fig, ax = _figure(9.0, 1.2 + 0.55 * len(categories) * max(1, len(values)))
    height = 0.8 / max(1, len(values))
    names = list(categories)
    linear_labelled = False
    for k, value in enumerate(values):
        label = f"{short_key(series)} = {_short(value)}" if series else "bounded up to"
        ys = [i + (k - (len(values) - 1) / 2) * height for i in range(len(names))]
        widths = [(categories[n].get(value) or StabilityLimit("", "", "")).bounded or 0.0
                  for n in names]
        ax.barh(ys, widths, height=height * 0.9, label=label)
        for y, n in zip(ys, names, strict=True):
            lim = categories[n].get(value)
            if lim is not None and lim.unbounded is None:
                ax.plot([lim.bounded], [y], ">", color="black", markersize=5)
            if lim is not None and lim.linear is not None:
                ax.plot([lim.linear], [y], "D", color="tab:red", markersize=5,
                        markeredgecolor="black", markeredgewidth=0.5,
                        label=None if linear_labelled else
                        "linear closed loop, frictionless (python-control)")
                linear_labelled = True
    labelled = False
    for i, n in enumerate(names):
        theory = next(iter(categories[n].values())).theory
        if theory is not None:
            ax.plot([theory, theory], [i - 0.45, i + 0.45], color="black", linewidth=2,
                    label=None if labelled else "theory (NOTES.md)")
            labelled = True
    if range_ is not None:
        ax.axvspan(*range_, color="0.9", zorder=0, label="swept range")
    ax.set_yticks(range(len(names)), names)
    ax.invert_yaxis()
    ax.set_xlabel("largest bounded Mbar / M [1]  (> : bounded over the whole range)")
    ax.set_title(f"{experiment.name}: stability limits")
    ax.grid(True, axis="x", alpha=0.3)
    fig.legend(fontsize="small", loc="outside lower center", ncols=3)
    return save_png(fig, path)
