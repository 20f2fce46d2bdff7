"""What an FMU offers, read without instantiating it: for ``tdcim-cosim inspect``.

:func:`inspect_fmu` gives an :class:`FMUInfo` (FMI version, interfaces, platforms,
capabilities, variables with causality, variability, type, unit and display unit, fmpy's
validation problems); :func:`mapping_skeleton` guesses a port mapping (tau, q, qd, qdd)
from causality, declared type / quantity and names, as YAML to paste into an experiment.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from tdcim_cosim.errors import FMUError
from tdcim_cosim.master.archive import open_archive
from tdcim_cosim.master.slave import Variable, _read_description, validation_problems, variables_of
from tdcim_cosim.master.units import KNOWN_UNITS, UnitCatalog

_CAPABILITIES = ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                 "canGetAndSetFMUState", "providesDirectionalDerivative",
                 "providesDirectionalDerivatives", "needsCompletedIntegratorStep",
                 "canInterpolateInputs", "hasEventMode")

# port -> (causality, quantities, name pattern); then units (_PORT_UNITS), then names
_END = r"($|[._\[]|(?-i:[A-Z0-9]))"  # end of a name part: phi, phi.x, phi[1], phiA, phi1
_GUESSES = {
    "tau": ("input", {"Torque"}, re.compile(r"(^|[._\[])(tau|torque|trq|moment|m_?cmd)", re.I)),
    "q": ("output", {"Angle"}, re.compile(r"(^|[._])(q|phi|angle|theta|pos|position)" + _END,
                                          re.I)),
    "qd": ("output", {"AngularVelocity"}, re.compile(r"(^|[._])(qd|w|omega|speed|vel|"
                                                     r"velocity|dphi)" + _END, re.I)),
    "qdd": ("output", {"AngularAcceleration"}, re.compile(r"(^|[._])(qdd|a|alpha|acc|"
                                                          r"accel|acceleration)" + _END,
                                                          re.I)),
}
_PORT_UNITS = {"tau": "N.m", "q": "rad", "qd": "rad/s", "qdd": "rad/s2"}
_LINEAR = {"tau": ({"Force"}, "N"), "q": ({"Position", "Length", "Displacement"}, "m"),
           "qd": ({"Velocity"}, "m/s"), "qdd": ({"Acceleration"}, "m/s2")}
"""A prismatic joint's quantities and SI unit per port: guessed only when no rotary
variable is found (an arm's end-effector position is no joint)."""
_MATRIX_ELEMENT = re.compile(r"\[\s*\d+\s*,\s*\d+\s*\]$")
"""``A[1,1]``: an element of a matrix (a rotation matrix), never a joint signal."""
_START_NAME = re.compile(r"(start|init|0)(\]|$|[._\[])", re.I)


@dataclass(frozen=True)
class FMUInfo:
    """An FMU as :func:`inspect_fmu` reads it.

    Attributes
    ----------
    path : Path
    model_name, fmi_version, generation_tool : str
    interfaces : list of str
        'co-simulation' and/or 'model-exchange', with their model identifiers
    platforms : list of str
        folders under ``binaries/``
    has_sources : bool
    capabilities : dict of str to object
        capability flags of the interfaces
    variables : list of Variable
    problems : list of str
        fmpy's validation problems
    units : UnitCatalog
        the FMU's units (with the known units as fallback)
    """

    path: Path
    model_name: str
    fmi_version: str
    generation_tool: str
    interfaces: list[str]
    platforms: list[str]
    has_sources: bool
    capabilities: dict[str, object]
    variables: list[Variable]
    problems: list[str]
    units: UnitCatalog = field(default_factory=UnitCatalog)

    @property
    def supported(self) -> bool:
        """Whether tdcim-cosim can run it (FMI 2.0 or 3.0)."""
        return self.fmi_version.split(".")[0] in ("2", "3")


def inspect_fmu(path: str | Path) -> FMUInfo:
    """Read the FMU at ``path`` (checked as an archive, not extracted, not instantiated).

    Raises
    ------
    FMUError
        not an FMU, an unsafe archive or an unreadable modelDescription.xml
    """
    archive = open_archive(path)
    problems = validation_problems(archive.path)
    md = _read_description(archive.path, f"FMU {str(archive.path)!r}")
    interfaces, capabilities = [], {}
    for name, desc in (("co-simulation", md.coSimulation), ("model-exchange", md.modelExchange)):
        if desc is None:
            continue
        interfaces.append(f"{name} ({desc.modelIdentifier})")
        for cap in _CAPABILITIES:
            if hasattr(desc, cap):
                capabilities[f"{name}.{cap}"] = getattr(desc, cap)
    return FMUInfo(archive.path, md.modelName, md.fmiVersion, md.generationTool or "",
                   interfaces, archive.platforms(), archive.has_sources, capabilities,
                   list(variables_of(md).values()), problems, UnitCatalog(md.unitDefinitions))


def format_info(info: FMUInfo) -> str:
    """The report printed by ``tdcim-cosim inspect``."""
    fmi = info.fmi_version if info.supported else (
        f"{info.fmi_version}: not supported by tdcim-cosim (FMI 2.0 or 3.0 expected: export "
        "the model again as FMI 2.0 or 3.0)")
    lines = [f"FMU         {info.path}", f"model       {info.model_name}",
             f"FMI         {fmi}", f"tool        {info.generation_tool}",
             f"interfaces  {', '.join(info.interfaces)}",
             f"platforms   {', '.join(info.platforms) or 'none'}"
             f"{' (sources included)' if info.has_sources else ''}",
             "capabilities"]
    lines += [f"  {k} = {v}" for k, v in info.capabilities.items()]
    lines.append(f"variables ({len(info.variables)})")
    header = ("name", "causality", "variability", "type", "unit", "displayUnit", "quantity")
    arrays = any(v.dimensions for v in info.variables)
    header += ("dimensions",) * arrays
    rows = [header] + [(v.name, v.causality, v.variability, v.type_name, v.unit or "-",
                        v.display_unit or "-", v.quantity or "-",
                        *([f"[{', '.join(v.dimensions)}]" if v.dimensions else "-"] * arrays))
                       for v in info.variables]
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines += ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
              for r in rows]
    lines.append(f"validation  {'ok' if not info.problems else f'{len(info.problems)} problem(s)'}")
    lines += [f"  - {p}" for p in info.problems]
    return "\n".join(lines)


def guess_ports(variables: list[Variable], units: UnitCatalog | None = None
                ) -> dict[str, list[Variable]]:
    """Port -> the variables that look like it: by quantity, else by declared unit (a
    revolute joint's; failing that a prismatic joint's: Force [N], Position [m], ...),
    else by name; never an element of a matrix (``R[1,1]``). Revolute and prismatic joints
    mixed (as many positions [m] as forces [N] in): both, in the FMU's variable order."""
    units = units or UnitCatalog()
    rotary: dict[str, list[Variable]] = {}
    linear: dict[str, list[Variable]] = {}
    named: dict[str, list[Variable]] = {}
    for port, (causality, quantities, pattern) in _GUESSES.items():
        candidates = [v for v in variables if v.causality == causality and v.kind == "real"
                      and not v.dimensions and not _MATRIX_ELEMENT.search(v.name)]
        linear_quantities, linear_unit = _LINEAR[port]
        rotary[port] = ([v for v in candidates if v.quantity in quantities]
                        or [v for v in candidates if _fits(v.unit, _PORT_UNITS[port], units)])
        linear[port] = ([v for v in candidates if v.quantity in linear_quantities]
                        or [v for v in candidates if _fits(v.unit, linear_unit, units)])
        named[port] = [v for v in candidates if pattern.search(v.name)
                       and (v.unit is None or _fits(v.unit, _PORT_UNITS[port], units))]
    # prismatic joints beside revolute ones: as many linear positions as force inputs (an
    # arm's end-effector position, with no force in, is no joint)
    mixed = bool(linear["tau"]) and len(linear["q"]) == len(linear["tau"])
    order = {id(v): i for i, v in enumerate(variables)}
    guesses: dict[str, list[Variable]] = {}
    for port in _GUESSES:
        if rotary[port] and mixed and (port in ("tau", "q")
                                       or len(linear[port]) == len(linear["tau"])):
            chosen = sorted(rotary[port] + linear[port], key=lambda v: order[id(v)])
        else:
            chosen = rotary[port] or linear[port] or named[port]
        if chosen:
            guesses[port] = chosen
    return guesses


def _fits(unit: str | None, port_unit: str, units: UnitCatalog) -> bool:
    """Whether a variable's unit is one of the port's dimension: compatible (the radian's
    exponent aside), and an angle-like unit when the port's has a radian, so that a
    dimensionless ``1`` is not taken for an angle (OpenModelica's ``rad`` [1] is)."""
    found, wanted = units.resolve(unit), KNOWN_UNITS[port_unit]
    if found is None or not found.compatible(wanted):
        return False
    named = KNOWN_UNITS.get(found.name)
    return found.exponents == wanted.exponents or (
        named is not None and named.exponents == wanted.exponents)


def start_variables(variables: list[Variable], found: list[Variable], port: str,
                    units: UnitCatalog) -> list[str]:
    """The settable variables (start parameters, or states with ``initial="exact"``) of
    the unit of ``port``, one per variable of ``found``; empty unless there is one each."""
    fits = [u for u in (found[0].unit,) if u] or [_PORT_UNITS[port]]
    settable = [v for v in variables if v.settable_before_initialization and v.kind == "real"
                and v.causality != "input" and not v.dimensions
                and (v.unit is None or _fits(v.unit, _si_name(fits[0], units), units))]
    named = [v for v in settable if _START_NAME.search(v.name)
             and any(_stem(f.name) in v.name for f in found)]
    named = named or [v for v in settable if _START_NAME.search(v.name) and v.unit]
    states = [v for v in settable if v.causality == "local"]
    for choice in (named, states):
        if len(choice) == len(found):
            return [v.name for v in choice]
    return []


def _si_name(unit: str, units: UnitCatalog) -> str:
    """The name in KNOWN_UNITS of the SI unit of ``unit``'s dimension (``m`` for ``mm``)."""
    found = units.resolve(unit)
    for name, known in KNOWN_UNITS.items():
        if found is not None and known.coherent and known.exponents == found.exponents and name:
            return name
    return unit


def _stem(name: str) -> str:
    return re.split(r"[\[.]", name)[0]


def mapping_skeleton(info: FMUInfo) -> str:
    """A ``plant:`` section with a guessed port mapping, as YAML with comments.

    Raises
    ------
    FMUError
        for an FMU of an FMI version tdcim-cosim does not run (FMI 1.0)
    """
    if not info.supported:
        raise FMUError(f"FMU {str(info.path)!r}: FMI {info.fmi_version} is not supported "
                       "(2.0 or 3.0 expected): export the model again as FMI 2.0 or 3.0")
    guesses = guess_ports(info.variables, info.units)
    ports = {port: [v.name for v in found] for port, found in guesses.items()}
    plant: dict = {"fmu": str(info.path), "ports": ports}
    start = {p: start_variables(info.variables, guesses[p], p, info.units)
             for p in ("q", "qd") if p in guesses}
    start = {p: names for p, names in start.items() if names}
    if start:
        plant["start"] = start
    text = yaml.safe_dump({"plant": plant}, sort_keys=False, default_flow_style=None)
    notes = ["# port mapping guessed by 'tdcim-cosim inspect --mapping': check it.",
             "# tau: joint torque inputs; q, qd, qdd: angle, velocity, acceleration outputs,",
             "# one variable per joint (qd and qdd are optional: estimated when missing).",
             "# Units come from the FMU; state one with {name: x, unit: deg} where missing."]
    unitless = [v.name for found in guesses.values() for v in found if v.unit is None]
    if unitless:
        notes.append(f"# no unit declared for {', '.join(unitless)}: state it, e.g. "
                     f"{{name: {unitless[0]}, unit: rad}}")
    if start:
        notes.append("# start: the FMU's start values set from the reference at t0")
    missing = [p for p in ("tau", "q") if p not in ports]
    if missing:
        notes.append(f"# no variable found for {', '.join(missing)}: map it by hand.")
    return "\n".join(notes) + "\n" + text
