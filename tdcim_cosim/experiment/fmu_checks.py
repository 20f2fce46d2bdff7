"""The experiment's names checked against an FMU's variables: ports, recorded outputs,
parameters and start values of the plant and of components exist with the right causality
and type. Run when the FMU is opened, before any simulation."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from tdcim_cosim.errors import ExperimentError

if TYPE_CHECKING:
    from tdcim_cosim.experiment.schema import Component, Plant


def check_plant_variables(plant: Plant, variables: dict[str, Any], *,
                          source: str | Path | None = None) -> None:
    """Check ports, recorded outputs and parameters against the FMU's variables.

    Parameters
    ----------
    plant : Plant
        the plant section
    variables : dict
        FMU variable name -> :class:`tdcim_cosim.master.slave.Variable`
    source : path-like, optional
        the experiment file, for the message

    Raises
    ------
    ExperimentError
        naming the key (``plant.ports.q[0]``) and the FMU
    """
    where = f"{source or '<experiment>'}: plant"
    fmu = plant.label
    for port, names in plant.port_map.mapping().items():
        wanted = "input" if port == "tau" else "output"
        kinds = ("integer", "real") if port == "mode" else ("real",)
        _check_port(variables, names, wanted, kinds, f"{where}.ports.{port}", fmu)
    for j, name in enumerate(plant.recorded_outputs):
        if getattr(variables.get(name), "causality", None) != "output":
            raise ExperimentError(f"{where}.record[{j}]: FMU {fmu!r} has no output {name!r}")
    _check_parameter_names(variables, plant.parameters, where, fmu)
    if plant.start is not None:
        for port, names in zip(("q", "qd"), plant.start_names, strict=True):
            _check_parameter_names(variables, dict.fromkeys(names), f"{where}.start.{port}",
                                   fmu, indexed=True)


def check_component_variables(component: Component, variables: dict[str, Any], *,
                              source: str | Path | None = None) -> None:
    """Check a component's ports and parameters against its FMU's variables.

    Raises
    ------
    ExperimentError
        naming the key (``components[drive].ports.tau[0]``) and the FMU
    """
    where = f"{source or '<experiment>'}: components[{component.name}]"
    fmu = component.builtin or component.fmu.name
    for port, names in component.mapping().items():
        first = variables.get(names[0])
        wanted = getattr(first, "causality", "output")
        wanted = wanted if wanted in ("input", "output") else "input or output"
        _check_port(variables, names, wanted, ("real", "integer"), f"{where}.ports.{port}",
                    fmu)
    _check_parameter_names(variables, component.parameters, where, fmu)


def _check_port(variables: dict[str, Any], names: list[str], wanted: str,
                kinds: tuple[str, ...], where: str, fmu: str) -> None:
    for j, name in enumerate(names):
        var = variables.get(name)
        if var is None:
            raise ExperimentError(f"{where}[{j}]: FMU {fmu!r} has no variable {name!r}")
        if var.causality != wanted:
            raise ExperimentError(f"{where}[{j}]: {name!r} is not an {wanted} of FMU "
                                  f"{fmu!r} (causality: {var.causality})")
        if var.kind not in kinds or (wanted == "input" and var.kind != "real"):
            raise ExperimentError(f"{where}[{j}]: {name!r} of FMU {fmu!r} is of type "
                                  f"{getattr(var, 'type_name', var.kind)}; expected a "
                                  "Real/Float64 variable")


def _check_parameter_names(variables: dict[str, Any], parameters: dict[str, Any], where: str,
                           fmu: str, *, indexed: bool = False) -> None:
    for j, name in enumerate(parameters):
        var = variables.get(name)
        if var is None or var.causality not in ("parameter", "input"):
            key = f"{where}[{j}]" if indexed else f"{where}.parameters.{name}"
            raise ExperimentError(f"{key}: FMU {fmu!r} has no parameter {name!r}")
