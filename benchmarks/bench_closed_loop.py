"""Microseconds per closed-loop step: the native and the Python executor, a bare fmpy loop,
against the C-loop limit, all in one process, interleaved (issue 15).

For Link1DOF (the paper's ramp, Coulomb friction) and Scara2DOF (as
``experiments/paper_2dof_circle.yaml``), TDC and TDCIM, FMI 2 and 3, four ways of running
the same closed loop on the same FMU:

* C-loop limit: ``benchmarks/c_loop_limit.c`` — dlopen the FMU binary, then per step get
  q, qd, qdd, tau_f (and mode), the control law in C (``fmus/src/control_law.c``), record
  the row, check the error bound, set tau, doStep. No master at all: what the FMU's own
  doStep and the law cost. Its recorded angles are compared with the native run's (the
  same work is done when they are the same bits);
* native executor: the :class:`~tdcim_cosim.master.execution.Execution` of a run as
  :func:`~tdcim_cosim.experiment.runner.run_controller` makes it (reference, controller,
  plant, recorder, divergence guard), ``mode="native"``;
* Python executor: the same with ``mode="python"``;
* bare fmpy: a hand-written Python loop on fmpy's ``getReal``/``setReal``/``doStep``
  (FMI 3: ``getFloat64``...), the controller's law on the values, the row recorded into
  a preallocated array.

Every variant is a closed loop (the plant follows the torques the law computes from its
own state, so the FMU does the same work in all four). The executors are timed over
``Execution.run`` alone (the system built outside the clock), less the time of a run of
SETUP_STEPS steps (the one-off cost of a run), over the extra steps. Times are process
CPU time (on a shared machine the time spent waiting for a CPU is not counted). The repeats are
interleaved — repeat r runs every variant of every case before repeat r + 1 — and each
figure is printed as min and median over the repeats; the ratio is min / min of the C-loop
limit of the same case. Below the table, the native executor's time over the limit's of
the same repeat (measured just before it), min and median over the repeats: steadier
than min / min where the machine's speed drifts from one repeat to the next.

Usage: ``python benchmarks/bench_closed_loop.py [--steps N] [--repeat R] [--plant P]
[--fmi-version V]``
"""

from __future__ import annotations

import argparse
import ctypes
import os
import shutil
import statistics
import time
from ctypes import POINTER, Structure, c_char_p, c_double, c_int, c_long, c_uint, c_void_p
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml
from fmpy import extract
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from tdcim_cosim.compiler import build_library
from tdcim_cosim.experiment.plants import joint_names
from tdcim_cosim.experiment.runner import (
    _guard,
    _plant_parameters,
    _signals,
    describe_system,
    plant_model,
)
from tdcim_cosim.experiment.schema import Experiment, experiment_from_dict
from tdcim_cosim.master.blocks import TrajectoryBlock
from tdcim_cosim.master.execution import Execution
from tdcim_cosim.master.native import ControlLaw, _reference_rows
from tdcim_cosim.master.observers import Recorder
from tdcim_cosim.paths import EXPERIMENTS

L = 1e-3
OUTPUTS = ("q", "qd", "qdd", "tau_f")  # the Real outputs every variant gets
CLOCK = time.process_time
SETUP_STEPS = 10
PLANTS = ("Link1DOF", "Scara2DOF")
VARIANTS = ("C-loop limit", "native executor", "Python executor", "bare fmpy")
HERE = Path(__file__).resolve().parent

# Link1DOF: plant parameters, Mbar of TDC and TDCIM, the paper's ramp reference.
LINK1DOF = ({"m": 1.0, "l": 1.0, "g": 0.0, "tau_c": 5.0}, (1.0, 0.5),
            {"acceleration": 1.0, "t_cross": 1.0})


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


@dataclass
class Case:
    """One plant, FMI version and controller, with what every variant needs."""

    e: Experiment
    index: int
    label: str
    path: str            # the FMU's shared library (unpacked)
    unzip: str
    token: str
    vr: dict[str, int]
    parameters: dict[str, float]
    reference: np.ndarray  # (n_steps + 1, 3 n)

    @property
    def n(self) -> int:
        return self.e.plant.n


def make_case(e: Experiment, index: int, *, like: Case | None = None) -> Case:
    """The case of controller ``index`` of ``e``; ``like``: a case of the same FMU whose
    unpacked folder is used again."""
    with plant_model(e) as model:
        parameters = _plant_parameters(e, model, e.trajectory.build())
        token = (model.description.guid if model.fmi_version == 2
                 else model.description.instantiationToken)
        vr = {name: v.valueReference for name, v in model.variables.items()}
        # a folder of its own, kept to the end
        unzip = Path(like.unzip) if like else Path(extract(str(model.path)))
        lib = next((unzip / "binaries").rglob(f"{model.model_identifier}.so"))
    block = TrajectoryBlock("ref", e.trajectory.build())
    reference = _reference_rows(block, e.n_steps + 1, e.start_time, e.step)[:e.n_steps + 1]
    return Case(e, index, e.controllers[index].label, str(lib), str(unzip), token, vr,
                {k: float(v) for k, v in parameters.items()}, np.ascontiguousarray(reference))


# -- C-loop limit ---------------------------------------------------------------------------

class _LimitRun(Structure):
    _fields_ = [("library", c_char_p), ("fmi_version", c_int), ("token", c_char_p),
                ("resources", c_char_p), ("n", c_int), ("n_parameters", c_int),
                ("parameter_vr", POINTER(c_uint)), ("parameter_values", POINTER(c_double)),
                ("tau_vr", POINTER(c_uint)), ("out_vr", POINTER(c_uint)), ("n_mode", c_int),
                ("mode_vr", POINTER(c_uint)), ("reference", c_void_p), ("n_steps", c_long),
                ("step", c_double), ("law", c_void_p), ("record", c_void_p),
                ("max_error", c_double), ("max_tau", c_double), ("steps", c_long)]


@lru_cache(maxsize=1)
def limit_library() -> ctypes.CDLL:
    lib = ctypes.CDLL(str(build_library("c_loop_limit", ["c_loop_limit.c", "control_law.c"],
                                        folders=[HERE])))
    lib.c_loop_limit.argtypes = [POINTER(_LimitRun)]
    lib.c_loop_limit.restype = c_double
    return lib


def _uints(values) -> ctypes.Array:
    values = list(values)
    return (c_uint * max(len(values), 1))(*values)


def c_loop_limit(case: Case, *, diverging: bool = False) -> tuple[float, np.ndarray]:
    """(seconds per step, recorded q) of the closed loop in C, bounded as the experiment's
    divergence guard bounds a run (``diverging``: a run may stop there; the seconds are
    then per step done)."""
    e, n = case.e, case.n
    controller = e.controllers[case.index].make(n)
    controller.bind(e.step)
    law = ControlLaw(controller, velocity=True, acceleration=True)
    modes = [case.vr[m] for m in joint_names("mode", n) if m in case.vr]
    record = np.zeros((e.n_steps + 1, 1 + 8 * n + len(modes)))
    names = list(case.parameters)
    fmi = e.plant.version
    resources = (Path(case.unzip) / "resources").as_uri() if fmi == 2 else \
        str(Path(case.unzip) / "resources") + "/"
    run = _LimitRun(case.path.encode(), fmi, case.token.encode(), resources.encode(), n,
                    len(names), _uints(case.vr[k] for k in names),
                    (c_double * max(len(names), 1))(*case.parameters.values()),
                    _uints(case.vr[k] for k in joint_names("tau", n)),
                    _uints(case.vr[k] for p in OUTPUTS for k in joint_names(p, n)),
                    len(modes), _uints(modes), case.reference.ctypes.data, e.n_steps,
                    e.step, law.address, record.ctypes.data,
                    e.divergence.max_abs_error or np.inf, e.divergence.max_abs_tau or np.inf)
    seconds = limit_library().c_loop_limit(ctypes.byref(run))
    if seconds < 0 or (run.steps < e.n_steps and not diverging):
        raise RuntimeError(f"C-loop limit failed ({seconds}, {run.steps} steps) on "
                           f"{case.label}")
    return seconds / max(run.steps, 1), record[:run.steps + 1, 1 + 3 * n:1 + 4 * n]


# -- the executors and bare fmpy ----------------------------------------------------------

def executor(case: Case, mode: str) -> tuple[float, np.ndarray]:
    """(seconds per step, recorded q) of the execution of a run as run_controller makes
    it, the system built outside the clock, less the time of a run of SETUP_STEPS
    (what a run costs once: the native plan, the recorder's table)."""
    e = case.e
    with plant_model(e) as model:
        times = []
        for n_steps in (SETUP_STEPS, e.n_steps):
            trajectory = e.trajectory.build()
            controller = e.controllers[case.index].make(e.plant.n)
            description = describe_system(e, model, trajectory, controller)
            with description.build(start_time=e.start_time,
                                   stop_time=e.start_time + e.duration) as system:
                recorder = Recorder(system, _signals(e, description))
                execution = Execution(system, step=e.step, start_time=e.start_time,
                                      observers=[recorder, _guard(e, system, recorder)],
                                      mode=mode)
                start = CLOCK()
                outcome = execution.run(n_steps)
                times.append(CLOCK() - start)
            assert outcome.status == "ok" and outcome.executor == mode, outcome
    q = recorder.recording().signals["q"]
    return (times[1] - times[0]) / (e.n_steps - SETUP_STEPS), q


def bare_fmpy(case: Case) -> tuple[float, None]:
    """Seconds per step of a hand-written closed loop on fmpy's API."""
    e, n, vr = case.e, case.n, case.vr
    fmi2 = e.plant.version == 2
    cls = FMU2Slave if fmi2 else FMU3Slave
    fmu = cls(guid=case.token, unzipDirectory=case.unzip,
              modelIdentifier=e.plant.builtin, instanceName="bare")
    fmu.instantiate()
    set_ = fmu.setReal if fmi2 else fmu.setFloat64
    get, get_int = (fmu.getReal, fmu.getInteger) if fmi2 else (fmu.getFloat64, fmu.getInt32)
    set_([vr[k] for k in case.parameters], list(case.parameters.values()))
    if fmi2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    controller = e.controllers[case.index].make(n)
    controller.bind(e.step)
    torque = controller._torque
    tau_vr = [vr[k] for k in joint_names("tau", n)]
    outs = [vr[k] for p in OUTPUTS for k in joint_names(p, n)]
    modes = [vr[m] for m in joint_names("mode", n) if m in vr]
    ref = case.reference
    rows = np.zeros((e.n_steps + 1, 1 + 8 * n + len(modes)))
    start = CLOCK()
    for k in range(e.n_steps + 1):
        t = k * L
        out = np.array(get(outs))
        mode = get_int(modes) if modes else []
        r = ref[k]
        tau = torque(r[:n], r[n:2 * n], r[2 * n:], out[:n], out[n:2 * n], out[2 * n:3 * n])
        rows[k] = [t, *r, *out, *tau, *mode]
        if max(abs(r[j] - out[j]) for j in range(n)) >= 1.0:
            raise RuntimeError("bare fmpy loop diverged")
        if k == e.n_steps:
            break
        set_(tau_vr, list(tau))
        fmu.doStep(t, L)
    seconds = CLOCK() - start
    fmu.terminate()
    fmu.freeInstance()
    return seconds / e.n_steps, None


def measure(case: Case, variant: str) -> tuple[float, np.ndarray | None]:
    if variant == "C-loop limit":
        return c_loop_limit(case)
    if variant == "native executor":
        return executor(case, "native")
    if variant == "Python executor":
        return executor(case, "python")
    return bare_fmpy(case)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--fmi-version", type=int, choices=(2, 3), action="append")
    parser.add_argument("--plant", choices=PLANTS, action="append",
                        help="plant(s) to run (default: all)")
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    cases = []
    for plant in args.plant or PLANTS:
        for version in args.fmi_version or (2, 3):
            e = experiment(plant, version, args.steps)
            cases += [make_case(e, i) for i in range(len(e.controllers))]
    times: dict[tuple[int, str], list[float]] = {}
    same_bits: dict[int, bool] = {}
    for _ in range(args.repeat):  # interleaved: every variant of every case per repeat
        for c, case in enumerate(cases):
            recorded = {}
            for variant in VARIANTS:
                seconds, q = measure(case, variant)
                times.setdefault((c, variant), []).append(seconds)
                recorded[variant] = q
            same_bits[c] = recorded["C-loop limit"].tobytes() == \
                recorded["native executor"].tobytes()
    print(f"{args.steps} steps per run, {args.repeat} interleaved repeats; us/step as min "
          "(median); ratio = min / min of the C-loop limit")
    print(f"{'plant':<10} {'FMI':>3} {'ctrl':<6} " + " ".join(f"{v:>24}" for v in VARIANTS)
          + "  limit q == native q")
    worst = {v: 0.0 for v in VARIANTS}
    for c, case in enumerate(cases):
        limit = min(times[(c, VARIANTS[0])])
        cells = []
        for v in VARIANTS:
            best, median = min(times[(c, v)]), statistics.median(times[(c, v)])
            worst[v] = max(worst[v], best / limit)
            cells.append(f"{best * 1e6:6.2f} ({median * 1e6:6.2f}) {best / limit:5.2f}x")
        print(f"{case.e.plant.builtin:<10} {case.e.plant.version:>3} {case.label:<6} "
              + " ".join(f"{cell:>24}" for cell in cells) + f"  {same_bits[c]}")
    print("worst ratio to the C-loop limit: " + ", ".join(
        f"{v} {worst[v]:.2f}x" for v in VARIANTS[1:]) + " (target for native: <= 1.3x)")
    _print_paired(cases, times)
    for case in cases:
        shutil.rmtree(case.unzip, ignore_errors=True)
    print(f"machine: load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after, "
          f"{os.cpu_count()} CPUs; numpy {np.__version__}")


def _print_paired(cases: list[Case], times: dict[tuple[int, str], list[float]]) -> None:
    """The native executor's time over the C-loop limit's of the same repeat (run just
    before it), min (median) over the repeats: on a machine whose speed drifts between
    repeats, steadier than min / min."""
    native, limit = VARIANTS[1], VARIANTS[0]
    medians, cells = [], []
    for c, case in enumerate(cases):
        paired = [n / b for n, b in zip(times[(c, native)], times[(c, limit)], strict=True)]
        medians.append(statistics.median(paired))
        cells.append(f"{case.e.plant.builtin} FMI {case.e.plant.version} {case.label} "
                     f"{min(paired):.2f} ({medians[-1]:.2f})")
    print(f"{native} / {limit}, paired per repeat, min (median):")
    for cell in cells:
        print(f"  {cell}")
    print(f"worst median of the paired ratios: {max(medians):.2f}x")


if __name__ == "__main__":
    main()
