"""The results of a sweep as a table: one row per point and run, written as ``points.csv``."""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tdcim_cosim.experiment.metrics import METRICS
from tdcim_cosim.sweep.engine import PointResult
from tdcim_cosim.sweep.store import write_atomic

METRIC_UNITS: dict[str, str] = {name: m.unit for name, m in METRICS.items()}
"""Per-joint metrics of a run and their units."""

RUN_COLUMNS = ("key", "label", "controller", "status", "failure_time", "failure_cause")


def override_columns(results: Sequence[PointResult]) -> list[str]:
    """The override key paths of the points, in order of first appearance."""
    columns: dict[str, None] = {}
    for r in results:
        columns.update(dict.fromkeys(r.overrides))
    return list(columns)


def varying_columns(results: Sequence[PointResult]) -> list[str]:
    """The override key paths that take more than one value over the points."""
    return [c for c in override_columns(results)
            if len({_text(r.overrides.get(c)) for r in results}) > 1]


def point_rows(results: Sequence[PointResult]) -> list[dict[str, Any]]:
    """One row per point and run (one row for a point without runs).

    Columns: the override key paths, ``key``, ``label``, ``controller``, ``status`` (the
    run's; 'error' for a point in error), ``failure_time`` [s], ``failure_cause`` and the
    metrics per joint, ``max_abs_error_deg_1`` [deg], ... (see :data:`METRIC_UNITS`).
    """
    columns = override_columns(results)
    rows = []
    for r in results:
        base = {c: r.overrides.get(c) for c in columns}
        base["key"] = r.key
        if not r.runs:
            rows.append({**base, "label": None, "controller": None, "status": r.status,
                         "failure_time": None, "failure_cause": r.error})
        for run in r.runs:
            failure = run.get("failure") or {}
            row = {**base, "label": run["label"], "controller": run["controller"],
                   "status": "error" if r.status == "error" else run["status"],
                   "failure_time": failure.get("time"),
                   "failure_cause": failure.get("cause") or r.error}
            for metric in METRIC_UNITS:
                for j, value in enumerate(run.get(metric) or []):
                    row[f"{metric}_{j + 1}"] = value
            rows.append(row)
    return rows


def metric_value(row: dict[str, Any], metric: str, joint: int | None = None) -> float:
    """A row's metric for ``joint`` (1-based), or the largest over the joints; NaN if none."""
    if joint is not None:
        value = row.get(f"{metric}_{joint}")
        return float(value) if value is not None else math.nan
    values = [float(v) for k, v in row.items()
              if k.startswith(f"{metric}_") and k[len(metric) + 1:].isdigit() and v is not None]
    return max(values) if values else math.nan


def write_csv(rows: list[dict[str, Any]], path: Path) -> Path:
    """Write ``rows`` as CSV (header = union of the keys), atomically."""
    header: dict[str, None] = {}
    for row in rows:
        header.update(dict.fromkeys(row))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(header), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _text(v) for k, v in row.items()})
    write_atomic(path, buffer.getvalue())
    return path


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict, tuple)):
        return json.dumps(value)
    return str(value)


__all__ = ["METRIC_UNITS", "metric_value", "override_columns", "point_rows",
           "varying_columns", "write_csv"]
