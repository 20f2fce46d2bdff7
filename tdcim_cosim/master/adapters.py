"""What a slave needs from one FMI version: the FMI 2.0 and 3.0 adapters (instantiation,
logger, get/set, initialisation, doStep, terminate), used as they are for co-simulation and
extended for model exchange by :mod:`tdcim_cosim.master.model_exchange`.

An adapter makes fmpy's FMU object, binds get/set of value references to preallocated
buffers (one direct call of the FMU's function per step, without ctypes argument
conversion), and knows its version's initialisation calls, doStep and terminate.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Sequence
from ctypes import c_double
from functools import partial
from typing import TYPE_CHECKING, Literal

import numpy as np
from fmpy import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64
from fmpy.logging import addLoggerProxy  # formats the printf-style FMI 2 log message
from numpy.typing import NDArray

from tdcim_cosim.errors import FMUError

if TYPE_CHECKING:
    from tdcim_cosim.master.slave import FMUModel

Kind = Literal["real", "integer", "boolean", "string"]

STATUS_NAMES = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}
TERMINATED = 100
"""Pseudo status of a doStep after which the FMU asked to terminate the simulation."""


class Adapter:
    """What :class:`Slave` needs from an FMI version."""

    do_step_name: str
    reset_name: str
    _terminate_name: str
    _functions_by_kind: dict[tuple[str, Kind], str]
    _ctypes_by_kind: dict[Kind, type]

    fmu: FMU2Slave | FMU3Slave
    _fmu_class: type  # fmpy's class of the FMU object (FMU2Model etc. for model exchange)

    _free_name: str

    def _make(self, model: FMUModel, name: str):
        """The fmpy object of the FMU: one of the model's idle ones (its library loaded,
        its instance freed) or a new one."""
        self._model = model
        idle = model._idle.get(self._fmu_class)
        if idle:
            fmu = idle.pop()
            fmu.instanceName = name
            return fmu
        return self._fmu_class(guid=model.description.guid, unzipDirectory=str(model.unzip_dir),
                               modelIdentifier=model.model_identifier, instanceName=name)

    def bind(self, op: str, kind: Kind, vrs: Sequence[int]) -> tuple[Callable[[], int], str,
                                                                       NDArray]:
        """A call without arguments doing get/set of ``vrs`` on a preallocated buffer."""
        try:
            function = self._functions_by_kind[(op, kind)]
        except KeyError:
            raise FMUError(f"cannot {op} variables of type {kind}") from None
        n = len(vrs)
        vr_array = (ctypes.c_uint32 * n)(*vrs)
        buf = (self._ctypes_by_kind[kind] * n)()
        call = self._partial(self._fast(function), vr_array, ctypes.c_size_t(n), buf)
        return call, function, np.ctypeslib.as_array(buf)

    def _fast(self, function: str):
        """The FMI function ``function`` without ctypes argument types, for the per-step
        calls: with fmpy's prototypes ctypes converts every argument at every call;
        here the caller passes ctypes objects of the C types, made once (``_partial``).
        A get of one variable then costs 0.4 times fmpy's bound call
        (benchmarks/bench_fmu_step.py, "master get(1)")."""
        prototyped = self.fmu._functions[function]  # the library stays loaded with self.fmu
        address = ctypes.cast(prototyped, ctypes.c_void_p).value
        return type(prototyped)(address)  # argtypes None, restype c_int (fmi2/3Status)

    def _partial(self, f, vr_array, n: ctypes.c_size_t, buf) -> Callable[[], int]:
        raise NotImplementedError

    def initialization(self, start_time: float, stop_time: float | None
                       ) -> list[tuple[str, Callable[[], int]]]:
        """The calls, in order, that initialise the instance at ``start_time`` [s]."""
        raise NotImplementedError

    def do_step(self, t: float, h: float) -> int:
        raise NotImplementedError

    def reset(self) -> int:
        """fmi2Reset / fmi3Reset of the instance: its status."""
        return self.fmu._functions[self.reset_name](self.fmu.component)

    def close(self, *, terminate: bool) -> None:
        """Terminate and free the instance; the fmpy object (library still loaded) goes
        back to the model for its next slave (:meth:`FMUModel.close` unloads it)."""
        try:
            if terminate:
                self.fmu._functions[self._terminate_name](self.fmu.component)
            self.fmu._functions[self._free_name](self.fmu.component)
        except Exception:  # noqa: BLE001 -- freeing after a failure must not hide the cause
            return
        self._model._idle.setdefault(self._fmu_class, []).append(self.fmu)


class FMI2Adapter(Adapter):
    _fmu_class = FMU2Slave
    do_step_name = "fmi2DoStep"
    reset_name = "fmi2Reset"
    _terminate_name = "fmi2Terminate"
    _free_name = "fmi2FreeInstance"
    _functions_by_kind = {
        ("get", "real"): "fmi2GetReal", ("set", "real"): "fmi2SetReal",
        ("get", "integer"): "fmi2GetInteger", ("set", "integer"): "fmi2SetInteger",
        ("get", "boolean"): "fmi2GetBoolean", ("set", "boolean"): "fmi2SetBoolean",
    }
    _ctypes_by_kind = {"real": ctypes.c_double, "integer": ctypes.c_int,
                       "boolean": ctypes.c_int}

    def __init__(self, model: FMUModel, name: str, log: Callable, logging_on: bool) -> None:
        self.fmu = self._make(model, name)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda env, instance, status, category, message: log(status, category, message))
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(self._callbacks))
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=logging_on)
        self._component = ctypes.c_void_p(self.fmu.component)
        self._f_do_step = self._fast("fmi2DoStep") if self.fmu._functions.get("fmi2DoStep") \
            else None
        self._t, self._h = c_double(), c_double()  # doStep's arguments, set per call

    def _partial(self, f, vr_array, n, buf):
        return partial(f, self._component, vr_array, n, buf)

    def initialization(self, start_time, stop_time):
        f, c = self.fmu._functions, self._component
        return [
            ("fmi2SetupExperiment", partial(f["fmi2SetupExperiment"], c, 0, 0.0, start_time,
                                            stop_time is not None, stop_time or 0.0)),
            ("fmi2EnterInitializationMode", partial(f["fmi2EnterInitializationMode"], c)),
            ("fmi2ExitInitializationMode", partial(f["fmi2ExitInitializationMode"], c)),
        ]

    def do_step(self, t: float, h: float) -> int:
        self._t.value, self._h.value = t, h
        return self._f_do_step(self._component, self._t, self._h, 1)


class FMI3Adapter(Adapter):
    _fmu_class = FMU3Slave
    do_step_name = "fmi3DoStep"
    reset_name = "fmi3Reset"
    _terminate_name = "fmi3Terminate"
    _free_name = "fmi3FreeInstance"
    _functions_by_kind = {
        ("get", "real"): "fmi3GetFloat64", ("set", "real"): "fmi3SetFloat64",
        ("get", "integer"): "fmi3GetInt32", ("set", "integer"): "fmi3SetInt32",
        ("get", "boolean"): "fmi3GetBoolean", ("set", "boolean"): "fmi3SetBoolean",
    }
    _ctypes_by_kind = {"real": ctypes.c_double, "integer": ctypes.c_int32,
                       "boolean": ctypes.c_bool}

    def __init__(self, model: FMUModel, name: str, log: Callable, logging_on: bool) -> None:
        self.fmu = self._make(model, name)
        self.fmu.instantiate(loggingOn=logging_on, logMessage=(
            lambda env, status, category, message: log(status, category, message)))
        self._component = ctypes.c_void_p(self.fmu.component)
        self._f_do_step = self._fast("fmi3DoStep") if self.fmu._functions.get("fmi3DoStep") \
            else None
        self._no_set_state = ctypes.c_bool(True)
        self._t, self._h = c_double(), c_double()  # doStep's arguments, set per call
        self._event = fmi3Boolean()
        self._terminate = fmi3Boolean()
        self._early_return = fmi3Boolean()
        self._last_time = fmi3Float64()
        self._out = tuple(ctypes.byref(x) for x in (self._event, self._terminate,
                                                     self._early_return, self._last_time))

    def _partial(self, f, vr_array, n, buf):
        return partial(f, self._component, vr_array, n, buf, n)

    def initialization(self, start_time, stop_time):
        # eventModeUsed = false: after ExitInitializationMode the FMU is in Step Mode
        f, c = self.fmu._functions, self._component
        return [
            ("fmi3EnterInitializationMode", partial(f["fmi3EnterInitializationMode"], c, False,
                                                    0.0, start_time, stop_time is not None,
                                                    stop_time or 0.0)),
            ("fmi3ExitInitializationMode", partial(f["fmi3ExitInitializationMode"], c)),
        ]

    def do_step(self, t: float, h: float) -> int:
        self._t.value, self._h.value = t, h
        status = self._f_do_step(self._component, self._t, self._h, self._no_set_state,
                                 *self._out)
        if self._terminate.value and status <= 1:
            return TERMINATED
        return status


CS_ADAPTERS: dict[int, type[Adapter]] = {2: FMI2Adapter, 3: FMI3Adapter}
"""The co-simulation adapter of each FMI version."""
