"""Tracking metrics of a run: error e = q_d - q and torque, per joint.

:data:`METRICS` is the one registry of the metrics (name, unit, meaning, how the report
shows it); summary.json, the sweep's points.csv and its ``metric`` choices, the plots'
axis labels and report.md are derived from it. Every metric is per joint.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.experiment.joints import effort_units, shown

Array = NDArray[np.float64]

CHATTER_WINDOW = 0.02
"""Moving-average window [s] of the chattering index: oscillations faster than 50 Hz."""


@dataclass(frozen=True)
class MetricSpec:
    """One metric of a run, given per joint.

    Attributes
    ----------
    name : str
        key in summary.json and :class:`TrackingMetrics`; ``<name>_<joint>`` in points.csv
    unit : str
        its unit (``1`` for a ratio)
    description : str
        what it is, one line
    label : str
        column heading in report.md (Markdown)
    fmt : str
        format of its values in report.md
    """

    name: str
    unit: str
    description: str
    label: str
    fmt: str = ".4g"


METRICS: dict[str, MetricSpec] = {m.name: m for m in (
    MetricSpec("max_abs_error_deg", "deg", "largest tracking error max_t |q_d - q|",
               r"max \|e\|"),
    MetricSpec("rms_error_deg", "deg", "root mean square tracking error", "rms e"),
    MetricSpec("max_abs_torque", "N.m", "largest torque max_t |tau|", r"max \|tau\|"),
    MetricSpec("t_max_error", "s", "time of the largest tracking error", "at t", ".3f"),
    MetricSpec("torque_variation", "N.m", "total variation of the torque sum_k |tau[k] - "
               "tau[k-1]|", "TV(tau)"),
    MetricSpec("torque_chattering", "1", "torque_variation over that of its 20 ms moving "
               "average (about 1: no chattering)", "chattering", ".3g"),
)}
"""The metrics of a run, in the order of summary.json and the report."""


def metric_unit(name: str) -> str:
    """The unit of metric ``name`` (KeyError naming the known ones otherwise)."""
    try:
        return METRICS[name].unit
    except KeyError:
        raise KeyError(f"unknown metric {name!r}; known: {list(METRICS)}") from None


def joint_units(name: str, types: Sequence[str]) -> list[str]:
    """The unit of metric ``name`` per joint: an error in deg, or mm for a prismatic joint;
    a torque in N.m, or a force in N (:mod:`tdcim_cosim.experiment.joints`)."""
    unit = metric_unit(name)
    if unit == "deg":
        return shown(types)[0]
    if unit == "N.m":
        return effort_units(types)
    return [unit] * len(types)


@dataclass(frozen=True)
class TrackingMetrics:
    """Per-joint figures of merit (lists of length n; NaN when nothing was recorded).

    Attributes
    ----------
    max_abs_error_deg : list of float
        max_t |q_d - q| [deg] (a prismatic joint's in mm: see
        :mod:`tdcim_cosim.experiment.joints`)
    rms_error_deg : list of float
        root mean square of q_d - q over the recorded points [deg] (or mm)
    max_abs_torque : list of float
        max_t |tau| [N.m] (a prismatic joint's force [N])
    t_max_error : list of float
        time [s] at which |q_d - q| is largest
    torque_variation : list of float
        total variation sum_k |tau[k] - tau[k-1]| [N.m]
    torque_chattering : list of float
        torque_variation divided by the total variation of the torque's moving average
        over :data:`CHATTER_WINDOW` [1]: about 1 for a smooth torque (steps included),
        much larger when the torque oscillates faster than the window
    """

    max_abs_error_deg: list[float]
    rms_error_deg: list[float]
    max_abs_torque: list[float]
    t_max_error: list[float]
    torque_variation: list[float]
    torque_chattering: list[float]

    def as_dict(self) -> dict[str, list[float | None]]:
        """JSON-ready: non-finite values become None."""
        return {k: [float(x) if math.isfinite(x) else None for x in getattr(self, k)]
                for k in METRICS}


def tracking_metrics(time: Array, q_d: Array, q: Array, tau: Array, *,
                     scale: Array | None = None) -> TrackingMetrics:
    """Metrics of one run.

    Parameters
    ----------
    time : ndarray, shape (m,)
        t_k [s]
    q_d, q : ndarray, shape (m, n)
        desired and measured joint angles [rad]
    tau : ndarray, shape (m, n)
        applied joint torques [N.m] (forces [N] of prismatic joints)
    scale : ndarray, shape (n,), optional
        factor from SI to the unit errors are given in, per joint: default deg
        (180 / pi); 1000 (mm) for a prismatic joint [m]
    """
    n = q.shape[1]
    if time.size == 0:
        nan = [float("nan")] * n
        return TrackingMetrics(nan, nan, nan, nan, nan, nan)
    e = (q_d - q) * (np.rad2deg(1.0) if scale is None else np.asarray(scale))
    abs_e = np.abs(e)
    abs_e[np.isnan(abs_e)] = np.inf  # a NaN error counts as the worst
    i_max = abs_e.argmax(axis=0).tolist()
    variation = _variation(tau)
    return TrackingMetrics(
        max_abs_error_deg=[float(abs_e[i, j]) for j, i in enumerate(i_max)],
        rms_error_deg=np.sqrt(_sum(e * e, axis=0) / e.shape[0]).tolist(),
        max_abs_torque=_max(np.abs(tau), axis=0).tolist(),
        t_max_error=time[i_max].tolist(),
        torque_variation=variation.tolist(),
        torque_chattering=_chattering(time, tau, variation).tolist(),
    )


# np.sum, np.max, np.min, np.diff and np.mean (a sum over the count) without their Python
# wrappers, the same operations: the metrics are one short pass after every run
_sum, _max, _min = np.add.reduce, np.maximum.reduce, np.minimum.reduce


def _diff(x: Array) -> Array:
    return x[1:] - x[:-1]


def _variation(x: Array) -> Array:
    return _sum(np.abs(_diff(x)), axis=0)


def _chattering(time: Array, tau: Array, raw: Array) -> Array:
    """Total variation ``raw`` of tau over that of its moving average (window
    CHATTER_WINDOW); 1 where neither varies, inf where only tau does."""
    width = _window(time)
    if tau.shape[0] <= width:
        return np.ones(tau.shape[1])
    kernel = np.ones(width) / width
    smooth = np.column_stack([np.convolve(tau[:, j], kernel, mode="valid")
                              for j in range(tau.shape[1])])
    base = _variation(smooth)
    out = np.where(raw > 0, np.inf, 1.0)
    return np.divide(raw, base, out=out, where=base > 0)


def _window(time: Array) -> int:
    """Points in CHATTER_WINDOW at the median step of ``time`` (at least 1)."""
    if time.size < 2:
        return 1
    steps = _diff(time)
    shortest, longest = float(_min(steps)), float(_max(steps))
    if math.isnan(shortest):  # numpy's median of them is NaN
        return 1
    if shortest > 0 and _points(shortest) == _points(longest):
        return _points(shortest)  # the median lies between them: so does its window
    half = steps.size // 2  # the median as numpy's: the middle one, or the mean of two
    middle = np.partition(steps, [half - 1, half] if steps.size % 2 == 0 else half)
    step = float(middle[half] if steps.size % 2 else (middle[half - 1] + middle[half]) / 2)
    return _points(step) if step > 0 else 1


def _points(step: float) -> int:
    """Points in CHATTER_WINDOW at steps of ``step`` [s] > 0 (at least 1; fewer or as
    many for a longer step)."""
    return max(1, int(round(CHATTER_WINDOW / step)))
