"""Microseconds per closed-loop step of the master, against a bare fmpy loop (issue 3).

For each built-in plant (Link1DOF, Scara2DOF), on the same FMU in the same process:

* bare: fmpy's ``setReal`` / ``doStep`` / ``getReal`` + ``getInteger`` (FMI 3:
  ``setFloat64`` ... ``getInt32``) in a Python loop, the torque fixed — the cost any
  Python master pays. It gets exactly the variables the closed loop gets (the run records
  them): q, qd, qdd, tau_f (Real) and, where the plant has it, mode (Integer); the row
  "reals only" leaves out the Integer get, as this benchmark did before;
* bare, replayed: the same loop with the torques a closed-loop run applied, step by step,
  and that run's plant parameters — the FMU then does the same work as in the closed loop
  (with friction, a doStep that locates stick/slip events costs more than one that does
  not), so the ratio to it is the cost of the master and the controller alone;
* master, constant-torque block: get, set, doStep and record through
  :class:`~tdcim_cosim.master.execution.Execution`, with a block that does nothing — the
  master's own overhead;
* closed loop: :func:`tdcim_cosim.experiment.runner.run_in_process`, i.e. what
  ``tdcim-cosim run`` does per step in its child process (get, reference, controller,
  set, doStep, record, divergence check; the cost of the child: bench_isolation.py), for
  TDC and TDCIM (less a run's one-off cost, measured by a 10-step run): on Link1DOF with
  the paper's ramp reference, on Scara2DOF as in
  ``experiments/paper_2dof_circle.yaml`` (the circle reference, friction and Mbar of the
  paper experiment; after the circle's period the reference rests at its end point);
* below each closed loop, the controller block alone (its ``do_step``) and the
  reference block alone, on the recorded signals.

Every figure is the best of ``--repeat`` runs; the ratio is to the bare loop of the same
plant. Whole loops are timed with the process's CPU time (``time.process_time``), not the
wall clock: on a shared machine (load 2-4) the time the process waits for a CPU is then
not counted, while the work it does is; the controller block alone, timed per call, uses
``time.perf_counter`` (a CPU-time clock costs a system call per reading, ~0.3 us, which
would be a large part of what is measured). The machine noise is shown as the spread
(median / best - 1) of the repetitions and the load average: on a loaded machine the
ratios are the figures to compare.

Usage: ``python benchmarks/bench_closed_loop.py [--steps N] [--repeat R] [--fmi-version 2|3]``
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import time

import numpy as np
import yaml
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from tdcim_cosim.experiment.fmubuild import builtin_fmu
from tdcim_cosim.experiment.plants import joint_names
from tdcim_cosim.experiment.runner import (
    _plant_parameters,
    plant_model,
    run_controller,
    run_in_process,
)
from tdcim_cosim.experiment.schema import Experiment, experiment_from_dict
from tdcim_cosim.master.blocks import Block, ControllerBlock, TrajectoryBlock
from tdcim_cosim.master.execution import Execution
from tdcim_cosim.master.observers import Recorder
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.master.system import SystemDescription
from tdcim_cosim.paths import EXPERIMENTS

L = 1e-3
OUTPUTS = ("q", "qd", "qdd", "tau_f")  # the Real outputs the closed loop gets
INTEGER_OUTPUTS = ("mode",)  # and the Integer one (recorded as signal 'mode')

CLOCK = time.process_time  # see the module docstring

# Link1DOF: plant parameters, Mbar of TDC and TDCIM, the ramp reference (slow enough that
# a long run stays in range: q_d = a/2 (t - t_cross)^2). Scara2DOF: the paper experiment.
LINK1DOF = ({"m": 1.0, "l": 1.0, "g": 0.0, "tau_c": 5.0}, (1.0, 0.5),
            {"acceleration": 1.0, "t_cross": 1.0})
PLANTS = ("Link1DOF", "Scara2DOF")


def experiment(plant: str, fmi_version: int, n_steps: int) -> Experiment:
    if plant == "Scara2DOF":
        path = EXPERIMENTS / "paper_2dof_circle.yaml"
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        data["plant"]["fmi_version"] = fmi_version
        data.update(name="bench_Scara2DOF", duration=n_steps * L, step=L)
        return experiment_from_dict(data, source=path)
    parameters, (mbar_tdc, mbar_tdcim), ramp = LINK1DOF
    return experiment_from_dict({
        "name": f"bench_{plant}",
        "plant": {"builtin": plant, "fmi_version": fmi_version, "parameters": parameters},
        "controllers": [{"label": "TDC", "class": "tdc", "params": {"Mbar": mbar_tdc}},
                        {"label": "TDCIM", "class": "tdcim", "params": {"Mbar": mbar_tdcim}}],
        "trajectory": {"type": "paper_ramp", **ramp},
        "step": L,
        "duration": n_steps * L,
    })


def bare_loop(path: str, n: int, n_steps: int, parameters: dict | None = None,
              torques: list[list[float]] | None = None, integers: bool = True) -> float:
    """Seconds per step of fmpy's own set/doStep/get (what the master is compared to):
    a constant torque, or ``torques[k]`` at step k with the plant ``parameters`` (a closed
    loop's torques replayed, so that the FMU does the same work as in that run). Gets
    the Real outputs q, qd, qdd, tau_f and, with ``integers`` and if the FMU has it, the
    Integer output ``mode`` — the same FMI traffic as the closed loop."""
    md = read_model_description(path)
    unzip = extract(path)
    cls = FMU2Slave if md.fmiVersion.startswith("2") else FMU3Slave
    fmu = cls(guid=md.guid, unzipDirectory=unzip,
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bare")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.instantiate()
    for name, value in (parameters or {}).items():
        (fmu.setReal if cls is FMU2Slave else fmu.setFloat64)([vr[name]], [value])
    if cls is FMU2Slave:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        set_, get, get_int = fmu.setReal, fmu.getReal, fmu.getInteger
    else:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        set_, get, get_int = fmu.setFloat64, fmu.getFloat64, fmu.getInt32
    tau = [vr[name] for name in joint_names("tau", n)]
    outs = [vr[name] for port in OUTPUTS for name in joint_names(port, n)]
    ints = [vr[name] for port in INTEGER_OUTPUTS for name in joint_names(port, n)
            if name in vr] if integers else []
    inputs = torques or [[1.0] * n] * n_steps
    start = CLOCK()
    if ints:
        for k in range(n_steps):
            set_(tau, inputs[k])
            fmu.doStep(k * L, L)
            get(outs)
            get_int(ints)
    else:
        for k in range(n_steps):
            set_(tau, inputs[k])
            fmu.doStep(k * L, L)
            get(outs)
    elapsed = CLOCK() - start
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzip, ignore_errors=True)
    return elapsed / n_steps


class ConstantTorque(Block):
    """tau = 1 N.m on every joint: a block that costs (almost) nothing."""

    def __init__(self, n: int) -> None:
        super().__init__("ctrl", inputs={"q": n}, outputs={"tau": n})
        self.outputs["tau"][:] = 1.0

    def do_step(self, t: float) -> None:
        pass


def master_without_controller(path: str, n: int, n_steps: int) -> float:
    """Seconds per step of the master with a trivial block (get, set, doStep, record): the
    same FMI traffic as the closed loop (the Real outputs and, where the FMU has it, the
    Integer mode), all recorded."""
    with FMUModel(path) as model:
        d = SystemDescription()
        ports = {port: joint_names(port, n) for port in ("tau", *OUTPUTS, *INTEGER_OUTPUTS)
                 if all(name in model.variables for name in joint_names(port, n))}
        d.add_slave("plant", model, ports=ports)
        d.add_block(ConstantTorque(n))
        d.connect("ctrl.q <- plant.q")
        d.connect("plant.tau <- ctrl.tau")
        with d.build() as system:
            rec = Recorder(system, {port: f"plant.{port}" for port in ports})
            ex = Execution(system, step=L, observers=[rec])
            start = CLOCK()
            ex.run(n_steps)
            return (CLOCK() - start) / n_steps


SETUP_STEPS = 10  # a run this short measures a run's one-off cost (system build, results)


def closed_loop(e: Experiment, index: int) -> float:
    """Seconds per step of a run of controller ``index`` (the run pipeline), its one-off
    cost (building the system, instantiating, metrics) taken out: the time of the run
    less that of a run of SETUP_STEPS steps, over the extra steps."""
    short = e.model_copy(update={"duration": SETUP_STEPS * e.step})
    with plant_model(e) as model:
        times = []
        for experiment in (short, e):
            start = CLOCK()
            run = run_in_process(experiment, index, model=model)  # CPU time of this process
            times.append(CLOCK() - start)
            assert run.status == "ok", run.failure
    return (times[1] - times[0]) / (e.n_steps - short.n_steps)


def recorded_inputs(e: Experiment, index: int) -> dict[str, np.ndarray]:
    """The controller's inputs of a run, per step: q_d, qd_d, q, qd, and the torque
    applied tau (shape (m, n))."""
    s = run_controller(e, index).recording.signals
    return {port: s[port] for port in ("q_d", "qd_d", "q", "qd", "tau")}


def plant_parameters(e: Experiment) -> dict:
    """The plant's parameters in a run (start values from the reference included)."""
    with plant_model(e) as model:
        return _plant_parameters(e, model, e.trajectory.build())


def controller_block_alone(e: Experiment, index: int, signals: dict[str, np.ndarray]) -> float:
    """Seconds per ``ControllerBlock.do_step`` (the law on the block's inputs) on recorded
    inputs."""
    block = ControllerBlock("ctrl", e.controllers[index].make(e.plant.n), velocity=True,
                            acceleration=True)
    block.bind(L)
    rows = list(zip(*(signals[p] for p in ("q_d", "qd_d", "q", "qd")), strict=True))
    i = block.inputs
    elapsed = 0.0
    for k, (q_d, qd_d, q, qd) in enumerate(rows):  # filling the inputs is not timed
        i["q_d"][...], i["qd_d"][...], i["q"][...], i["qd"][...] = q_d, qd_d, q, qd
        start = time.perf_counter()
        block.do_step(k * L)
        elapsed += time.perf_counter() - start
    return elapsed / len(rows)


def reference_block_alone(e: Experiment) -> float:
    """Seconds per ``TrajectoryBlock.do_step`` (the reference into its output buffers,
    evaluated ahead in chunks)."""
    block = TrajectoryBlock("ref", e.trajectory.build())
    block.bind(L)  # evaluated ahead as in a run
    do_step = block.do_step
    start = CLOCK()
    for k in range(e.n_steps):
        do_step(k * L)
    return (CLOCK() - start) / e.n_steps


def timed(f, repeat: int, *args) -> tuple[float, float]:
    """(best, median) seconds of ``repeat`` calls of f(*args)."""
    runs = [f(*args) for _ in range(repeat)]
    return min(runs), statistics.median(runs)


def bench_plant(plant: str, args: argparse.Namespace) -> list[tuple[str, float, float,
                                                                     float | None]]:
    """Rows (name, best, median, best of the replayed bare loop or None) for one plant;
    times in seconds per step."""
    e = experiment(plant, args.fmi_version, args.steps)
    n, path = e.plant.n, str(builtin_fmu(plant, args.fmi_version))
    rows = [("bare fmpy set/doStep/get reals+mode",
             *timed(bare_loop, args.repeat, path, n, args.steps), None),
            ("bare fmpy set/doStep/get, reals only",
             *timed(bare_loop, args.repeat, path, n, args.steps, None, None, False), None),
            ("master, constant-torque block",
             *timed(master_without_controller, args.repeat, path, n, args.steps), None)]
    parameters = plant_parameters(e)
    for i, c in enumerate(e.controllers):
        signals = recorded_inputs(e, i)
        torques = signals["tau"][:-1].tolist()
        replay = timed(bare_loop, args.repeat, path, n, args.steps, parameters, torques)
        rows.append((f"bare fmpy reals+mode, {c.label}'s torques", *replay, replay[0]))
        rows.append((f"closed loop with {c.label}", *timed(closed_loop, args.repeat, e, i),
                     replay[0]))
        rows.append((f"  {c.label} block alone (do_step)",
                     *timed(controller_block_alone, args.repeat, e, i, signals), None))
    rows.append((f"  reference block alone ({e.trajectory.type})",
                 *timed(reference_block_alone, args.repeat, e), None))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--fmi-version", type=int, choices=(2, 3), default=2)
    parser.add_argument("--plant", choices=PLANTS, action="append",
                        help="plant(s) to run (default: all)")
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    results = {plant: bench_plant(plant, args) for plant in args.plant or PLANTS}
    worst = {"bare": 0.0, "reals": 0.0, "replay": 0.0}
    for plant, rows in results.items():
        bare, reals_only = rows[0][1], rows[1][1]
        print(f"\n{plant}, FMI {args.fmi_version}, {args.steps} steps, best of {args.repeat}; "
              f"the bare loops get {', '.join(OUTPUTS)} (Real) + mode (Integer) as the "
              "closed loop does, unless 'reals only'")
        print(f"{'':<40} {'us/step':>8} {'ratio to bare':>14} {'to replay':>10} "
              f"{'to reals only':>14} {'spread':>7}")
        for name, best, median, replay in rows:
            to_replay = f"{best / replay:10.2f}" if replay is not None else " " * 10
            print(f"{name:<40} {best * 1e6:8.2f} {best / bare:14.2f} {to_replay} "
                  f"{best / reals_only:14.2f} {median / best - 1:7.0%}")
            if name.startswith("closed loop"):
                worst["bare"] = max(worst["bare"], best / bare)
                worst["reals"] = max(worst["reals"], best / reals_only)
                worst["replay"] = max(worst["replay"], best / replay)
    print(f"\nworst closed loop / bare = {worst['bare']:.2f}, / bare with the same torques "
          f"replayed = {worst['replay']:.2f}, / bare getting the reals only = "
          f"{worst['reals']:.2f} (target <= 1.5); whole loops timed in process CPU time, "
          "controller block alone per call with perf_counter")
    print(f"machine: load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after, "
          f"{os.cpu_count()} CPUs; spread = median / best - 1 over the repetitions; "
          f"numpy {np.__version__}")


if __name__ == "__main__":
    main()
