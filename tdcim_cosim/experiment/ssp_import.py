"""``plant: {ssp: system.ssp}``: an SSP 1.0 package as the plant of an experiment, with its
other components, their connections and their parameter values (SSV).

The package is parsed with fmpy's SSD reader (which also validates it against the SSP 1.0
schema); the connector types and units are read here. Element names follow
:mod:`~tdcim_cosim.experiment.ssp_export`: the component ``plant`` (another one with
``plant: {ssp: ..., component: name}``) is the plant; ``ctrl`` and ``ref``, if present, are
the controller and the reference of the package and are replaced by the experiment's
controllers and trajectory; every other component becomes an experiment component, its
connectors grouped into ports by base name (``tau[1]``, ``tau[2]`` -> port ``tau``).
Connections are checked (known elements and connectors, output to input, compatible
units) and grouped into port connections; the plant's ports come from its connections
to ``ctrl`` unless ``plant.ports`` is given.

Not supported, refused naming the element: nested systems, signal dictionaries, parameter
mappings, connections with a transformation, components that are not FMUs.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.master.portunits import parameter_value
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.master.system import SystemDescription
from tdcim_cosim.master.units import BASE_NAMES, KNOWN_UNITS, Unit
from tdcim_cosim.paths import cache_dir, in_folder, mark_used, prune

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSC = "{http://ssp-standard.org/SSP1/SystemStructureCommon}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
FMU_TYPES = (None, "application/x-fmu-sharedlibrary")
REPLACED = ("ctrl", "ref")
_INDEXED = re.compile(r"^(\w+)\[(\d+)\]$")
_PLANT_PORTS = ("tau", "q", "qd", "qdd", "tau_f", "mode")


@dataclass
class SspComponent:
    """A component of the package: its FMU, connectors (name -> (kind, type, unit)) and
    parameter values."""

    name: str
    fmu: Path
    connectors: dict[str, tuple[str, str, str | None]]
    parameters: dict[str, Any] = field(default_factory=dict)


@dataclass
class SspSystem:
    """What the importer takes from a package."""

    name: str
    components: dict[str, SspComponent]
    connections: list[tuple[str, str, str, str]]  # start element, connector, end, connector


class SspError(ExperimentError):
    """An SSP package the importer cannot use (one line, naming the element)."""


# --------------------------------------------------------------------------- reading


def read_ssp(path: Path, where: str = "ssp") -> SspSystem:
    """The system of the SSP package ``path``, extracted into the cache, checked."""
    if not Path(path).is_file():
        raise SspError(f"{where}: no such SSP file {str(path)!r}")
    folder = _extracted(Path(path), where)
    _validate(Path(path), where)
    root = ET.parse(folder / "SystemStructure.ssd").getroot()
    if root.tag != f"{SSD}SystemStructureDescription" or root.get("version") != "1.0":
        raise SspError(f"{where}: SystemStructure.ssd: only SSP 1.0 is supported "
                       f"(version {root.get('version')!r})")
    system = root.find(f"{SSD}System")
    units = _units(root)
    _refuse_unsupported(system, where)
    components = {c.get("name"): _component(c, folder, units, where)
                  for c in system.findall(f"{SSD}Elements/{SSD}Component")}
    connections = [(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
                    c.get("endConnector"))
                   for c in system.findall(f"{SSD}Connections/{SSD}Connection")]
    ssp = SspSystem(system.get("name"), components, connections)
    for c in connections:
        _check_connection(ssp, c, units, where)
    return ssp


def _extracted(path: Path, where: str) -> Path:
    """The folder in the cache that ``path`` is extracted into (once per content)."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:20]
    folder = cache_dir() / "ssp" / digest
    if folder.is_dir():
        return mark_used(folder)
    try:
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
            if "SystemStructure.ssd" not in names:
                raise SspError(f"{where}: {path.name} has no SystemStructure.ssd")
            if any(n.startswith("/") or ".." in Path(n).parts for n in names):
                raise SspError(f"{where}: {path.name}: unsafe member names")
            folder.parent.mkdir(parents=True, exist_ok=True)
            tmp = Path(tempfile.mkdtemp(prefix=".ssp-", dir=folder.parent))
            zf.extractall(tmp)
    except zipfile.BadZipFile:
        raise SspError(f"{where}: {path.name} is not an SSP package (not a ZIP file)") from None
    try:
        os.replace(tmp, folder)
    except OSError:  # extracted by another process meanwhile
        shutil.rmtree(tmp, ignore_errors=True)
    prune(folder.parent)
    return mark_used(folder)


def _validate(path: Path, where: str) -> None:
    from fmpy.ssp.ssd import read_ssd

    try:
        read_ssd(str(path), validate=True)
    except Exception as err:  # fmpy raises bare Exceptions
        lines = [x for x in str(err).splitlines() if x.strip()]
        detail = lines[1] if len(lines) > 1 else (lines[0] if lines else type(err).__name__)
        raise SspError(f"{where}: {path.name}: not a valid SSP 1.0 package: "
                       f"{detail.strip()}") from None


def _refuse_unsupported(system: ET.Element, where: str) -> None:
    checks = [(f"{SSD}Elements/{SSD}System", "nested system"),
              (f"{SSD}Elements/{SSD}SignalDictionaryReference", "signal dictionary reference"),
              (f"{SSD}SignalDictionaries", "signal dictionaries"),
              (f".//{SSD}ParameterMapping", "parameter mapping"),
              (f"{SSD}Connections/{SSD}Connection/{SSC}LinearTransformation",
               "connection with a linear transformation"),
              (f"{SSD}Connections/{SSD}Connection/{SSC}BooleanMappingTransformation",
               "connection with a mapping transformation")]
    for path, what in checks:
        e = system.find(path)
        if e is not None:
            name = e.get("name") or e.get("source") or ""
            raise SspError(f"{where}: {what} {name!r} in system {system.get('name')!r}: "
                           "not supported".replace(" '' ", " "))
    for c in system.findall(f"{SSD}Elements/{SSD}Component"):
        if c.get("type") not in FMU_TYPES:
            raise SspError(f"{where}: component {c.get('name')!r} is of type "
                           f"{c.get('type')!r}: only FMUs (application/x-fmu-sharedlibrary) "
                           "are supported")


def _units(root: ET.Element) -> dict[str, Unit]:
    units = {}
    for u in root.findall(f"{SSD}Units/{SSC}Unit"):
        base = u.find(f"{SSC}BaseUnit")
        attrs = base.attrib if base is not None else {}
        units[u.get("name")] = Unit(u.get("name"), tuple(int(attrs.get(b, 0))
                                                         for b in BASE_NAMES),
                                    float(attrs.get("factor", 1.0)),
                                    float(attrs.get("offset", 0.0)))
    return units


def _component(c: ET.Element, folder: Path, units: dict, where: str) -> SspComponent:
    name, source = c.get("name"), c.get("source")
    fmu = folder / source
    if not fmu.is_file():
        raise SspError(f"{where}: component {name!r}: no FMU {source!r} in the package")
    connectors = {}
    for k in c.findall(f"{SSD}Connectors/{SSD}Connector"):
        typed = next(iter(k), None)
        type_name = typed.tag.split("}")[-1] if typed is not None else "Real"
        unit = typed.get("unit") if typed is not None else None
        connectors[k.get("name")] = (k.get("kind"), type_name, unit)
    parameters: dict[str, Any] = {}
    for b in c.findall(f"{SSD}ParameterBindings/{SSD}ParameterBinding"):
        prefix = b.get("prefix") or ""
        sets = []
        if b.get("source"):
            sets.append(ET.parse(folder / b.get("source")).getroot())
        sets.extend(b.findall(f"{SSD}ParameterValues/{SSV}ParameterSet"))
        for s in sets:
            for p in s.findall(f"{SSV}Parameters/{SSV}Parameter"):
                parameters[p.get("name").removeprefix(prefix)] = _value(p)
    return SspComponent(name, fmu, connectors, parameters)


def _value(p: ET.Element) -> Any:
    typed = next(iter(p))
    kind, value = typed.tag.split("}")[-1], typed.get("value")
    if kind == "Real":
        v = float(value)
        return {"value": v, "unit": typed.get("unit")} if typed.get("unit") else v
    if kind == "Integer":
        return int(value)
    if kind == "Boolean":
        return value in ("true", "1")
    raise SspError(f"parameter {p.get('name')!r}: {kind} values are not supported")


def _resolve(unit: str | None, units: dict[str, Unit]) -> Unit | None:
    return None if unit is None else units.get(unit) or KNOWN_UNITS.get(unit)


def _check_connection(ssp: SspSystem, c: tuple[str, str, str, str], units: dict,
                      where: str) -> None:
    start, start_c, end, end_c = c
    text = f"connection {start}.{start_c} -> {end}.{end_c}"
    ends = []
    for element, connector, kinds in ((start, start_c, ("output", "inout", "parameter",
                                                         "calculatedParameter")),
                                      (end, end_c, ("input", "inout", "parameter"))):
        comp = ssp.components.get(element)
        if comp is None:
            raise SspError(f"{where}: {text}: no component {element!r} (components: "
                           f"{', '.join(ssp.components)})")
        if connector not in comp.connectors:
            raise SspError(f"{where}: {text}: component {element!r} has no connector "
                           f"{connector!r}")
        kind = comp.connectors[connector][0]
        if kind not in kinds:
            raise SspError(f"{where}: {text}: {element}.{connector} is an {kind}")
        ends.append(comp.connectors[connector])
    (_, _, u1), (_, _, u2) = ends
    a, b = _resolve(u1, units), _resolve(u2, units)
    if a is not None and b is not None and not a.compatible(b):
        raise SspError(f"{where}: {text}: incompatible units {u1!r} [{a.dimension}] and "
                       f"{u2!r} [{b.dimension}]")


# --------------------------------------------------------------------------- to an experiment


def expand_plant_ssp(data: dict[str, Any], *, base_dir: Path, source: str | None
                     ) -> dict[str, Any]:
    """The experiment ``data`` (a dict as read from YAML) with ``plant: {ssp: ...}``
    replaced by the package's plant FMU, parameters and ports, its other components
    added to ``components`` and its connections to ``connections`` (the experiment's own
    take precedence)."""
    plant = dict(data["plant"])
    where = f"{source or '<experiment>'}: plant.ssp"
    for key in ("builtin", "fmu", "fmi_version"):
        if key in plant:
            raise ExperimentError(f"{source or '<experiment>'}: plant.{key}: not with "
                                  "'ssp' (the package holds the plant FMU)")
    path = in_folder(str(plant.pop("ssp")), base_dir)
    name = plant.pop("component", "plant")
    ssp = read_ssp(path, where)
    if name not in ssp.components:
        raise SspError(f"{where}: no component {name!r} in system {ssp.name!r} (components: "
                       f"{', '.join(ssp.components)}); say which with plant.component")
    comp = ssp.components[name]
    ports = _ports_of(ssp, comp) if "ports" not in plant else None
    port_of = {v: p for p, vs in (ports or {}).items() for v in vs}
    if "ports" in plant:
        port_of = {(v if isinstance(v, str) else v["name"]).split(" [")[0]: p
                   for p, vs in plant["ports"].items() for v in vs}
    parameters = dict(comp.parameters)
    if plant.get("initial_state", "from_reference") == "from_reference":
        for key in [k for k in parameters if k.split("[")[0] in ("q_start", "qd_start")]:
            del parameters[key]
    plant["parameters"] = {**parameters, **plant.get("parameters", {})}
    plant["fmu"] = str(comp.fmu)
    plant["ssp"] = str(path)
    if ports is not None:
        plant["ports"] = ports
    components = [_component_entry(c) for n, c in ssp.components.items()
                  if n != name and n not in REPLACED]
    connections = _port_connections(ssp, name, port_of, where)
    own_targets = {t.split("<-")[0].strip() for t in data.get("connections", [])}
    connections = [c for c in connections if c.split("<-")[0].strip() not in own_targets]
    return {**data, "plant": plant,
            "components": [*components, *data.get("components", [])],
            "connections": [*connections, *data.get("connections", [])]}


def _base(connector: str) -> tuple[str, int]:
    m = _INDEXED.match(connector)
    return (m[1], int(m[2])) if m else (connector, 1)


def _ports_of(ssp: SspSystem, plant: SspComponent) -> dict[str, list[str]]:
    """The plant's ports from its connections with ``ctrl`` (and its tau_f / mode)."""
    found: dict[str, dict[int, str]] = {}
    for start, start_c, end, end_c in ssp.connections:
        if start == plant.name and end == "ctrl":
            port, i = _base(end_c)
            found.setdefault(port, {})[i] = start_c
        elif start == "ctrl" and end == plant.name:
            port, i = _base(start_c)
            found.setdefault(port, {})[i] = end_c
    if "tau" not in found:  # through a component (a drive): the plant's inputs
        inputs = [k for k, (kind, *_ ) in plant.connectors.items() if kind == "input"]
        found["tau"] = dict(enumerate(inputs, start=1))
    for port in ("tau_f", "mode"):
        names = sorted((k for k in plant.connectors if _base(k)[0] == port
                        and plant.connectors[k][0] == "output"), key=lambda k: _base(k)[1])
        if names:
            found[port] = dict(enumerate(names, start=1))
    return {p: [found[p][i] for i in sorted(found[p])] for p in _PLANT_PORTS if p in found}


def _component_entry(c: SspComponent) -> dict[str, Any]:
    ports: dict[str, list[tuple[int, str]]] = {}
    for name, (kind, *_) in c.connectors.items():
        if kind in ("input", "output"):
            port, i = _base(name)
            ports.setdefault(port, []).append((i, name))
    return {"name": c.name, "fmu": str(c.fmu), "parameters": c.parameters,
            "ports": {p: [n for _, n in sorted(v)] for p, v in ports.items()}}


def _element_port(ssp: SspSystem, element: str, connector: str, plant: str,
                  port_of: dict[str, str], text: str, where: str) -> tuple[str, str]:
    if element == plant:
        if connector not in port_of:
            raise SspError(f"{where}: {text}: plant connector {connector!r} is in none of the "
                           f"plant's ports ({', '.join(_PLANT_PORTS)})")
        return "plant", port_of[connector]
    return element, _base(connector)[0]


def _port_connections(ssp: SspSystem, plant: str, port_of: dict[str, str], where: str
                      ) -> list[str]:
    """The package's connections as ``target.port <- source.port``, without those the
    experiment makes by default (reference and plant into ctrl, ctrl.tau into the plant)."""
    grouped: dict[str, set[str]] = {}
    for start, start_c, end, end_c in ssp.connections:
        text = f"connection {start}.{start_c} -> {end}.{end_c}"
        if end == "ctrl" and start in ("ref", plant):
            continue  # default wiring
        if start == "ref":
            raise SspError(f"{where}: {text}: the reference 'ref' may feed only 'ctrl'")
        source = _element_port(ssp, start, start_c, plant, port_of, text, where)
        target = _element_port(ssp, end, end_c, plant, port_of, text, where)
        if source == ("ctrl", "tau") and target == ("plant", "tau"):
            continue  # default wiring
        grouped.setdefault(".".join(target), set()).add(".".join(source))
    out = []
    for target, sources in grouped.items():
        if len(sources) != 1:
            raise SspError(f"{where}: port {target} is fed from several ports "
                           f"({', '.join(sorted(sources))}): not supported")
        out.append(f"{target} <- {sources.pop()}")
    return out


# --------------------------------------------------------------------------- the whole system


def system_description(ssp: SspSystem) -> tuple[SystemDescription, list[FMUModel]]:
    """Every component of the package as a slave (connectors grouped into ports by base
    name, parameters from the SSV) with the package's connections: the system as the
    package describes it, reference and controller included. Returns the description and
    the FMU models to close after the run."""
    description, models = SystemDescription(), []
    for comp in ssp.components.values():
        model = FMUModel(comp.fmu)
        models.append(model)
        entry = _component_entry(comp)
        parameters = {name: (value if not isinstance(value, dict) else
                             parameter_value(model, name, value["value"], value["unit"]))
                      for name, value in comp.parameters.items()}
        description.add_slave(comp.name, model, ports=entry["ports"], parameters=parameters)
    grouped: dict[str, set[str]] = {}
    for start, start_c, end, end_c in ssp.connections:
        target = f"{end}.{_base(end_c)[0]}"
        grouped.setdefault(target, set()).add(f"{start}.{_base(start_c)[0]}")
    for target, sources in grouped.items():
        if len(sources) != 1:
            raise SspError(f"port {target} is fed from several ports "
                           f"({', '.join(sorted(sources))}): not supported")
        description.connect(f"{target} <- {sources.pop()}")
    return description, models
