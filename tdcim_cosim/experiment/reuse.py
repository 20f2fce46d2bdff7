"""FMU instances reused from one run to the next (``process.reuse_instances``).

Runs after each other that build the same system — the points of a sweep, the runs of a
tuning grid: the same FMUs, ports, units, blocks and connections, other parameter values,
gains or reference — need not instantiate their FMUs, bind their ports and resolve their
units again, nor build what sits on the system: its description and blocks, recorder,
divergence guard, execution and the compiled loop's plan. After a run whose FMUs ended
well, :func:`keep` keeps its :class:`RunTemplate` (one per thread); :func:`take` gives
it to the next run of the same :func:`template_key`, which sets on it what it changes
and :func:`start` restarts its system
(:meth:`~tdcim_cosim.master.system.System.restart`: fmi2Reset / fmi3Reset, then the new
parameters and initialisation, as a new instance gets them); a run of another key gets
a new template, built. The first run of a structure and the next ones take the same path
(the runner's ``_run``): what a run sets, it sets on a new template too. Results are bit
for bit those of new instances (tests/test_reuse.py).

A reset is part of every FMU's interface (FMI 2.0 and 3.0), but not every exporting tool
implements it well, so by default (``auto``) only the FMUs tdcim-cosim builds (built-in
and URDF plants, built-in components) are reused; ``always`` reuses every co-simulation
FMU, ``never`` none. A restart that fails builds the system anew.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.master.execution import Execution
from tdcim_cosim.master.observers import DivergenceGuard, Recorder
from tdcim_cosim.master.system import System, SystemDescription


@dataclass(eq=False)
class RunTemplate:
    """What the runs of one structure share (:func:`template_key`): the description (its
    blocks and slaves' parameters set again per run), what is derived from it, and the
    system with the recorder, guard and execution on it (patched per run, see
    :func:`tdcim_cosim.experiment.runner`'s ``_run``). ``system`` and the observers are
    None until the first run builds them (and again after a rebuild).

    Attributes
    ----------
    key : tuple or None
        :func:`template_key` of its runs (None: not kept)
    description : SystemDescription
    derived : dict
        what the runner derived from the description once (recorded signals, units)
    """

    key: tuple | None
    description: SystemDescription
    derived: dict[str, Any] = field(default_factory=dict)
    system: System | None = None
    recorder: Recorder | None = None
    guard: DivergenceGuard | None = None
    execution: Execution | None = None

    def close(self) -> None:
        """Close the system and let go of what the runs left on the template (the last
        recording's table, the plan); no longer kept."""
        if _KEPT.template is self:
            _KEPT.template = None
        if self.system is not None:
            self.system.close()
            for slave in self.system.slaves.values():  # (see keep)
                slave.model.forget_on_close(self.close)
        self.recorder = self.guard = self.execution = None


class _Kept(threading.local):
    template: RunTemplate | None = None

    @property
    def system(self) -> System | None:
        """The kept template's system."""
        return None if self.template is None else self.template.system


_KEPT = _Kept()

_PER_RUN = frozenset({"name", "description", "step", "start_time", "duration", "trajectory",
                      "divergence", "controllers", "outputs", "process", "sweep", "plant",
                      "components"})
"""The experiment's fields a run sets on the template (or that do not shape the system);
``plant``, ``components`` and the run's controller enter the key but their parameters."""


def template_key(experiment: Experiment, spec, models: tuple, shapes: tuple) -> tuple:
    """What makes two runs of the same structure: every field of the experiment that
    shapes its system — all but the values set per run (:data:`_PER_RUN`: step, times,
    trajectory, bounds, the parameters of the plant, the components and the controller)
    — the controller entry but its label, class and parameters (the block's controller is
    set per run), ``outputs.record_every``, the FMU objects ``models`` and ``shapes``
    (joints of the reference and the controller). A field
    added to the schema is part of the key unless listed: at worst a run is built anew."""
    def fields(section, *skip: str) -> tuple:
        values = vars(section)  # a pydantic model's fields
        return tuple(values[name] for name in _names(type(section), skip))

    return (fields(experiment, *_PER_RUN), fields(experiment.plant, "parameters"),
            tuple(fields(c, "parameters") for c in experiment.components),
            fields(spec, "label", "class_", "params"), experiment.outputs.record_every, models,
            shapes)


@lru_cache(maxsize=64)
def _names(cls: type, skip: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(name for name in cls.model_fields if name not in skip)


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


def take(key: tuple | None) -> RunTemplate | None:
    """The kept template of runs of ``key`` (taken: kept again by :func:`keep`), else
    None (a kept one of another key closed)."""
    kept, _KEPT.template = _KEPT.template, None
    if kept is not None and key is not None and kept.key == key and kept.system is not None \
            and not kept.system.closed:
        return kept
    if kept is not None:
        kept.close()  # (its FMUs still hold it, until they close: what it holds goes now)
    return None


def start(experiment: Experiment, template: RunTemplate) -> System:
    """The system of a run: the template's restarted (its description, this run's values
    set) when it has one, else the description built (the observers made again).

    Raises
    ------
    SystemDescriptionError, FMUError, SimulationError
        as :meth:`~tdcim_cosim.master.system.SystemDescription.build`
    """
    kept, template.system = template.system, None
    stop = experiment.start_time + experiment.duration
    if kept is not None and not kept.closed:  # (the key holds algorithm and loop_break)
        try:
            kept.restart(start_time=experiment.start_time, stop_time=stop)
            template.system = kept
            return kept
        except Exception:  # noqa: BLE001 -- a new build gives the FMU's error, if any
            pass
    if kept is not None:
        kept.close()
    template.recorder = template.guard = template.execution = None
    template.system = template.description.build(
        start_time=experiment.start_time, stop_time=stop, algorithm=experiment.algorithm,
        loop_break=experiment.loop_break)
    return template.system


def keep(template: RunTemplate, *, ended_well: bool) -> None:
    """After a run: keep ``template`` for the next run of its key (not None) when the run
    ``ended_well`` (not interrupted) and no FMU call of it failed; else close its system."""
    system = template.system
    if system is None:
        return
    if not (template.key is not None and ended_well and system.can_restart
            and not any(s.failed for s in system.slaves.values())):
        system.close()
        return
    release()
    _KEPT.template = template
    for slave in system.slaves.values():
        slave.model.on_close(template.close)  # freed before its FMU's library is unloaded


def release() -> None:
    """Close the system kept by this thread, if any."""
    kept, _KEPT.template = _KEPT.template, None
    if kept is not None:
        kept.close()
