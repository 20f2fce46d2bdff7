"""``sweep.md``: what was swept, how the points ended, the stability limits, the figures."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.sweep.engine import PointResult
from tdcim_cosim.sweep.points import expand
from tdcim_cosim.sweep.spec import SweepSpec, axis_values
from tdcim_cosim.sweep.stability_map import StabilityLimit

MAX_LISTED = 30


def render_report(base: Experiment, spec: SweepSpec, results: Sequence[PointResult], *,
                  plots: Sequence[Path] = (), limits: Sequence[StabilityLimit] = (),
                  backend: str = "") -> str:
    """The Markdown summary of a sweep."""
    lines = [f"# Sweep of {base.name}", ""]
    if base.description:
        lines += [base.description, ""]
    lines += [f"- source: `{base.source}`", f"- plant: {base.plant.label}, L = "
              f"{base.step * 1e3:g} ms, duration {base.duration:g} s"]
    if backend:
        lines.append(f"- backend: {backend}")
    lines += ["", "## Swept keys", "", *_axes(spec), "", "## Points", "", *_counts(results)]
    lines += _failures(results)
    if limits:
        lines += ["", "## Stability limits (largest bounded ratio)", "", *_limits(limits)]
    if plots:
        lines += ["", "## Figures", ""]
        lines += [f"![{p.stem}]({p.name})" for p in plots]
    lines += ["", "Files: `points.csv` (one row per point and run), `points/` (the store, "
              "one JSON per point).", ""]
    return "\n".join(lines)


def _axes(spec: SweepSpec) -> list[str]:
    lines = []
    for section, axes in spec.axes().items():
        for key, axis in axes.items():
            if section == "random":
                kind = "uniform" if axis.uniform is not None else "loguniform"
                low, high = axis.bounds
                lines.append(f"- `{key}` ({section}): {kind} on [{low:g}, {high:g}], "
                             f"n = {spec.random.n}, seed {spec.random.seed}")
                continue
            values = axis_values(axis, f"{section}.{key}")
            lines.append(f"- `{key}` ({section}): {_values(values)}")
    if spec.controllers:
        lines.append(f"- controllers: {', '.join(spec.controllers)}")
    lines.append(f"- {len(expand(spec))} points")
    return lines


def _values(values: list) -> str:
    if len(values) <= 8:
        return ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)
    return f"{len(values)} values from {values[0]} to {values[-1]}"


def _counts(results: Sequence[PointResult]) -> list[str]:
    status = Counter(r.status for r in results)
    reused = sum(r.reused for r in results)
    runs = Counter(run["status"] for r in results for run in r.runs)
    return [f"- {len(results)} points: {status['ok']} ok, {status['failed']} with a failed "
            f"run, {status['error']} in error; {reused} reused from the store",
            f"- runs: {', '.join(f'{n} {s}' for s, n in sorted(runs.items())) or 'none'}"]


def _failures(results: Sequence[PointResult]) -> list[str]:
    rows = [(r.overrides, run["label"], run["failure"]) for r in results for run in r.runs
            if run.get("failure")]
    errors = [r for r in results if r.status == "error"]
    lines = []
    if rows:
        lines += ["", f"### Failed runs ({len(rows)}, first {min(len(rows), MAX_LISTED)})", "",
                  "| point | label | t [s] | cause |", "|---|---|---|---|"]
        lines += [f"| {_point(o)} | {label} | {f['time']:.4g} | {f['cause']} |"
                  for o, label, f in rows[:MAX_LISTED]]
    if errors:
        lines += ["", f"### Points in error ({len(errors)})", "", "| point | error |",
                  "|---|---|"]
        lines += [f"| {_point(r.overrides)} | {r.error} |" for r in errors[:MAX_LISTED]]
    return lines


def _point(overrides: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in overrides.items())


def _limits(limits: Sequence[StabilityLimit]) -> list[str]:
    lines = ["| label | estimator | group | bounded up to | first unbounded | theory | "
             "linear | error |", "|---|---|---|---|---|---|---|---|"]
    for lim in limits:
        group = ", ".join(f"{k} = {v}" for k, v in lim.group.items()
                          if not k.endswith(".acceleration"))
        err = f"{100 * lim.relative_error:+.1f} %" if lim.relative_error is not None else ""
        lines.append(f"| {lim.label} | {lim.acceleration} | {group} | {_num(lim.bounded)} | "
                     f"{_num(lim.unbounded)} | {_num(lim.theory)} | {_num(lim.linear)} | {err} |")
    return lines


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.4g}"
