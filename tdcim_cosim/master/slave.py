"""FMU slaves: instances of an FMI 2.0 or 3.0 co-simulation FMU, stepped by the master.

Loading and binding FMI is fmpy's job (:class:`fmpy.fmi2.FMU2Slave`,
:class:`fmpy.fmi3.FMU3Slave`); this module adds what a fixed-step master needs:

* variable names resolved to value references once (:meth:`Slave.input_port`,
  :meth:`Slave.output_port`), with preallocated ctypes arrays, so that a per-step
  set/get is one direct call of the FMU's function, without allocation or ctypes
  argument conversion (:meth:`~tdcim_cosim.master.adapters.Adapter._fast`);
* the FMI 2/3 differences kept in small adapter classes (:mod:`tdcim_cosim.master.adapters`
  for co-simulation, :mod:`tdcim_cosim.master.model_exchange`);
* one place, :meth:`Slave._fail`, that turns a non-OK status into a
  :class:`FMUCallError` naming the FMU, the function, the simulation time and the
  FMU's last log messages (captured through the logger callback).
"""

from __future__ import annotations

import ctypes
import shutil
import warnings
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Literal

import numpy as np
from fmpy import read_model_description
from numpy.typing import NDArray

from tdcim_cosim.errors import FMUError, SimulationError
from tdcim_cosim.master import calls, fmu_log
from tdcim_cosim.master.adapters import CS_ADAPTERS, STATUS_NAMES, TERMINATED, Adapter, Kind
from tdcim_cosim.master.archive import Archive, binary_member, extract_archive, open_archive
from tdcim_cosim.master.model_exchange import ME_ADAPTERS
from tdcim_cosim.master.units import UnitCatalog
from tdcim_cosim.tempdirs import make_temp_dir

Interface = Literal["auto", "co-simulation", "model-exchange"]
Conversion = tuple[NDArray[np.float64], NDArray[np.float64]]
"""(scale, offset) per variable of a port: master value = scale * FMU value + offset."""

Causality = Literal["parameter", "calculatedParameter", "input", "output", "local",
                    "independent", "structuralParameter"]


_KINDS: dict[str, Kind] = {
    "Real": "real", "Float64": "real", "Float32": "real",
    "Integer": "integer", "Enumeration": "integer", "Int32": "integer",
    "Boolean": "boolean", "String": "string",
}


class FMUCallError(SimulationError):
    """An FMI function returned a status worse than Warning (or the FMU asked to stop)."""


@dataclass(frozen=True)
class Variable:
    """A scalar variable of an FMU, as the master sees it.

    Attributes
    ----------
    name : str
        the variable's name in the model description, e.g. ``tau[1]``
    valueReference : int
        its value reference
    kind : {'real', 'integer', 'boolean', 'string'}
        its base type (Float64/Real, Int32/Integer/Enumeration, Boolean, String)
    causality : str
        FMI causality: 'input', 'output', 'parameter', ...
    variability : str
        FMI variability: 'fixed', 'continuous', 'discrete', ...
    unit : str or None
        unit of the variable or of its declared type
    display_unit : str or None
        display unit of the variable or of its declared type
    quantity : str or None
        quantity of the variable or of its declared type (``Angle``, ``Torque``)
    declared_type : str or None
        name of its declared type
    type_name : str
        the element name in the modelDescription (``Real``, ``Float64``, ``Int32``, ...)
    initial : str or None
        FMI ``initial`` ('exact', 'approx', 'calculated'; None when not given)
    dimensions : tuple of str
        FMI 3.0 array dimensions (a fixed size or the name of the structural parameter
        that sets it); empty for a scalar
    """

    name: str
    valueReference: int
    kind: Kind
    causality: Causality
    variability: str
    unit: str | None
    display_unit: str | None = None
    quantity: str | None = None
    declared_type: str | None = None
    type_name: str = "Real"
    initial: str | None = None
    dimensions: tuple[str, ...] = ()

    @property
    def settable_before_initialization(self) -> bool:
        """Whether FMI allows setting it before (and in) Initialization Mode: a
        non-constant parameter or input, or any variable with ``initial`` exact/approx
        (Dymola's states are locals with ``initial="exact"``); not a structural parameter
        (FMI 3.0: set in Configuration Mode only)."""
        if self.variability == "constant" or self.causality == "structuralParameter":
            return False
        return (self.causality in ("parameter", "input")
                or self.initial in ("exact", "approx"))


class FMUWarning(UserWarning):
    """Something about an FMU the user should know (validation problems, assumed units)."""


class FMUModel:
    """An FMU file, checked, read and unpacked once; instances of it are slaves (:class:`Slave`).

    Parameters
    ----------
    path : path-like
        the ``.fmu`` file (FMI 2.0 or 3.0, co-simulation or model exchange)
    interface : {'auto', 'co-simulation', 'model-exchange'}
        which interface to use; 'auto' takes co-simulation when the FMU has it
    strict : bool
        refuse an FMU that fails fmpy's validation (else warn and go on)
    validate : bool
        run fmpy's validation (off for the built-in FMUs, validated by the test suite)

    Raises
    ------
    FMUError
        naming the file and the cause: not a ZIP file or no modelDescription.xml, an
        unsafe archive member, validation problems (with ``strict``), an unsupported
        FMI version, no such interface, no binary for this platform
    """

    def __init__(self, path: str | Path, *, interface: Interface = "auto",
                 strict: bool = True, validate: bool = True) -> None:
        self.path = Path(path)
        self.archive: Archive = open_archive(self.path)
        where = f"FMU {str(self.path)!r}"
        version = self.archive.fmi_version()
        if version is not None and version.split(".")[0] not in ("2", "3"):
            raise FMUError(f"{where}: FMI {version} is not supported (2.0 or 3.0 expected): "
                           "export the model again as FMI 2.0 or 3.0")
        self.problems = validation_problems(self.path) if validate else []
        if self.problems and strict:
            raise FMUError(f"{where}: fails validation ({_count(self.problems)}: "
                           f"{'; '.join(self.problems[:SHOWN_PROBLEMS])}"
                           f"{'; ...' * (len(self.problems) > SHOWN_PROBLEMS)}); if they "
                           "are harmless, set 'strict: false' for it in the experiment file "
                           f"to go on{_problem_list(self.problems)}")
        if self.problems:
            _warn_once(self.path, f"{where}: validation: {_count(self.problems)} (going on, "
                       f"strict: false): {'; '.join(self.problems[:SHOWN_PROBLEMS])}"
                       f"{'; ...' * (len(self.problems) > SHOWN_PROBLEMS)}; the full list: "
                       f"{VALIDATION_FILE} in the results folder")
        self.description = _read_description(self.path, where)
        self.fmi_version = int(self.description.fmiVersion.split(".")[0])
        if self.fmi_version not in (2, 3):
            raise FMUError(f"{where}: FMI {self.description.fmiVersion} is not supported "
                           "(2.0 or 3.0 expected)")
        self.interface = _choose_interface(self.description, interface, where)
        self.model_identifier = self._interface_description().modelIdentifier
        binary_member(self.archive, self.model_identifier, self.fmi_version)  # raises if none
        self.model_name = self.description.modelName
        self.variables = variables_of(self.description)
        self.units = UnitCatalog(self.description.unitDefinitions)
        self.feedthrough = _declares_feedthrough(self.description)
        self._unzip_dir: Path | None = None
        # fmpy objects (library loaded, functions bound) whose instance was freed: the
        # next slave of the same class takes one instead of loading the library again
        # (1-3 ms per instance, most of a short run's setup)
        self._idle: dict[type, list] = {}
        self._on_close: list[Callable[[], None]] = []

    def _interface_description(self):
        md = self.description
        return md.coSimulation if self.interface == "co-simulation" else md.modelExchange

    @property
    def can_get_and_set_state(self) -> bool:
        """Whether the FMU declares canGetAndSetFMUstate (FMI 3.0: canGetAndSetFMUState)."""
        cs = self._interface_description()
        return bool(getattr(cs, "canGetAndSetFMUstate", False)
                    or getattr(cs, "canGetAndSetFMUState", False))

    @property
    def unzip_dir(self) -> Path:
        """The folder the FMU was extracted into (extracted on first use)."""
        if self._unzip_dir is None:
            folder = make_temp_dir("fmu")
            try:
                self._unzip_dir = extract_archive(self.archive, folder)
            except BaseException:
                shutil.rmtree(folder, ignore_errors=True)
                raise
        return self._unzip_dir

    def instantiate(self, instance_name: str, *, logging_on: bool | None = None) -> Slave:
        """A new slave (instantiated FMU, not yet initialised) called ``instance_name``;
        ``logging_on`` None follows :func:`tdcim_cosim.master.fmu_log.fmu_log_setting`."""
        if self.interface == "model-exchange":
            adapter_cls = ME_ADAPTERS[self.fmi_version]
        else:
            adapter_cls = CS_ADAPTERS[self.fmi_version]
        return Slave(self, instance_name, adapter_cls, logging_on=logging_on)

    def on_close(self, callback: Callable[[], None]) -> None:
        """Have :meth:`close` call ``callback()`` first (to free the slaves kept by their
        user while the library is loaded)."""
        if callback not in self._on_close:
            self._on_close.append(callback)

    def forget_on_close(self, callback: Callable[[], None]) -> None:
        """Undo :meth:`on_close` (nothing left to free)."""
        if callback in self._on_close:
            self._on_close.remove(callback)

    def close(self) -> None:
        """Unload the FMU's library and delete the unpacked folder (after all slaves are
        freed, and the :meth:`on_close` callbacks called)."""
        callbacks, self._on_close = self._on_close, []
        for callback in callbacks:
            callback()
        for objects in self._idle.values():
            for fmu in objects:
                fmu.freeLibrary()
        self._idle.clear()
        if self._unzip_dir is not None:
            shutil.rmtree(self._unzip_dir, ignore_errors=True)
            self._unzip_dir = None

    def __enter__(self) -> FMUModel:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"FMUModel({str(self.path)!r}, FMI {self.fmi_version}, {self.interface})"


SHOWN_PROBLEMS = 3
"""Validation problems shown in a warning or an error's first line."""
VALIDATION_FILE = "validation.txt"
"""The file of the results folder that lists every validation problem."""
_WARNED: set[Path] = set()


def _count(problems: Sequence[str]) -> str:
    return f"{len(problems)} problem{'s' * (len(problems) > 1)}"


def _problem_list(problems: Sequence[str]) -> str:
    """The problems one a line (after the first) when there are more than shown."""
    if len(problems) <= SHOWN_PROBLEMS:
        return ""
    return "".join(f"\n  - {p}" for p in problems)


def _warn_once(path: Path, message: str) -> None:
    """One warning per FMU file and process (an FMU is loaded by the experiment's
    validation and again by each run)."""
    key = path.resolve()
    if key not in _WARNED:
        _WARNED.add(key)
        warnings.warn(message, FMUWarning, stacklevel=3)


def validation_problems(path: Path) -> list[str]:
    """fmpy's validation problems of the FMU file (cached per file size and time)."""
    st = path.stat()
    return list(_validation_problems(str(path.resolve()), st.st_size, st.st_mtime_ns))


@lru_cache(maxsize=64)
def _validation_problems(path: str, size: int, mtime_ns: int) -> tuple[str, ...]:
    from fmpy.validation import validate_fmu

    return tuple(" ".join(str(p).split()) for p in validate_fmu(path))


def _read_description(path: Path, where: str):
    try:
        return read_model_description(str(path), validate=False)
    except Exception as err:  # noqa: BLE001 -- fmpy raises bare Exceptions for invalid files
        text = " ".join(str(err).split())
        raise FMUError(f"{where}: cannot read modelDescription.xml: {text}") from None


def _choose_interface(md, interface: Interface, where: str) -> str:
    available = [name for name, desc in (("co-simulation", md.coSimulation),
                                         ("model-exchange", md.modelExchange)) if desc]
    if not available:
        raise FMUError(f"{where}: has neither a co-simulation nor a model-exchange interface")
    if interface == "auto":
        return available[0]
    if interface not in available:
        raise FMUError(f"{where}: has no {interface} interface (it has: "
                       f"{', '.join(available)})")
    return interface


def _declares_feedthrough(md) -> bool:
    """Whether every output declares (ModelStructure ``dependencies``) that it depends on
    an input at the same instant — a discrete controller, a static map. A plant whose
    acceleration output depends on the torque while its angle does not is not taken for
    one (its outputs are read at t_k before its inputs are set, as for any slave), nor is
    an FMU that declares no dependencies: either would make an algebraic loop of every
    closed loop."""
    outputs = list(md.outputs)
    return bool(outputs) and all(
        any(v.causality == "input" for v in (unknown.dependencies or ()))
        for unknown in outputs)


def _a(word: str) -> str:
    """``word`` with its indefinite article: 'an input', 'a parameter'."""
    return f"{'an' if word[:1] in 'aeiou' else 'a'} {word}"


def _variable(v, by_vr: Mapping[int, str] | None = None) -> Variable:
    declared = v.declaredType
    unit = v.unit or getattr(declared, "unit", None)
    display = v.displayUnit or getattr(declared, "displayUnit", None)
    quantity = v.quantity or getattr(declared, "quantity", None)
    return Variable(v.name, int(v.valueReference), _KINDS.get(v.type, "string"),
                    v.causality, v.variability, unit, display, quantity,
                    getattr(declared, "name", None), v.type, v.initial,
                    tuple(_dimension(d, by_vr or {}) for d in getattr(v, "dimensions", ())))


def _dimension(d, by_vr: Mapping[int, str]) -> str:
    """A ``<Dimension>`` as text: its size, or the structural parameter setting it."""
    if getattr(d, "start", None) is not None:
        return str(d.start)
    vr = getattr(d, "valueReference", None)
    return by_vr.get(vr, f"vr {vr}") if vr is not None else "?"


def variables_of(md) -> dict[str, Variable]:
    """The variables of a model description by name."""
    by_vr = {int(v.valueReference): v.name for v in md.modelVariables}
    return {v.name: _variable(v, by_vr) for v in md.modelVariables}


def _nontrivial(conversion: Conversion | None, n: int) -> Conversion | None:
    """The conversion as float arrays of shape (n,), or None when it is the identity."""
    if conversion is None:
        return None
    scale, offset = (np.array(np.broadcast_to(np.asarray(c, dtype=float), (n,)))
                     for c in conversion)
    if np.all(scale == 1.0) and np.all(offset == 0.0):
        return None
    return scale, offset


class OutputPort:
    """Output variables of a slave read as one vector; ``values`` is updated by :meth:`read`.

    Parameters
    ----------
    slave : Slave
    names : sequence of str
        FMU variable names
    kind : {'real', 'integer'}
    conversion : (ndarray, ndarray) or None
        scale and offset per variable, ``values = scale * FMU value + offset`` (unit
        conversion into the master's SI units), applied in place at every read

    Attributes
    ----------
    names : tuple of str
        FMU variable names
    values : ndarray, shape (len(names),)
        the values of the last :meth:`read`, as float (integers converted), in the
        master's units
    """

    def __init__(self, slave: Slave, names: Sequence[str], kind: Kind,
                 conversion: Conversion | None = None) -> None:
        self.names = tuple(names)
        self.slave = slave
        self._call, self._function, self._raw = slave._bind("get", names, kind)
        self._board, self._code = slave._board.ints, slave._code(self._function)
        self._conversion = _nontrivial(conversion, len(names))
        zero_copy = kind == "real" and self._conversion is None
        self.values = self._raw if zero_copy else np.zeros(len(names))

    def read(self) -> NDArray[np.float64]:
        """Get the variables from the FMU into :attr:`values` and return it."""
        board = self._board
        board[0] = self._code  # the call in progress, for a crash report (master.calls)
        status = self._call()
        board[0] = 0
        if status > 1:
            self.slave._fail(self._function, status)
        if self._conversion is not None:
            scale, offset = self._conversion
            np.multiply(self._raw, scale, out=self.values)
            np.add(self.values, offset, out=self.values)
        elif self._raw is not self.values:
            self.values[...] = self._raw
        return self.values


class OutputGroup:
    """Several output ports of a slave, read with one get call per base type.

    Parameters
    ----------
    slave : Slave
    ports : mapping of str to sequence of str
        port name -> FMU variable names
    conversions : mapping of str to (ndarray, ndarray), optional
        port name -> (scale, offset) per variable, see :class:`OutputPort`

    Attributes
    ----------
    values : dict of str to ndarray
        port name -> its values (views into the shared buffers), updated by :meth:`read`
    """

    def __init__(self, slave: Slave, ports: Mapping[str, Sequence[str]],
                 conversions: Mapping[str, Conversion] | None = None) -> None:
        conversions = conversions or {}
        by_kind: dict[Kind, list[str]] = {}
        for port, names in ports.items():
            by_kind.setdefault(slave._port_kind(names, "output"), []).append(port)
        self.values: dict[str, NDArray[np.float64]] = {}
        self._reads: list[Callable[[], object]] = []
        for kind, group in by_kind.items():
            names = [n for p in group for n in ports[p]]
            parts = [_identity(len(ports[p])) if conversions.get(p) is None
                     else _as_arrays(conversions[p], len(ports[p])) for p in group]
            combined = OutputPort(slave, names, kind, (np.concatenate([c[0] for c in parts]),
                                                       np.concatenate([c[1] for c in parts])))
            self._reads.append(combined.read)
            start = 0
            for port in group:
                size = len(ports[port])
                self.values[port] = combined.values[start:start + size]
                start += size

    def read(self) -> None:
        """Get all ports from the FMU (one call per base type)."""
        for read in self._reads:
            read()


def _identity(n: int) -> Conversion:
    return np.ones(n), np.zeros(n)


def _as_arrays(conversion: Conversion, n: int) -> Conversion:
    return tuple(np.broadcast_to(np.asarray(c, dtype=float), (n,)) for c in conversion)


class InputPort:
    """Input variables of a slave written as one vector by :meth:`write`.

    Parameters
    ----------
    slave : Slave
    names : sequence of str
        FMU variable names (Real/Float64)
    kind : str
    conversion : (ndarray, ndarray) or None
        scale and offset per variable, master value = scale * FMU value + offset; the
        FMU gets ``(values - offset) / scale``, computed in place at every write

    Attributes
    ----------
    names : tuple of str
        FMU variable names
    values : ndarray, shape (len(names),)
        the buffer :meth:`write` sends, in the master's units; fill it in place or pass
        new values
    """

    def __init__(self, slave: Slave, names: Sequence[str], kind: Kind,
                 conversion: Conversion | None = None) -> None:
        if kind != "real":
            raise FMUError(f"FMU {slave.model.model_name!r}: input port {list(names)} must be "
                           f"of type Real/Float64, not {kind}")
        self.names = tuple(names)
        self.slave = slave
        self._call, self._function, self._raw = slave._bind("set", names, kind)
        self._board, self._code = slave._board.ints, slave._code(self._function)
        conv = _nontrivial(conversion, len(names))
        self._conversion = None if conv is None else (1.0 / conv[0], conv[1])
        self.values = self._raw if conv is None else np.zeros(len(names))

    def write(self, values: NDArray[np.float64] | None = None) -> None:
        """Set the FMU inputs to ``values`` (shape (n,)) or to the current :attr:`values`."""
        if values is not None:
            self.values[...] = values
        if self._conversion is not None:
            inverse_scale, offset = self._conversion
            np.subtract(self.values, offset, out=self._raw)
            np.multiply(self._raw, inverse_scale, out=self._raw)
        board = self._board
        board[0] = self._code
        status = self._call()
        board[0] = 0
        if status > 1:
            self.slave._fail(self._function, status)


_STATE_FUNCTIONS = {(2, "get"): "fmi2GetFMUstate", (2, "set"): "fmi2SetFMUstate",
                    (3, "get"): "fmi3GetFMUState", (3, "set"): "fmi3SetFMUState"}


class Slave:
    """One instance of an FMU, stepped by the master.

    Life cycle: :meth:`setup` (parameters, initialisation at the start time), then
    :meth:`do_step` per communication step with :class:`InputPort`/:class:`OutputPort`
    around it, then :meth:`close`.

    Attributes
    ----------
    name : str
        instance name (used in messages)
    model : FMUModel
        the FMU it instantiates
    time : float
        current simulation time of the slave [s]
    messages : collections.deque of str
        the FMU's last log messages (at most 20)
    """

    def __init__(self, model: FMUModel, name: str, adapter_cls: type[Adapter], *,
                 logging_on: bool | None = None) -> None:
        setting, categories = fmu_log.fmu_log_setting()
        logging_on = setting if logging_on is None else logging_on
        self.model = model
        self.name = name
        self.time = 0.0
        self.messages: deque[str] = deque(maxlen=20)
        self._failed = False
        self._freed = False
        self._state: ctypes.c_void_p | None = None  # FMU state kept by save_state
        self._setters: dict[str, tuple] = {}  # set_value's bound calls, by variable
        self._saved_time = 0.0
        self._board = calls.BOARD
        self._codes: dict[str, int] = {}  # the board's code of each function (_code)
        prefix = "fmi2" if model.fmi_version == 2 else "fmi3"
        try:
            with self._board.calling(self._code(f"{prefix}Instantiate (loading the library)")):
                self._fmi = adapter_cls(model, name, self._log, logging_on)
        except Exception as err:  # fmpy: bare Exception when loading or instantiating fails
            raise FMUError(f"FMU {model.model_name!r} ({model.path}): cannot instantiate "
                           f"{name!r}: {err}{self._last_messages()}") from None
        self._do_step = self._fmi.do_step
        self._step_code = self._code(self._fmi.do_step_name)
        self._board_ints, self._board_time = self._board.ints, self._board.time
        self._log_categories = categories if logging_on else []
        if self._log_categories:
            self._set_debug_logging(self._log_categories)

    def _set_debug_logging(self, categories: list[str]) -> None:
        """Enable only these log categories (fmi2/fmi3SetDebugLogging): all debug logging
        off first, for FMUs that add the listed categories to those already on."""
        try:
            self._fmi.fmu.setDebugLogging(False, [])
            self._fmi.fmu.setDebugLogging(True, categories)
        except Exception as err:  # fmpy raises a bare Exception for a non-OK status
            self._failed = True
            messages = self._last_messages()
            self.close()
            raise FMUError(f"FMU {self.model.model_name!r} ({self.model.path}): "
                           f"SetDebugLogging({categories}) failed: {err}{messages}") from None

    @property
    def failed(self) -> bool:
        """Whether an FMI call of this instance returned an error (or fatal) status."""
        return self._failed

    # -- setup -----------------------------------------------------------------------

    def setup(self, *, start_time: float = 0.0, stop_time: float | None = None,
              parameters: Mapping[str, float | int | bool] | None = None) -> None:
        """Set parameters/start values and initialise the slave at ``start_time`` [s].

        Raises
        ------
        FMUError
            for an unknown variable or one that cannot be set before initialisation
        FMUCallError
            when the FMU rejects a value or fails to initialise
        """
        self.time = start_time
        parameters = self._whole_arrays(parameters or {})
        for name, value in parameters.items():
            self.set_value(name, value)
        self._board.time[0] = start_time
        for function, call in self._fmi.initialization(start_time, stop_time):
            if function.endswith("ExitInitializationMode"):
                self._set_in_initialization(parameters)
            self._checked_call(function, call)

    def reset(self) -> None:
        """Back to the state of a new instance (fmi2Reset / fmi3Reset), its ports kept
        bound: :meth:`setup` then starts another run on it.

        Raises
        ------
        FMUCallError
            when the FMU rejects the reset
        """
        self._free_state()
        self._state = None
        if hasattr(self._fmi, "_no_set_state"):  # as a new instance has it (save_state)
            self._fmi._no_set_state.value = True
        self.messages.clear()
        self.time = 0.0
        self._checked_call(self._fmi.reset_name, self._fmi.reset)
        if self._log_categories:  # as a new instance has them
            self._set_debug_logging(self._log_categories)

    def _set_in_initialization(self, parameters: Mapping[str, float | int | bool]) -> None:
        """Set the values again in Initialization Mode, where FMI allows it: some FMUs
        take start values only there (and reset them on entering it)."""
        for name, value in parameters.items():
            var = self.variable(name)
            if var.causality == "input" or (var.causality != "structuralParameter"
                                            and var.initial in (None, "exact")):
                self.set_value(name, value)

    def _whole_arrays(self, parameters: Mapping[str, object]) -> dict[str, object]:
        """``parameters`` with the elements ``a[i]`` of an FMI 3.0 array ``a`` gathered into
        the whole array (its other elements at their start values)."""
        out: dict[str, object] = {}
        for name, value in parameters.items():
            base, _, rest = name.partition("[")
            var = self.model.variables.get(base)
            if name in self.model.variables or var is None or not var.dimensions:
                out[name] = value
                continue
            if base not in out:
                md = next(v for v in self.model.description.modelVariables if v.name == base)
                out[base] = [float(x) for x in str(md.start).split()]
            out[base][int(rest.rstrip("]")) - 1] = float(value)  # type: ignore[index]
        return out

    def set_value(self, name: str, value: float | int | bool | Sequence[float]) -> None:
        """Set one variable (parameter or start value) by name, an FMI 3.0 array by the
        list of its values; not for the stepping loop."""
        var = self.variable(name)
        if not var.settable_before_initialization:
            raise FMUError(f"FMU {self.model.model_name!r}: {name!r} is {_a(var.causality)} "
                           f"({var.variability}, initial {var.initial or 'calculated'}) and "
                           "cannot be set")
        if var.dimensions:
            self._set_array(var, [float(x) for x in value])  # type: ignore[union-attr]
            return
        if name not in self._setters:  # bound once per instance (runs reuse instances)
            self._setters[name] = self._bind("set", [name], var.kind)
        call, function, buf = self._setters[name]
        buf[0] = value
        self._checked_call(function, call)

    def _set_array(self, var: Variable, values: list[float]) -> None:
        """fmi3SetFloat64 of an array variable (nValues = its size)."""
        function = "fmi3SetFloat64"
        f = getattr(self._fmi.fmu.dll, function)
        f.restype = ctypes.c_int
        vr = (ctypes.c_uint32 * 1)(var.valueReference)
        buf = (ctypes.c_double * len(values))(*values)
        with self._board.calling(self._code(function)):
            status = f(ctypes.c_void_p(self._fmi.fmu.component), vr, ctypes.c_size_t(1), buf,
                       ctypes.c_size_t(len(values)))
        self._check(status, function)

    def variable(self, name: str) -> Variable:
        """The FMU variable called ``name``; FMUError naming the FMU if there is none."""
        try:
            return self.model.variables[name]
        except KeyError:
            raise FMUError(f"FMU {self.model.model_name!r} has no variable {name!r}") from None

    def output_port(self, names: Sequence[str], *,
                    conversion: Conversion | None = None) -> OutputPort:
        """A port reading the output variables ``names`` (all of the same base type),
        converted by ``conversion`` (scale, offset) into the master's units."""
        return OutputPort(self, names, self._port_kind(names, "output"), conversion)

    def output_group(self, ports: Mapping[str, Sequence[str]], *,
                     conversions: Mapping[str, Conversion] | None = None) -> OutputGroup:
        """Output ports ``{port: [names]}`` read together (one get per base type)."""
        return OutputGroup(self, ports, conversions)

    def input_port(self, names: Sequence[str], *,
                   conversion: Conversion | None = None) -> InputPort:
        """A port writing the input variables ``names`` (Real/Float64), converted from
        the master's units by ``conversion`` (scale, offset)."""
        return InputPort(self, names, self._port_kind(names, "input"), conversion)

    def _port_kind(self, names: Sequence[str], causality: str) -> Kind:
        kinds = set()
        for name in names:
            var = self.variable(name)
            if var.causality != causality:
                raise FMUError(f"FMU {self.model.model_name!r}: {name!r} is "
                               f"{_a(var.causality)}, not {_a(causality)}")
            kinds.add(var.kind)
        if len(kinds) != 1 or kinds & {"string", "boolean"}:
            raise FMUError(f"FMU {self.model.model_name!r}: variables {list(names)} must all "
                           f"be Real or all Integer, found {sorted(kinds)}")
        return kinds.pop()

    def _bind(self, op: Literal["get", "set"], names: Sequence[str], kind: Kind):
        """(call, function name, numpy view of the value buffer) for one get/set."""
        vrs = [self.variable(n).valueReference for n in names]
        return self._fmi.bind(op, kind, vrs)

    # -- stepping --------------------------------------------------------------------

    def do_step(self, t: float, h: float) -> None:
        """Advance the slave from communication point ``t`` [s] by ``h`` [s] (doStep)."""
        board, board_time = self._board_ints, self._board_time
        board[0] = self._step_code  # the call in progress and its time (master.calls)
        board_time[0] = t
        status = self._do_step(t, h)
        board[0] = 0
        if status > 1:
            self._fail(self._fmi.do_step_name, status)
        self.time = board_time[0] = t + h

    # -- FMU state (canGetAndSetFMUstate) ---------------------------------------------

    def state_function(self, op: Literal["get", "set"]) -> str:
        """The name of the FMI function that gets or sets the FMU state."""
        return _STATE_FUNCTIONS[(self.model.fmi_version, op)]

    def prepare_state(self) -> ctypes.c_void_p:
        """The FMU state pointer that :meth:`save_state` fills (made on first use: FMI 3.0
        doSteps from then on allow the state to be set back)."""
        if self._state is None:
            self._state = ctypes.c_void_p()
            # FMI 3.0: doStep must allow the state to be set back (noSetFMUStatePriorTo...)
            if hasattr(self._fmi, "_no_set_state"):
                self._fmi._no_set_state.value = False
        return self._state

    def save_state(self) -> None:
        """Keep the FMU's state (fmi2GetFMUstate / fmi3GetFMUState; one snapshot, reused)."""
        name = self.state_function("get")
        state = self.prepare_state()
        self._saved_time = self.time
        self._check(self._call_state(name, ctypes.byref(state)), name)

    def restore_state(self) -> None:
        """Go back to the state kept by :meth:`save_state` (its time too)."""
        name = self.state_function("set")
        self._check(self._call_state(name, self._state), name)
        self.time = self._saved_time

    def _call_state(self, name: str, arg) -> int:
        lib = self._fmi.fmu.dll
        f = getattr(lib, name)
        f.restype = ctypes.c_int
        return int(f(ctypes.c_void_p(self._fmi.fmu.component), arg))

    def _free_state(self) -> None:
        if self._state is not None and self._state.value:
            name = "fmi2FreeFMUstate" if self.model.fmi_version == 2 else "fmi3FreeFMUState"
            self._call_state(name, ctypes.byref(self._state))

    # -- status and log --------------------------------------------------------------

    def _checked_call(self, function: str, call: Callable[[], int]) -> None:
        """``call()`` of FMI function ``function``, marked on the call board as in progress
        (as :meth:`~tdcim_cosim.master.calls.CallBoard.calling` marks a call, without a
        context manager: a run's set-up makes a few dozen), its status checked."""
        board = self._board_ints
        board[0] = self._code(function)
        try:
            status = call()
        finally:
            board[0] = 0
        self._check(status, function)

    def _check(self, status: int, function: str) -> None:
        if status > 1:
            self._fail(function, status)

    def _fail(self, function: str, status: int) -> None:
        """The one place a bad status becomes an exception (:class:`FMUCallError`)."""
        self._failed = True
        what = ("asked to terminate the simulation" if status == TERMINATED
                else f"returned {STATUS_NAMES.get(status, f'illegal status {status}')}")
        cause = f"{function} {what} at t = {self.time:.6g} s{self._last_messages()}"
        raise FMUCallError(f"FMU {self.model.model_name!r} (instance {self.name!r}): {cause}",
                           time=self.time, cause=f"FMU {self.name!r}: {cause}")

    def _code(self, function: str) -> int:
        """The call board's code of ``function`` of this slave (see master.calls), asked
        of the board once per function."""
        code = self._codes.get(function)
        if code is None:
            code = self._codes[function] = self._board.code(self.name, self.model.model_name,
                                                            function)
        return code

    def _log(self, status: int, category: bytes | None, message: bytes | None) -> None:
        text = (message or b"").decode("utf-8", "replace")
        cat = (category or b"").decode("utf-8", "replace")
        status_name = STATUS_NAMES.get(status, str(status))
        self.messages.append(f"[{status_name}] {cat}: {text}".rstrip())
        self._board.log(self.messages[-1])
        fmu_log.emit(self.name, status_name, cat, text)

    def _last_messages(self) -> str:
        if not self.messages:
            return ""
        return "; FMU log: " + " | ".join(list(self.messages)[-3:])

    # -- end -------------------------------------------------------------------------

    def close(self) -> None:
        """Terminate (unless the slave failed) and free the instance; safe to call twice."""
        if self._freed:
            return
        self._freed = True
        self._free_state()
        with self._board.calling(self._code("fmi2Terminate/fmi2FreeInstance"
                                            if self.model.fmi_version == 2 else
                                            "fmi3Terminate/fmi3FreeInstance")):
            self._fmi.close(terminate=not self._failed)

    def __repr__(self) -> str:
        return f"Slave({self.name!r} of {self.model!r}, t = {self.time})"


# ---------------------------------------------------------------------------------------
# FMI 2 / FMI 3 adapters: everything that differs between the two versions lives here.
