"""What ``tdcim-cosim tune`` writes: tune.json, a landscape plot per controller, tune.md,
and on request a new experiment file with the tuned Mbar."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

from tdcim_cosim.analysis.tuning import Landscape, TuneResult
from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.sweep.store import write_atomic

DPI = 120
MARKERS = {"diverged": ("x", "red", "diverged / failed"),
           "condition": ("+", "orange", "sufficient stability condition violated"),
           "chattering": (".", "0.3", "torque chatters")}


def rounded(mbar: np.ndarray, digits: int = 4) -> list[float]:
    """Mbar entries rounded to ``digits`` significant digits, for experiment files."""
    return [float(f"{v:.{digits}g}") for v in mbar]


def write_tune_outputs(outdir: Path, experiment: Experiment, results: Sequence[TuneResult],
                       *, settings: dict[str, Any]) -> list[Path]:
    """Write tune.json, landscape_<label>.png and tune.md into ``outdir``."""
    written = [_write_json(outdir / "tune.json", experiment, results, settings)]
    plots = [plot_landscape(r, outdir / f"landscape_{_slug(r.label)}.png", experiment)
             for r in results]
    written += plots
    report = outdir / "tune.md"
    write_atomic(report, render(experiment, results, plots, settings))
    return [*written, report]


def _landscape_dict(landscape: Landscape | None) -> dict[str, Any] | None:
    if landscape is None:
        return None
    extra = ({"label": landscape.label, "Mbar": landscape.points.tolist()}
             if landscape.points is not None else {})
    return {**extra, "axes": [a.tolist() for a in landscape.axes],
            "objective_deg": np.where(np.isfinite(landscape.objective), landscape.objective,
                                      None).tolist(),
            "verdict": landscape.verdict.tolist()}


def _write_json(path: Path, experiment: Experiment, results: Sequence[TuneResult],
                settings: dict[str, Any]) -> Path:
    data = {"experiment": experiment.name, "objective": "sum over joints of max |e| [deg]",
            "settings": settings,
            "controllers": [{"label": r.label, "index": r.index,
                             "start_Mbar": r.start_Mbar.tolist(),
                             "best_Mbar": rounded(r.best_Mbar),
                             "best_objective_deg": _finite(r.best_objective),
                             "coarse": _landscape_dict(r.coarse),
                             "fine": _landscape_dict(r.fine),
                             "stages": [_landscape_dict(s) for s in r.stages]}
                            for r in results]}
    write_atomic(path, json.dumps(data, indent=2) + "\n")
    return path


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def plot_landscape(result: TuneResult, path: Path, experiment: Experiment) -> Path:
    """The coarse landscape: objective over the Mbar grid, inadmissible points marked,
    the fine grid's extent outlined and the best point starred."""
    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    land = result.coarse
    if len(land.axes) == 1:
        _landscape_1d(ax, result)
    else:
        _landscape_2d(fig, ax, result)
    fig.suptitle(f"Tuning Mbar of {result.label} — {experiment.name}\n"
                 f"objective: sum over joints of max |e| [deg]; best Mbar = "
                 f"{rounded(result.best_Mbar)}, objective {result.best_objective:.4g} deg")
    fig.savefig(path, dpi=DPI)
    return path


def _landscape_1d(ax, result: TuneResult) -> None:
    for land, style, name in ((result.coarse, "o-", "coarse grid"),
                              (result.fine, "s-", "fine grid")):
        if land is None:
            continue
        x = land.axes[0]
        ok = land.admissible
        ax.semilogx(x[ok], land.objective[ok], style, label=name)
        for verdict, (marker, color, text) in MARKERS.items():
            bad = land.verdict == verdict
            if bad.any():
                y = np.where(np.isfinite(land.objective[bad]), land.objective[bad],
                             np.nanmax(np.where(ok, land.objective, np.nan)))
                ax.plot(x[bad], y, marker, color=color, linestyle="none", label=text)
    coarse = result.coarse
    if coarse.points is None:
        ax.plot(result.best_Mbar[0], result.best_objective, "*", color="gold", markersize=16,
                markeredgecolor="k", label="best")
    elif np.isfinite(coarse.best_objective):
        ax.plot(coarse.axes[0][coarse.best_index], coarse.best_objective, "*", color="gold",
                markersize=16, markeredgecolor="k", label="best shared scale")
    ax.set_xlabel(coarse.label or "Mbar [kg.m2]")
    ax.set_ylabel("sum of max |e| [deg]")
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")


def _landscape_2d(fig, ax, result: TuneResult) -> None:
    land = result.coarse
    x, y = land.axes
    grid = np.where(land.admissible, land.objective, np.nan).T
    finite = grid[np.isfinite(grid)]
    norm = LogNorm(finite.min(), finite.max()) if finite.size else None
    mesh = ax.pcolormesh(_edges(x), _edges(y), grid, norm=norm, cmap="viridis_r",
                         shading="flat")
    fig.colorbar(mesh, ax=ax, label="sum over joints of max |e| [deg] (admissible points)")
    for verdict, (marker, color, text) in MARKERS.items():
        i, j = np.nonzero(land.verdict == verdict)
        if i.size:
            ax.plot(x[i], y[j], marker, color=color, markersize=9, linestyle="none",
                    label=text)
    if result.fine is not None:
        fx, fy = result.fine.axes
        ax.plot([fx[0], fx[-1], fx[-1], fx[0], fx[0]], [fy[0], fy[0], fy[-1], fy[-1], fy[0]],
                "w--", linewidth=1.0, label="fine grid")
    ax.plot(*result.start_Mbar, "o", color="white", markeredgecolor="k",
            label="Mbar in the experiment file")
    ax.plot(*result.best_Mbar, "*", color="gold", markersize=16, markeredgecolor="k",
            label="best")
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis, values in ((ax.xaxis, x), (ax.yaxis, y)):
        axis.set_major_locator(FixedLocator(values))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
        axis.set_minor_locator(NullLocator())
    ax.tick_params(axis="x", labelrotation=45)
    ax.set_xlabel("Mbar[1] [kg.m2]")
    ax.set_ylabel("Mbar[2] [kg.m2]")
    ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3)


def _edges(values: np.ndarray) -> np.ndarray:
    """Cell edges of a geometric axis (geometric midpoints, extended at both ends)."""
    logs = np.log(values)
    mids = 0.5 * (logs[1:] + logs[:-1])
    step = logs[1] - logs[0] if len(logs) > 1 else 0.5
    return np.exp(np.concatenate([[logs[0] - step / 2], mids, [logs[-1] + step / 2]]))


def render(experiment: Experiment, results: Sequence[TuneResult], plots: Sequence[Path],
           settings: dict[str, Any]) -> str:
    """tune.md: settings, the best Mbar per controller and the landscape plots."""
    lines = [f"# Tuning Mbar — {experiment.name}", "",
             "Objective: sum over joints of each joint's maximum tracking error [deg], over "
             "admissible candidates (bounded run, the paper's sufficient stability condition "
             "along the reference, torque chattering index at most "
             f"{settings['max_chattering']}).", "",
             f"Grid: {settings['grid']} values per joint, from {settings['span'][0]:g} to "
             f"{settings['span'][1]:g} times each joint's inertia M_ii, then a finer grid "
             "around the "
             "best point." if settings["refine"] else "", "",
             *(["With more than two joints the grid is not full: first a shared scale s "
                "on each joint's inertia (Mbar = s M_ii), then each joint in turn over its "
                "own grid, the others at the best so far.", ""]
               if any(r.stages for r in results) else []),
             "| controller | start Mbar | best Mbar | objective [deg] | admissible points |",
             "|---|---|---|---|---|"]
    for r in results:
        count = sum(int(land.admissible.sum()) for land in r.landscapes)
        total = sum(land.objective.size for land in r.landscapes)
        lines.append(f"| {r.label} | {r.start_Mbar.tolist()} | {rounded(r.best_Mbar)} | "
                     f"{r.best_objective:.4g} | {count} of {total} |")
    lines.append("")
    for path in plots:
        lines += [f"![{path.stem}]({path.name})", ""]
    return "\n".join(lines)


def write_tuned_experiment(source: Path, target: Path, results: Sequence[TuneResult], *,
                           force: bool = False) -> Path:
    """A copy of the experiment file ``source`` with each tuned controller's Mbar replaced.

    Comments of the source are not kept; a header line says where the values come from.
    """
    if target.exists() and not force:
        raise UserError(f"{target} exists; use --force to replace it")
    data = yaml.safe_load(source.read_text(encoding="utf-8"))
    for r in results:
        if np.isfinite(r.best_objective):
            data["controllers"][r.index].setdefault("params", {})["Mbar"] = rounded(r.best_Mbar)
    header = (f"# Mbar tuned by 'tdcim-cosim tune {source.name}': "
              + "; ".join(f"{r.label} {rounded(r.best_Mbar)}" for r in results) + "\n")
    write_atomic(target, header + yaml.safe_dump(data, sort_keys=False))
    return target


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text)
