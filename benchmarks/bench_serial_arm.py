"""Cost of a SerialArm FMU step for n = 1, 2, 6, 7 joints beside pinocchio, in one run.

For each arm (a 1- and a 2-link arm written here, the UR5 and the Panda of
example-robot-data) the FMU (FMI 2, default h_max = 0.1 ms: 10 inner RK4 steps of 4
stages per 1 ms doStep, each stage one M(q) by CRBA, one bias by RNEA and a Cholesky solve)
is stepped from fmpy with held torques (gravity at the start plus a sine beyond break-away
on every joint, so joints stick and slip); beside it pinocchio's ``aba`` (forward
dynamics) and ``crba`` (mass matrix) on the same configurations. Printed: microseconds per
call and the ratio doStep / aba. Last, the whole closed loop (reference, TDCIM controller,
plant FMU through the master) per step on the shipped 7-DOF experiment.

Usage: python benchmarks/bench_serial_arm.py [--steps N]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from tdcim_cosim.experiment.fmubuild import urdf_fmu
from tdcim_cosim.experiment.robots import ROBOTS, resolve_urdf
from tdcim_cosim.experiment.runner import run_controller
from tdcim_cosim.experiment.schema import load_experiment
from tdcim_cosim.experiment.urdf import read_chain
from tdcim_cosim.paths import EXPERIMENTS

H = 1e-3


def _planar_urdf(n: int) -> Path:
    links = ['<link name="base"/>']
    for i in range(n):
        parent = "base" if i == 0 else f"l{i}"
        links.append(
            f'<joint name="j{i + 1}" type="revolute"><parent link="{parent}"/>'
            f'<child link="l{i + 1}"/><origin xyz="{0.0 if i == 0 else 0.4} 0 0"/>'
            '<axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="2"/>'
            f'</joint><link name="l{i + 1}"><inertial><origin xyz="0.2 0 0"/>'
            '<mass value="2"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" '
            'izz="0.03"/></inertial></link>')
    path = Path(tempfile.mkdtemp()) / f"planar{n}.urdf"
    path.write_text(f'<robot name="planar{n}">{"".join(links)}</robot>', encoding="utf-8")
    return path


def _arms() -> list[tuple[str, Path, dict]]:
    arms = [(f"planar{n}", _planar_urdf(n), {}) for n in (1, 2)]
    for name in ("ur5", "panda"):
        r = ROBOTS[name]
        arms.append((name, resolve_urdf(r.urdf), {"base": r.base, "tip": r.tip,
                                                   "locked": r.locked}))
    return arms


def _pin_model(urdf: Path, locked: dict) -> pin.Model:
    model = pin.buildModelFromUrdf(str(urdf))
    if locked:
        model = pin.buildReducedModel(model, [model.getJointId(j) for j in locked],
                                      pin.neutral(model))
    return model


def _per_call_us(body, n: int) -> float:
    start = time.perf_counter_ns()
    for k in range(n):
        body(k)
    return (time.perf_counter_ns() - start) / n / 1e3


def bench(label: str, urdf: Path, chain_args: dict, steps: int) -> dict[str, float]:
    chain = read_chain(urdf, **chain_args)
    n = chain.n
    path = urdf_fmu(chain)
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    key = (lambda b: [f"{b}[{i + 1}]" for i in range(n)]) if n > 1 else (lambda b: [b])
    model = _pin_model(urdf, chain_args.get("locked", {}))
    data = model.createData()
    q0 = np.full(n, 0.3)
    gravity = pin.rnea(model, data, q0, np.zeros(n), np.zeros(n))
    fmu = FMU2Slave(guid=md.guid, modelIdentifier=md.coSimulation.modelIdentifier,
                    unzipDirectory=extract(str(path), tempfile.mkdtemp()), instanceName="b")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    start = {**dict(zip(key("q_start"), q0, strict=True)),
             **dict(zip(key("tau_c"), [1.0] * n, strict=True))}
    fmu.setReal([vr[k] for k in start], list(start.values()))
    fmu.exitInitializationMode()
    tau_vr = [vr[k] for k in key("tau")]
    q_vr = [vr[k] for k in key("q")]
    qs = []

    def step(k: int) -> None:
        tau = gravity + 3.0 * np.sin(2 * np.pi * 2.0 * k * H + np.arange(n))
        fmu.setReal(tau_vr, list(tau))
        fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        qs.append(fmu.getReal(q_vr))

    do_step = _per_call_us(step, steps)
    fmu.terminate()
    fmu.freeInstance()
    configs = [np.asarray(q) for q in qs]
    v, tau = np.full(n, 0.1), np.zeros(n)
    aba = _per_call_us(lambda k: pin.aba(model, data, configs[k], v, tau), steps)
    crba = _per_call_us(lambda k: pin.crba(model, data, configs[k]), steps)
    return {"n": n, "doStep": do_step, "aba": aba, "crba": crba}


def closed_loop_us(steps: int) -> float:
    """Microseconds per step of the shipped Panda experiment's TDCIM run (master,
    reference, controller and plant), over ``steps`` steps."""
    experiment = load_experiment(EXPERIMENTS / "panda_via_points.yaml")
    experiment = experiment.model_copy(update={"duration": steps * experiment.step})
    index = [c.label for c in experiment.controllers].index("TDCIM")
    run_controller(experiment, index)  # builds the FMU, warms up
    start = time.perf_counter_ns()
    run_controller(experiment, index)
    return (time.perf_counter_ns() - start) / steps / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    args = parser.parse_args()
    print(f"{'arm':>8} {'n':>2} {'doStep [us]':>12} {'aba [us]':>9} {'crba [us]':>10} "
          f"{'doStep/aba':>11} {'doStep/crba':>12}")
    for label, urdf, chain_args in _arms():
        r = bench(label, urdf, chain_args, args.steps)
        print(f"{label:>8} {r['n']:>2} {r['doStep']:>12.1f} {r['aba']:>9.2f} "
              f"{r['crba']:>10.2f} {r['doStep'] / r['aba']:>11.0f} "
              f"{r['doStep'] / r['crba']:>12.0f}")
    print(f"closed loop, Panda (7 DOF) with TDCIM: {closed_loop_us(args.steps):.0f} us per "
          "1 ms step (master + reference + controller + plant)")


if __name__ == "__main__":
    main()
