"""tdcim-cosim: FMI co-simulation of TDC and TDCIM controllers on robot-joint plants.

From Python (names are imported on first use, so ``import tdcim_cosim`` stays fast)::

    import tdcim_cosim as tc

    exp = tc.load_experiment("experiments/paper_1dof_coulomb.yaml")
    result = tc.run_experiment(exp, outdir="results/paper")   # outdir optional
    df = result["TDC"].to_dataframe()                         # or .to_array()

See :mod:`tdcim_cosim.api`.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "load_experiment": "tdcim_cosim.experiment.schema",
    "Experiment": "tdcim_cosim.experiment.schema",
    "ExperimentResult": "tdcim_cosim.experiment.runner",
    "RunResult": "tdcim_cosim.experiment.runner",
    "run_experiment": "tdcim_cosim.api",
    "run_sweep": "tdcim_cosim.api",
    "SweepResult": "tdcim_cosim.api",
    "write_results": "tdcim_cosim.outputs.results",
    "apply_overrides": "tdcim_cosim.sweep.overrides",
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'tdcim_cosim' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
