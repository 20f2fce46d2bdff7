"""FMU instances reused between runs of the same system (tdcim_cosim.experiment.reuse):
bit for bit the results of new instances, and only where they may be."""

from __future__ import annotations

import numpy as np
import pytest
from foreign_fmus import shared_layer_fmu

from tdcim_cosim.controllers.base import DiscreteController
from tdcim_cosim.experiment import reuse
from tdcim_cosim.experiment.runner import component_models, plant_model, run_controller
from tdcim_cosim.experiment.schema import Experiment, load_experiment
from tdcim_cosim.paths import EXPERIMENTS
from tdcim_cosim.sweep import load_sweep
from tdcim_cosim.sweep.points import prepare

OM_PLANT = {"fmu": None, "parameters": {"J": 1.0, "tau_c": 5.0, "d": 0.1},
            "ports": {"tau": ["M_A"], "q": ["phiA"], "qd": ["wA"]},
            "start": {"q": ["phi_start"], "qd": ["w_start"]}}


def _with(e: Experiment, setting: str) -> Experiment:
    return e.model_copy(update={"process": e.process.model_copy(
        update={"reuse_instances": setting, "isolated": False})})


def _map_points() -> list[Experiment]:
    """Points of the shipped stability map: stable and diverging runs, with and without
    Coulomb friction, the three estimators."""
    base, _ = load_sweep(EXPERIMENTS / "stability_map_1dof.yaml")
    picks = [{"controllers[*].params.Mbar": m, "plant.parameters.tau_c": c,
              "controllers[*].params.acceleration": a}
             for m, c, a in [(0.5, 5.0, "velocity_difference"), (2.4, 0.0, "plant"),
                             (1.0, 5.0, "position_difference"), (1.9, 5.0, "plant"),
                             (0.3, 0.0, "velocity_difference")]]
    return [prepare(base, p).experiment for p in picks]


def _runs(experiments: list[Experiment], setting: str) -> tuple[list, list]:
    """Every run of the experiments on one loaded FMU; and the slaves of each run's kept
    system (None where none was kept)."""
    runs, kept = [], []
    experiments = [_with(e, setting) for e in experiments]
    with plant_model(experiments[0]) as model, \
            component_models(experiments[0]) as components:
        for e in experiments:
            for i in range(len(e.controllers)):
                runs.append(run_controller(e, i, model=model, components=components))
                system = reuse._KEPT.system
                kept.append(None if system is None else system.slaves["plant"])
    return runs, kept


def _same(a, b) -> bool:
    return (a.status == b.status and str(a.failure) == str(b.failure)
            and np.array_equal(a.recording.time, b.recording.time)
            and a.recording.signals.keys() == b.recording.signals.keys()
            and all(np.array_equal(a.recording.signals[k], b.recording.signals[k])
                    for k in a.recording.signals))


def test_reused_instances_give_the_results_of_new_ones():
    fresh, none_kept = _runs(_map_points(), "never")
    reused, kept = _runs(_map_points(), "auto")
    assert none_kept == [None] * len(fresh)
    assert {r.status for r in fresh} == {"ok", "failed"}  # diverged runs are reused too
    assert all(_same(a, b) for a, b in zip(fresh, reused, strict=True))
    # one instance of the built-in plant served every run after the first
    assert all(s is kept[0] for s in kept) and kept[0] is not None


def test_the_kept_system_is_freed_with_its_fmu():
    e = _with(_map_points()[0], "auto")
    with plant_model(e) as model:
        run_controller(e, 0, model=model)
        system = reuse._KEPT.system
        assert system is not None and not system.closed
    assert system.closed  # closed before the FMU's library was unloaded
    assert reuse._KEPT.template is None  # nor is the run's template kept (its recording)


def test_a_template_given_up_lets_go_of_what_it_held():
    """Runs of two structures in turn on one FMU (record_every 1, 2): each run gives up
    the template of the run before; none stays alive with its recorder and plan until
    the FMU closes (they did: one per run, in a sweep worker for its whole life)."""
    import gc

    one = _with(_map_points()[0], "auto")
    two = one.model_copy(update={"outputs": one.outputs.model_copy(
        update={"record_every": 2})})
    with plant_model(one) as model:
        for i in range(6):
            assert run_controller((one, two)[i % 2], 0, model=model).status == "ok"
        gc.collect()
        alive = [t for t in gc.get_objects() if isinstance(t, reuse.RunTemplate)]
        assert alive == [reuse._KEPT.template], len(alive)


def test_a_run_whose_fmu_failed_is_not_kept(paper_dict):
    paper_dict["plant"]["parameters"]["m"] = -1.0  # refused by the FMU at set-up
    e = _with(Experiment.from_dict(paper_dict, source="bad.yaml"), "auto")
    good = _with(load_experiment(EXPERIMENTS / "paper_1dof_coulomb.yaml"), "auto")
    with plant_model(good) as model:
        ok = run_controller(good, 0, model=model)
        assert reuse._KEPT.system is not None
        failed = run_controller(e, 0, model=model)
        again = run_controller(good, 0, model=model)
    assert ok.status == "ok" and failed.status == "failed"
    assert "m = -1 refused" in failed.failure.cause
    assert _same(ok, again)


@pytest.fixture(scope="module")
def om_link(tmp_path_factory):
    return shared_layer_fmu("OMLink", 2, tmp_path_factory.mktemp("reuse"))


@pytest.mark.parametrize("setting, reused", [("auto", False), ("always", True)])
def test_other_tools_fmus_are_reused_only_when_asked(paper_dict, om_link, setting, reused):
    paper_dict["plant"] = {**OM_PLANT, "fmu": str(om_link)}
    points = []
    for tau_c in (5.0, 2.0):
        paper_dict["plant"]["parameters"]["tau_c"] = tau_c
        points.append(Experiment.from_dict(paper_dict, source="om.yaml"))
    fresh, _ = _runs(points, "never")
    runs, kept = _runs(points, setting)
    assert all(_same(a, b) for a, b in zip(fresh, runs, strict=True))
    assert (kept[-1] is not None and kept[-1] is kept[0]) == reused
    assert fresh[0].metrics.max_abs_error_deg != fresh[2].metrics.max_abs_error_deg  # tau_c matters


@pytest.fixture(scope="module")
def dc_motor(tmp_path_factory):
    return shared_layer_fmu("DCMotor", 2, tmp_path_factory.mktemp("reuse-motor"))


@pytest.mark.parametrize("loop_break", ["auto", "iterate"])
def test_a_loop_of_fmus_restarted_gives_the_results_of_new_instances(paper_dict, dc_motor,
                                                                     loop_break):
    """Link1DOF and the DC motor test FMU in a loop (broken, or iterated with FMU states):
    both instances reset and set up again, run after run, as new ones would be."""
    paper_dict["components"] = [{"name": "motor", "fmu": str(dc_motor), "ports": {
        "v": [{"name": "v", "unit": "N.m", "gain": 2.0}], "w": ["w"], "tau": ["tau"]}}]
    paper_dict["connections"] = ["motor.v <- ctrl.tau", "motor.w <- plant.qd",
                                 "plant.tau <- motor.tau"]
    paper_dict.update(duration=0.5, loop_break=loop_break)
    points = []
    for mbar in (1.0, 0.6):
        for c in paper_dict["controllers"]:
            c["params"]["Mbar"] = mbar
        points.append(Experiment.from_dict(paper_dict, source="motor.yaml"))
    fresh, _ = _runs(points, "never")
    runs, kept = _runs(points, "always")
    assert all(_same(a, b) for a, b in zip(fresh, runs, strict=True))
    assert [r.iterations for r in runs] == [r.iterations for r in fresh]
    assert (min(r.iterations for r in runs) > 1) == (loop_break == "iterate")
    assert kept[-1] is kept[0] is not None


def _changed(e: Experiment, **update) -> Experiment:
    """``e`` with top-level fields ``update`` and ``trajectory`` / ``params`` of every
    controller given as dicts of changes."""
    trajectory = update.pop("trajectory", {})
    params = update.pop("params", {})
    spec = e.trajectory.model_copy(update=trajectory)
    spec = type(spec).model_validate({**spec.model_dump(), **trajectory})
    controllers = [c.model_copy(update={"params": {**c.params, **params}})
                   for c in e.controllers]
    return e.model_copy(update={"trajectory": spec, "controllers": controllers, **update})


def test_runs_after_changes_equal_fresh_python_runs():
    """What is kept from run to run (the instances, each port's plan of the native loop,
    the reference sampled ahead) follows every change between runs: a sequence of runs of
    changed experiments on one kept system gives, bit for bit, what the Python loop gives
    on new instances."""
    e = _map_points()[0]
    sequence = [e, e, _changed(e, trajectory={"acceleration": 2.0}), e,
                _changed(e, step=0.002), _changed(e, duration=1.5),
                _changed(e, params={"Mbar": 0.7}),
                _changed(e, trajectory={"t_cross": 0.5}, params={"KD": 30.0}), e]
    fresh, _ = _runs([x.model_copy(update={"execution": "python"}) for x in sequence],
                     "never")
    runs, kept = _runs(sequence, "auto")
    assert {r.executor for r in runs} == {"native"}
    assert all(_same(a, b) for a, b in zip(fresh, runs, strict=True))
    assert all(a.metrics == b.metrics for a, b in zip(fresh, runs, strict=True))
    assert len({r.metrics.max_abs_error_deg[0] for r in runs}) >= 6  # the changes matter
    assert all(s is kept[0] for s in kept) and kept[0] is not None


class Negative(DiscreteController):
    """A user controller (Python code, no C law): tau = -50 (q - q_d)."""

    def reset(self) -> None:
        pass

    def step(self, sample):
        return -50.0 * (sample.q - sample.q_d)


def _kept_parts() -> tuple:
    """The kept template and the compiled loop's plan on it (None where none)."""
    template = reuse._KEPT.template
    execution = None if template is None else template.execution
    return template, None if execution is None else execution._native


def test_the_run_template_follows_every_change_between_runs():
    """The template of a structure (description, blocks, recorder, guard, execution, the
    compiled loop's plan) is kept from run to run, and each run sets what it changes: a
    later start time, other divergence bounds (a run that now diverges, then one that
    no longer does), a Python controller on the block of a built-in one (the Python
    loop, then the compiled one again), and progress reported. Bit for bit what new
    instances give under the Python loop."""
    e = _map_points()[0]
    tight = e.model_copy(update={"divergence": e.divergence.model_copy(
        update={"max_abs_error": 2e-4})})
    user = e.model_copy(update={"controllers": [e.controllers[0].model_copy(
        update={"class_": f"{__name__}:Negative", "params": {}})]})
    sequence = [e, _changed(e, start_time=0.25, duration=1.0), tight, e, user, e]
    fresh, _ = _runs([x.model_copy(update={"execution": "python"}) for x in sequence],
                     "never")
    runs, parts, steps = [], [], []
    with plant_model(sequence[0]) as model:
        for x in (_with(x, "auto") for x in sequence):
            for i in range(len(x.controllers)):
                done: list[int] = []
                runs.append(run_controller(x, i, model=model, progress=done.append))
                parts.append(_kept_parts())
                steps.append((sum(done), x.n_steps))
    assert len(runs) == len(fresh) and all(_same(a, b) for a, b in zip(fresh, runs,
                                                                      strict=True))
    assert all(a.metrics == b.metrics for a, b in zip(fresh, runs, strict=True))
    assert runs[4].status == "failed" and "joint error" in runs[4].failure.cause  # tight
    assert runs[0].status == runs[6].status == "ok"
    assert [r.executor for r in runs] == ["native"] * 8 + ["python"] + ["native"] * 2
    assert runs[2].recording.time[0] == 0.25
    assert all(d == n for (d, n), r in zip(steps, runs, strict=True) if r.status == "ok")
    templates = {id(t) for t, _ in parts}
    plans = {id(p) for _, p in parts if p is not None}
    assert len(templates) == 1 and len(plans) == 2  # the plan made again after Python


def test_a_run_of_another_structure_builds_its_own_template():
    """A change of what shapes the system (here: recording every 3rd step) makes a new
    template and system, whose runs equal fresh ones."""
    e = _map_points()[1]
    every = e.model_copy(update={"outputs": e.outputs.model_copy(
        update={"record_every": 3})})
    sequence = [e, every, e]
    fresh, _ = _runs(sequence, "never")
    runs, kept = _runs(sequence, "auto")
    assert all(_same(a, b) for a, b in zip(fresh, runs, strict=True))
    assert len(runs[2].recording.time) < len(runs[0].recording.time)
    assert kept[1] is kept[0] and kept[2] is not kept[1] and kept[4] is not kept[2]
