"""Experiment files: YAML validated at load time into typed, immutable objects.

An experiment is one plant and one reference trajectory, run once per controller in
``controllers`` so that the runs can be compared. Every check that can be made before
running is made by :func:`load_experiment` (unknown keys, types, files, controller
classes and parameters, trajectory parameters, sizes); errors are one line naming the
file and the key path, e.g. ``paper.yaml: controllers[1].params.Mbar: expected positive
finite values, got -1``.

A config chooses what code runs: ``class: "mypkg.ctrl:MyController"`` imports
``mypkg.ctrl`` (see :mod:`tdcim_cosim.controllers.registry`), and a trajectory ``type`` may name a
class registered in :data:`tdcim_cosim.experiment.trajectories.TRAJECTORIES`.

Example (all keys; defaults where marked)::

    name: paper_1dof_coulomb            # results go to results/<name>
    description: TDC vs TDCIM under Coulomb friction (paper Figs. 3b, 9b)
    plant:
      builtin: Link1DOF                 # or  fmu: path/to/model.fmu  (relative to this file)
      fmi_version: 2                    # built-ins only: 2 (default) or 3
      interface: auto                   # or co-simulation / model-exchange (fmu: only)
      strict: true                      # false: go on despite fmpy validation problems
      parameters:                       # FMU parameters / start values by name, in the
        tau_c: 5.0                      # FMU's units, or with a unit:
        # q0: {value: 90, unit: deg}
      ports:                            # default for built-ins; required with fmu:
        tau: [tau]                      # controller port -> FMU variables, one per joint
        q: [q]                          # an item: name, "name [unit]" or {name:, unit:}
        qd: [qd]                        # optional: else velocity from positions
        qdd: [qdd]                      # optional
        tau_f: [tau_f]                  # optional, recorded
        mode: [mode]                    # optional, recorded
      start: {q: [q_start], qd: [qd_start]}  # start-value parameters set from the
                                        # reference (default: q_start/qd_start if present)
      record: []                        # further FMU outputs to write to the CSV
      initial_state: from_reference     # default; or 'parameters' (FMU start values)
      initial_state_check: warning      # plant at t0 off the reference: warning or error
      inertia: null                     # M [kg.m2] for tune/stability when the plant
                                        # publishes no M(q): a number, the diagonal or n x n
      mass_matrix: null                 # or the FMU's n*n outputs holding M(q), row-major
      joint_types: null                 # [revolute, prismatic, ...]; default: prismatic
                                        # where q is in a unit of length, else revolute
    components:                         # further FMUs between controller and plant
      - name: drive
        builtin: Drive                  # or fmu: path; fmi_version, interface, strict
        parameters: {T_i: 0.0005, tau_max: 50.0}
        ports: {tau_cmd: [tau_cmd], tau: [tau]}
    connections:                        # added to (and replacing) the default wiring
      - plant.tau <- drive.tau          # ref -> ctrl, plant -> ctrl, ctrl.tau -> plant.tau
      - drive.tau_cmd <- ctrl.tau
    algorithm: gauss_seidel             # default; FMU -> FMU connections: the plant gets
                                        # the drive's output at t_k+1 (drive stepped
                                        # first); jacobi: at t_k (one step of delay)
    execution: auto                     # default: the loop in compiled code when every
                                        # part can run compiled (FMU co-simulation slaves,
                                        # built-in controllers), else Python; or native
                                        # (an error if it cannot) / python; same results
    loop_break: auto                    # a loop of FMU -> FMU connections (a motor that
                                        # needs the plant's speed) under gauss_seidel is
                                        # broken at one connection, fed at t_k: auto (the
                                        # one out of the plant), none (refuse loops) or
                                        # one of the connections, e.g. motor.w <- plant.qd;
                                        # iterate: broken as auto, then each step repeated
                                        # (FMU states set back) until the broken value
                                        # converges: no delay (canGetAndSetFMUstate needed)
    controllers:
      - {label: TDC, class: tdc, params: {Mbar: 1.0, KD: 20, KP: 100}}
      - {label: TDCIM, class: tdcim, params: {Mbar: 0.5}}
    trajectory: {type: paper_ramp, acceleration: 1.0, t_cross: 1.0}
    step: 0.001                         # L [s], default 1 ms
    start_time: 0.0                     # t0 [s], default 0
    duration: 2.0                       # [s]
    divergence:                         # a run stops as 'failed' beyond these (and on NaN)
      max_abs_error: 1.0                # |q_d - q| [rad], default 1 rad; null = off
      max_abs_q: null                   # |q| [rad]
      max_abs_qd: null                  # |qd| [rad/s]
      max_abs_tau: null                 # |tau| [N.m]
    outputs:
      plots: [error, torque]            # also: friction, tracking
      csv: true
      report: true
      record_every: 1                   # record every k-th step (and the last): long runs
                                        # in bounded memory; metrics from those points
    process:                            # how each run executes (docs/reliability.md)
      isolated: true                    # in a child process: an FMU crash, exit or hang
                                        # fails only its run (false: in this process)
      timeout: null                     # [s] wall clock per run; null = none
      call_timeout: 30                  # [s] one FMI call (doStep, get, ...); null = none
      memory: null                      # [MB] memory of a run; null = no limit
"""

from __future__ import annotations

import inspect
import math
import re
import types
import typing
from functools import cache
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    ValidationInfo,
    create_model,
    field_validator,
    model_serializer,
    model_validator,
)

from tdcim_cosim.controllers.registry import make_controller, resolve_controller
from tdcim_cosim.errors import ExperimentError, FMUError, UserError, short_repr
from tdcim_cosim.experiment.fmu_checks import check_component_variables, check_plant_variables
from tdcim_cosim.experiment.joints import joint_type_of
from tdcim_cosim.experiment.plants import BUILTIN_PLANTS, PORT_NAMES, joint_names
from tdcim_cosim.experiment.robots import PACKAGE_DATA, resolve_urdf
from tdcim_cosim.experiment.schema_errors import first_error, key_error, yaml_message
from tdcim_cosim.experiment.trajectories import Trajectory, trajectory_class
from tdcim_cosim.experiment.urdf import Chain
from tdcim_cosim.experiment.urdfmodel import ArmOptions, model_identifier
from tdcim_cosim.experiment.urdfplant import arm_options, cached_chain, locked_joints
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.paths import in_folder, shipped_experiment

Interface = Literal["auto", "co-simulation", "model-exchange"]
URDF_RECORD = ("x", "y", "z")
"""Outputs of a URDF plant written to the CSV by default (the tip position)."""

RESERVED_ELEMENTS = ("plant", "ctrl", "ref")
"""Element names of the default system (see
:func:`tdcim_cosim.experiment.runner.describe_system`)."""

_NAME_WITH_UNIT = re.compile(r"^(.*\S)\s+\[([^\[\]]+)\]$")

PlotName = Literal["error", "torque", "friction", "tracking", "joints", "xy"]


_fail = key_error


def _base_dir(info: ValidationInfo) -> Path:
    return Path((info.context or {}).get("base_dir") or Path.cwd())


PositiveFinite = Annotated[float, Field(gt=0, allow_inf_nan=False)]
"""A positive, finite float (``.inf`` and ``.nan`` refused)."""


def _numeric(annotation: Any) -> bool:
    """Whether a field of this annotation takes numbers (int, float, possibly optional)."""
    if annotation in (int, float):
        return True
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return _numeric(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        return any(_numeric(a) for a in typing.get_args(annotation))
    return False


def refuse_booleans(value: Any, info: ValidationInfo, annotation: Any) -> Any:
    """A validator's body: ValueError for true/false given where a number is expected
    (pydantic would read them as 1 and 0)."""
    if isinstance(value, bool) and _numeric(annotation):
        raise ValueError(f"expected a number, got {str(value).lower()}")
    return value


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    @field_validator("*", mode="before")
    @classmethod
    def _no_booleans(cls, value: Any, info: ValidationInfo) -> Any:
        return refuse_booleans(value, info, cls.model_fields[info.field_name].annotation)


class PortVariable(_Strict):
    """An FMU variable in a port mapping, with the unit its values are in.

    Written ``angle``, ``"angle [deg]"`` or ``{name: angle, unit: deg}``; without a unit
    the FMU's declared unit is used. ``gain`` and ``offset`` scale the value on its way,
    after the unit conversion (in SI): into an input the FMU gets ``gain * x + offset``
    (``{name: f, gain: -1}`` for a plant that takes the reaction torque), from an output
    the master gets ``gain * y + offset``.
    """

    name: str = Field(min_length=1)
    unit: str | None = None
    gain: float = 1.0
    offset: float = 0.0

    @model_validator(mode="before")
    @classmethod
    def _from_string(cls, value: Any) -> Any:
        if isinstance(value, str):
            m = _NAME_WITH_UNIT.match(value)
            return {"name": m[1], "unit": m[2]} if m else {"name": value}
        return value

    @field_validator("gain", "offset")
    @classmethod
    def _finite(cls, value: float, info: ValidationInfo) -> float:
        if not math.isfinite(value) or (info.field_name == "gain" and value == 0.0):
            what = "a finite nonzero number" if info.field_name == "gain" else "a finite number"
            raise ValueError(f"{info.field_name}: expected {what}, got {value!r}")
        return value

    @model_serializer
    def _dump(self) -> str | dict[str, Any]:
        extra = {k: v for k, v in (("gain", self.gain), ("offset", self.offset))
                 if v != (1.0 if k == "gain" else 0.0)}
        if self.unit is None and not extra:
            return self.name
        return {"name": self.name, **({"unit": self.unit} if self.unit else {}), **extra}

    @property
    def scaling(self) -> tuple[float, float]:
        """(gain, offset) applied after the unit conversion."""
        return self.gain, self.offset

    @classmethod
    def __get_pydantic_json_schema__(cls, core_schema: Any, handler: Any) -> dict[str, Any]:
        """JSON Schema: the mapping form, or a string ``name`` / ``"name [unit]"``."""
        return {"anyOf": [{"type": "string", "minLength": 1}, handler(core_schema)]}


def _names(variables: list[PortVariable]) -> list[str]:
    return [v.name for v in variables]


class Ports(_Strict):
    """Controller ports of the plant -> FMU variables, one per joint."""

    tau: list[PortVariable] = Field(min_length=1)
    q: list[PortVariable] = Field(min_length=1)
    qd: list[PortVariable] | None = None
    qdd: list[PortVariable] | None = None
    tau_f: list[PortVariable] | None = None
    mode: list[PortVariable] | None = None

    @model_validator(mode="after")
    def _same_lengths(self, info: ValidationInfo) -> Ports:
        for port, names in self.mapping().items():
            if len(names) != self.n:
                raise _fail(info, f"plant.ports.{port}", f"expected {self.n} variable names "
                            f"(one per joint, as tau), got {len(names)}")
        return self

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.tau)

    def mapping(self) -> dict[str, list[str]]:
        """The ports that are mapped: port -> FMU variable names."""
        return {p: _names(getattr(self, p)) for p in PORT_NAMES if getattr(self, p) is not None}

    def units(self) -> dict[str, list[str | None]]:
        """Port -> unit stated for each variable (None: the FMU's)."""
        return {p: [v.unit for v in getattr(self, p)] for p in PORT_NAMES
                if getattr(self, p) is not None}

    def scaling(self) -> dict[str, list[tuple[float, float]]]:
        """Port -> (gain, offset) of each variable (see :class:`PortVariable`)."""
        return {p: [v.scaling for v in getattr(self, p)] for p in PORT_NAMES
                if getattr(self, p) is not None}


class StartValues(_Strict):
    """Start-value parameters of the plant set from the reference at t0 (SI converted to
    the parameters' units)."""

    q: list[PortVariable] | None = None
    qd: list[PortVariable] | None = None


def _check_parameters(value: dict[str, Any], info: ValidationInfo, where: str
                      ) -> dict[str, Any]:
    for name, v in value.items():
        if isinstance(v, dict):
            ok = (set(v) == {"value", "unit"} and isinstance(v["unit"], str)
                  and isinstance(v["value"], (int, float)) and not isinstance(v["value"], bool))
            if ok:
                continue
        elif isinstance(v, (int, float, bool)):
            continue
        elif isinstance(v, list) and v and all(isinstance(x, (int, float))
                                               and not isinstance(x, bool) for x in v):
            continue  # an FMI 3.0 array parameter, in the FMU's unit
        raise _fail(info, f"{where}.parameters.{name}", "expected a number, true/false, a "
                    f"list of numbers (an FMI 3.0 array) or {{value: <number>, unit: <unit>}}"
                    f", got {short_repr(v)}")
    return value


def parameter_items(parameters: dict[str, Any]) -> list[tuple[str, float | int | bool,
                                                             str | None]]:
    """(name, value, unit or None) of each parameter of a plant or component section."""
    return [(n, v["value"], v["unit"]) if isinstance(v, dict) else (n, v, None)
            for n, v in parameters.items()]


def parameters_text(parameters: dict[str, Any]) -> str:
    """``tau_c = 5, tau_s = 5000 mN.m``: the parameters of a section as a user wrote them."""
    def text(value) -> str:
        if isinstance(value, bool):
            return str(value).lower()
        if isinstance(value, list):
            return f"[{', '.join(f'{x:g}' for x in value)}]"
        return f"{value:g}"

    return ", ".join(f"{name} = {text(value)}{f' {unit}' if unit else ''}"
                     for name, value, unit in parameter_items(parameters))


def _fmu_path(value: Path | None, info: ValidationInfo, where: str) -> Path | None:
    if value is None:
        return None
    path = in_folder(value, _base_dir(info))
    if not path.is_file():
        raise _fail(info, f"{where}.fmu", f"no such FMU file {str(path)!r}")
    return path


def _load_fmu(path: Path, interface: str, strict: bool, info: ValidationInfo, where: str):
    try:
        return FMUModel(path, interface=interface, strict=strict)
    except FMUError as err:
        raise _fail(info, f"{where}.fmu", str(err)) from None


@cache
def _builtin_ports(builtin: str) -> Ports:
    """The default ports of a built-in plant (made once: a run asks for them often)."""
    return Ports(**BUILTIN_PLANTS[builtin].ports())


class Plant(_Strict):
    """The plant FMU: a built-in one, an FMU file, or one generated from a URDF
    (``urdf`` with ``base``, ``tip``, ``locked``, ``joints``: see
    :mod:`tdcim_cosim.experiment.urdfplant`)."""

    builtin: str | None = None
    fmu: Path | None = None
    urdf: str | None = None
    base: str | None = None
    tip: str | None = None
    locked: dict[str, float] | None = None
    joints: dict[str, dict[str, float]] | None = None
    ssp: Path | None = None  # the SSP package the plant came from (fmu: its plant FMU)
    fmi_version: Literal[2, 3] | None = None
    interface: Interface = "auto"
    strict: bool = True
    parameters: dict[str, Any] = Field(default_factory=dict)
    ports: Ports | None = None
    start: StartValues | None = None
    record: list[str] | None = None
    initial_state: Literal["from_reference", "parameters"] = "from_reference"
    initial_state_check: Literal["warning", "error"] = "warning"
    inertia: float | list[float] | list[list[float]] | None = None
    mass_matrix: list[str] | None = None
    joint_types: list[Literal["revolute", "prismatic"]] | None = None
    _inferred_joints: tuple[str, ...] | None = PrivateAttr(default=None)

    @field_validator("parameters")
    @classmethod
    def _numbers(cls, value: dict[str, Any], info: ValidationInfo) -> dict[str, Any]:
        return _check_parameters(value, info, "plant")

    @field_validator("builtin")
    @classmethod
    def _known_builtin(cls, value: str | None, info: ValidationInfo) -> str | None:
        if value is not None and value not in BUILTIN_PLANTS:
            raise _fail(info, "plant.builtin", f"unknown built-in plant {value!r}; expected "
                        f"one of {sorted(BUILTIN_PLANTS)}")
        return value

    @field_validator("fmu")
    @classmethod
    def _fmu_file(cls, value: Path | None, info: ValidationInfo) -> Path | None:
        return _fmu_path(value, info, "plant")

    @field_validator("urdf")
    @classmethod
    def _urdf_file(cls, value: str | None, info: ValidationInfo) -> str | None:
        if value is None:
            return None
        try:
            resolve_urdf(value, _base_dir(info))
        except UserError as err:
            raise _fail(info, "plant.urdf", str(err)) from None
        return value if value.partition(":")[0] in PACKAGE_DATA else str(
            in_folder(value, _base_dir(info)))

    @model_validator(mode="after")
    def _one_source(self, info: ValidationInfo) -> Plant:
        if sum(x is not None for x in (self.builtin, self.fmu, self.urdf)) != 1:
            raise _fail(info, "plant", "expected exactly one of 'builtin' (one of "
                        f"{sorted(BUILTIN_PLANTS)}), 'fmu' (a path) or 'urdf' (a path or "
                        "<package>:<path>)")
        if self.urdf is None:
            for key in ("base", "tip", "locked", "joints"):
                if getattr(self, key) is not None:
                    raise _fail(info, f"plant.{key}", "only with 'urdf'")
        else:
            self._check_urdf(info)
        if self.fmu is not None and self.fmi_version is not None:
            raise _fail(info, "plant.fmi_version", "only for built-in and URDF plants; an "
                        "FMU file has its own FMI version")
        if self.fmu is not None and self.ports is None:
            raise _fail(info, "plant.ports", "required with 'fmu': map at least tau and q "
                        "to FMU variables, e.g. {tau: [torque], q: [angle]}")
        if self.initial_state == "from_reference":
            start = set(self.start_names[0] + self.start_names[1])
            for name in self.parameters:
                if name.split("[")[0] in ("q_start", "qd_start") or name in start:
                    raise _fail(info, f"plant.parameters.{name}", "conflicts with "
                                "'initial_state: from_reference'; set 'initial_state: "
                                "parameters' to give the initial state yourself")
        if self.inertia is not None:
            self._check_inertia(info)
        if self.joint_types is not None and len(self.joint_types) != self.n:
            raise _fail(info, "plant.joint_types", f"expected {self.n} joint types (revolute "
                        f"or prismatic), got {len(self.joint_types)}")
        if self.fmu is not None:
            model = _load_fmu(self.fmu, self.interface, self.strict, info, "plant")
            source = (info.context or {}).get("source")
            check_plant_variables(self, model.variables, source=source)
            self._inferred_joints = _joint_types(self, model)
        elif self.interface != "auto" or not self.strict:
            raise _fail(info, "plant.interface" if self.interface != "auto" else
                        "plant.strict", "only for an FMU file ('fmu:'); built-in plants "
                        "are co-simulation FMUs that pass validation")
        return self

    def _check_inertia(self, info: ValidationInfo) -> None:
        try:
            M = self.inertia_matrix
        except ValueError:
            M = None
        if M is None or not (np.all(np.isfinite(M)) and np.all(np.diagonal(M) > 0)):
            n = self.n
            raise _fail(info, "plant.inertia", f"expected a positive number, {n} numbers "
                        f"(the diagonal) or a {n} x {n} matrix [kg.m2], got {self.inertia!r}")

    @property
    def inertia_matrix(self) -> np.ndarray | None:
        """``inertia`` as an n x n matrix [kg.m2] (a number or list: the diagonal)."""
        if self.inertia is None:
            return None
        M = np.asarray(self.inertia, dtype=float)
        n = self.n
        if M.ndim == 0 or M.shape == (n,):
            return np.diag(np.broadcast_to(M, (n,)))
        if M.shape != (n, n):
            raise ValueError(f"inertia of shape {M.shape}")
        return M

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """``revolute`` or ``prismatic`` per joint: ``joint_types`` if given, else a URDF
        plant's joints (continuous as revolute), else prismatic where the FMU's q variable
        is in a unit of length (m, mm), else revolute."""
        if self.joint_types is not None:
            return tuple(self.joint_types)
        return self._inferred_joints or ("revolute",) * self.n

    def _check_urdf(self, info: ValidationInfo) -> None:
        try:
            self.arm_options()
        except UserError as err:
            raise _fail(info, "plant.urdf", str(err)) from None
        kinds = tuple(j.kind for j in self.chain().joints)
        if self.joint_types is not None and tuple(self.joint_types) != kinds:
            raise _fail(info, "plant.joint_types", f"{list(self.joint_types)} contradicts the "
                        f"URDF's joints {list(kinds)}; leave it out for a URDF plant")
        self._inferred_joints = kinds  # per-joint units: rad, N.m or m, N

    def chain(self) -> Chain:
        """The serial chain of a URDF plant (read once per file and settings)."""
        locked = locked_joints(self.locked, "plant.locked")
        return cached_chain(str(resolve_urdf(self.urdf)), self.base, self.tip, locked)

    def arm_options(self) -> ArmOptions:
        """Start values of a URDF plant's FMU parameters (``joints``)."""
        return arm_options({"joints": self.joints}, self.chain(), "plant")

    @property
    def start_names(self) -> tuple[list[str], list[str]]:
        """FMU names of the start angle and velocity parameters (``start``; default
        q_start/qd_start of a built-in or of an FMU that has them)."""
        if self.start is None:
            return joint_names("q_start", self.n), joint_names("qd_start", self.n)
        return _names(self.start.q or []), _names(self.start.qd or [])

    @property
    def start_units(self) -> tuple[list[str | None], list[str | None]]:
        """Units stated for the start parameters (None: the FMU's)."""
        if self.start is None:
            return [None] * self.n, [None] * self.n
        return ([v.unit for v in self.start.q or []], [v.unit for v in self.start.qd or []])

    @property
    def port_map(self) -> Ports:
        """The ports in use (the built-in defaults unless ``ports`` is given)."""
        if self.ports is not None:
            return self.ports
        if self.urdf is not None:
            n = self.chain().n
            return Ports(**{port: joint_names(port, n) for port in PORT_NAMES})
        return _builtin_ports(self.builtin)

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.port_map.n

    @property
    def recorded_outputs(self) -> list[str]:
        """Further FMU outputs written to the CSV."""
        if self.record is not None:
            return self.record
        if self.urdf is not None:
            return list(URDF_RECORD)
        return BUILTIN_PLANTS[self.builtin].record if self.builtin else []

    @property
    def version(self) -> int:
        """FMI version asked for a built-in plant (2 unless given)."""
        return self.fmi_version or 2

    @property
    def label(self) -> str:
        """Short name: the built-in's name, the URDF model's or the FMU file's name."""
        if self.urdf is not None:
            return model_identifier(self.chain(), self.arm_options())
        return self.builtin or self.fmu.name


class Component(_Strict):
    """A further FMU of the system (a drive between controller and plant, a sensor)."""

    name: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")
    builtin: str | None = None
    fmu: Path | None = None
    fmi_version: Literal[2, 3] | None = None
    interface: Interface = "auto"
    strict: bool = True
    parameters: dict[str, Any] = Field(default_factory=dict)
    ports: dict[str, list[PortVariable]] = Field(min_length=1)

    @field_validator("fmu")
    @classmethod
    def _fmu_file(cls, value: Path | None, info: ValidationInfo) -> Path | None:
        return _fmu_path(value, info, "components[]")

    @model_validator(mode="after")
    def _one_source(self, info: ValidationInfo) -> Component:
        where = f"components[{self.name}]"
        _check_parameters(self.parameters, info, where)
        if self.name in RESERVED_ELEMENTS:
            raise _fail(info, f"{where}.name", f"{self.name!r} is reserved "
                        f"({', '.join(RESERVED_ELEMENTS)} are the default elements)")
        if (self.builtin is None) == (self.fmu is None):
            raise _fail(info, where, "expected exactly one of 'builtin' (one of "
                        f"{list(_builtin_fmus())}) or 'fmu' (a path)")
        if self.builtin is not None and self.builtin not in _builtin_fmus():
            raise _fail(info, f"{where}.builtin", f"unknown built-in FMU {self.builtin!r}; "
                        f"expected one of {list(_builtin_fmus())}")
        if self.fmu is not None:
            model = _load_fmu(self.fmu, self.interface, self.strict, info, where)
            source = (info.context or {}).get("source")
            check_component_variables(self, model.variables, source=source)
        return self

    @property
    def version(self) -> int:
        """FMI version asked for a built-in (2 unless given)."""
        return self.fmi_version or 2

    def mapping(self) -> dict[str, list[str]]:
        """Port -> FMU variable names."""
        return {p: _names(v) for p, v in self.ports.items()}

    def units(self) -> dict[str, list[str | None]]:
        """Port -> unit stated for each variable (None: the FMU's)."""
        return {p: [x.unit for x in v] for p, v in self.ports.items()}

    def scaling(self) -> dict[str, list[tuple[float, float]]]:
        """Port -> (gain, offset) of each variable (see :class:`PortVariable`)."""
        return {p: [x.scaling for x in v] for p, v in self.ports.items()}


def _joint_types(plant: Plant, model: FMUModel) -> tuple[str, ...]:
    """Joint types from the units of the q variables (stated in the mapping, else the
    FMU's)."""
    items = plant.port_map.q
    units = [model.units.resolve(v.unit or model.variables[v.name].unit) for v in items]
    return tuple(joint_type_of(u) for u in units)


def _builtin_fmus() -> tuple[str, ...]:
    from tdcim_cosim.experiment.fmubuild import BUILTIN_FMUS

    return BUILTIN_FMUS


class ControllerSpec(_Strict):
    """One run: a labelled controller with its parameters — a Python class, the built-in
    controller FMU of that class (``fmu: builtin``), or a controller FMU file (``fmu:
    path``, whose ``params`` are FMU parameters by name)."""

    label: str = Field(min_length=1)
    class_: str | None = Field(default=None, alias="class", min_length=1)
    params: dict[str, Any] = Field(default_factory=dict)
    fmu: str | None = Field(default=None, min_length=1)
    fmi_version: Literal[2, 3] | None = None
    strict: bool = True
    ports: dict[str, list[PortVariable]] | None = None
    feedthrough: bool = True  # a controller FMU: tau at t_k from the inputs at t_k

    @field_validator("fmu")
    @classmethod
    def _fmu_file(cls, value: str | None, info: ValidationInfo) -> str | None:
        if value is None or value == "builtin":
            return value
        return str(_fmu_path(Path(value), info, "controllers[]"))

    def make(self, n: int):
        """A fresh instance of the Python controller for n joints (with ``fmu: builtin``:
        the one whose parameters the FMU gets)."""
        if self.class_ is None:
            raise ValueError(f"controller {self.label!r} is an FMU ({self.fmu}), not a class")
        return make_controller(self.class_, dict(self.params), n=n)

    @property
    def builtin_fmu(self) -> bool:
        """The built-in controller FMU of ``class`` (``fmu: builtin``)."""
        return self.fmu == "builtin"

    @property
    def fmu_file(self) -> Path | None:
        """A controller FMU file (``fmu: path``, made absolute at load time)."""
        return None if self.fmu is None or self.builtin_fmu else Path(self.fmu)

    @property
    def version(self) -> int:
        """FMI version asked for the built-in controller FMU (2 unless given)."""
        return self.fmi_version or 2

    @property
    def kind(self) -> str:
        """What runs, for reports: the class spec, ``tdcim (FMU, FMI 3)``, or the file name."""
        if self.builtin_fmu:
            return f"{self.class_} (FMU, FMI {self.version})"
        return self.class_ if self.fmu is None else f"FMU {Path(self.fmu).name}"


class TrajectorySpec(BaseModel):
    """``type`` (a key of TRAJECTORIES) and the keyword parameters of that class."""

    model_config = ConfigDict(extra="allow", frozen=True)
    type: str

    @property
    def params(self) -> dict[str, Any]:
        """The parameters (file names already made absolute)."""
        return dict(self.__pydantic_extra__ or {})

    def build(self) -> Trajectory:
        """A new trajectory object."""
        return trajectory_class(self.type)(**self.params)


class Divergence(_Strict):
    """Bounds beyond which a run is stopped and marked failed (NaN/Inf always stops it)."""

    max_abs_error: PositiveFinite | None = 1.0
    max_abs_q: PositiveFinite | None = None
    max_abs_qd: PositiveFinite | None = None
    max_abs_tau: PositiveFinite | None = None


class Outputs(_Strict):
    """What :func:`tdcim_cosim.experiment.runner.run_experiment` writes besides summary.json."""

    plots: list[PlotName] = Field(default_factory=lambda: ["error", "torque"])
    csv: bool = True
    mat: bool = False  # <label>.mat per run (MATLAB 5 format, scipy.io.savemat)
    report: bool = True
    record_every: int = Field(1, ge=1)


class Process(_Strict):
    """How each run executes (docs/reliability.md): in a child process by default, so
    that an FMU crash or hang fails only that run; limits end a run as failed."""

    isolated: bool = True
    reuse_instances: Literal["auto", "always", "never"] = "auto"
    timeout: PositiveFinite | None = None
    call_timeout: PositiveFinite | None = 30.0
    memory: PositiveFinite | None = None


class Experiment(_Strict):
    """A validated experiment (see the module docstring for the YAML form)."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
    description: str = ""
    plant: Plant
    controllers: list[ControllerSpec] = Field(min_length=1)
    trajectory: TrajectorySpec
    step: PositiveFinite = 1e-3
    start_time: float = 0.0
    duration: PositiveFinite
    divergence: Divergence = Field(default_factory=Divergence)
    outputs: Outputs = Field(default_factory=Outputs)
    process: Process = Field(default_factory=Process)
    # Validated by tdcim_cosim.sweep.spec when the experiment is swept; ignored by `run`.
    sweep: dict[str, Any] | None = None
    components: list[Component] = Field(default_factory=list)
    connections: list[str] = Field(default_factory=list)
    algorithm: Literal["gauss_seidel", "jacobi"] = "gauss_seidel"
    execution: Literal["auto", "native", "python"] = "auto"
    loop_break: str = "auto"
    _source: Path | None = PrivateAttr(default=None)

    @property
    def source(self) -> Path | None:
        """The YAML file it was loaded from."""
        return self._source

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, source: str | Path | None = None
                  ) -> Experiment:
        """Validate an experiment given as a dict of the YAML form (as
        :func:`experiment_from_dict`; ``source`` for messages and relative paths)."""
        return experiment_from_dict(data, source=source)

    @property
    def n_steps(self) -> int:
        """Number of communication steps: duration / step."""
        return int(round(self.duration / self.step))

    @model_validator(mode="after")
    def _consistent(self, info: ValidationInfo) -> Experiment:
        if abs(self.n_steps * self.step - self.duration) > 1e-9 * self.duration:
            raise _fail(info, "duration", f"{self.duration} s is not a whole number of steps "
                        f"of {self.step} s")
        labels = [c.label for c in self.controllers]
        for i, label in enumerate(labels):
            if labels.index(label) != i:
                raise _fail(info, f"controllers[{i}].label", f"{label!r} is used twice")
        for i, spec in enumerate(self.controllers):
            _check_controller(spec, i, self.plant, info)
            period = spec.params.get("period")
            if spec.builtin_fmu and period is not None and period != self.step:
                raise _fail(info, f"controllers[{i}].params.period", f"{period} s: a "
                            f"controller FMU samples at every communication step "
                            f"({self.step} s); leave period out")
        trajectory = _check_trajectory(self.trajectory, info)
        if trajectory.n != self.plant.n:
            raise _fail(info, "trajectory", f"gives {trajectory.n} joint(s), the plant has "
                        f"{self.plant.n}")
        _check_wiring(self, info)
        return self

    @field_validator("trajectory", mode="after")
    @classmethod
    def _trajectory_paths(cls, spec: TrajectorySpec, info: ValidationInfo) -> TrajectorySpec:
        try:
            klass = trajectory_class(spec.type)
        except ValueError as err:
            raise _fail(info, "trajectory.type", str(err)) from None
        params = spec.params
        for name in getattr(klass, "path_parameters", ()):
            if isinstance(params.get(name), str):
                params[name] = str(in_folder(params[name], _base_dir(info)))
        return TrajectorySpec(type=spec.type, **params)


def _check_wiring(experiment: Experiment, info: ValidationInfo) -> None:
    """Component names unique, connections well-formed between known elements (ports,
    directions and units are checked when the system is built)."""
    from tdcim_cosim.master.system import Connection, SystemDescriptionError

    names = [c.name for c in experiment.components]
    for i, name in enumerate(names):
        if names.index(name) != i:
            raise _fail(info, f"components[{i}].name", f"{name!r} is used twice")
    elements = {*RESERVED_ELEMENTS, *names}
    targets: list[str] = []
    for i, text in enumerate(experiment.connections):
        try:
            c = Connection.parse(text)
        except SystemDescriptionError as err:
            raise _fail(info, f"connections[{i}]", str(err)) from None
        for ref in (c.target, c.source):
            if ref.element not in elements:
                raise _fail(info, f"connections[{i}]", f"{text!r}: no element "
                            f"{ref.element!r}; elements: {', '.join(sorted(elements))}")
        if str(c.target) in targets:
            raise _fail(info, f"connections[{i}]", f"{text!r}: {c.target} is already "
                        "connected")
        targets.append(str(c.target))
    if experiment.loop_break not in ("auto", "none", "iterate"):
        try:
            named = Connection.parse(experiment.loop_break)
        except SystemDescriptionError as err:
            raise _fail(info, "loop_break",
                        f"expected auto, iterate, none or a connection: {err}") from None
        if named not in [Connection.parse(t) for t in experiment.connections]:
            raise _fail(info, "loop_break", f"{experiment.loop_break!r} is not one of the "
                        f"connections {experiment.connections}")


def _check_controller(spec: ControllerSpec, i: int, plant: Plant, info: ValidationInfo) -> None:
    where = f"controllers[{i}]"
    from tdcim_cosim.experiment.controller_slaves import check_controller_fmu

    check_controller_fmu(spec, plant, info, where)
    if spec.class_ is None:
        return
    try:
        resolve_controller(spec.class_, search=(_base_dir(info),))
    except ValueError as err:
        raise _fail(info, f"{where}.class", str(err)) from None
    if "n" in spec.params:
        raise _fail(info, f"{where}.params.n", "the number of joints is set by the plant")
    klass = resolve_controller(spec.class_, search=(_base_dir(info),))
    for name, value in spec.params.items():
        if _boolean_for_number(value, _controller_hints(klass).get(name)):
            raise _fail(info, f"{where}.params.{name}", f"expected a number, got "
                        f"{str(value).lower()}" if isinstance(value, bool)
                        else "expected numbers, got true/false in the list")
    try:
        controller = spec.make(plant.n)
    except ValueError as err:
        path = _param_path(str(err), spec.params)
        raise _fail(info, f"{where}.params{path}", _unprefixed(str(err), path)) from None
    except Exception as err:  # noqa: BLE001 -- a user class's constructor may raise anything
        raise _fail(info, f"{where}.class", f"the constructor of {spec.class_!r} raised "
                    f"{type(err).__name__}: {short_repr(str(err))[1:-1]}") from None
    if getattr(controller, "acceleration", None) == "plant" and plant.port_map.qdd is None:
        raise _fail(info, f"{where}.params.acceleration", "'plant' needs the plant port "
                    "'qdd' (map it in plant.ports)")


@cache
def _controller_hints(klass: type) -> dict[str, Any]:
    """Type hint of each keyword parameter of a controller class and its base classes
    (a subclass's own hint first; ``{}`` where the hints cannot be resolved)."""
    hints: dict[str, Any] = {}
    for base in klass.__mro__:
        if base is object:
            continue
        try:
            found = typing.get_type_hints(base.__init__)
        except Exception:  # noqa: BLE001 -- a user class's annotations may not resolve
            continue
        for name, hint in found.items():
            hints.setdefault(name, hint)
    return hints


def _boolean_for_number(value: Any, annotation: Any) -> bool:
    """Whether ``value`` is true/false (or a list holding one) where ``annotation`` takes
    numbers (``float``, ``float | list[float]``)."""
    if annotation is None or not _numeric(annotation):
        return False
    if isinstance(value, bool):
        return True
    return isinstance(value, list) and any(isinstance(v, bool) for v in value)


def _param_path(message: str, params: dict[str, Any]) -> str:
    """``.name`` of the parameter a controller's error message is about, if it names one."""
    m = re.match(r"^(\w+):", message) or re.search(r"argument:? '(\w+)'", message)
    return f".{m[1]}" if m and (m[1] in params or "unexpected" in message) else ""


def _check_trajectory(spec: TrajectorySpec, info: ValidationInfo) -> Trajectory:
    klass = trajectory_class(spec.type)
    model = _signature_model(klass)
    try:
        params = model.model_validate(spec.params).model_dump(exclude_unset=True)
    except ValidationError as err:
        path, message = first_error(err, model)
        raise _fail(info, f"trajectory.{path}", message) from None
    try:
        return klass(**params)
    except ValueError as err:
        path = _param_path(str(err), params)
        raise _fail(info, f"trajectory{path}", _unprefixed(str(err), path)) from None


def _unprefixed(message: str, path: str) -> str:
    """The message without a leading ``name: `` that repeats the key path's last part."""
    return message.removeprefix(f"{path[1:]}: ") if path else message


@cache
def _signature_model(klass: type) -> type[BaseModel]:
    """A pydantic model of the keyword parameters of ``klass.__init__`` (from type hints)."""
    hints = typing.get_type_hints(klass.__init__)
    fields: dict[str, Any] = {}
    for p in inspect.signature(klass.__init__).parameters.values():
        if p.name == "self" or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        default = ... if p.default is p.empty else p.default
        fields[p.name] = (hints.get(p.name, Any), default)
    annotations = {name: f[0] for name, f in fields.items()}

    def no_booleans(cls, value: Any, info: ValidationInfo) -> Any:
        return refuse_booleans(value, info, annotations[info.field_name])

    return create_model(f"{klass.__name__}Parameters",
                        __config__=ConfigDict(extra="forbid", arbitrary_types_allowed=True),
                        __validators__={"_no_booleans": field_validator("*", mode="before")(
                            no_booleans)}, **fields)


# -- loading and error messages ----------------------------------------------------------


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads 1e-3 (no dot) as a float, as YAML 1.2 does."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_experiment(path: str | Path) -> Experiment:
    """Read and validate an experiment file.

    Parameters
    ----------
    path : path-like
        the YAML file; relative paths in it are taken from its folder, ``~`` is the
        home folder (:func:`tdcim_cosim.paths.in_folder`). A shipped experiment can be
        named without its folder (``paper_1dof_coulomb``, or
        ``experiments/paper_1dof_coulomb.yaml`` where no such file is):
        :func:`tdcim_cosim.paths.shipped_experiment`

    Raises
    ------
    ExperimentError
        one line naming the file, the key path and what was expected
    """
    path = shipped_experiment(path) or Path(path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ExperimentError(f"{path}: expected a mapping of keys (name, plant, controllers, "
                              "trajectory, duration, ...) at the top level")
    return experiment_from_dict(data, source=path)


MAX_FILE_BYTES = 16 * 1024**2
"""Largest experiment file read [bytes]."""
MAX_VALUES = 200_000
"""Largest number of values (scalars, lists, mappings) of a document once its YAML aliases
are expanded: a few thousand in a real experiment; an alias bomb reaches billions."""


def read_yaml(path: Path) -> Any:
    """The YAML document of ``path``, read with bounded time and memory.

    Raises
    ------
    ExperimentError
        the file cannot be read, is larger than :data:`MAX_FILE_BYTES`, is not UTF-8, is
        not valid YAML, or expands (through aliases) to more than :data:`MAX_VALUES`
        values or into itself
    """
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ExperimentError(f"{path}: the file has {size / 1024**2:.0f} MB; an "
                                  f"experiment file has at most {MAX_FILE_BYTES // 1024**2} MB")
        text = path.read_bytes().decode("utf-8")
    except OSError as err:
        raise ExperimentError(f"{path}: cannot read: {err.strerror}") from None
    except UnicodeDecodeError as err:
        line = path.read_bytes()[:err.start].count(b"\n") + 1
        raise ExperimentError(f"{path}: not UTF-8 text (byte {err.object[err.start]:#04x} "
                              f"at line {line}); save the file as UTF-8") from None
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 -- a SafeLoader subclass
    except yaml.YAMLError as err:
        raise ExperimentError(f"{path}: {yaml_message(err)}") from None
    except RecursionError:
        raise ExperimentError(f"{path}: the document is nested too deeply") from None
    _check_expanded_size(data, path)
    return data


def _check_expanded_size(data: Any, path: Path) -> None:
    """Refuse a document whose aliases expand to more than MAX_VALUES values (counted
    once per shared object, so in time linear in the document) or into itself."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(x: Any) -> int:
        if not isinstance(x, (dict, list)):
            return 1
        if id(x) in sizes:
            return sizes[id(x)]
        if id(x) in active:
            raise ExperimentError(f"{path}: a YAML alias refers to a value that contains it "
                                  "(the document would be infinite)")
        active.add(id(x))
        items = list(x.keys()) + list(x.values()) if isinstance(x, dict) else x
        total = 1
        for item in items:
            total += size(item)
            if total > MAX_VALUES:
                raise ExperimentError(
                    f"{path}: refused: its YAML aliases expand it to more than {MAX_VALUES} "
                    "values (an alias bomb?); write the values out or use fewer aliases")
        active.discard(id(x))
        sizes[id(x)] = total
        return total

    try:
        size(data)
    except RecursionError:
        raise ExperimentError(f"{path}: the document is nested too deeply") from None


def experiment_from_dict(data: dict[str, Any], *, source: str | Path | None = None,
                         base_dir: str | Path | None = None) -> Experiment:
    """Validate an experiment given as a dict (as read from YAML).

    Parameters
    ----------
    data : dict
        the experiment
    source : path-like, optional
        file name used in messages; its folder is the default ``base_dir``
    base_dir : path-like, optional
        folder for relative paths (default: the source's folder, else the working folder)
    """
    if base_dir is None:
        base_dir = Path(source).resolve().parent if source is not None else Path.cwd()
    context = {"source": str(source) if source is not None else None, "base_dir": base_dir}
    plant = data.get("plant")
    if isinstance(plant, dict) and plant.get("ssp") is not None and "fmu" not in plant:
        # (with 'fmu' it was expanded already: a dumped experiment, e.g. a sweep point)
        from tdcim_cosim.experiment.ssp_import import expand_plant_ssp

        data = expand_plant_ssp(data, base_dir=Path(base_dir), source=context["source"])
    try:
        experiment = Experiment.model_validate(data, context=context)
    except ValidationError as err:
        key, message = first_error(err, Experiment)
        more = len(err.errors()) - 1
        suffix = f" (and {more} more error{'s' * (more > 1)})" if more else ""
        raise ExperimentError(f"{source or '<experiment>'}: {key}: {message}{suffix}") \
            from None
    experiment._source = Path(source) if source is not None else None
    return experiment


__all__ = ["Component", "ControllerSpec", "Divergence", "Experiment", "Outputs", "Plant",
           "PortVariable", "Ports", "StartValues", "TrajectorySpec",
           "experiment_from_dict", "load_experiment",
           "parameter_items", "parameters_text"]
