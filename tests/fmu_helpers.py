"""Helpers for the FMU tests: the built-in FMUs, built and extracted once per session, and
FMU instances driven through fmpy's low-level FMU2Slave / FMU3Slave classes with their log
messages captured."""

from __future__ import annotations

import atexit
import shutil
import tempfile
from collections.abc import Callable, Iterable, Sequence
from ctypes import byref
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy
from fmpy.model_description import ModelDescription

from tdcim_cosim.experiment.fmubuild import builtin_fmu

MODELS = ("Link1DOF", "Scara2DOF")
CASES = [(name, version) for name in MODELS for version in (2, 3)]
CASE_IDS = [f"{name}-fmi{version}" for name, version in CASES]
OK, ERROR = 0, 3


@dataclass(frozen=True)
class BuiltFMU:
    """A built FMU, its parsed modelDescription and the folder it is extracted to."""

    name: str
    fmi_version: int
    path: Path
    unzipdir: str
    description: ModelDescription

    @property
    def vr(self) -> dict[str, int]:
        """Value reference of each variable name."""
        return {v.name: v.valueReference for v in self.description.modelVariables}


@cache
def built(name: str, fmi_version: int) -> BuiltFMU:
    """The FMU ``name`` for FMI ``fmi_version``, built (if stale) in the user's cache."""
    path = builtin_fmu(name, fmi_version)
    unzipdir = extract(str(path), tempfile.mkdtemp(prefix=f"{name}-fmi{fmi_version}-"))
    atexit.register(shutil.rmtree, unzipdir, ignore_errors=True)
    return BuiltFMU(name, fmi_version, path, unzipdir, read_model_description(str(path)))


def status_of(call: Callable[..., Any], *args: Any) -> int:
    """FMI status of ``call(*args)`` (fmpy raises on error and discard)."""
    try:
        call(*args)
    except FMICallException as err:
        return err.status
    return OK


class Instance:
    """One instance of a built FMU, FMI 2 or 3 behind the same small interface.

    ``log`` holds (status, category, message) of every message the FMU logged.
    """

    def __init__(self, fmu: BuiltFMU, *, logging_on: bool = False, instantiate: bool = True):
        self.fmu = fmu
        self.log: list[tuple[int, str, str]] = []
        cls = FMU2Slave if fmu.fmi_version == 2 else FMU3Slave
        self.slave = cls(
            guid=fmu.description.guid,
            modelIdentifier=fmu.name,
            unzipDirectory=fmu.unzipdir,
            instanceName="test",
        )
        if instantiate:
            self.instantiate(logging_on=logging_on)

    # ---- logging ----------------------------------------------------------------------

    def _log2(self, env: Any, name: bytes, status: int, category: bytes, message: bytes) -> None:
        self.log.append((status, category.decode(), message.decode()))

    def _log3(self, env: Any, status: int, category: bytes, message: bytes) -> None:
        self.log.append((status, category.decode(), message.decode()))

    def messages(self, status: int | None = ERROR) -> str:
        """All logged messages of ``status`` (None: any), one per line."""
        return "\n".join(m for s, _, m in self.log if status is None or s == status)

    # ---- life cycle -------------------------------------------------------------------

    def instantiate(self, *, logging_on: bool = False, **kwargs: Any) -> None:
        if self.fmu.fmi_version == 2:
            self._callbacks = fmi2CallbackFunctions()
            self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log2)
            self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            addLoggerProxy(byref(self._callbacks))  # formats the printf-style message
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=logging_on, **kwargs)
        else:
            self.slave.instantiate(logMessage=self._log3, loggingOn=logging_on, **kwargs)

    def enter_initialization(self, start_time: float = 0.0) -> None:
        if self.fmu.fmi_version == 2:
            self.slave.setupExperiment(startTime=start_time)
            self.slave.enterInitializationMode()
        else:
            self.slave.enterInitializationMode(startTime=start_time)

    def initialize(self, start_time: float = 0.0, **values: float) -> None:
        """Enter initialization mode, set ``values`` by name, exit initialization mode."""
        self.enter_initialization(start_time)
        self.set(values)
        self.slave.exitInitializationMode()

    def do_step(self, t: float, h: float) -> float | None:
        """One doStep; returns lastSuccessfulTime [s] (FMI 3 from doStep, FMI 2 from status)."""
        result = self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        if self.fmu.fmi_version == 3:
            return result[3]
        return self.slave.getRealStatus(2)  # fmi2LastSuccessfulTime

    def close(self) -> None:
        if self.slave.component:
            self.slave.freeInstance()
        else:
            self.slave.freeLibrary()

    # ---- variables --------------------------------------------------------------------

    def vrs(self, names: Iterable[str]) -> list[int]:
        return [self.fmu.vr[n] for n in names]

    def set(self, values: dict[str, float]) -> None:
        if not values:
            return
        vr, x = self.vrs(values), list(values.values())
        if self.fmu.fmi_version == 2:
            self.slave.setReal(vr, x)
        else:
            self.slave.setFloat64(vr, x)

    def get(self, names: Sequence[str]) -> list[float]:
        vr = self.vrs(names)
        return self.slave.getReal(vr) if self.fmu.fmi_version == 2 else self.slave.getFloat64(vr)

    def get_int(self, names: Sequence[str]) -> list[int]:
        vr = self.vrs(names)
        return self.slave.getInteger(vr) if self.fmu.fmi_version == 2 else self.slave.getInt32(vr)

    def __enter__(self) -> Instance:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
