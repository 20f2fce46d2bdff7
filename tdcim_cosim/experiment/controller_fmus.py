"""The controller FMUs TDC, TDCIM, PD and PID: their variables, written once here, and the
files generated from them for each FMU (``config.h``, ``variables.c``, ``FMI2.xml``,
``FMI3.xml``, ``sources.txt``). The equations are ``fmus/src/control_law.c``; the model
callbacks are ``fmus/src/controller_model.c``.

Every controller FMU serves up to ``CONTROL_LAW_MAX_JOINTS`` joints (the arm maximum of
``fmus/src/arm.h``): its ports have that many variables, the parameter ``n`` says how many
are used. The generated files are not in the repository: building a controller FMU
(:func:`tdcim_cosim.experiment.fmubuild.builtin_fmu`) writes them into the cache with
:func:`generate`, keyed by a hash of this file and of ``fmus/src``
(:func:`tdcim_cosim.experiment.fmubuild.controller_sources`).
"""

from __future__ import annotations

import re
import uuid
from dataclasses import dataclass
from pathlib import Path

from tdcim_cosim.paths import FMU_SOURCES

CONTROLLER_FMUS: dict[str, str] = {
    "TDC": "Time-delay control, eq. (8)",
    "TDCIM": "Time-delay control with internal model, eqs. (19)-(20) or (30)",
    "PD": "PD with inertia feed-forward, no time-delay estimate",
    "PID": "PID with inertia feed-forward, no time-delay estimate",
}
"""Model identifier -> description."""

KINDS = {"TDC": "CONTROL_LAW_TDC", "TDCIM": "CONTROL_LAW_TDCIM", "PD": "CONTROL_LAW_PD",
         "PID": "CONTROL_LAW_PID"}
ESTIMATOR_CODES = {"velocity_difference": 0, "position_difference": 1, "plant": 2}
FORM_CODES = {"internal_model": 0, "compact": 1}
INPUTS = ("q_d", "qd_d", "qdd_d", "q", "qd", "qdd")
"""The input ports, each of n variables ``port[i]``; the output port is ``tau``."""

_TYPES = {  # declared type -> (quantity, unit)
    "Time": ("Time", "s"),
    "Angle": ("Angle", "rad"),
    "AngularVelocity": ("AngularVelocity", "rad/s"),
    "AngularAcceleration": ("AngularAcceleration", "rad/s2"),
    "Torque": ("Torque", "N.m"),
    "MomentOfInertia": ("MomentOfInertia", "kg.m2"),
}
_UNITS = {  # unit -> SI base exponents
    "s": {"s": 1}, "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "kg.m2": {"kg": 1, "m": 2}, "1/s": {"s": -1}, "1/s2": {"s": -2}, "1/s3": {"s": -3},
}
_PORT_TYPES = {"q_d": "Angle", "qd_d": "AngularVelocity", "qdd_d": "AngularAcceleration",
               "q": "Angle", "qd": "AngularVelocity", "qdd": "AngularAcceleration",
               "tau": "Torque"}
_PORT_TEXT = {"q_d": "Desired joint angle", "qd_d": "Desired joint velocity",
              "qdd_d": "Desired joint acceleration", "q": "Measured joint angle",
              "qd": "Measured joint velocity (used when measured_velocity = 1)",
              "qdd": "Measured joint acceleration (used by acceleration = 2, plant)",
              "tau": "Joint torque command tau[k], held over the step"}


@dataclass(frozen=True)
class ControllerVariable:
    """A variable of a controller FMU.

    Attributes
    ----------
    name : str
        as in the modelDescription (``KD[1]``, ``Mbar[1,2]``)
    causality : {'parameter', 'input', 'output'}
    integer : bool
        Int32 (Integer) instead of Float64 (Real)
    field : str
        the C lvalue in ModelData (``KD[0]``)
    start : str or None
        start value as written in the XML
    declared_type, unit : str or None
        the declared type or, without one, the unit
    description : str
    range : str
        the shared layer's range check (``RANGE_POSITIVE`` ...)
    """

    name: str
    causality: str
    integer: bool
    field: str
    start: str | None
    declared_type: str | None
    unit: str | None
    description: str
    range: str = "RANGE_ANY"


def max_joints(source_root: Path | None = None) -> int:
    """ARM_MAX_JOINTS of ``fmus/src/arm.h`` (= CONTROL_LAW_MAX_JOINTS)."""
    text = ((source_root or FMU_SOURCES) / "src" / "arm.h").read_text(encoding="utf-8")
    m = re.search(r"#\s*define\s+ARM_MAX_JOINTS\s+(\d+)", text)
    if m is None:
        raise ValueError("fmus/src/arm.h: no '#define ARM_MAX_JOINTS <number>'")
    return int(m[1])


def variables(name: str, m: int) -> list[ControllerVariable]:
    """The variables of controller FMU ``name`` for m joints at most, in value-reference
    order from 1 (0 is time)."""
    V, out = ControllerVariable, []
    out.append(V("n", "parameter", True, "n", "1", None, None,
                 f"Number of joints in use (1 to {m}); ports beyond n are ignored / zero",
                 "RANGE_AT_LEAST_ONE"))
    out.append(V("L", "parameter", False, "L", "1e-3", "Time", None,
                 "Sample period; doStep takes communication steps of this size",
                 "RANGE_POSITIVE"))
    out.append(V("acceleration", "parameter", True, "acceleration", "0", None, None,
                 "Estimate of thdd[k-1]: 0 velocity_difference, 1 position_difference, "
                 "2 plant (input qdd)"))
    out.append(V("filter_time_constant", "parameter", False, "filter_time_constant", "0",
                 "Time", None, "Low-pass filter on the acceleration estimate (0: off)",
                 "RANGE_NONNEGATIVE"))
    out.append(V("measured_velocity", "parameter", True, "measured_velocity", "1", None, None,
                 "1: input qd is the measured velocity; 0: velocity from the angles"))
    if name == "TDCIM":
        out.append(V("form", "parameter", True, "form", "0", None, None,
                     "0: internal model, eqs. (19)-(20); 1: compact, eq. (30)"))
    for i in range(m):
        for j in range(m):
            out.append(V(f"Mbar[{i + 1},{j + 1}]", "parameter", False, f"Mbar[{i * m + j}]",
                         "1" if i == j else "0", "MomentOfInertia", None,
                         "Constant inertia matrix Mbar (diagonal or full)"))
    gains = [("KD", "1/s", "20", "Derivative gain of eq. (5)"),
             ("KP", "1/s2", "100", "Proportional gain of eq. (5)")]
    if name == "PID":
        gains.append(("KI", "1/s3", "100", "Integral gain"))
    for gain, unit, start, text in gains:
        out.extend(V(f"{gain}[{i + 1}]", "parameter", False, f"{gain}[{i}]", start, None,
                     unit, text, "RANGE_POSITIVE") for i in range(m))
    for port in INPUTS:
        out.extend(V(f"{port}[{i + 1}]", "input", False, f"{port}[{i}]", "0",
                     _PORT_TYPES[port], None, _PORT_TEXT[port]) for i in range(m))
    out.extend(V(f"tau[{i + 1}]", "output", False, f"tau[{i}]", None, "Torque", None,
                 _PORT_TEXT["tau"]) for i in range(m))
    return out


def fmu_name(controller: object) -> str:
    """The controller FMU computing what ``controller`` (a built-in Python controller or
    its class) computes; ValueError for another class."""
    from tdcim_cosim.controllers.pid import PD, PID
    from tdcim_cosim.controllers.tdc import TDC
    from tdcim_cosim.controllers.tdcim import TDCIM

    klass = controller if isinstance(controller, type) else type(controller)
    for cls, name in ((TDCIM, "TDCIM"), (PID, "PID"), (PD, "PD"), (TDC, "TDC")):
        if klass is cls:
            return name
    raise ValueError(f"{klass.__name__} has no controller FMU; built-in FMUs: "
                     f"{', '.join(CONTROLLER_FMUS)} (classes tdc, tdcim, pd, pid)")


def fmu_parameters(controller, *, velocity: bool, step: float) -> dict[str, float | int]:
    """The FMU parameters (by variable name) of the controller FMU that computes what the
    built-in ``controller`` computes, for a plant that measures the velocity or not and a
    communication step ``step`` [s] (the sample period unless the controller has one)."""
    n = controller.n
    params: dict[str, float | int] = {
        "n": n, "L": controller.period or step,
        "acceleration": ESTIMATOR_CODES[controller.acceleration],
        "filter_time_constant": float(controller.filter_time_constant),
        "measured_velocity": int(velocity),
    }
    name = fmu_name(controller)
    if name == "TDCIM":
        params["form"] = FORM_CODES[controller.form]
    for i in range(n):
        params[f"Mbar[{i + 1},{i + 1}]"] = float(controller.Mbar[i])
        params[f"KD[{i + 1}]"] = float(controller.KD[i])
        params[f"KP[{i + 1}]"] = float(controller.KP[i])
        if name == "PID":
            params[f"KI[{i + 1}]"] = float(controller.KI[i])
    return params


def fmu_ports(n: int, *, velocity: bool, acceleration: bool) -> dict[str, list[str]]:
    """Port -> FMU variables of a controller FMU for n joints: the reference and angle
    inputs, ``qd`` / ``qdd`` when measured, and the output ``tau``."""
    used = [p for p in INPUTS if (p != "qd" or velocity) and (p != "qdd" or acceleration)]
    return {p: [f"{p}[{i + 1}]" for i in range(n)] for p in [*used, "tau"]}


def guid(name: str) -> str:
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"tdcim-cosim/controller/{name}")) + "}"


# ------------------------------------------------------------------------------- C


def config_h(name: str, m: int) -> str:
    vs = variables(name, m)
    enum = ",\n".join(f"    VR_{_c_name(v.name)}" for v in vs)
    return f"""/* config.h -- identity and value references of the {name} controller FMU.
 * Generated by tdcim_cosim/experiment/controller_fmus.py: do not edit. */
#ifndef CONFIG_H
#define CONFIG_H

#define MODEL_IDENTIFIER "{name}"
#define INSTANTIATION_TOKEN "{guid(name)}"
#define MODEL_FEEDTHROUGH 1 /* outputs depend on the inputs at the same instant */
#define CONTROLLER_KIND {KINDS[name]}
#define CONTROLLER_JOINTS {m}

#include "controller_data.h"

typedef enum {{
    VR_TIME,
{enum},
    N_VARIABLES
}} ValueReference;

#endif /* CONFIG_H */
"""


def variables_c(name: str, m: int) -> str:
    rows = []
    for v in variables(name, m):
        kind = "TYPE_INT32" if v.integer else "TYPE_FLOAT64"
        causality = {"parameter": "CAUSALITY_PARAMETER", "input": "CAUSALITY_INPUT",
                     "output": "CAUSALITY_OUTPUT"}[v.causality]
        rows.append(f'    [VR_{_c_name(v.name)}] = {{"{v.name}", {kind}, {causality}, '
                    f'{v.range}, offsetof(ModelData, {v.field})}},')
    body = "\n".join(rows)
    return f"""/* variables.c -- the variables of the {name} controller FMU, by value reference.
 * Generated by tdcim_cosim/experiment/controller_fmus.py: do not edit. */
#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {{
    [VR_TIME] = VAR_TIME,
{body}
}};
"""


def _c_name(name: str) -> str:
    return re.sub(r"\W+", "_", name).strip("_").upper()


# ----------------------------------------------------------------------------- XML


def _attr(v: ControllerVariable) -> str:
    a = f' declaredType="{v.declared_type}"' if v.declared_type else ""
    a += f' unit="{v.unit}"' if v.unit and not v.declared_type else ""
    if v.range == "RANGE_POSITIVE" or v.range == "RANGE_NONNEGATIVE":
        a += ' min="0"'
    if v.range == "RANGE_AT_LEAST_ONE":
        a += ' min="1"'
    return a


def _common(v: ControllerVariable, vr: int) -> str:
    variability = {"parameter": "fixed", "input": "discrete", "output": "discrete"}[v.causality]
    initial = {"parameter": ' initial="exact"', "input": "",
               "output": ' initial="calculated"'}[v.causality]
    return (f'name="{v.name}" valueReference="{vr}" causality="{v.causality}" '
            f'variability="{variability}"{initial}')


def _units_xml() -> str:
    units = []
    for unit, base in _UNITS.items():
        exps = " ".join(f'{k}="{e}"' for k, e in base.items())
        display = '\n      <DisplayUnit name="deg" factor="57.29577951308232"/>' \
            if unit == "rad" else ""
        units.append(f'    <Unit name="{unit}">\n      <BaseUnit {exps}/>{display}\n    </Unit>')
    return "\n".join(units)


@dataclass(frozen=True)
class Identity:
    """What the modelDescription says of an FMU besides its variables."""

    name: str
    description: str
    token: str
    generator: str = "tdcim_cosim/experiment/controller_fmus.py"


def _controller_identity(name: str) -> Identity:
    return Identity(name, f"{CONTROLLER_FMUS[name]} (tdcim-cosim controller; direct "
                    "feedthrough: tau at t_k\n    from the inputs at t_k, doStep commits "
                    "the step)", guid(name))


def _header(identity: Identity, version: int) -> str:
    token = "guid" if version == 2 else "instantiationToken"
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by {identity.generator}: do not edit. -->
<fmiModelDescription
  fmiVersion="{version}.0"
  modelName="{identity.name}"
  description="{identity.description}"
  {token}="{identity.token}"
  generationTool="tdcim-cosim"
  variableNamingConvention="structured">
"""


_LOG = """  <LogCategories>
    <Category name="logCalls" description="FMI calls (debug logging)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1" stepSize="1e-3"/>
"""


def fmi2_xml(name: str, m: int) -> str:
    return modelica_fmi2_xml(_controller_identity(name), variables(name, m))


def fmi3_xml(name: str, m: int) -> str:
    return modelica_fmi3_xml(_controller_identity(name), variables(name, m))


def _start_and_range(v: ControllerVariable, m: int) -> tuple[str, str]:
    """The ``start`` attribute and the other value attributes (unit, range) of ``v``, as
    both FMI versions write them; ``m`` is the number of joints the ports hold."""
    start = f' start="{v.start}"' if v.start is not None else ""
    if v.integer:
        return start, f' min="1" max="{m}"' if v.range == "RANGE_AT_LEAST_ONE" else ""
    return start, _attr(v)


def modelica_fmi2_xml(identity: Identity, vs: list[ControllerVariable]) -> str:
    """The FMI 2.0 modelDescription of a co-simulation FMU with variables ``vs`` (value
    references 1, 2, ...); every output depends on every input (none: no dependency)."""
    name, m = identity.name, sum(v.causality == "output" for v in vs)
    types = "\n".join(f'    <SimpleType name="{t}">\n      <Real quantity="{q}" unit="{u}"/>\n'
                      f'    </SimpleType>' for t, (q, u) in _TYPES.items())
    rows = ['    <!-- index 1 -->\n    <ScalarVariable name="time" valueReference="0" '
            'causality="independent" variability="continuous" description="Simulation time">'
            '\n      <Real declaredType="Time"/>\n    </ScalarVariable>']
    for vr, v in enumerate(vs, start=1):
        element = "Integer" if v.integer else "Real"
        start, attrs = _start_and_range(v, m)
        rows.append(f"    <!-- index {vr + 1} -->\n    <ScalarVariable {_common(v, vr)} "
                    f'description="{v.description}">\n      <{element}{start}{attrs}/>\n'
                    f"    </ScalarVariable>")
    inputs = " ".join(str(i + 1) for i, v in enumerate(vs, start=1) if v.causality == "input")
    outputs = [i + 1 for i, v in enumerate(vs, start=1) if v.causality == "output"]
    deps = "\n".join(f'      <Unknown index="{i}" dependencies="{inputs}"/>' for i in outputs)
    initial = "\n".join(f'      <Unknown index="{i}"/>' for i in outputs)
    return (_header(identity, 2) + f"""
  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true" \
canGetAndSetFMUstate="false" canSerializeFMUstate="false" \
canNotUseMemoryManagementFunctions="true" \
providesDirectionalDerivative="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>

  <UnitDefinitions>
{_units_xml()}
  </UnitDefinitions>

  <TypeDefinitions>
{types}
  </TypeDefinitions>

{_LOG}
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>

  <ModelStructure>
    <Outputs>
{deps}
    </Outputs>
    <InitialUnknowns>
{initial}
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
""")


def modelica_fmi3_xml(identity: Identity, vs: list[ControllerVariable]) -> str:
    """The FMI 3.0 modelDescription, as :func:`modelica_fmi2_xml`."""
    name, m = identity.name, sum(v.causality == "output" for v in vs)
    types = "\n".join(f'    <Float64Type name="{t}" quantity="{q}" unit="{u}"/>'
                      for t, (q, u) in _TYPES.items())
    rows = ['    <Float64 name="time" valueReference="0" causality="independent" '
            'variability="continuous" declaredType="Time" description="Simulation time"/>']
    for vr, v in enumerate(vs, start=1):
        element = "Int32" if v.integer else "Float64"
        start, attrs = _start_and_range(v, m)
        rows.append(f'    <{element} {_common(v, vr)}{attrs}{start} '
                    f'description="{v.description}"/>')
    inputs = " ".join(str(vr) for vr, v in enumerate(vs, start=1) if v.causality == "input")
    outputs = [vr for vr, v in enumerate(vs, start=1) if v.causality == "output"]
    deps = "\n".join(f'    <Output valueReference="{vr}" dependencies="{inputs}"/>'
                     for vr in outputs)
    initial = "\n".join(f'    <InitialUnknown valueReference="{vr}"/>' for vr in outputs)
    return (_header(identity, 3) + f"""
  <CoSimulation
    modelIdentifier="{name}"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="false"
    canSerializeFMUState="false"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    maxOutputDerivativeOrder="0"
    hasEventMode="false"
    providesIntermediateUpdate="false"/>

  <UnitDefinitions>
{_units_xml()}
  </UnitDefinitions>

  <TypeDefinitions>
{types}
  </TypeDefinitions>

{_LOG}
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>

  <ModelStructure>
{deps}
{initial}
  </ModelStructure>

</fmiModelDescription>
""")


SOURCES_TXT = """# C files of a controller FMU besides the shared FMI layer (generated: do not edit)
variables.c
controller_model.c
control_law.c
"""


def generated_files(name: str, m: int) -> dict[str, str]:
    """File name -> text of what is generated in the model folder ``<name>/`` of controller
    FMU ``name`` for m joints at most."""
    return {"config.h": config_h(name, m), "variables.c": variables_c(name, m),
            "FMI2.xml": fmi2_xml(name, m), "FMI3.xml": fmi3_xml(name, m),
            "sources.txt": SOURCES_TXT}


def generate(root: Path) -> list[Path]:
    """Write the model folders ``root/<name>/`` of every controller FMU, for the joint
    maximum of ``root/src/arm.h``; the paths written."""
    m, written = max_joints(root), []
    for name in CONTROLLER_FMUS:
        folder = root / name
        folder.mkdir(exist_ok=True)
        for file, text in generated_files(name, m).items():
            (folder / file).write_text(text, encoding="utf-8")
            written.append(folder / file)
    return written
