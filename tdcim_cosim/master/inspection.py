"""What an FMU offers, read without instantiating it: for ``tdcim-cosim inspect``.

:func:`inspect_fmu` gives an :class:`FMUInfo` (FMI version, interfaces, platforms,
capabilities, variables with causality, variability, type, unit and display unit, fmpy's
validation problems); :func:`mapping_skeleton` guesses a port mapping (tau, q, qd, qdd)
from causality, declared type / quantity and names, as YAML to paste into an experiment.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from tdcim_cosim.master.archive import open_archive
from tdcim_cosim.master.slave import Variable, _read_description, _variable, validation_problems

_CAPABILITIES = ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                 "canGetAndSetFMUState", "providesDirectionalDerivative",
                 "providesDirectionalDerivatives", "needsCompletedIntegratorStep",
                 "canInterpolateInputs", "hasEventMode")

# port -> (causality, quantities, name pattern)
_GUESSES = {
    "tau": ("input", {"Torque"}, re.compile(r"(^|[._\[])(tau|torque|trq|moment|m_?cmd)", re.I)),
    "q": ("output", {"Angle"}, re.compile(r"(^|[._])(q|phi|angle|theta|pos|position)"
                                          r"($|[._\[])", re.I)),
    "qd": ("output", {"AngularVelocity"}, re.compile(r"(^|[._])(qd|w|omega|speed|vel|"
                                                     r"velocity|dphi)($|[._\[])", re.I)),
    "qdd": ("output", {"AngularAcceleration"}, re.compile(r"(^|[._])(qdd|a|alpha|acc|"
                                                          r"accel|acceleration)($|[._\[])",
                                                          re.I)),
}
_UNIT_DIMENSIONS = {"tau": "N.m", "q": "rad", "qd": "rad/s", "qdd": "rad/s2"}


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
                   [_variable(v) for v in md.modelVariables], problems)


def format_info(info: FMUInfo) -> str:
    """The report printed by ``tdcim-cosim inspect``."""
    lines = [f"FMU         {info.path}", f"model       {info.model_name}",
             f"FMI         {info.fmi_version}", f"tool        {info.generation_tool}",
             f"interfaces  {', '.join(info.interfaces)}",
             f"platforms   {', '.join(info.platforms) or 'none'}"
             f"{' (sources included)' if info.has_sources else ''}",
             "capabilities"]
    lines += [f"  {k} = {v}" for k, v in info.capabilities.items()]
    lines.append(f"variables ({len(info.variables)})")
    header = ("name", "causality", "variability", "type", "unit", "displayUnit", "quantity")
    rows = [header] + [(v.name, v.causality, v.variability, v.type_name, v.unit or "-",
                        v.display_unit or "-", v.quantity or "-") for v in info.variables]
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines += ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
              for r in rows]
    lines.append(f"validation  {'ok' if not info.problems else f'{len(info.problems)} problem(s)'}")
    lines += [f"  - {p}" for p in info.problems]
    return "\n".join(lines)


def guess_ports(variables: list[Variable]) -> dict[str, list[Variable]]:
    """Port -> the variables that look like it (quantity first, then names)."""
    guesses: dict[str, list[Variable]] = {}
    for port, (causality, quantities, pattern) in _GUESSES.items():
        candidates = [v for v in variables if v.causality == causality and v.kind == "real"]
        by_quantity = [v for v in candidates if v.quantity in quantities]
        chosen = by_quantity or [v for v in candidates if pattern.search(v.name)]
        if chosen:
            guesses[port] = chosen
    return guesses


def mapping_skeleton(info: FMUInfo) -> str:
    """A ``plant:`` section with a guessed port mapping, as YAML with comments."""
    ports: dict[str, list] = {}
    for port, found in guess_ports(info.variables).items():
        ports[port] = [v.name if v.unit else {"name": v.name, "unit": _UNIT_DIMENSIONS[port]}
                       for v in found]
    plant = {"plant": {"fmu": str(info.path), "ports": ports}}
    text = yaml.safe_dump(plant, sort_keys=False, default_flow_style=None)
    notes = ["# port mapping guessed by 'tdcim-cosim inspect --mapping': check it.",
             "# tau: joint torque inputs; q, qd, qdd: angle, velocity, acceleration outputs,",
             "# one variable per joint (qd and qdd are optional: estimated when missing).",
             "# Units come from the FMU; state one with {name: x, unit: deg} where missing."]
    missing = [p for p in ("tau", "q") if p not in ports]
    if missing:
        notes.append(f"# no variable found for {', '.join(missing)}: map it by hand.")
    return "\n".join(notes) + "\n" + text
