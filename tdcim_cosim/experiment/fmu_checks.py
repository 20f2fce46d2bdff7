"""The experiment's names checked against an FMU's variables: ports, recorded outputs,
parameters and start values of the plant and of components exist with the right causality
and type. Run when the FMU is opened, before any simulation."""

from __future__ import annotations

import math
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
            raise ExperimentError(f"{where}[{j}]: FMU {fmu!r} has no variable {name!r}"
                                  f"{_array_hint(variables, name)}")
        if getattr(var, "dimensions", ()):
            raise ExperimentError(f"{where}[{j}]: {name!r} of FMU {fmu!r} is an FMI 3.0 "
                                  f"array [{', '.join(var.dimensions)}]: array variables "
                                  "cannot be mapped yet (map scalar variables)")
        if var.causality != wanted:
            raise ExperimentError(f"{where}[{j}]: {name!r} is not an {wanted} of FMU "
                                  f"{fmu!r} (causality: {var.causality})")
        if var.kind not in kinds or (wanted == "input" and var.kind != "real"):
            raise ExperimentError(f"{where}[{j}]: {name!r} of FMU {fmu!r} is of type "
                                  f"{getattr(var, 'type_name', var.kind)}; expected a "
                                  "Real/Float64 variable")


def _array_hint(variables: dict[str, Any], name: str) -> str:
    """``; 'u' is an array ...`` when ``name`` is an element ``u[1]`` of an array ``u``."""
    base = name.split("[")[0]
    var = variables.get(base)
    if base == name or var is None or not getattr(var, "dimensions", ()):
        return ""
    return (f"; {base!r} is an FMI 3.0 array [{', '.join(var.dimensions)}], whose elements "
            "cannot be mapped one by one yet")


def array_size(var: Any) -> int | None:
    """Elements of an FMI 3.0 array of fixed dimensions; None for a scalar or for an
    array sized by a structural parameter."""
    dims = getattr(var, "dimensions", ())
    if not dims or not all(d.isdigit() for d in dims):
        return None
    return math.prod(int(d) for d in dims)


def _check_array_parameter(var: Any, name: str, value: Any, key: str, fmu: str) -> None:
    """An array parameter: fixed dimensions, set whole (a list of its size) or by element."""
    dims = ", ".join(var.dimensions)
    size = array_size(var)
    if size is None:
        raise ExperimentError(f"{key}: {name!r} of FMU {fmu!r} is an FMI 3.0 array [{dims}] "
                              "sized by a structural parameter: only arrays of fixed "
                              "dimensions can be set")
    if isinstance(value, dict):
        raise ExperimentError(f"{key}: give the FMI 3.0 array {name!r} of FMU {fmu!r} as "
                              f"plain numbers in its unit ({var.unit or 'none'})")
    count = len(value) if isinstance(value, list) else 1
    if count != size:
        raise ExperimentError(f"{key}: {name!r} of FMU {fmu!r} is an FMI 3.0 array [{dims}]: "
                              f"expected a list of {size} numbers (or one element "
                              f"{name}[i], i = 1..{size}), got {count}")


def _array_element(variables: dict[str, Any], name: str) -> tuple[Any, int] | None:
    """(the array, 1-based index) when ``name`` is ``a[i]`` of a 1-D array ``a``."""
    base, _, rest = name.partition("[")
    var = variables.get(base)
    if var is None or not rest.endswith("]") or not rest[:-1].strip().isdigit() \
            or len(getattr(var, "dimensions", ())) != 1:
        return None
    return var, int(rest[:-1])


def _check_parameter_names(variables: dict[str, Any], parameters: dict[str, Any], where: str,
                           fmu: str, *, indexed: bool = False) -> None:
    for j, name in enumerate(parameters):
        var = variables.get(name)
        key = f"{where}[{j}]" if indexed else f"{where}.parameters.{name}"
        element = None if var is not None else _array_element(variables, name)
        if element is not None:
            array, index = element
            size = array_size(array)
            if size is None or isinstance(parameters[name], (dict, list)) \
                    or not 1 <= index <= size:
                raise ExperimentError(
                    f"{key}: {name!r}: {array.name!r} of FMU {fmu!r} is an FMI 3.0 array "
                    f"[{', '.join(array.dimensions)}]; an element is set by a plain number, "
                    f"{array.name}[i] with i = 1..{size or 'n'} (fixed dimensions only)")
            continue
        if var is not None and var.causality == "structuralParameter":
            raise ExperimentError(f"{key}: {name!r} of FMU {fmu!r} is a structural "
                                  "parameter (it sets array sizes): tdcim-cosim does not "
                                  "enter Configuration Mode to set it; leave it at its start")
        if var is not None and getattr(var, "dimensions", ()):
            _check_array_parameter(var, name, parameters[name], key, fmu)
        elif isinstance(parameters[name], list):
            raise ExperimentError(f"{key}: {name!r} of FMU {fmu!r} is a scalar; a list is "
                                  "for an FMI 3.0 array parameter")
        if var is None or not var.settable_before_initialization:
            why = ("" if var is None else f" ({name!r} is {var.causality}, initial "
                   f"{var.initial or 'calculated'}: FMI does not allow setting it before "
                   "initialization)")
            raise ExperimentError(f"{key}: FMU {fmu!r} has no parameter {name!r}{why}")
