"""fmus/src/control_law.c compiled into a shared library and driven through ctypes, with
the parameters taken from a Python controller (controllers/*.py)."""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np

from tdcim_cosim.controllers.base import DiscreteController
from tdcim_cosim.controllers.pid import PD, PID
from tdcim_cosim.controllers.tdc import TDC
from tdcim_cosim.controllers.tdcim import TDCIM
from tdcim_cosim.experiment import fmubuild
from tdcim_cosim.paths import FMU_SOURCES

ESTIMATORS = {"velocity_difference": 0, "position_difference": 1, "plant": 2}
KIND_TDC, KIND_TDCIM, KIND_TDCIM_COMPACT, KIND_PD, KIND_PID = range(5)

_double_p = ctypes.POINTER(ctypes.c_double)


def build(out: Path) -> ctypes.CDLL:
    """control_law.c compiled to ``out`` with the compiler and flags of the FMUs."""
    subprocess.run(
        [*fmubuild._compiler(), *fmubuild.CFLAGS, f"-I{FMU_SOURCES / 'src'}",
         str(FMU_SOURCES / "src" / "control_law.c"), "-o", str(out), *fmubuild.LIBS],
        check=True, capture_output=True, text=True,
    )
    lib = ctypes.CDLL(str(out))
    lib.control_law_max_joints.restype = ctypes.c_int
    lib.control_law_size.restype = ctypes.c_size_t
    lib.control_law_configure.restype = ctypes.c_int
    lib.control_law_configure.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_char_p,
                                          ctypes.c_size_t]
    lib.control_law_reset.argtypes = [ctypes.c_void_p]
    lib.control_law_torque.argtypes = [ctypes.c_void_p, *[_double_p] * 7]
    lib.control_law_commit.restype = ctypes.c_int
    lib.control_law_commit.argtypes = [ctypes.c_void_p]
    lib.control_law_steps.restype = ctypes.c_long
    lib.control_law_steps.argtypes = [ctypes.c_void_p]
    return lib


def parameters_type(lib: ctypes.CDLL) -> type[ctypes.Structure]:
    """The ctypes mirror of ControlLawParameters for the library's joint maximum."""
    m = lib.control_law_max_joints()

    class ControlLawParameters(ctypes.Structure):
        _fields_ = [*[(k, ctypes.c_int) for k in ("kind", "n", "Mbar_full", "estimator",
                                                  "measured_velocity",
                                                  "measured_acceleration")],
                    ("Mbar", ctypes.c_double * (m * m)),
                    *[(k, ctypes.c_double * m) for k in ("KD", "KP", "KI")],
                    ("filter_time_constant", ctypes.c_double), ("L", ctypes.c_double)]

    return ControlLawParameters


def kind_of(controller: DiscreteController) -> int:
    if isinstance(controller, TDCIM):
        return KIND_TDCIM_COMPACT if controller.form == "compact" else KIND_TDCIM
    return {TDC: KIND_TDC, PD: KIND_PD, PID: KIND_PID}[type(controller)]


class NativeLaw:
    """One ControlLaw of the library, configured like ``controller`` (bound to a period)."""

    def __init__(self, lib: ctypes.CDLL, params: ctypes.Structure) -> None:
        self.lib = lib
        self.n = params.n
        self._c = ctypes.create_string_buffer(lib.control_law_size())
        msg = ctypes.create_string_buffer(256)
        if lib.control_law_configure(self._c, ctypes.byref(params), msg, len(msg)):
            raise ValueError(msg.value.decode())
        self._tau = np.zeros(self.n)

    @classmethod
    def like(cls, lib: ctypes.CDLL, controller: DiscreteController, *, velocity: bool = True,
             acceleration: bool = False, Mbar_full: np.ndarray | None = None) -> NativeLaw:
        p = parameters_type(lib)()
        n = controller.n
        p.kind, p.n = kind_of(controller), n
        p.estimator = ESTIMATORS[controller.acceleration]
        p.measured_velocity, p.measured_acceleration = int(velocity), int(acceleration)
        if Mbar_full is None:
            p.Mbar[:n] = controller.Mbar.tolist()
        else:
            p.Mbar_full = 1
            p.Mbar[:n * n] = np.asarray(Mbar_full, dtype=float).ravel().tolist()
        p.KD[:n], p.KP[:n] = controller.KD.tolist(), controller.KP.tolist()
        if isinstance(controller, PID):
            p.KI[:n] = controller.KI.tolist()
        p.filter_time_constant, p.L = controller.filter_time_constant, controller.period
        return cls(lib, p)

    def torque(self, q_d, qd_d, qdd_d, q, qd=None, qdd=None) -> np.ndarray:
        """tau[k] for the sample (not committed): a new array."""
        def ptr(x):
            return None if x is None else np.ascontiguousarray(x, dtype=float).ctypes.data_as(
                _double_p)
        arrays = [np.ascontiguousarray(x, dtype=float) if x is not None else None
                  for x in (q_d, qd_d, qdd_d, q, qd, qdd)]
        self.lib.control_law_torque(self._c, *map(ptr, arrays), self._tau.ctypes.data_as(
            _double_p))
        return self._tau.copy()

    def commit(self) -> int:
        return self.lib.control_law_commit(self._c)

    def step(self, *sample) -> np.ndarray:
        tau = self.torque(*sample)
        assert self.commit() == 0
        return tau

    def reset(self) -> None:
        self.lib.control_law_reset(self._c)

    @property
    def steps(self) -> int:
        return self.lib.control_law_steps(self._c)
