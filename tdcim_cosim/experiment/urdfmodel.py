"""Generate the SerialArm FMU model folder of a URDF chain (C table, variables, XML).

The C model is written once, in ``fmus/SerialArm/`` (``model.c``, ``dynamics.c``, ...);
what is particular to a robot is generated here from a :class:`tdcim_cosim.experiment.urdf.Chain`
and :class:`JointSettings`:

``chain.c``
    the chain table ``SERIAL_CHAIN`` and the parameters' start values ``SERIAL_START``;
``config.h``
    the identity, ``N_JOINTS`` and the value references;
``variables.c``
    ``model_variables[]``;
``FMI2.xml``, ``FMI3.xml``
    the modelDescriptions, with Modelica-style units (revolute joints rad, N.m;
    prismatic joints m, N);

all from one list of :class:`Variable` (:func:`model_variables`). Variables are named as
the built-ins' (``q[1]``..., ``M[1,2]``; ``q`` for a single joint), see
``fmus/VARIABLES.md``.
"""

from __future__ import annotations

import hashlib
import re
import uuid
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tdcim_cosim.experiment.plants import joint_names
from tdcim_cosim.experiment.urdf import Chain

SERIAL_ARM_FILES = ("model.c", "dynamics.c", "dynamics.h", "modeldata.h")
"""The robot-independent files of ``fmus/SerialArm/`` copied into each model folder."""

FRICTION_KEYS = ("tau_c", "d", "peak", "w_stribeck", "Jm", "N")
"""Per-joint settings of a joints file (and FMU parameters of the same names)."""


@dataclass(frozen=True)
class JointSettings:
    """Start values of a joint's friction and motor parameters.

    Attributes (all SI; revolute: N.m, N.m.s/rad, rad/s; prismatic: N, N.s/m, m/s)
    ---------------------------------------------------------------------------
    tau_c : float or None
        Coulomb friction; None: the URDF's ``<dynamics friction>``
    d : float or None
        viscous friction; None: the URDF's ``<dynamics damping>``
    peak : float
        break-away / Coulomb ratio (>= 1)
    w_stribeck : float
        Stribeck velocity, 0: no Stribeck decay
    Jm : float
        rotor inertia [kg.m2]
    N : float
        gear ratio (reflected inertia Jm N^2)
    """

    tau_c: float | None = None
    d: float | None = None
    peak: float = 1.0
    w_stribeck: float = 0.0
    Jm: float = 0.0
    N: float = 1.0


@dataclass(frozen=True)
class ArmOptions:
    """What the generated FMU's parameters start at besides the chain.

    Attributes
    ----------
    joints : mapping of str to JointSettings
        by URDF joint name; joints not named get the defaults
    g : tuple of 3 float
        gravity in the base frame [m/s2]
    m_payload : float
        point mass at the tip [kg]
    h_max : float
        largest inner integration step [s]
    name : str or None
        model identifier; default from the robot's name
    """

    joints: Mapping[str, JointSettings] = field(default_factory=dict)
    g: tuple[float, float, float] = (0.0, 0.0, -9.81)
    m_payload: float = 0.0
    h_max: float = 1e-4
    name: str | None = None


@dataclass(frozen=True)
class Variable:
    """One scalar variable of the generated FMU.

    Attributes
    ----------
    name : str
    causality : {'independent', 'input', 'output', 'parameter'}
    type : {'Float64', 'Int32'}
    field : str
        C expression of the ModelData member (``state.q[0]``)
    declared : str or None
        declared type (see :data:`DECLARED_TYPES`)
    start : float or None
    description : str
    range : str
        C ``Range`` of a parameter
    """

    name: str
    causality: str
    type: str
    field: str
    declared: str | None
    start: float | None
    description: str
    range: str = "RANGE_ANY"


DECLARED_TYPES: dict[str, tuple[str, str, str | None]] = {
    # name: (quantity, unit, displayUnit)
    "Time": ("Time", "s", None),
    "Position": ("Position", "m", None),
    "Velocity": ("Velocity", "m/s", None),
    "Acceleration": ("Acceleration", "m/s2", None),
    "Angle": ("Angle", "rad", "deg"),
    "AngularVelocity": ("AngularVelocity", "rad/s", "deg/s"),
    "AngularAcceleration": ("AngularAcceleration", "rad/s2", None),
    "Torque": ("Torque", "N.m", None),
    "Force": ("Force", "N", None),
    "Mass": ("Mass", "kg", None),
    "MomentOfInertia": ("MomentOfInertia", "kg.m2", None),
    "MassLength": ("", "kg.m", None),
    "RotationalDampingConstant": ("RotationalDampingConstant", "N.m.s/rad", None),
    "TranslationalDampingConstant": ("TranslationalDampingConstant", "N.s/m", None),
    "TranslationalGearRatio": ("", "rad/m", None),
}

UNITS: dict[str, dict[str, int]] = {
    "s": {"s": 1}, "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2}, "N": {"kg": 1, "m": 1, "s": -2}, "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2}, "kg.m": {"kg": 1, "m": 1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1}, "N.s/m": {"kg": 1, "s": -1},
    "rad/m": {"rad": 1, "m": -1},
}
DISPLAY_FACTORS = {"deg": 57.29577951308232, "deg/s": 57.29577951308232}

_KIND_TYPES = {  # per joint kind: position, velocity, acceleration, effort, damping
    "revolute": ("Angle", "AngularVelocity", "AngularAcceleration", "Torque",
                 "RotationalDampingConstant"),
    "prismatic": ("Position", "Velocity", "Acceleration", "Force",
                  "TranslationalDampingConstant"),
}


def model_identifier(chain: Chain, options: ArmOptions) -> str:
    """A C identifier for the model: ``options.name`` or the robot's name."""
    name = options.name or chain.robot
    ident = re.sub(r"\W", "_", name)
    return ident if re.match(r"[A-Za-z_]", ident) else f"Arm_{ident}"


def settings(chain: Chain, options: ArmOptions) -> list[JointSettings]:
    """Each joint's settings with the URDF's friction and damping filled in."""
    out = []
    for j in chain.joints:
        s = options.joints.get(j.name, JointSettings())
        out.append(JointSettings(j.friction if s.tau_c is None else s.tau_c,
                                 j.damping if s.d is None else s.d,
                                 s.peak, s.w_stribeck, s.Jm, s.N))
    return out


def model_variables(chain: Chain, options: ArmOptions) -> list[Variable]:
    """The FMU's variables in value-reference order (0 = time)."""
    n = chain.n
    kinds = [_KIND_TYPES[j.kind] for j in chain.joints]
    js = settings(chain, options)
    names = [j.name for j in chain.joints]
    v = [Variable("time", "independent", "Float64", "", "Time", None, "Simulation time")]

    def per_joint(base: str, causality: str, field_: str, type_index: int | None,
                  text: str, start=None, rng: str = "RANGE_ANY", typ: str = "Float64",
                  declared=None) -> None:
        for i, name in enumerate(joint_names(base, n)):
            dt = declared[i] if declared else (kinds[i][type_index]
                                               if type_index is not None else None)
            s = start(i) if callable(start) else start
            v.append(Variable(name, causality, typ, f"{field_}[{i}]", dt, s,
                              f"{text} of joint {i + 1} ({names[i]})", rng))

    per_joint("tau", "input", "tau", 3, "Actuator effort (link side of the gear)", 0.0)
    per_joint("q", "output", "state.q", 0, "Position")
    per_joint("qd", "output", "state.qd", 1, "Velocity")
    per_joint("qdd", "output", "state.qdd", 2, "True acceleration (diagnostics)")
    per_joint("tau_f", "output", "state.tau_f", 3, "Friction effort")
    per_joint("mode", "output", "mode", None, "Friction mode (-1 backward, 0 stuck, "
              "1 forward)", typ="Int32")
    for k, axis in enumerate("xyz"):
        v.append(Variable(axis, "output", "Float64", f"tip[{k}]", "Position", None,
                          f"Tip ({chain.tip}) {axis} in the base frame ({chain.base})"))
    for k, name in enumerate(mass_matrix_outputs(n)):
        i, j = divmod(k, n)
        v.append(Variable(name, "output", "Float64", f"M[{k}]", _mass_type(chain, i, j), None,
                          f"Joint-space mass matrix M(q), element ({i + 1},{j + 1}), "
                          "reflected rotor inertia included"))
    per_joint("tau_c", "parameter", "friction", 3, "Coulomb friction",
              lambda i: js[i].tau_c, "RANGE_NONNEGATIVE")
    per_joint("d", "parameter", "friction", 4, "Viscous friction",
              lambda i: js[i].d, "RANGE_NONNEGATIVE")
    per_joint("peak", "parameter", "friction", None, "Break-away / Coulomb ratio (>= 1)",
              lambda i: js[i].peak, "RANGE_AT_LEAST_ONE")
    per_joint("w_stribeck", "parameter", "friction", 1, "Stribeck velocity (0: none)",
              lambda i: js[i].w_stribeck, "RANGE_NONNEGATIVE")
    per_joint("Jm", "parameter", "arm.Jm", None, "Rotor inertia, motor side",
              lambda i: js[i].Jm, "RANGE_NONNEGATIVE",
              declared=["MomentOfInertia"] * n)
    per_joint("N", "parameter", "arm.N", None, "Gear ratio (reflected inertia Jm N^2)",
              lambda i: js[i].N, "RANGE_POSITIVE",
              declared=[None if j.kind == "revolute" else "TranslationalGearRatio"
                        for j in chain.joints])
    per_joint("q_start", "parameter", "q_start", 0, "Initial position", 0.0)
    per_joint("qd_start", "parameter", "qd_start", 1, "Initial velocity", 0.0)
    for k in range(3):
        v.append(Variable(f"g[{k + 1}]", "parameter", "Float64", f"arm.g[{k}]",
                          "Acceleration", options.g[k],
                          f"Gravity, component {'xyz'[k]} in the base frame"))
    v.append(Variable("m_payload", "parameter", "Float64", "arm.m_payload", "Mass",
                      options.m_payload, "Payload point mass at the tip",
                      "RANGE_NONNEGATIVE"))
    v.append(Variable("h_max", "parameter", "Float64", "h_max", "Time", options.h_max,
                      "Largest inner integration step", "RANGE_POSITIVE"))
    return [_friction_field(x) for x in v]


def _friction_field(v: Variable) -> Variable:
    """``friction[i]`` fields name their member (tau_c -> friction[i].tau_c)."""
    if not v.field.startswith("friction["):
        return v
    member = v.name.split("[")[0]
    return Variable(v.name, v.causality, v.type, f"{v.field}.{member}", v.declared, v.start,
                    v.description, v.range)


def mass_matrix_outputs(n: int) -> list[str]:
    """Names of the M(q) outputs, row-major: ``M[1,1]``, ``M[1,2]``, ..."""
    return [f"M[{i + 1},{j + 1}]" for i in range(n) for j in range(n)]


def _mass_type(chain: Chain, i: int, j: int) -> str:
    prismatic = [chain.joints[k].kind == "prismatic" for k in (i, j)]
    return ("MomentOfInertia", "MassLength", "Mass")[sum(prismatic)]


# ------------------------------------------------------------------- C files


def _c_array(values) -> str:
    return "{" + ", ".join(repr(float(x)) for x in np.asarray(values).ravel()) + "}"


def chain_c(chain: Chain, options: ArmOptions) -> str:
    """``chain.c``: the table and the parameters' start values."""
    rows = []
    for j in chain.joints:
        kind = "JOINT_PRISMATIC" if j.kind == "prismatic" else "JOINT_REVOLUTE"
        rows.append(f"        {{{kind}, {_c_array(j.axis)}, {_c_array(j.origin.R)},\n"
                    f"         {_c_array(j.origin.p)}, {float(j.body.mass)!r}, "
                    f"{_c_array(j.body.com)},\n         {_c_array(j.body.inertia)}}}, "
                    f"/* {j.name} */")
    js = settings(chain, options)
    friction = ", ".join(f"{{{s.tau_c!r}, {s.d!r}, {s.peak!r}, {s.w_stribeck!r}}}"
                         for s in js)
    return ("/* chain.c -- generated by tdcim_cosim/experiment/urdfmodel.py from "
            f"{Path(chain.source).name}\n * (robot {chain.robot}, base {chain.base}, "
            f"tip {chain.tip}). Do not edit. */\n"
            '#include "model.h"\n\n'
            "const SerialChain SERIAL_CHAIN = {\n"
            f"    {chain.n},\n    {{\n" + "\n".join(rows) + "\n    },\n"
            f"    {_c_array(chain.tip_frame.R)},\n    {_c_array(chain.tip_frame.p)},\n}};\n\n"
            "const SerialStart SERIAL_START = {\n"
            f"    {{{friction}}},\n"
            f"    {_c_array([s.Jm for s in js])},\n    {_c_array([s.N for s in js])},\n"
            f"    {_c_array(options.g)},\n    {float(options.m_payload)!r},\n"
            f"    {float(options.h_max)!r},\n}};\n")


def _vr_symbol(name: str) -> str:
    return "VR_" + re.sub(r"\W+", "_", name).strip("_").upper()


def config_h(ident: str, token: str, n: int, variables: list[Variable]) -> str:
    """``config.h``: identity, N_JOINTS, the value references and ModelData."""
    entries = "\n".join(f"    {_vr_symbol(v.name)} = {vr}," for vr, v in enumerate(variables))
    return (f"/* config.h -- generated by tdcim_cosim/experiment/urdfmodel.py. Do not edit. */\n"
            "#ifndef CONFIG_H\n#define CONFIG_H\n\n"
            f'#define MODEL_IDENTIFIER "{ident}"\n#define INSTANTIATION_TOKEN "{token}"\n\n'
            f"#define N_JOINTS {n}\n\n"
            f"typedef enum {{\n{entries}\n    N_VARIABLES = {len(variables)}\n}} "
            'ValueReference;\n\n#include "modeldata.h"\n\n#endif /* CONFIG_H */\n')


def variables_c(variables: list[Variable]) -> str:
    """``variables.c``: model_variables[] for the shared FMI layer."""
    lines = []
    for v in variables:
        sym = _vr_symbol(v.name)
        if v.causality == "independent":
            lines.append(f"    [{sym}] = VAR_TIME,")
        elif v.causality == "parameter":
            lines.append(f'    [{sym}] = VAR_PARAMETER("{v.name}", {v.range}, {v.field}),')
        elif v.causality == "input":
            lines.append(f'    [{sym}] = VAR_INPUT("{v.name}", {v.field}),')
        elif v.type == "Int32":
            lines.append(f'    [{sym}] = VAR_INT32_OUTPUT("{v.name}", {v.field}),')
        else:
            lines.append(f'    [{sym}] = VAR_OUTPUT("{v.name}", {v.field}),')
    return ("/* variables.c -- generated by tdcim_cosim/experiment/urdfmodel.py. Do not edit. */\n"
            '#include "model.h"\n\nconst VariableInfo model_variables[N_VARIABLES] = {\n'
            + "\n".join(lines) + "\n};\n")


# ------------------------------------------------------------------- XML


def _units_used(variables: list[Variable]) -> list[str]:
    declared = sorted({v.declared for v in variables if v.declared})
    return declared


def _unit_definitions(parent: ET.Element, declared: list[str]) -> None:
    units = ET.SubElement(parent, "UnitDefinitions")
    for name in sorted({DECLARED_TYPES[d][1] for d in declared}):
        unit = ET.SubElement(units, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
        for d in declared:
            q, u, display = DECLARED_TYPES[d]
            if u == name and display:
                ET.SubElement(unit, "DisplayUnit", name=display,
                              factor=repr(DISPLAY_FACTORS[display]))
                break


def _type_attributes(declared: str) -> dict[str, str]:
    quantity, unit, display = DECLARED_TYPES[declared]
    attrs = {"quantity": quantity} if quantity else {}
    attrs["unit"] = unit
    if display:
        attrs["displayUnit"] = display
    if declared == "Mass":
        attrs["min"] = "0"
    return attrs


def _variability(v: Variable) -> str:
    if v.causality == "parameter":
        return "fixed"
    return "discrete" if v.type == "Int32" else "continuous"


def _common(v: Variable, vr: int) -> dict[str, str]:
    attrs = {"name": v.name, "valueReference": str(vr), "causality": v.causality,
             "variability": _variability(v)}
    if v.causality == "output":
        attrs["initial"] = "calculated"
    elif v.causality == "parameter":
        attrs["initial"] = "exact"
    attrs["description"] = v.description
    return attrs


def _root(version: int, ident: str, token: str, description: str) -> ET.Element:
    return ET.Element("fmiModelDescription", {
        "fmiVersion": f"{version}.0", "modelName": ident, "description": description,
        ("guid" if version == 2 else "instantiationToken"): token,
        "generationTool": "tdcim-cosim", "variableNamingConvention": "structured"})


def _log_categories(root: ET.Element) -> None:
    cats = ET.SubElement(root, "LogCategories")
    for name, text in (("logCalls", "FMI calls (debug logging)"),
                       ("logStatusWarning", "Warnings"), ("logStatusDiscard", "Discarded calls"),
                       ("logStatusError", "Errors")):
        ET.SubElement(cats, "Category", name=name, description=text)


def fmi2_xml(ident: str, token: str, description: str, variables: list[Variable]) -> bytes:
    """``FMI2.xml``."""
    root = _root(2, ident, token, description)
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": ident, "canHandleVariableCommunicationStepSize": "true",
        "canGetAndSetFMUstate": "false", "canSerializeFMUstate": "false",
        "canNotUseMemoryManagementFunctions": "true", "providesDirectionalDerivative": "false",
        "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0"})
    declared = _units_used(variables)
    _unit_definitions(root, declared)
    types = ET.SubElement(root, "TypeDefinitions")
    for d in declared:
        ET.SubElement(ET.SubElement(types, "SimpleType", name=d), "Real", _type_attributes(d))
    _log_categories(root)
    ET.SubElement(root, "DefaultExperiment", startTime="0", stopTime="2", stepSize="1e-3")
    mv = ET.SubElement(root, "ModelVariables")
    for vr, v in enumerate(variables):
        sv = ET.SubElement(mv, "ScalarVariable", _common(v, vr))
        attrs = {}
        if v.declared:
            attrs["declaredType"] = v.declared
        if v.start is not None and v.causality in ("input", "parameter"):
            attrs["start"] = repr(float(v.start))
        ET.SubElement(sv, "Real" if v.type == "Float64" else "Integer", attrs)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(structure, "Outputs")
    initial = ET.SubElement(structure, "InitialUnknowns")
    for vr, v in enumerate(variables):
        if v.causality == "output":
            ET.SubElement(outputs, "Unknown", index=str(vr + 1), dependencies="")
    for vr, v in enumerate(variables):
        if v.causality == "output":
            ET.SubElement(initial, "Unknown", index=str(vr + 1))
    return _to_bytes(root)


def fmi3_xml(ident: str, token: str, description: str, variables: list[Variable]) -> bytes:
    """``FMI3.xml``."""
    root = _root(3, ident, token, description)
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": ident, "canHandleVariableCommunicationStepSize": "true",
        "canGetAndSetFMUState": "false", "canSerializeFMUState": "false",
        "providesDirectionalDerivatives": "false", "providesAdjointDerivatives": "false",
        "maxOutputDerivativeOrder": "0", "hasEventMode": "false",
        "providesIntermediateUpdate": "false"})
    declared = _units_used(variables)
    _unit_definitions(root, declared)
    types = ET.SubElement(root, "TypeDefinitions")
    for d in declared:
        ET.SubElement(types, "Float64Type", {"name": d, **_type_attributes(d)})
    _log_categories(root)
    ET.SubElement(root, "DefaultExperiment", startTime="0", stopTime="2", stepSize="1e-3")
    mv = ET.SubElement(root, "ModelVariables")
    for vr, v in enumerate(variables):
        attrs = _common(v, vr)
        if v.declared:
            attrs["declaredType"] = v.declared
        if v.start is not None and v.causality in ("input", "parameter"):
            attrs["start"] = repr(float(v.start)) if v.type == "Float64" else str(v.start)
        ET.SubElement(mv, v.type, attrs)
    structure = ET.SubElement(root, "ModelStructure")
    for tag in ("Output", "InitialUnknown"):
        for vr, v in enumerate(variables):
            if v.causality == "output":
                ET.SubElement(structure, tag, {"valueReference": str(vr),
                                               **({"dependencies": ""} if tag == "Output"
                                                  else {})})
    return _to_bytes(root)


def _to_bytes(root: ET.Element) -> bytes:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


# ------------------------------------------------------------------- the folder


def chain_digest(chain: Chain, options: ArmOptions) -> str:
    """SHA-256 of what the generated files depend on (the table and the options)."""
    return hashlib.sha256(chain_c(chain, options).encode()
                          + repr(model_identifier(chain, options)).encode()).hexdigest()


def write_model(chain: Chain, options: ArmOptions, folder: Path, serial_arm: Path) -> str:
    """Writes the model folder ``folder`` (created) and returns the model identifier.

    ``serial_arm`` is ``fmus/SerialArm``, whose files are copied in.
    """
    ident = model_identifier(chain, options)
    token = "{" + str(uuid.UUID(chain_digest(chain, options)[:32])) + "}"
    variables = model_variables(chain, options)
    description = (f"{chain.robot} from its URDF ({chain.base} -> {chain.tip}, {chain.n} "
                   "joints) with joint friction")
    folder.mkdir(parents=True, exist_ok=True)
    files = {
        "config.h": config_h(ident, token, chain.n, variables).encode(),
        "chain.c": chain_c(chain, options).encode(),
        "variables.c": variables_c(variables).encode(),
        "FMI2.xml": fmi2_xml(ident, token, description, variables),
        "FMI3.xml": fmi3_xml(ident, token, description, variables),
        "sources.txt": b"model.c\nvariables.c\nchain.c\ndynamics.c\narm.c\n",
    }
    for name in SERIAL_ARM_FILES:
        files[name] = (serial_arm / name).read_bytes()
    for name, data in files.items():
        (folder / name).write_bytes(data)
    return ident
