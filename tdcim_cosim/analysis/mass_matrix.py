"""The plant's joint-space mass matrix M(q) along a reference, read from the plant FMU.

A plant publishes M(q) as output variables: the built-in plants do (``J`` for Link1DOF,
``M[i,j]`` for Scara2DOF and the URDF plants); for another FMU, name its n*n outputs
(row-major) in ``plant.mass_matrix``, or give a constant ``plant.inertia``, or let it be
estimated (:mod:`tdcim_cosim.analysis.probe`). M is read
after initialisation of an instance started at the reference state (q, qd), set through
the plant's start parameters exactly as for a run (``plant.start``, by default
``q_start``/``q_start[i]``), so the FMU's own model is used, not a copy of it.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.plants import BUILTIN_PLANTS, joint_names
from tdcim_cosim.experiment.runner import plant_model, plant_parameters_at
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.experiment.urdfmodel import mass_matrix_outputs
from tdcim_cosim.master.slave import FMUWarning


def mass_matrix_names(experiment: Experiment, names: Sequence[str] | None = None) -> list[str]:
    """The FMU outputs holding M(q), row-major: ``names`` if given, else ``plant.mass_matrix``,
    else the built-in ones; empty when none is known.

    Raises ExperimentError when their number is not n*n.
    """
    n = experiment.plant.n
    builtin = BUILTIN_PLANTS.get(experiment.plant.builtin or "")
    known = (builtin.mass_matrix if builtin else
             mass_matrix_outputs(n) if experiment.plant.urdf is not None else [])
    chosen = list(names or experiment.plant.mass_matrix or known)
    if chosen and len(chosen) != n * n:
        raise ExperimentError(f"mass matrix: expected {n * n} output names for {n} joint(s), "
                              f"got {len(chosen)}: {chosen}")
    return chosen


def mass_matrices(experiment: Experiment, times: NDArray[np.float64],
                  names: Sequence[str] | None = None) -> NDArray[np.float64]:
    """M(q_d(t)) [kg.m2], shape (K, n, n), at the reference configurations of ``times`` [s].

    From, in this order: the FMU's M(q) outputs (``names``, ``plant.mass_matrix``, the
    built-in ones); ``plant.inertia`` (constant); the probe.json of ``tdcim-cosim probe``
    (results/<name>-probe/probe.json, constant); else estimated now by the probe's
    torque pulses at the reference's start (constant). Each source but the first is said
    in a warning.
    """
    outputs = mass_matrix_names(experiment, names)
    if outputs:
        return _from_outputs(experiment, times, outputs)
    plant, shape = experiment.plant, (len(times), experiment.plant.n, experiment.plant.n)
    if plant.inertia is not None:
        return np.broadcast_to(plant.inertia_matrix, shape).copy()
    from tdcim_cosim.analysis.probe import default_probe_path, probe_plant, read_probe

    path = default_probe_path(experiment)
    if path.is_file():
        _note(f"M of plant {plant.label!r} from {path} (constant along the reference)")
        return np.broadcast_to(read_probe(path, plant.n), shape).copy()
    _note(f"plant {plant.label!r} publishes no M(q) and the experiment gives no "
          "plant.inertia: M estimated from the FMU by torque pulses at the reference's start "
          "(constant along the reference; see 'tdcim-cosim probe')")
    return np.broadcast_to(np.array(probe_plant(experiment).inertia), shape).copy()


def _note(message: str) -> None:
    warnings.warn(message, FMUWarning, stacklevel=3)


def _from_outputs(experiment: Experiment, times: NDArray[np.float64],
                  outputs: Sequence[str]) -> NDArray[np.float64]:
    """M read from the FMU's outputs after initialisation at each reference state; at its
    own start state, once, when the plant has no start variables (with a warning)."""
    n = experiment.plant.n
    trajectory = experiment.trajectory.build()
    start = experiment.plant.start_names[0] or joint_names("q_start", n)
    result = np.empty((len(times), n, n))
    with plant_model(experiment) as model:
        missing = [v for v in outputs if v not in model.variables]
        if missing:
            raise ExperimentError(f"{experiment.source}: plant: {experiment.plant.label} has no "
                                  f"output(s) {missing} to read M(q) from")
        q_d, qd_d, _ = trajectory.sample_times(np.asarray(times, dtype=float))
        if not all(v in model.variables for v in start):
            _note(f"plant {experiment.plant.label!r} has no start variables (plant.start): "
                  "M(q) read once at its own start configuration, taken constant")
            times, q_d, qd_d = times[:1], q_d[:1], qd_d[:1]
        for k, (t, q, qd) in enumerate(zip(times, q_d, qd_d, strict=True)):
            slave = model.instantiate(f"mass_matrix_{k}")
            try:
                slave.setup(start_time=float(t),
                            parameters=plant_parameters_at(experiment, model, q, qd))
                result[k] = slave.output_port(outputs).read().reshape(n, n)
            finally:
                slave.close()
    if len(times) == 1:
        result[:] = result[0]
    return result
