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
:mod:`~tdcim_cosim.sweep.outputs` (the sweep folder) and
:mod:`~tdcim_cosim.sweep.stability_map` (limits of Mbar/M against the theory).
"""

from tdcim_cosim.sweep.backends import Backend, DaskBackend, LocalBackend
from tdcim_cosim.sweep.engine import PointResult, evaluate
from tdcim_cosim.sweep.overrides import apply_overrides
from tdcim_cosim.sweep.points import expand, load_sweep
from tdcim_cosim.sweep.spec import SweepSpec, parse_sweep
from tdcim_cosim.sweep.stability_map import StabilityLimit, bisect_limits, stability_limits

__all__ = ["Backend", "DaskBackend", "LocalBackend", "PointResult", "StabilityLimit",
           "SweepSpec", "apply_overrides", "bisect_limits", "evaluate", "expand",
           "load_sweep", "parse_sweep", "stability_limits"]
