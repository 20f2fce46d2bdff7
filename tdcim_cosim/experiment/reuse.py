"""FMU instances reused from one run to the next (``process.reuse_instances``).

Runs after each other that build the same system — the points of a sweep, the runs of a
tuning grid: the same FMUs, ports, units, blocks and connections, other parameter values,
gains or reference — need not instantiate their FMUs, bind their ports and resolve their
units again. After a run whose FMUs ended well, :func:`keep` keeps its system (one per
thread); :func:`start` restarts it for the next run of the same
:meth:`~tdcim_cosim.master.system.SystemDescription.structure`
(:meth:`~tdcim_cosim.master.system.System.restart`: fmi2Reset / fmi3Reset, then the new
parameters and initialisation, as a new instance gets them) and builds a new one
otherwise. Results are bit for bit those of new instances (tests/test_reuse.py).

A reset is part of every FMU's interface (FMI 2.0 and 3.0), but not every exporting tool
implements it well, so by default (``auto``) only the FMUs tdcim-cosim builds (built-in
and URDF plants, built-in components) are reused; ``always`` reuses every co-simulation
FMU, ``never`` none. A restart that fails builds the system anew.
"""

from __future__ import annotations

import threading

from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.master.system import System, SystemDescription


class _Kept(threading.local):
    system: System | None = None


_KEPT = _Kept()


def reusable(experiment: Experiment, *, controller_fmu: bool) -> bool:
    """Whether the runs of ``experiment`` (one with a controller FMU or not) reuse their
    FMU instances (``process.reuse_instances``)."""
    setting = experiment.process.reuse_instances
    if setting != "auto":
        return setting == "always"
    plant = experiment.plant
    ours = plant.builtin is not None or getattr(plant, "urdf", None) is not None
    return ours and not controller_fmu and all(c.builtin is not None
                                               for c in experiment.components)


def start(experiment: Experiment, description: SystemDescription, *, reuse: bool) -> System:
    """The system of a run: the kept one restarted when ``reuse`` and it has
    ``description``'s structure and build options, else ``description`` built.

    Raises
    ------
    SystemDescriptionError, FMUError, SimulationError
        as :meth:`~tdcim_cosim.master.system.SystemDescription.build`
    """
    kept, _KEPT.system = _KEPT.system, None
    stop = experiment.start_time + experiment.duration
    if kept is not None and reuse and not kept.closed and _fits(kept, experiment):
        try:
            kept.restart(description, start_time=experiment.start_time, stop_time=stop)
            return kept
        except Exception:  # noqa: BLE001 -- another structure; or a new build gives the
            # FMU's error, if any
            pass
    if kept is not None:
        kept.close()
    return description.build(start_time=experiment.start_time, stop_time=stop,
                             algorithm=experiment.algorithm, loop_break=experiment.loop_break)


def _fits(system: System, experiment: Experiment) -> bool:
    """Built with the experiment's options (restart checks the rest)."""
    return (system.algorithm == experiment.algorithm
            and system.loop_break == experiment.loop_break)


def keep(system: System, *, reuse: bool, ended_well: bool) -> None:
    """After a run: keep ``system`` for the next one when ``reuse``, the run
    ``ended_well`` (not interrupted) and no FMU call of it failed; else close it."""
    if not (reuse and ended_well and system.can_restart
            and not any(s.failed for s in system.slaves.values())):
        system.close()
        return
    release()
    _KEPT.system = system
    for slave in system.slaves.values():
        slave.model.on_close(system.close)  # freed before its FMU's library is unloaded


def release() -> None:
    """Close the system kept by this thread, if any."""
    kept, _KEPT.system = _KEPT.system, None
    if kept is not None:
        kept.close()
