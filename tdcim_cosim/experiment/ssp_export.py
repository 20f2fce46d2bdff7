"""An experiment's system for one controller as an SSP 1.0 package (System Structure and
Parameterization, https://ssp-standard.org): ``SystemStructure.ssd`` with a component per
FMU — ``plant``, the experiment's components, ``ref`` (the reference as a table FMU,
:mod:`~tdcim_cosim.experiment.reference_fmu`) and ``ctrl`` (the controller FMU) — their
connectors with units, the connections variable by variable, and the parameter values of
each component as ``resources/<name>.ssv``; the FMUs as ``resources/<name>.fmu``.

What SSP does not say is written as an annotation of the system
(``org.tdcim-cosim.master``): the communication step, the algorithm, and that ``ctrl`` has
direct feedthrough (declared in its FMU's ModelStructure) and must be evaluated at t_k
before the plant steps. Values are written with Python's shortest round-trip ``repr``,
so they are read back exactly.
"""

from __future__ import annotations

import re
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.controller_slaves import open_controller_fmu
from tdcim_cosim.experiment.reference_fmu import PORTS as REFERENCE_PORTS
from tdcim_cosim.experiment.reference_fmu import reference_fmu
from tdcim_cosim.experiment.runner import component_models, describe_system, plant_model
from tdcim_cosim.experiment.schema import Experiment
from tdcim_cosim.master.slave import FMUModel
from tdcim_cosim.master.system import SystemDescription

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
FMU_TYPE = "application/x-fmu-sharedlibrary"
ANNOTATION = "org.tdcim-cosim.master"
_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

for prefix, uri in (("ssd", SSD), ("ssc", SSC), ("ssv", SSV)):
    ET.register_namespace(prefix, uri)


@dataclass(frozen=True)
class ExportedComponent:
    """One component of the package: its FMU and what the SSD says of it."""

    name: str
    model: FMUModel
    connectors: list[str]
    parameters: dict[str, float | int | bool]


def export_ssp(experiment: Experiment, label: str, out: Path, *, fmi_version: int | None = None,
               force: bool = False) -> Path:
    """Write the SSP package of ``experiment`` with controller ``label`` to ``out``.

    Parameters
    ----------
    experiment : Experiment
    label : str
        the controller (a built-in class: its controller FMU; or a controller FMU file)
    out : Path
        the ``.ssp`` file
    fmi_version : int, optional
        FMI version of the built-in FMUs (plant, reference, controller); default: the
        plant's
    force : bool
        replace an existing file

    Raises
    ------
    ExperimentError
        unknown label, a controller with no FMU, or ``out`` exists
    """
    out = Path(out)
    if out.exists() and not force:
        raise ExperimentError(f"{out} exists; use --force to replace it")
    spec = _controller(experiment, label, fmi_version)
    version = fmi_version or experiment.plant.version
    if experiment.plant.builtin is not None:
        experiment = experiment.model_copy(update={"plant": experiment.plant.model_copy(
            update={"fmi_version": version})})
    trajectory = experiment.trajectory.build()
    ref_path = reference_fmu(trajectory, start_time=experiment.start_time, step=experiment.step,
                             n_steps=experiment.n_steps, fmi_version=version)
    with plant_model(experiment) as plant, component_models(experiment) as components, \
            open_controller_fmu(spec, experiment.plant.n) as ctrl, FMUModel(ref_path) as ref:
        description = describe_system(experiment, plant, trajectory, ctrl,
                                      components=components, spec=spec)
        _write(out, experiment, label, description, ref)
    return out


def _controller(experiment: Experiment, label: str, fmi_version: int | None):
    labels = [c.label for c in experiment.controllers]
    if label not in labels:
        raise ExperimentError(f"--label {label!r}: no such controller in "
                              f"{experiment.source or experiment.name}; labels: "
                              f"{', '.join(labels)}")
    spec = experiment.controllers[labels.index(label)]
    if spec.fmu is None:
        from tdcim_cosim.experiment.controller_fmus import fmu_name

        try:
            fmu_name(spec.make(experiment.plant.n))
        except ValueError as err:
            raise ExperimentError(f"controller {label!r}: {err}; export needs a controller "
                                  "FMU") from None
        spec = spec.model_copy(update={"fmu": "builtin"})
    if spec.builtin_fmu:
        spec = spec.model_copy(update={"fmi_version": fmi_version or experiment.plant.version})
    return spec


# ------------------------------------------------------------------------------ writing


def _components(description: SystemDescription, ref: FMUModel, n: int
                ) -> list[ExportedComponent]:
    out = []
    for name, slave in description.slaves.items():
        connectors = [v for names in slave.ports.values() for v in names]
        out.append(ExportedComponent(name, slave.model, connectors, dict(slave.parameters)))
    ref_connectors = [f"{p}[{i + 1}]" for p in REFERENCE_PORTS for i in range(n)]
    out.insert(len(out) - 1, ExportedComponent("ref", ref, ref_connectors, {}))
    return out


def _variable_names(description: SystemDescription, element: str, port: str, n: int
                    ) -> list[str]:
    if element == "ref":
        return [f"{port}[{i + 1}]" for i in range(n)]
    return description.slaves[element].ports[port]


def _connections(description: SystemDescription, n: int) -> list[tuple[str, str, str, str]]:
    """(startElement, startConnector, endElement, endConnector), variable by variable."""
    rows = []
    for c in description.connections:
        sources = _variable_names(description, c.source.element, c.source.port, n)
        targets = _variable_names(description, c.target.element, c.target.port, n)
        rows.extend((c.source.element, s, c.target.element, t)
                    for s, t in zip(sources, targets, strict=True))
    return rows


def _q(namespace: str, tag: str) -> str:
    return f"{{{namespace}}}{tag}"


def _write(out: Path, experiment: Experiment, label: str, description: SystemDescription,
           ref: FMUModel) -> None:
    n = experiment.plant.n
    components = _components(description, ref, n)
    units: dict[str, object] = {}
    root = ET.Element(_q(SSD, "SystemStructureDescription"), version="1.0",
                      name=f"{experiment.name}-{label}", generationTool="tdcim-cosim")
    system = ET.SubElement(root, _q(SSD, "System"), name=experiment.name,
                           description=f"{experiment.name} with controller {label}")
    elements = ET.SubElement(system, _q(SSD, "Elements"))
    for comp in components:
        _component(elements, comp, units)
    connections = ET.SubElement(system, _q(SSD, "Connections"))
    for start, start_connector, end, end_connector in _connections(description, n):
        ET.SubElement(connections, _q(SSD, "Connection"), startElement=start,
                      startConnector=start_connector, endElement=end,
                      endConnector=end_connector)
    _annotation(system, experiment)
    if units:
        unit_list = ET.SubElement(root, _q(SSD, "Units"))
        for name, unit in units.items():
            _unit(unit_list, name, unit)
    ET.SubElement(root, _q(SSD, "DefaultExperiment"), startTime=repr(experiment.start_time),
                  stopTime=repr(experiment.start_time + experiment.duration))
    ET.indent(root)
    with tempfile.TemporaryDirectory(prefix="ssp-") as tmp:
        path = Path(tmp) / out.name
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("SystemStructure.ssd", ET.tostring(root, encoding="UTF-8",
                                                           xml_declaration=True))
            for comp in components:
                zf.write(comp.model.path, f"resources/{comp.name}.fmu")
                if comp.parameters:
                    zf.writestr(f"resources/{comp.name}.ssv", _ssv(comp, units))
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(path, out)


def _component(elements: ET.Element, comp: ExportedComponent, units: dict) -> None:
    e = ET.SubElement(elements, _q(SSD, "Component"), name=comp.name, type=FMU_TYPE,
                      source=f"resources/{comp.name}.fmu")
    connectors = ET.SubElement(e, _q(SSD, "Connectors"))
    names = list(dict.fromkeys([*comp.connectors, *comp.parameters]))
    for name in names:
        var = comp.model.variables[name]
        kind = "parameter" if var.causality == "parameter" else var.causality
        c = ET.SubElement(connectors, _q(SSD, "Connector"), name=name, kind=kind)
        _typed(c, SSC, var, comp.model, units)
    if comp.parameters:
        bindings = ET.SubElement(e, _q(SSD, "ParameterBindings"))
        ET.SubElement(bindings, _q(SSD, "ParameterBinding"),
                      source=f"resources/{comp.name}.ssv")


def _typed(parent: ET.Element, namespace: str, var, model: FMUModel, units: dict,
           value: object = None) -> None:
    """The type element (``Real unit=...``, ``Integer``, ``Boolean``) of a variable."""
    tag = {"real": "Real", "integer": "Integer", "boolean": "Boolean"}.get(var.kind, "String")
    attrs = {}
    if value is not None:
        attrs["value"] = (str(bool(value)).lower() if tag == "Boolean" else
                          repr(float(value)) if tag == "Real" else str(int(value)))
    if tag == "Real" and var.unit:
        attrs["unit"] = var.unit
        unit = model.units.resolve(var.unit)
        if unit is not None:
            units.setdefault(var.unit, unit)
    ET.SubElement(parent, _q(namespace, tag), attrs)


def _ssv(comp: ExportedComponent, units: dict) -> bytes:
    root = ET.Element(_q(SSV, "ParameterSet"), version="1.0", name=comp.name)
    parameters = ET.SubElement(root, _q(SSV, "Parameters"))
    used: dict = {}
    for name, value in comp.parameters.items():
        p = ET.SubElement(parameters, _q(SSV, "Parameter"), name=name)
        _typed(p, SSV, comp.model.variables[name], comp.model, used, value)
    if used:
        unit_list = ET.SubElement(root, _q(SSV, "Units"))
        for name, unit in used.items():
            _unit(unit_list, name, unit)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _unit(parent: ET.Element, name: str, unit) -> None:
    u = ET.SubElement(parent, _q(SSC, "Unit"), name=name)
    base = {b: str(e) for b, e in zip(_BASE, unit.exponents, strict=True) if e}
    if unit.factor != 1.0:
        base["factor"] = repr(unit.factor)
    if unit.offset != 0.0:
        base["offset"] = repr(unit.offset)
    ET.SubElement(u, _q(SSC, "BaseUnit"), base)


def _annotation(system: ET.Element, experiment: Experiment) -> None:
    annotations = ET.SubElement(system, _q(SSD, "Annotations"))
    a = ET.SubElement(annotations, _q(SSC, "Annotation"), type=ANNOTATION)
    ET.SubElement(a, "Master", step=repr(experiment.step), algorithm=experiment.algorithm,
                  feedthrough="ctrl",
                  note="ctrl has direct feedthrough: set its inputs at t_k and get tau "
                       "before the plant's doStep(t_k, L); its doStep commits the step")


def safe_name(text: str) -> str:
    """A file-name-safe version of a label."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)
