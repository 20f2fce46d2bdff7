"""A run's time series as one table: the columns of its CSV, its MAT file and its NumPy
structured array / pandas DataFrame, defined once.

Columns, in order: ``time``, then per joint ``q_d``, ``qd_d``, ``q``, ``qd`` (where the
plant outputs it), ``e`` = q_d - q, ``e_deg`` (the same in degrees), ``tau`` and, where
the plant outputs them, ``tau_f`` and ``mode``; then the plant's other recorded outputs
under their FMU names. With n > 1 joints a signal's columns are named as FMI arrays,
``q[1]``, ``q[2]`` (the built-in 2-DOF plant's own variable names). Names are plain; the
units are in :func:`units` (and in summary.json): SI, or the FMU's declared unit for the
extra outputs (``-`` for ``mode``, None where the FMU declares none).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.experiment.joints import port_units, shown

if TYPE_CHECKING:
    from tdcim_cosim.experiment.runner import RunResult

OWN_SIGNALS = ("q_d", "qd_d", "q", "qd", "tau", "tau_f", "mode")
"""The signals of every run (``qd``, ``tau_f``, ``mode`` where the plant outputs them);
the rest of a recording are the plant's extra outputs."""


@dataclass(frozen=True)
class Signal:
    """One signal of a run: ``values`` of shape (m, k), k = n joints (or an extra output's
    size), in ``unit``."""

    name: str
    unit: str | None | list[str | None]
    values: NDArray[np.float64]

    def column_names(self) -> list[str]:
        """``name`` for one column, else ``name[1]`` ... ``name[k]``."""
        k = self.values.shape[1]
        return [self.name] if k == 1 else [f"{self.name}[{j + 1}]" for j in range(k)]

    def column_units(self) -> list[str | None]:
        """The unit of each column (``unit`` may give one per joint)."""
        k = self.values.shape[1]
        return list(self.unit) if isinstance(self.unit, list) else [self.unit] * k


def signals(run: RunResult, *, values: bool = True) -> list[Signal]:
    """The run's signals in table order, ``time`` first (shape (m, 1)); a joint signal's
    unit per joint (rad or m, N.m or N); ``e_deg`` is the error as shown: deg for a
    revolute joint, mm for a prismatic one. Without ``values`` the errors are not
    computed (their signals hold ``q``: the names, units and shapes are right)."""
    rec = run.recording
    s = rec.signals
    types = run.joint_types
    shown_units, factors = shown(types)
    e = s["q_d"] - s["q"] if values else s["q"]
    out = [Signal("time", "s", rec.time[:, None])]
    for name in ("q_d", "qd_d", "q", "qd"):
        if name in s:
            out.append(Signal(name, _units(types, name), s[name]))
    out += [Signal("e", _units(types, "q"), e),
            Signal("e_deg", _one(shown_units), e * factors if values else e),
            Signal("tau", _units(types, "tau"), s["tau"])]
    if "tau_f" in s:
        out.append(Signal("tau_f", _units(types, "tau_f"), s["tau_f"]))
    if "mode" in s:
        out.append(Signal("mode", "-", s["mode"]))
    for name, values in s.items():
        if name not in OWN_SIGNALS:
            out.append(Signal(name, run.units.get(name), values))
    return out


def _units(types: tuple[str, ...], name: str) -> str | list[str | None]:
    return _one(port_units(types, {"q_d": "q", "qd_d": "qd"}.get(name, name)) or [])


def _one(units: list) -> str | list:
    """One unit when all joints share it, else the list."""
    return units[0] if len(set(units)) == 1 else list(units)


def columns(run: RunResult) -> tuple[list[str], NDArray[np.float64]]:
    """(column names, table of shape (m, columns)) of the run."""
    sig = signals(run)
    names = [c for s in sig for c in s.column_names()]
    return names, np.hstack([s.values for s in sig])


def units(run: RunResult) -> dict[str, str | None]:
    """Unit of every column, in column order."""
    return {c: u for s in signals(run, values=False)
            for c, u in zip(s.column_names(), s.column_units(), strict=True)}


def to_array(run: RunResult) -> NDArray[Any]:
    """The run as a NumPy structured array of shape (m,), one float64 field per column
    (``arr["time"]``, ``arr["q"]``, ``arr["q[2]"]``)."""
    names, table = columns(run)
    arr = np.empty(table.shape[0], dtype=[(n, np.float64) for n in names])
    for k, name in enumerate(names):
        arr[name] = table[:, k]
    return arr


def to_dataframe(run: RunResult) -> Any:
    """The run as a pandas DataFrame indexed by ``time`` [s], one column per table column
    but time; ``df.attrs["units"]`` maps every column (and ``time``) to its unit.

    Raises ImportError with the install hint when pandas is missing.
    """
    pd = import_pandas()
    names, table = columns(run)
    df = pd.DataFrame(table[:, 1:], columns=names[1:],
                      index=pd.Index(table[:, 0], name="time"))
    df.attrs["units"] = units(run)
    df.attrs["label"] = run.label
    return df


def import_pandas() -> Any:
    """pandas, or ImportError saying how to install it."""
    try:
        import pandas
    except ImportError:
        raise ImportError("to_dataframe() needs pandas: pip install 'tdcim-cosim[pandas]' "
                          "(or pandas)") from None
    return pandas
