"""Cost of one 1 ms communication step of each built-in plant FMU, measured from fmpy.

For each FMU (Link1DOF, Scara2DOF x FMI 2, 3) the loop sets the torque input(s), calls
doStep and gets all outputs (Float64 and Int32), through fmpy's bound FMI functions with
preallocated ctypes arrays, as a co-simulation master would at 1 kHz. The torque is a
1 Hz sine beyond break-away, so the joints stick and slip. The baseline in the same run is
a bare fmpy call of fmi2GetReal / fmi3GetFloat64 of one variable; beside it, the same get
through the master (:class:`tdcim_cosim.master.slave.OutputPort`, which calls the FMI function
without ctypes argument types, on ctypes objects made once).

Usage: python benchmarks/bench_fmu_step.py [--steps N]
"""

from __future__ import annotations

import argparse
import ctypes
import math
import shutil
import tempfile
import time
from collections.abc import Callable

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from tdcim_cosim.experiment.fmubuild import builtin_fmu
from tdcim_cosim.master.slave import FMUModel

H = 1e-3  # communication step [s]
AMPLITUDE = {"Link1DOF": (8.0,), "Scara2DOF": (40.0, 15.0)}  # torque amplitudes [N.m]


def _per_call_us(body: Callable[[int], None], n: int) -> float:
    """Mean wall time of body(k), k = 0..n-1, in microseconds."""
    start = time.perf_counter_ns()
    for k in range(n):
        body(k)
    return (time.perf_counter_ns() - start) / n / 1e3


def bench(name: str, version: int, steps: int) -> dict[str, float]:
    """Microseconds per step cycle, per doStep alone and per bare get of one variable."""
    path = builtin_fmu(name, version)
    md = read_model_description(str(path))
    unzipdir = extract(str(path), tempfile.mkdtemp())
    cls = FMU2Slave if version == 2 else FMU3Slave
    fmu = cls(guid=md.guid, modelIdentifier=name, unzipDirectory=unzipdir, instanceName="bench")
    try:
        fmu.instantiate()
        if version == 2:
            fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        return {**_measure(fmu, md, name, version, steps),
                "master_get1": _master_get_one(path, md, steps)}
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)


def _master_get_one(path, md, steps: int) -> float:
    """Microseconds per get of the first Real output through the master's OutputPort."""
    first = next(v.name for v in md.modelVariables
                 if v.causality == "output" and v.type in ("Real", "Float64"))
    with FMUModel(path) as model:
        slave = model.instantiate("bench_master")
        try:
            slave.setup(start_time=0.0)
            read = slave.output_port([first]).read
            return _per_call_us(lambda k: read(), steps)
        finally:
            slave.close()


def _measure(fmu, md, name: str, version: int, steps: int) -> dict[str, float]:
    c = fmu.component
    inputs = [v.valueReference for v in md.modelVariables if v.causality == "input"]
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    reals = [v.valueReference for v in outputs if v.type in ("Real", "Float64")]
    ints = [v.valueReference for v in outputs if v.type in ("Integer", "Int32")]

    def array(ctype, values):
        return (ctype * len(values))(*values)

    vr_in, tau = array(ctypes.c_uint32, inputs), (ctypes.c_double * len(inputs))()
    vr_real, y = array(ctypes.c_uint32, reals), (ctypes.c_double * len(reals))()
    vr_int, modes = array(ctypes.c_uint32, ints), (ctypes.c_int32 * len(ints))()
    one_vr, one = array(ctypes.c_uint32, reals[:1]), (ctypes.c_double * 1)()
    amplitude = AMPLITUDE[name]
    torque = [[a * math.sin(2 * math.pi * k * H) for a in amplitude] for k in range(2 * steps)]

    if version == 2:

        def set_in() -> None:
            fmu.fmi2SetReal(c, vr_in, len(inputs), tau)

        def get_out() -> None:
            fmu.fmi2GetReal(c, vr_real, len(reals), y)
            fmu.fmi2GetInteger(c, vr_int, len(ints), modes)

        def get_one() -> None:
            fmu.fmi2GetReal(c, one_vr, 1, one)

        def do_step(t: float) -> None:
            fmu.fmi2DoStep(c, t, H, True)

    else:
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        refs = [ctypes.byref(f) for f in flags] + [ctypes.byref(last)]

        def set_in() -> None:
            fmu.fmi3SetFloat64(c, vr_in, len(inputs), tau, len(inputs))

        def get_out() -> None:
            fmu.fmi3GetFloat64(c, vr_real, len(reals), y, len(reals))
            fmu.fmi3GetInt32(c, vr_int, len(ints), modes, len(ints))

        def get_one() -> None:
            fmu.fmi3GetFloat64(c, one_vr, 1, one, 1)

        def do_step(t: float) -> None:
            fmu.fmi3DoStep(c, t, H, True, *refs)

    def cycle(k: int) -> None:
        tau[:] = torque[k]
        set_in()
        do_step(k * H)
        get_out()

    def step_only(k: int) -> None:
        do_step((steps + k) * H)

    return {
        "cycle": _per_call_us(cycle, steps),
        "doStep": _per_call_us(step_only, steps),
        "get1": _per_call_us(lambda k: get_one(), steps),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="steps per FMU (default 20000)")
    args = parser.parse_args()
    print(f"{args.steps} steps of {H * 1e3:g} ms per FMU; times in microseconds per call")
    print(f"{'FMU':<16}{'set+doStep+get':>16}{'doStep':>10}{'bare get(1)':>13}{'ratio':>8}"
          f"{'master get(1)':>15}{'ratio':>8}")
    for name in ("Link1DOF", "Scara2DOF"):
        for version in (2, 3):
            r = bench(name, version, args.steps)
            print(f"{name + f' FMI {version}':<16}{r['cycle']:>16.2f}{r['doStep']:>10.2f}"
                  f"{r['get1']:>13.2f}{r['cycle'] / r['get1']:>8.1f}"
                  f"{r['master_get1']:>15.2f}{r['master_get1'] / r['get1']:>8.2f}")
    print("ratios = (set + doStep + get) / bare get of one variable, and master get of one "
          "variable / bare get")


if __name__ == "__main__":
    main()
