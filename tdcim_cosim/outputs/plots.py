"""Figures of an experiment (PNG), in the manner of the paper's Figs. 3(b) and 9(b).

Built on :class:`matplotlib.figure.Figure` without pyplot, so no global backend or
figure state is touched.
"""

from __future__ import annotations

import functools
import re
import textwrap
import warnings
from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import Locator, LogFormatterSciNotation, NullLocator

from tdcim_cosim.errors import describe
from tdcim_cosim.experiment.joints import effort_units, shown
from tdcim_cosim.experiment.runner import ExperimentResult, RunResult
from tdcim_cosim.experiment.schema import parameters_text
from tdcim_cosim.outputs.forked import do_all
from tdcim_cosim.outputs.png import write_png

DPI = 120


def _figure(n_rows: int, title: str, height: float = 3.0) -> tuple[Figure, list[Axes]]:
    fig, axes = _grid(n_rows, 1, title, width=9.0, height=height)
    return fig, list(axes[:, 0])


def _grid(n_rows: int, n_cols: int, title: str, *, width: float, height: float):
    """A figure of n_rows x n_cols axes of ``height`` inches (x shared) under a wrapped
    title, laid out by fixed margins: matplotlib's constrained layout would measure every
    text first, which costs more than drawing the figure."""
    fig = Figure(figsize=(width, 0.6 + height * n_rows), dpi=DPI)
    FigureCanvasAgg(fig)
    lines = _title(fig, title)
    axes = fig.subplots(n_rows, n_cols, squeeze=False, sharex=True)
    _margins(fig, n_rows, n_cols, lines)
    return fig, axes


_LEFT, _RIGHT, _BOTTOM = 0.85, 0.2, 0.55  # [in]: y labels and ticks, edge, x label
_ROW_GAP, _COL_GAP = 0.5, 0.95            # [in]: a panel's title; the next y labels
_LINE = 0.24                               # [in]: one line of the figure's title
# Panel titles are placed at y = 1.0 (set_title(..., y=1.0)): without y, matplotlib
# measures every axis's tick labels at each draw to keep the title clear of them.


def _margins(fig: Figure, n_rows: int, n_cols: int, title_lines: int) -> None:
    w, h = fig.get_size_inches()
    top = 0.15 + _LINE * title_lines + _ROW_GAP  # [in]
    panel_h = (h - top - _BOTTOM - _ROW_GAP * (n_rows - 1)) / n_rows
    panel_w = (w - _LEFT - _RIGHT - _COL_GAP * (n_cols - 1)) / n_cols
    fig.subplots_adjust(left=_LEFT / w, right=1 - _RIGHT / w, bottom=_BOTTOM / h,
                        top=1 - top / h, hspace=_ROW_GAP / panel_h, wspace=_COL_GAP / panel_w)


def _title(fig: Figure, text: str) -> int:
    """The figure's title, each line wrapped to the figure's width (a long parameter line
    would otherwise be cut at the edges); the number of lines."""
    size = 12.0  # pt, matplotlib's 'large' at the default font size
    width = int(fig.get_figwidth() * 72 / (0.6 * size))  # characters per line, about
    lines = [w for line in text.split("\n") for w in textwrap.wrap(line, width) or [""]]
    fig.suptitle("\n".join(lines), fontsize=size, y=1 - 0.12 / fig.get_figheight(),
                 va="top")
    return len(lines)


def _setup_line(result: ExperimentResult) -> str:
    e = result.experiment
    params = parameters_text(e.plant.parameters)
    return f"{e.plant.label}{f' ({params})' if params else ''}, L = {e.step * 1e3:g} ms"


def _mark_events(ax: Axes, result: ExperimentResult, joint: int, *, label: bool) -> None:
    """Dotted vertical lines where the reference velocity of ``joint`` crosses zero."""
    first = True
    for t, j in result.events:
        if j == joint:
            ax.axvline(t, color="0.4", linestyle=":", linewidth=1.0,
                       label="reference velocity = 0" if (label and first) else None)
            first = False


def _finish(ax: Axes, result: ExperimentResult, joint: int, title: str, ylabel: str) -> None:
    """Reversal marks, title, label, grid and legend of one joint's panel."""
    _mark_events(ax, result, joint, label=True)
    ax.set_title(f"{title}{_joint(result.experiment.plant.n, joint)}", y=1.0)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_DECADE = re.compile(r"\$\\mathdefault\{(-?)(\d+)\^\{(-?\d+)\}\}\$")


class _DecadeFormatter(LogFormatterSciNotation):
    """matplotlib's log-axis labels with each decade written as plain text, ``10⁻³``
    (superscript characters) in place of the mathtext ``$10^{-3}$`` that looks the same:
    parsing mathtext took a third of the drawing time of a figure with log panels."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        label = super().__call__(x, pos)
        match = _DECADE.fullmatch(label)
        if match is None:
            return label
        sign, base, exponent = match.groups()
        return ("\u2212" if sign else "") + base + exponent.translate(_SUPERSCRIPT)


def _joint(n: int, j: int) -> str:
    return f", joint {j + 1}" if n > 1 else ""


def _error_deg(run: RunResult) -> np.ndarray:
    """e = q_d - q as shown: deg per revolute joint, mm per prismatic one."""
    s = run.recording.signals
    return (s["q_d"] - s["q"]) * shown(run.joint_types)[1]


def _shown_unit(result: ExperimentResult, j: int) -> str:
    """deg, or mm for a prismatic joint."""
    return shown(result.experiment.plant.joint_kinds)[0][j]


def _effort_unit(result: ExperimentResult, j: int) -> str:
    """N.m, or N for a prismatic joint."""
    return effort_units(result.experiment.plant.joint_kinds)[j]


def _run_label(run: RunResult, j: int) -> str:
    unit = shown(run.joint_types)[0][j]
    label = f"{run.label}: max |e| = {run.metrics.max_abs_error_deg[j]:.4g} {unit} at " \
            f"t = {run.metrics.t_max_error[j]:.3f} s"
    return label if run.status == "ok" else f"{label} ({run.status})"


def plot_errors(result: ExperimentResult, path: Path) -> Path:
    """Tracking error e = q_d - q [deg] over time, per joint, the runs overlaid; a second
    panel per joint shows |e| on a log scale so that small errors stay visible."""
    n = result.experiment.plant.n
    fig, axes = _figure(2 * n, f"Tracking error e = q_d - q — {result.experiment.name}\n"
                        f"{_setup_line(result)}")
    for j in range(n):
        lin, log = axes[2 * j], axes[2 * j + 1]
        for run in result.runs:
            t, e = run.recording.time, _error_deg(run)[:, j]
            lin.plot(*thinned(t, e), linewidth=1.2, label=_run_label(run, j))
            log.semilogy(*thinned(t, np.abs(e), log=True), linewidth=1.0,
                         label=run.label)
        log.yaxis.set_minor_locator(NullLocator())  # dozens of tick objects per decade
        log.yaxis.set_major_formatter(_DecadeFormatter())
        unit = _shown_unit(result, j)
        for ax, ylabel in ((lin, f"e [{unit}]"), (log, f"|e| [{unit}] (log)")):
            _mark_events(ax, result, j, label=ax is lin)
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
        lin.set_title(f"Error{_joint(n, j)}", y=1.0)
        log.set_title(f"Absolute error, log scale{_joint(n, j)}", y=1.0)
        lin.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time t [s]")
    return _save(fig, path)


def plot_torques(result: ExperimentResult, path: Path) -> Path:
    """Joint torque tau [N.m] applied to the plant, per joint, the runs overlaid."""
    n = result.experiment.plant.n
    fig, axes = _figure(n, f"Joint torque command tau — {result.experiment.name}\n"
                        f"{_setup_line(result)}")
    for j, ax in enumerate(axes):
        for run in result.runs:
            peak = run.metrics.max_abs_torque[j]
            ax.plot(*thinned(run.recording.time, run.recording.signals["tau"][:, j]),
                    linewidth=1.0,
                    label=f"{run.label}: max |tau| = {peak:.3g} {_effort_unit(result, j)}")
        _finish(ax, result, j, "Torque", f"tau [{_effort_unit(result, j)}]")
    axes[-1].set_xlabel("time t [s]")
    return _save(fig, path)


def plot_friction(result: ExperimentResult, path: Path) -> Path | None:
    """Friction torque tau_f [N.m] and friction mode of the plant, per joint and run;
    None when the plant gives no friction output."""
    runs = [r for r in result.runs if "tau_f" in r.recording.signals]
    if not runs:
        return None
    n = result.experiment.plant.n
    fig, axes = _figure(n, f"Friction torque in the plant — {result.experiment.name}\n"
                        f"{_setup_line(result)}")
    for j, ax in enumerate(axes):
        for run in runs:
            ax.plot(*thinned(run.recording.time, run.recording.signals["tau_f"][:, j]),
                    linewidth=1.0, label=run.label)
        _finish(ax, result, j, "Friction torque tau_f (acts against the motion)",
                f"tau_f [{_effort_unit(result, j)}]")
    axes[-1].set_xlabel("time t [s]")
    return _save(fig, path)


def plot_tracking(result: ExperimentResult, path: Path) -> Path:
    """Desired and measured joint angle [deg], per joint."""
    n = result.experiment.plant.n
    fig, axes = _figure(n, f"Joint angle — {result.experiment.name}\n{_setup_line(result)}")
    units, factors = shown(result.experiment.plant.joint_kinds)
    for j, ax in enumerate(axes):
        first = result.runs[0].recording if result.runs else None
        if first is not None:
            ax.plot(*thinned(first.time, factors[j] * first.signals["q_d"][:, j]), "k--",
                    linewidth=1.5, label="reference q_d")
        for run in result.runs:
            ax.plot(*thinned(run.recording.time, factors[j] * run.recording.signals["q"][:, j]),
                    linewidth=1.0, label=f"q, {run.label}")
        _finish(ax, result, j, "Joint angle" if units[j] == "deg" else "Joint position",
                f"q [{units[j]}]")
    axes[-1].set_xlabel("time t [s]")
    return _save(fig, path)


def plot_joints(result: ExperimentResult, path: Path) -> Path:
    """The paper's Fig. 12: per joint, tracking error [deg] (left) and torque [N.m] (right),
    the runs overlaid (first run dashed, as the paper draws TDC)."""
    n = result.experiment.plant.n
    fig, axes = _grid(n, 2, f"Tracking error and torque per joint — "
                            f"{result.experiment.name}\n{_setup_line(result)}",
                      width=12.0, height=2.8)
    for j in range(n):
        err_ax, tau_ax = axes[j]
        for i, run in enumerate(result.runs):
            style = "--" if i == 0 and len(result.runs) > 1 else "-"
            t = run.recording.time
            err_ax.plot(*thinned(t, _error_deg(run)[:, j]), style, linewidth=1.1,
                        label=_run_label(run, j))
            tau_ax.plot(*thinned(t, run.recording.signals["tau"][:, j]), style, linewidth=1.0,
                        label=run.label)
        _finish(err_ax, result, j, "Error", f"error e [{_shown_unit(result, j)}]")
        _finish(tau_ax, result, j, "Torque", f"torque tau [{_effort_unit(result, j)}]")
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    return _save(fig, path)


def _magnification(deviation: float, radius: float) -> float:
    """A round factor (1, 2, 5 x 10^k) that makes ``deviation`` about a fifth of ``radius``."""
    if deviation <= 0:
        return 1.0
    raw = 0.2 * radius / deviation
    decade = 10.0 ** np.floor(np.log10(raw))
    return float(max(f for f in (1.0, 2.0, 5.0) if f * decade <= raw) * decade)


def plot_xy(result: ExperimentResult, path: Path) -> Path | None:
    """The paper's Fig. 13: end-effector path in the plane against the reference, the
    deviation from the reference magnified by one factor for all runs, so that it is
    visible and the runs compare fairly. Needs the plant's recorded ``x``, ``y`` outputs
    and a trajectory with a Cartesian reference (``cartesian(t)`` at an array of m times,
    position first, shape (m, 2)); None otherwise."""
    trajectory = result.experiment.trajectory.build()
    runs = [r for r in result.runs if {"x", "y"} <= set(r.recording.signals)]
    if not runs or not hasattr(trajectory, "cartesian"):
        return None
    t = max((r.recording.time for r in runs), key=len)
    ref = trajectory.cartesian(t)[0]
    deviations = [_xy(run) - ref[: len(run.recording.time)] for run in runs]
    worst = max(float(np.max(np.hypot(d[:, 0], d[:, 1]))) for d in deviations)
    k = _magnification(worst, float(np.ptp(ref[:, 0]) / 2) or 1e-3)
    fig, axes = _grid(1, 1, f"End-effector path (x, y), deviation from the reference "
                            f"magnified x {k:g} — {result.experiment.name}\n"
                            f"{_setup_line(result)}", width=8.0, height=6.9)
    ax = axes[0, 0]
    ax.plot(*_every_kth(1e3 * ref), "k--", linewidth=1.2, label="reference")
    for run, dev in zip(runs, deviations, strict=True):
        shown = ref[: len(dev)] + k * dev
        peak = 1e6 * float(np.max(np.hypot(dev[:, 0], dev[:, 1])))
        ax.plot(*_every_kth(1e3 * shown), linewidth=1.2,
                label=f"{run.label} (max deviation {peak:.3g} µm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return _save(fig, path)


MAX_POINTS = 4000
"""Points drawn of a time series at most: about 4 per pixel column of a panel."""


def thinned(t: np.ndarray, y: np.ndarray, points: int = MAX_POINTS, *, log: bool = False
            ) -> tuple[np.ndarray, np.ndarray]:
    """The samples of ``y(t)`` that draw it as all of them would at a panel's resolution:
    all of them up to ``points``; else, in each of ``points / 4`` runs of consecutive
    samples, its first and last, its smallest and its largest (NaN where there is one),
    and with ``log`` (a log axis, which leaves out values <= 0 and scales to the smallest
    positive one) its smallest positive. The peaks stay where they are. matplotlib draws
    a run's millions of points slowly and, past Agg's cell limit, not at all."""
    n = len(t)
    if n <= points:
        return t, y
    k = -(-n // (points // 4))  # samples per run
    starts = np.arange(0, n, k)
    ends = np.append(starts[1:], n)
    picks = [starts, ends - 1]
    extremes = [np.argmin, np.argmax]
    if log:
        extremes.append(lambda v, axis=None: np.argmin(np.where(v > 0, v, np.inf), axis=axis))
    full = n // k * k
    runs = y[:full].reshape(-1, k)
    for arg in extremes:
        picks.append(starts[:len(runs)] + arg(runs, axis=1))
        if full < n:  # the last, shorter run
            picks.append(np.array([full + arg(y[full:])]))
    index = np.unique(np.concatenate(picks))
    return t[index], y[index]


def _every_kth(xy: np.ndarray, points: int = 5 * MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """x and y of a path in the plane (shape (m, 2)), every k-th point and the last when
    there are more than ``points``: a smooth path looks the same."""
    k = max(1, -(-len(xy) // points))
    index = np.unique(np.append(np.arange(0, len(xy), k), len(xy) - 1)) if len(xy) else []
    return xy[index, 0], xy[index, 1]


def _xy(run: RunResult) -> np.ndarray:
    s = run.recording.signals
    return np.column_stack([s["x"][:, 0], s["y"][:, 0]])


PLOTS = {"error": plot_errors, "torque": plot_torques, "friction": plot_friction,
         "tracking": plot_tracking, "joints": plot_joints, "xy": plot_xy}
"""Plot name (experiment ``outputs.plots``) -> function(result, path)."""


COSTS = {"error": 2.0, "torque": 1.0, "friction": 1.0, "tracking": 1.0, "joints": 2.0}
"""Drawing time of a plot per joint, relative (measured on the 2-DOF paper run: 0.056 s
per joint for torque); ``xy``: :data:`XY_COST`."""
XY_COST = 1.2


def write_plots(result: ExperimentResult, folder: Path, names: Sequence[str]) -> list[Path]:
    """Write the plots ``names`` as ``<name>.png`` into ``folder``; the files written.
    The figures are drawn side by side by this process and forked helpers, one per
    further CPU (:mod:`tdcim_cosim.outputs.forked`)."""
    n = result.experiment.plant.n
    tasks = [functools.partial(_drawn, name, result, folder / f"{name}.png") for name in names]
    costs = [COSTS[name] * n if name in COSTS else XY_COST for name in names]
    return [p for p in do_all(tasks, costs) if p is not None]


def _drawn(name: str, result: ExperimentResult, path: Path) -> Path | None:
    """``PLOTS[name](result, path)``; a figure that cannot be drawn is left out with a
    warning naming it and why, so that it costs no other output."""
    try:
        return PLOTS[name](result, path)
    except Exception as err:  # noqa: BLE001 -- any failure of matplotlib's: this figure only
        path.unlink(missing_ok=True)
        warnings.warn(f"{path.name} was not drawn ({describe(err, 200)}); the other "
                      "outputs are written", stacklevel=1)
        return None


class _InView(Locator):
    """The major ticks of ``locator`` that lie in the axis's view. matplotlib makes a tick
    (five artists: a sixth of a figure's drawing time) for every location a locator gives,
    and locators give one beyond each end of the axis, which is never drawn; the ticks
    drawn and their labels are the same."""

    def __init__(self, locator: Locator) -> None:
        self.locator = locator

    def set_axis(self, axis) -> None:
        super().set_axis(axis)
        self.locator.set_axis(axis)

    def __call__(self) -> np.ndarray:
        locs = np.asarray(self.locator(), dtype=float)
        scale = self.axis.get_transform()  # the axis's scale: drawn where matplotlib draws
        low, high = np.sort(scale.transform(np.asarray(self.axis.get_view_interval())))
        at = scale.transform(locs)
        margin = 1e-9 * (high - low)  # matplotlib draws within 1e-10 of the ends
        return locs[(at >= low - margin) & (at <= high + margin)]

    def tick_values(self, vmin: float, vmax: float) -> np.ndarray:
        return self.locator.tick_values(vmin, vmax)

    def nonsingular(self, v0: float, v1: float) -> tuple[float, float]:
        return self.locator.nonsingular(v0, v1)

    def view_limits(self, vmin: float, vmax: float) -> tuple[float, float]:
        return self.locator.view_limits(vmin, vmax)


def _only_ticks_in_view(fig: Figure) -> None:
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            locator = axis.get_major_locator()
            if not isinstance(locator, _InView):  # shared axes share their locator
                axis.set_major_locator(_InView(locator))


def _save(fig: Figure, path: Path) -> Path:
    _only_ticks_in_view(fig)
    return save_png(fig, path)


def save_png(fig: Figure, path: Path) -> Path:
    """Draw ``fig`` (an Agg canvas, at its own dpi) once and write it as PNG
    (:mod:`tdcim_cosim.outputs.png`): half of matplotlib's savefig time, which encodes
    through Pillow and, for a figure with a layout engine, draws it twice."""
    fig.canvas.draw()
    return write_png(path, np.asarray(fig.canvas.buffer_rgba()), dpi=fig.dpi, text=_SOFTWARE)


_SOFTWARE = {"Software": f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"}
