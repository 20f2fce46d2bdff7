"""The plant's joint-space mass matrix M(q) along a reference, read from the plant FMU.

A plant publishes M(q) as output variables: the built-in plants do (``J`` for Link1DOF,
``M[i,j]`` for Scara2DOF and the URDF plants); for another FMU, name its n*n outputs
(row-major). M is read
after initialisation of an instance started at the reference state (q, qd), set through
the plant's start parameters exactly as for a run (``plant.start``, by default
``q_start``/``q_start[i]``), so the FMU's own model is used, not a copy of it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.plants import BUILTIN_PLANTS, joint_names
from tdcim_cosim.experiment.runner import plant_model, plant_parameters_at
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.experiment.urdfmodel import mass_matrix_outputs


def mass_matrix_names(experiment: Experiment, names: Sequence[str] | None = None) -> list[str]:
    """The FMU outputs holding M(q), row-major: ``names`` if given, else the built-in ones.

    Raises ExperimentError when none are known or their number is not n*n.
    """
    n = experiment.plant.n
    builtin = BUILTIN_PLANTS.get(experiment.plant.builtin or "")
    known = (builtin.mass_matrix if builtin else
             mass_matrix_outputs(n) if experiment.plant.urdf is not None else [])
    chosen = list(names) if names else known
    if not chosen:
        raise ExperimentError(f"{experiment.source}: plant: the mass matrix M(q) of "
                              f"{experiment.plant.label} is not known; name its {n * n} "
                              "output variable(s), row-major (--mass-matrix)")
    if len(chosen) != n * n:
        raise ExperimentError(f"mass matrix: expected {n * n} output names for {n} joint(s), "
                              f"got {len(chosen)}: {chosen}")
    return chosen


def mass_matrices(experiment: Experiment, times: NDArray[np.float64],
                  names: Sequence[str] | None = None) -> NDArray[np.float64]:
    """M(q_d(t)) [kg.m2], shape (K, n, n), at the reference configurations of ``times`` [s]."""
    n = experiment.plant.n
    outputs = mass_matrix_names(experiment, names)
    trajectory = experiment.trajectory.build()
    start = experiment.plant.start_names[0] or joint_names("q_start", n)
    result = np.empty((len(times), n, n))
    with plant_model(experiment) as model:
        missing = [v for v in [*start, *outputs] if v not in model.variables]
        if missing:
            raise ExperimentError(f"{experiment.source}: plant: {experiment.plant.label} has no "
                                  f"variable(s) {missing} needed to evaluate M(q)")
        q_d, qd_d, _ = trajectory.sample_times(np.asarray(times, dtype=float))
        for k, (t, q, qd) in enumerate(zip(times, q_d, qd_d, strict=True)):
            slave = model.instantiate(f"mass_matrix_{k}")
            try:
                slave.setup(start_time=float(t),
                            parameters=plant_parameters_at(experiment, model, q, qd))
                result[k] = slave.output_port(outputs).read().reshape(n, n)
            finally:
                slave.close()
    return result
