"""Native execution: the whole fixed-step loop of an :class:`~tdcim_cosim.master.execution.
Execution` in compiled code (``fmus/src/native_loop.c``).

When every part of a system can run compiled — co-simulation FMU slaves (FMI 2 and 3;
those with direct feedthrough, such as the controller FMUs, evaluated with the blocks at
t_k as :class:`~tdcim_cosim.master.system.FeedthroughEvaluation` does), the built-in
reference block (sampled ahead at the exact step times t0 + k L, as the Python block
samples it), the built-in controllers TDC, TDCIM, PD and PID (their C laws,
``fmus/src/control_law.c``), one :class:`~tdcim_cosim.master.observers.Recorder` and its
:class:`~tdcim_cosim.master.observers.DivergenceGuard` — the loop runs in C on the same
memory the Python loop uses: the slaves' ctypes value arrays, the port buffers and the
recorder's table, through the function pointers of the FMU binaries that fmpy loaded
(the instances are the ones the system instantiated and initialised). The FMI calls
are the Python loop's, in the same order, and so is every floating-point operation:
results are bit-identical (tests/test_native.py).

Gauss–Seidel upstream slaves, loop breaks and ``loop_break: iterate`` (the loop's FMU
states kept and set back through the FMUs' own fmi2GetFMUstate / fmi3SetFMUState ...,
:meth:`~tdcim_cosim.master.system.System.iterated_step`) run as in Python.
:class:`NativeLoop` says why a system cannot run natively (Python blocks, user
controllers, manipulators, model-exchange slaves, other observers) or runs it in chunks
of steps, between which Python calls ``progress`` and sees KeyboardInterrupt. A
divergence, a loop that does not converge or an FMU error ends the run with the exception
the Python loop raises (same cause, same time).

An execution keeps the plan of its last run: the next run on the same system, blocks and
observers (a system restarted, :mod:`tdcim_cosim.experiment.reuse`) sets only what
differs (:meth:`NativeLoop.prepare`: steps, t0, L, reference rows, controller laws,
recorder table, bounds), as the first run sets it.

The library is compiled on first use with the compiler checks and cache of
:mod:`tdcim_cosim.compiler` (those of the FMUs).
"""

from __future__ import annotations

import copy
import ctypes
from ctypes import POINTER, Structure, c_double, c_int32, c_int64, c_size_t, c_void_p
from functools import cache, lru_cache
from typing import TYPE_CHECKING

import numpy as np

from tdcim_cosim.errors import UserError
from tdcim_cosim.master import calls
from tdcim_cosim.master.adapters import FMI2Adapter, FMI3Adapter
from tdcim_cosim.master.blocks import ControllerBlock, TrajectoryBlock
from tdcim_cosim.master.observers import DivergenceGuard, Recorder
from tdcim_cosim.master.slave import InputPort, OutputGroup, OutputPort, Slave
from tdcim_cosim.master.system import (
    LOOP_MAX_ITERATIONS,
    LOOP_TOLERANCE,
    FeedthroughEvaluation,
    IterationPlan,
    SlaveStep,
)

if TYPE_CHECKING:
    from tdcim_cosim.master.execution import Execution

SOURCES = ("native_loop.c", "control_law.c")
"""The C files of the native loop (in ``fmus/src``)."""

REAL, INT32 = 0, 1
DONE, DIVERGED, CALL_FAILED, NOT_CONVERGED = 0, 1, 2, 3
GET, SET, DO_STEP, GET_STATE, SET_STATE = 0, 1, 2, 3, 4
BLOCK_REFERENCE, BLOCK_CONTROLLER, BLOCK_FEEDTHROUGH = 0, 1, 2


class NotNativeError(Exception):
    """Why a system cannot run natively (one line)."""


class NativeUnavailableError(UserError):
    """``execution: native`` asked for a system that cannot run compiled."""


# -- the plan's C structures (fmus/src/native_loop.h) --------------------------------------

class _Port(Structure):
    _fields_ = [("function", c_void_p), ("component", c_void_p), ("vr", c_void_p),
                ("n", c_size_t), ("raw", c_void_p), ("values", c_void_p),
                ("scale", c_void_p), ("offset", c_void_p), ("kind", c_int32),
                ("slave", c_int32), ("board", c_void_p), ("code", c_int64)]


class _Slave(Structure):
    _fields_ = [("fmi_version", c_int32), ("no_set_state", c_int32), ("do_step", c_void_p),
                ("component", c_void_p), ("time", c_double), ("board", c_void_p),
                ("board_time", c_void_p), ("step_code", c_int64), ("get_state", c_void_p),
                ("set_state", c_void_p), ("state", c_void_p), ("saved_time", c_double)]


class _Copy(Structure):
    _fields_ = [("dst", c_void_p), ("src", c_void_p), ("n", c_size_t)]


class _Upstream(Structure):
    _fields_ = [(name, c_int32) for name in ("slave", "w0", "w1", "r0", "r1", "f0", "f1",
                                             "pad")]


class _Reference(Structure):
    _fields_ = [("buffer", c_void_p), ("width", c_size_t), ("rows", c_void_p),
                ("k0", c_int64), ("n_rows", c_int64)]


class _Controller(Structure):
    _fields_ = [("law", c_void_p), *((name, c_void_p) for name in
                                     ("q_d", "qd_d", "qdd_d", "q", "qd", "qdd", "tau")),
                ("every", c_int64), ("k", c_int64)]


class _Feedthrough(Structure):
    _fields_ = [(name, c_int32) for name in ("w0", "w1", "r0", "r1")]


class _Block(Structure):
    _fields_ = [("type", c_int32), ("pad", c_int32), ("block", c_void_p)]


class _Source(Structure):
    _fields_ = [("src", c_void_p), ("n", c_size_t)]


class _Bound(Structure):
    _fields_ = [("i", c_int32), ("j", c_int32), ("limit", c_double)]


class _Pair(Structure):
    _fields_ = [("used", c_void_p), ("new_value", c_void_p), ("n", c_size_t),
                ("r0", c_int32), ("r1", c_int32)]


class _Iteration(Structure):
    _fields_ = [("loop", POINTER(c_int32)), ("n_loop", c_int32),
                ("once", POINTER(_Upstream)), ("n_once", c_int32),
                ("pairs", POINTER(_Pair)), ("n_pairs", c_int32),
                ("reads", POINTER(_Port)), ("max_iterations", c_int32), ("pad", c_int32),
                ("tolerance", c_double), ("steps", c_int64), ("iterations", c_int64)]


class _Plan(Structure):
    _fields_ = [
        ("slaves", POINTER(_Slave)),
        ("reads", POINTER(_Port)), ("n_reads", c_int32),
        ("blocks", POINTER(_Block)), ("n_blocks", c_int32),
        ("through_writes", POINTER(_Port)), ("through_inputs", POINTER(_Copy)),
        ("through_reads", POINTER(_Port)),
        ("copies", POINTER(_Copy)), ("n_copies", c_int32),
        ("upstream", POINTER(_Upstream)), ("n_upstream", c_int32),
        ("up_writes", POINTER(_Port)), ("up_reads", POINTER(_Port)),
        ("forwards", POINTER(_Copy)),
        ("writes", POINTER(_Port)), ("n_writes", c_int32),
        ("steps", POINTER(c_int32)), ("n_steps_slaves", c_int32),
        ("time", c_void_p), ("table", c_void_p), ("width", c_size_t),
        ("sources", POINTER(_Source)), ("n_sources", c_int32),
        ("bounds", POINTER(_Bound)), ("n_bounds", c_int32),
        ("t0", c_double), ("step", c_double),
        ("iteration", POINTER(_Iteration)),
    ]


class _Outcome(Structure):
    _fields_ = [("code", c_int32), ("which", c_int32), ("call", c_int32),
                ("status", c_int32), ("points", c_int64), ("recorded", c_int64),
                ("list", c_int32), ("port", c_int32), ("value", c_double),
                ("time", c_double)]


def _array(struct: type, items: list) -> ctypes.Array:
    return (struct * len(items))(*items) if items else _empty(struct)


@cache
def _empty(struct: type) -> ctypes.Array:
    """One zeroed ``struct``: the array of an empty list, shared (the C loop reads no
    element of it, and writes only into the slaves' array, never empty)."""
    return (struct * 1)()


@lru_cache(maxsize=1)
def library() -> ctypes.CDLL:
    """The compiled native loop (built on first use, then taken from the cache)."""
    from tdcim_cosim.compiler import build_library

    lib = ctypes.CDLL(str(build_library("native_loop", SOURCES)))
    lib.native_run.argtypes = [POINTER(_Plan), c_int64, c_int64, c_int64, POINTER(_Outcome)]
    lib.native_run.restype = None
    lib.control_law_max_joints.restype = ctypes.c_int
    lib.control_law_size.restype = c_size_t
    lib.control_law_configure.argtypes = [c_void_p, c_void_p, ctypes.c_char_p, c_size_t]
    lib.control_law_configure.restype = ctypes.c_int
    return lib


# -- the built-in controllers' C laws (fmus/src/control_law.h) ------------------------------

_ESTIMATORS = {"velocity_difference": 0, "position_difference": 1, "plant": 2}
_TDC, _TDCIM, _TDCIM_COMPACT, _PD, _PID = range(5)


@lru_cache(maxsize=1)
def _parameters_type() -> type[Structure]:
    """ControlLawParameters for the library's joint maximum."""
    m = library().control_law_max_joints()

    class ControlLawParameters(Structure):
        _fields_ = [*((name, ctypes.c_int) for name in (
                        "kind", "n", "Mbar_full", "estimator", "measured_velocity",
                        "measured_acceleration")),
                    ("Mbar", c_double * (m * m)),
                    *((name, c_double * m) for name in ("KD", "KP", "KI")),
                    ("filter_time_constant", c_double), ("L", c_double)]

    return ControlLawParameters


@cache
def _kinds() -> tuple[type, dict[type, int]]:
    """(TDCIM, the other built-in classes with a C law -> their kind)."""
    from tdcim_cosim.controllers.pid import PD, PID
    from tdcim_cosim.controllers.tdc import TDC
    from tdcim_cosim.controllers.tdcim import TDCIM

    return TDCIM, {TDC: _TDC, PD: _PD, PID: _PID}


@cache
def _law_sizes() -> tuple[int, int]:
    """(most joints of a C law, bytes of a ControlLaw)."""
    lib = library()
    return lib.control_law_max_joints(), lib.control_law_size()


def _kind(controller) -> int:
    tdcim, kinds = _kinds()
    if type(controller) is tdcim:
        return _TDCIM_COMPACT if controller.form == "compact" else _TDCIM
    if type(controller) not in kinds:
        raise NotNativeError(f"controller {type(controller).__name__} is Python code")
    return kinds[type(controller)]


class ControlLaw:
    """A ControlLaw of the library for a block measuring ``velocity`` / ``acceleration``,
    configured as the built-in ``controller`` (bound to its period) and again by each
    :meth:`configure` (all its history forgotten, as a new one).

    Attributes
    ----------
    address : int
        of the C struct
    """

    def __init__(self, controller=None, *, velocity: bool, acceleration: bool) -> None:
        self.velocity, self.acceleration = velocity, acceleration
        self._c = ctypes.create_string_buffer(_law_sizes()[1])
        self._message = ctypes.create_string_buffer(256)
        self.address = ctypes.addressof(self._c)
        if controller is not None:
            self.configure(controller)

    def configure(self, controller) -> None:
        """Set the law and parameters of the built-in ``controller`` (bound), its state
        reset; NotNativeError for a controller without a C law."""
        kind = _kind(controller)
        n = controller.n
        most = _law_sizes()[0]
        if n > most:
            raise NotNativeError(f"{n} joints: the C controllers take at most {most}")
        p = _parameters_type()()
        p.kind, p.n, p.estimator = kind, n, _ESTIMATORS[controller.acceleration]
        p.measured_velocity = int(self.velocity)
        p.measured_acceleration = int(self.acceleration)
        p.Mbar[:n], p.KD[:n], p.KP[:n] = (controller.Mbar.tolist(), controller.KD.tolist(),
                                          controller.KP.tolist())
        if kind == _PID:
            p.KI[:n] = controller.KI.tolist()
        p.filter_time_constant, p.L = controller.filter_time_constant, controller._L
        message = self._message
        if library().control_law_configure(self._c, ctypes.byref(p), message, len(message)):
            raise NotNativeError(f"controller {type(controller).__name__}: "
                                 f"{message.value.decode()}")


# -- what can run natively -----------------------------------------------------------------

def _owner(bound, cls: type, what: str):
    """The object a bound method belongs to, checked to be of exactly ``cls``."""
    owner = getattr(bound, "__self__", None)
    if type(owner) is not cls:
        raise NotNativeError(f"{what} is not a {cls.__name__}")
    return owner


def _address(array: np.ndarray, what: str) -> int:
    if array.dtype != np.float64 or not array.flags.c_contiguous:
        raise NotNativeError(f"{what} is not a contiguous float64 buffer")
    return array.ctypes.data


def _slave_index(slaves: list[Slave], slave: Slave) -> int:
    for i, s in enumerate(slaves):
        if s is slave:
            return i
    raise NotNativeError(f"slave {slave.name!r} is not part of the system")


def _port(port: OutputPort | InputPort, slaves: list[Slave]) -> _Port:
    """The C description of a port: the call's function, component, value references and
    buffers are the arguments of its prepared call (:meth:`slave._Adapter.bind`). Made
    once per port (kept on it: they do not change while its slave lives, across the runs
    of a system restarted, :mod:`tdcim_cosim.experiment.reuse`)."""
    c = getattr(port, "_native", None)
    if c is None or c.slave >= len(slaves) or slaves[c.slave] is not port.slave:
        c = port._native = _new_port(port, slaves)
    return c


def _new_port(port: OutputPort | InputPort, slaves: list[Slave]) -> _Port:
    call = port._call
    function, component, vr, n, raw = call.func, *call.args[:4]
    conversion = port._conversion
    scale = offset = None
    if conversion is not None:
        scale, offset = (np.ascontiguousarray(c, dtype=float) for c in conversion)
        port._native_conversion = (scale, offset)  # kept alive with the port
    kind = REAL if port._raw.dtype == np.float64 else INT32
    if kind == INT32 and port._raw.dtype != np.int32:
        raise NotNativeError(f"port {port.names} has values of type {port._raw.dtype}")
    return _Port(ctypes.cast(function, c_void_p).value, component.value,
                 ctypes.addressof(vr), n.value, ctypes.addressof(raw),
                 _address(port.values, f"port {port.names}"),
                 None if scale is None else scale.ctypes.data,
                 None if offset is None else offset.ctypes.data, kind,
                 _slave_index(slaves, port.slave), port.slave._board.address(), port._code)


def _c_slave(slave: Slave, *, state: bool) -> _Slave:
    """The C description of a co-simulation slave; ``state``: with its FMU state
    functions (``loop_break: iterate``)."""
    fmi = slave._fmi
    if type(fmi) not in (FMI2Adapter, FMI3Adapter):
        raise NotNativeError(f"slave {slave.name!r} is not a co-simulation FMU "
                        f"({slave.model.interface})")
    board = slave._board.address()  # the calls in progress, as the Python loop marks them
    no_set_state = fmi._no_set_state.value if isinstance(fmi, FMI3Adapter) else True
    c = _Slave(slave.model.fmi_version, int(no_set_state),
               ctypes.cast(fmi._f_do_step, c_void_p).value, fmi._component.value, slave.time,
               board, board + calls.TIME_OFFSET, slave._step_code)
    if state:
        functions = []
        for op in ("get", "set"):
            name = slave.state_function(op)
            if not fmi.fmu._functions.get(name):  # fmpy binds what the binary exports
                raise NotNativeError(f"slave {slave.name!r} has no {name}")
            functions.append(ctypes.cast(fmi.fmu._functions[name], c_void_p).value)
        c.get_state, c.set_state = functions
        c.state = ctypes.addressof(slave._state)
        c.saved_time = slave._saved_time
    return c


def _copies(pairs, what: str) -> list[_Copy]:
    return [_Copy(_address(dst, what), _address(src, what), dst.size) for dst, src in pairs]


_LAST_ROWS: tuple = ()
"""(copy of the trajectory, n_points, t0, L, chunk, rows) of the last :func:`_kept_rows`."""


def _kept_rows(block: TrajectoryBlock, n_points: int, t0: float, L: float) -> np.ndarray:
    """:func:`_reference_rows`, read-only, kept for the next run on the same grid of a
    trajectory with the same data as this one had (the points of a sweep that do not
    change it; a copy is kept, so a trajectory changed in place is sampled again)."""
    global _LAST_ROWS
    last = _LAST_ROWS
    if last and last[1:5] == (n_points, t0, L, block.chunk) and \
            _same_data(last[0], block.trajectory):
        return last[5]
    rows = _reference_rows(block, n_points, t0, L)
    rows.flags.writeable = False
    try:
        _LAST_ROWS = (copy.deepcopy(block.trajectory), n_points, t0, L, block.chunk, rows)
    except Exception:  # noqa: BLE001 -- a trajectory that cannot be copied: not kept
        _LAST_ROWS = ()
    return rows


def _same_data(a: object, b: object, depth: int = 0) -> bool:
    """Whether ``a`` and ``b`` hold the same data bit for bit: the same object, or of the
    same class with the same attributes — arrays of the same dtype, shape and bytes,
    numbers and strings equal (floats to the bit: 0.0 is not -0.0), lists, tuples and
    dicts of such, objects of such nested at most 8 deep; anything else only if it is
    the same object."""
    if a is b:
        return True
    if type(a) is not type(b) or depth > 8:
        return False
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, float):
        return a.hex() == b.hex()
    if isinstance(a, (int, str, bytes)):
        return a == b
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same_data(x, y, depth + 1)
                                        for x, y in zip(a, b, strict=True))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same_data(a[k], b[k], depth + 1) for k in a)
    if type(a).__module__ == "builtins" or not hasattr(a, "__dict__"):
        return False
    return _same_data(vars(a), vars(b), depth + 1)


def _reference_rows(block: TrajectoryBlock, n_points: int, t0: float, L: float) -> np.ndarray:
    """The rows (q_d, qd_d, qdd_d) at t_k = t0 + k L, k = 0 ... n_points - 1, evaluated as
    :class:`TrajectoryBlock` evaluates them: in chunks of ``block.chunk`` points from k = 0
    (the same arrays of times, hence the same values)."""
    n, m = block.trajectory.n, block.chunk
    rows = np.empty((-(-n_points // m) * m, 3 * n))
    for k0 in range(0, n_points, m):
        times = t0 + (k0 + np.arange(m)) * L
        try:
            values = block.trajectory.sample_times(times)
        except Exception as err:  # noqa: BLE001 -- user code: the Python block handles it
            raise NotNativeError(f"trajectory {type(block.trajectory).__name__} raises for times "
                            f"ahead ({type(err).__name__})") from None
        shapes = [np.shape(v) for v in values] if isinstance(values, tuple) else None
        if shapes != [(m, n)] * 3:
            raise NotNativeError(f"trajectory {type(block.trajectory).__name__}: sample_times "
                            "gives no 3 arrays of the expected shape")
        rows[k0:k0 + m] = np.concatenate(values, axis=1)
    return rows


class NativeLoop:
    """The plan of one run of an execution, ready for the C loop.

    Made after the execution has bound its blocks and started its observers (it points
    into their buffers). Raises :class:`NotNativeError` with the reason when some part of
    the system cannot run compiled.

    Parameters
    ----------
    execution : Execution
    n_steps : int
        steps of the run
    """

    def __init__(self, execution: Execution, n_steps: int) -> None:
        if execution.manipulators:
            raise NotNativeError("manipulators are Python code")
        self.execution = execution
        self.n_steps = n_steps
        self._keep: list = []  # everything the C plan points to
        system = execution.system
        self.slaves = list(system.slaves.values())
        self._iteration = system.iteration_plan() if system.iterate else None
        loop = self._iteration.loop if self._iteration else []
        for slave in loop:
            slave.prepare_state()  # as the first save_state does, before any doStep
        c_slaves = [_c_slave(s, state=any(s is x for x in loop)) for s in self.slaves]
        self._read_ports = [_owner(r, OutputPort, "an output read") for r in
                            system.output_reads()]
        self._plan = _Plan()
        p = self._plan
        p.slaves = self._keep_array(_Slave, c_slaves)
        p.reads, p.n_reads = self._ports(self._read_ports), len(self._read_ports)
        self._through_writes: list[InputPort] = []
        self._through_inputs: list[tuple[np.ndarray, np.ndarray]] = []
        self._through_reads: list[OutputPort] = []
        self._iteration_reads: list[OutputPort] = []
        self._references: list[tuple[TrajectoryBlock, _Reference]] = []
        self._controllers: list[tuple[ControllerBlock, ControlLaw, _Controller]] = []
        self._bound_lists: tuple | None = None  # the guard's lists the bounds are made of
        blocks = [self._block(e) for e in system.evaluations()]
        p.blocks, p.n_blocks = self._keep_array(_Block, blocks), len(blocks)
        p.through_writes = self._ports(self._through_writes)
        p.through_inputs = self._keep_array(_Copy, _copies(self._through_inputs,
                                                           "a feedthrough slave's input"))
        p.through_reads = self._ports(self._through_reads)
        copies = _copies(system.slave_inputs(), "a slave input")
        p.copies, p.n_copies = self._keep_array(_Copy, copies), len(copies)
        if self._iteration is None:
            self._steps(system.slave_steps())
        else:
            self._iterated_steps(self._iteration)
        self._observers(execution.observers)
        self._c_slaves = p.slaves
        self._basis = self._parts(execution)
        self.prepare(n_steps)

    @staticmethod
    def _parts(execution: Execution) -> tuple:
        """What the plan's structure is made of: the system, its evaluations and output
        reads (the blocks and ports it points into) and the observers."""
        system = execution.system
        return (system, system.iterate, tuple(system._evaluations), tuple(system._reads),
                tuple(execution.observers), bool(execution.manipulators))

    def fits(self, execution: Execution) -> bool:
        """Whether this plan can run ``execution`` again after :meth:`prepare`: the same
        execution, system, blocks, ports and observers (a system restarted on the same
        description keeps them), no iterated loop (its FMU states are per run)."""
        return (execution is self.execution and self._iteration is None
                and self._parts(execution) == self._basis)

    def prepare(self, n_steps: int) -> None:
        """Set what differs from run to run of the same structure: ``n_steps``, t0, L,
        the slaves' times, the reference rows, the controllers' laws (their parameters
        and period), the recorder's table and the bounds' limits — read from the
        execution, its blocks (bound) and observers (started). Made once per run, also
        by the constructor: one way to set them."""
        e = self.execution
        self.n_steps = n_steps
        p = self._plan
        p.t0, p.step = e.start_time, e.step
        for i, slave in enumerate(self.slaves):
            self._c_slaves[i].time = slave.time
        self._base_iterations = list(e.system.iterations)
        self._run_keep: list = []  # what this run's plan points to
        for block, ref in self._references:
            rows = _kept_rows(block, n_steps + 1, e.start_time, e.step)
            self._run_keep.append(rows)
            ref.rows, ref.k0, ref.n_rows = rows.ctypes.data, 0, rows.shape[0]
        for block, law, c in self._controllers:
            law.configure(block.controller)
            c.every, c.k = block._every, block._k
        self._observed(n_steps)

    def _keep_array(self, struct: type, items: list) -> ctypes.Array:
        array = _array(struct, items)  # a pointer field of the plan takes it as it is
        self._keep.append(array)
        return array

    def _ports(self, ports: list) -> ctypes.Array:
        return self._keep_array(_Port, [_port(port, self.slaves) for port in ports])

    def _block(self, evaluate) -> _Block:
        """The C block of one of the system's evaluations (a block's ``do_step`` or a
        feedthrough slave's ``evaluate``)."""
        block = getattr(evaluate, "__self__", None)
        if type(block) is FeedthroughEvaluation:
            return self._feedthrough(block)
        if type(block) is TrajectoryBlock:  # its rows: prepare
            ref = _Reference(_address(block._buffer, "the reference buffer"),
                             block._buffer.size, None, 0, 0)
            self._keep.append(ref)
            self._references.append((block, ref))
            return _Block(BLOCK_REFERENCE, 0, ctypes.addressof(ref))
        if type(block) is ControllerBlock:  # its law and buffers: prepare
            _kind(block.controller)  # NotNativeError for a Python controller
            views = block._views  # of the buffers of the system's ports: they stay
            law = ControlLaw(velocity="qd" in block.inputs, acceleration="qdd" in block.inputs)
            c = _Controller(law.address, *(None if v is None else _address(v, "an input")
                                           for v in views), _address(block._tau, "the torque"))
            self._keep.append(c)
            self._controllers.append((block, law, c))
            return _Block(BLOCK_CONTROLLER, 0, ctypes.addressof(c))
        name = getattr(block, "name", getattr(evaluate, "__name__", "?"))
        raise NotNativeError(f"block {name!r} ({type(block).__name__}) is Python code")

    def _feedthrough(self, evaluation: FeedthroughEvaluation) -> _Block:
        """A slave with direct feedthrough: its input sets (each after the copy of its
        source) and output gets at t_k, into the plan's ``through_*`` lists."""
        w0, r0 = len(self._through_writes), len(self._through_reads)
        for port, source in evaluation.inputs:
            if type(port) is not InputPort:
                raise NotNativeError(f"an input of slave {evaluation.name!r} is not an "
                                     "InputPort")
            self._through_writes.append(port)
            self._through_inputs.append((port.values, source))
        self._through_reads += [_owner(r, OutputPort, f"an output read of "
                                       f"{evaluation.name!r}") for r in evaluation.reads]
        f = _Feedthrough(w0, len(self._through_writes), r0, len(self._through_reads))
        self._keep.append(f)
        return _Block(BLOCK_FEEDTHROUGH, 0, ctypes.addressof(f))

    def _steps(self, plan: list[SlaveStep]) -> None:
        """Gauss–Seidel upstream slaves (write, doStep, read, forward) and the others."""
        p, up, lists = self._plan, [], ([], [], [])
        writes, steps = [], []
        for s in plan:
            if s.forwards:
                up.append(self._upstream(s, lists))
                continue
            writes += self._writes(s)
            steps.append(self._index(s))
        self._upstream_lists(up, lists)
        self._write_lists = (*lists[:2], writes)
        p.writes, p.n_writes = self._ports(writes), len(writes)
        p.steps = self._keep_array(c_int32, steps)
        p.n_steps_slaves = len(steps)

    def _index(self, s: SlaveStep) -> int:
        """The index of step ``s``'s slave in the plan."""
        return _slave_index(self.slaves, _owner(s.do_step, Slave, f"slave {s.name!r}'s doStep"))

    def _writes(self, s: SlaveStep) -> list[InputPort]:
        return [_owner(w, InputPort, f"an input write of {s.name!r}") for w in s.writes]

    def _upstream(self, s: SlaveStep, lists: tuple[list, list, list]) -> _Upstream:
        """The entry of step ``s`` (writes, doStep, reads, forwards), its ports and copies
        appended to ``lists`` (up_writes, up_reads, forwards)."""
        up_writes, up_reads, forwards = lists
        group = getattr(s.read, "__self__", None)
        if s.read is not None and type(group) is not OutputGroup:
            raise NotNativeError(f"the reads of slave {s.name!r} are not an OutputGroup")
        writes = self._writes(s)
        reads = [_owner(r, OutputPort, "an output read") for r in
                 (group._reads if s.read is not None else [])]
        entry = _Upstream(self._index(s), len(up_writes), len(up_writes) + len(writes),
                          len(up_reads), len(up_reads) + len(reads), len(forwards),
                          len(forwards) + len(s.forwards), 0)
        up_writes += writes
        up_reads += reads
        forwards += s.forwards
        return entry

    def _upstream_lists(self, up: list[_Upstream], lists: tuple[list, list, list]) -> None:
        p = self._plan
        p.upstream, p.n_upstream = self._keep_array(_Upstream, up), len(up)
        p.up_writes, p.up_reads = self._ports(lists[0]), self._ports(lists[1])
        p.forwards = self._keep_array(_Copy, _copies(lists[2], "a forwarded output"))

    def _iterated_steps(self, it: IterationPlan) -> None:
        """``loop_break: iterate``: every slave stepped before the observers, the loop's
        slaves (upstream entries) iterated, the others (the iteration's once entries)
        stepped once after (System.iterated_step)."""
        p, lists = self._plan, ([], [], [])
        up = [self._upstream(s, lists) for s in it.steps]
        once = [self._upstream(s, lists) for s in it.once]
        self._upstream_lists(up, lists)
        self._write_lists = (*lists[:2], [])
        p.writes, p.n_writes = self._ports([]), 0
        p.steps, p.n_steps_slaves = self._keep_array(c_int32, []), 0
        reads, pairs = [], []
        for used, new, group in it.pairs:
            ports = [_owner(r, OutputPort, "a broken connection's read") for r in group._reads]
            pairs.append(_Pair(_address(used, "a broken connection's input"),
                               _address(new, "a broken connection's source"), used.size,
                               len(reads), len(reads) + len(ports)))
            reads += ports
        self._iteration_reads = reads
        c = _Iteration()
        loop = [_slave_index(self.slaves, s) for s in it.loop]
        c.loop, c.n_loop = self._keep_array(c_int32, loop), len(loop)
        c.once, c.n_once = self._keep_array(_Upstream, once), len(once)
        c.pairs, c.n_pairs = self._keep_array(_Pair, pairs), len(pairs)
        c.reads = self._ports(reads)
        c.max_iterations, c.tolerance = LOOP_MAX_ITERATIONS, LOOP_TOLERANCE
        self._keep.append(c)
        p.iteration = ctypes.pointer(c)

    def _observers(self, observers) -> None:
        p = self._plan
        recorders = [o for o in observers if type(o) is Recorder]
        guards = [o for o in observers if type(o) is DivergenceGuard]
        if len(recorders) + len(guards) != len(observers) or len(recorders) > 1 \
                or len(guards) > 1:
            raise NotNativeError("observers other than one Recorder and its DivergenceGuard")
        if guards and (not recorders or guards[0]._recorder is not recorders[0]
                       or observers.index(guards[0]) < observers.index(recorders[0])):
            raise NotNativeError("a DivergenceGuard that does not check its Recorder's rows")
        self.recorder = recorders[0] if recorders else None
        self.guard = guards[0] if guards else None
        if self.recorder is not None:
            r = self.recorder
            p.width = r._table.shape[1]
            sources = [_Source(_address(s, "a recorded buffer"), s.size) for s in r._sources]
            p.sources, p.n_sources = self._keep_array(_Source, sources), len(sources)

    def _observed(self, n_steps: int) -> None:
        """The run's recorder table (or a time array of its own) and bounds."""
        p = self._plan
        if self.recorder is None:
            time = np.zeros(n_steps + 1)
            self._run_keep.append(time)
            p.time, p.table, p.width = time.ctypes.data, None, 0
        else:
            r = self.recorder
            p.time = _address(r._time, "the recorder's time")
            p.table = _address(r._table, "the recorder's table")
        lists = (self.guard._single, self.guard._pairs) if self.guard is not None else ()
        if self._bound_lists != lists:  # made again by set_bounds
            self._bound_lists = lists
            self._bounds = [] if not lists else (
                [(b, _Bound(i, -1, limit)) for i, limit, b in lists[0]]
                + [(b, _Bound(i, j, limit)) for i, j, limit, b in lists[1]])
            self._bound_array = _array(_Bound, [c for _, c in self._bounds])
            p.bounds, p.n_bounds = self._bound_array, len(self._bounds)

    # -- running -------------------------------------------------------------------------

    def run(self, chunk: int = 4096) -> None:
        """Run all the steps, in chunks of ``chunk`` steps (``progress_every`` when the
        execution reports progress); raises as the Python loop does."""
        e, n = self.execution, self.n_steps
        progress, every = e.progress, e.progress_every
        if progress is not None:
            chunk = every
        run, outcome = library().native_run, _Outcome()
        plan = ctypes.byref(self._plan)
        for k_begin in range(0, n + 1, chunk):
            k_end = min(k_begin + chunk, n + 1)
            run(plan, k_begin, k_end, n, ctypes.byref(outcome))
            self._sync(outcome)
            if outcome.code != DONE:
                self._raise(outcome)
            if progress is not None and k_end <= n:
                progress(every)
        if progress is not None:
            progress(n % every)

    def _sync(self, outcome: _Outcome) -> None:
        """Make the Python objects show where the C loop is: points seen, rows recorded,
        slave times."""
        self.execution._points = outcome.points
        if self.recorder is not None:
            self.recorder._n = self.recorder._rows[0] = outcome.recorded  # rows: see calls
        for i, slave in enumerate(self.slaves):
            slave.time = self._c_slaves[i].time
        if self._iteration is not None:
            it, base = self._plan.iteration.contents, self._base_iterations
            stats = self.execution.system.iterations
            stats[0], stats[1] = base[0] + it.steps, base[1] + it.iterations

    def _raise(self, outcome: _Outcome) -> None:
        if outcome.code == DIVERGED:
            bound = self._bounds[outcome.which][0]
            DivergenceGuard._stop(outcome.time, bound, outcome.value)
        if outcome.code == NOT_CONVERGED:
            raise self.execution.system.not_converged(outcome.time, outcome.value)
        slave = self.slaves[outcome.which]
        if outcome.call == DO_STEP:
            slave._fail(slave._fmi.do_step_name, outcome.status)
        if outcome.call in (GET_STATE, SET_STATE):
            slave._fail(slave.state_function("get" if outcome.call == GET_STATE else "set"),
                        outcome.status)
        lists = (self._read_ports, *self._write_lists, self._through_writes,
                 self._through_reads, self._iteration_reads)  # the C loop's list numbers
        slave._fail(lists[outcome.list][outcome.port]._function, outcome.status)
