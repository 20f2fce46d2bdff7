"""Parameter sweeps: many co-simulations of one experiment with values changed by key path.

Modules, one job each: :mod:`~tdcim_cosim.sweep.spec` (the ``sweep`` section),
:mod:`~tdcim_cosim.sweep.overrides` (changing an experiment by key path),
:mod:`~tdcim_cosim.sweep.points` (expansion, validation, keys),
:mod:`~tdcim_cosim.sweep.engine` (:func:`evaluate`), :mod:`~tdcim_cosim.sweep.backends`
(local processes, Dask), :mod:`~tdcim_cosim.sweep.files` (the points' files, sent to the
workers by content), :mod:`~tdcim_cosim.sweep.dask_files` (the Dask worker plugin that
installs them), :mod:`~tdcim_cosim.sweep.worker` (one point in a worker),
:mod:`~tdcim_cosim.sweep.store` (resumable results), :mod:`~tdcim_cosim.sweep.table`,
:mod:`~tdcim_cosim.sweep.plots`, :mod:`~tdcim_cosim.sweep.report`,
:mod:`~tdcim_cosim.sweep.outputs` (the sweep folder),
:mod:`~tdcim_cosim.sweep.stability_map` (limits of Mbar/M against the theory) and
:mod:`~tdcim_cosim.sweep.linear_edges` (the map's linear edges, kept in the folder).

The names below are imported on first use, so that importing one module of the package
(a worker imports :mod:`~tdcim_cosim.sweep.worker`) does not import the others.
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "Backend": "backends", "DaskBackend": "backends", "LocalBackend": "backends",
    "PointResult": "engine", "evaluate": "engine",
    "apply_overrides": "overrides",
    "expand": "points", "load_sweep": "points",
    "SweepSpec": "spec", "parse_sweep": "spec",
    "StabilityLimit": "stability_map", "bisect_limits": "stability_map",
    "stability_limits": "stability_map",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
