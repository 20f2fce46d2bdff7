"""The units of a slave's port: which unit each FMU variable is in, and the conversion.

On the master's side every port is in the coherent SI unit of its dimension (rad, rad/s,
N.m); the FMU's variables may be in any unit of that dimension (deg, rpm, mN.m). For each
variable the unit is, in this order: the one stated in the port mapping, the one the FMU
declares (``unit`` of the variable or of its declared type), or — for a variable without
a unit — the port's SI unit, with a warning. :func:`resolve_port` does this once, when the
system is built, and gives the scale and offset per variable that the port applies.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tdcim_cosim.errors import UserError
from tdcim_cosim.master.slave import Conversion, FMUModel, FMUWarning
from tdcim_cosim.master.units import KNOWN_UNITS, Unit, conversion, convert, si_unit


class UnitError(UserError):
    """A unit that is unknown or does not fit the port it is connected to."""


@dataclass(frozen=True)
class PortUnits:
    """The resolved units of one port.

    Attributes
    ----------
    unit : Unit or None
        the port's unit on the master side (SI); None when no variable has a unit and
        none was asked for
    variable_units : tuple of (Unit or None)
        the unit of each FMU variable
    conversion : (ndarray, ndarray)
        scale and offset per variable: master value = scale * FMU value + offset
    """

    unit: Unit | None
    variable_units: tuple[Unit | None, ...]
    conversion: Conversion

    def describe(self, names: Sequence[str]) -> str:
        """``'joint.angle' [deg]`` for the variables of the port, for messages."""
        return ", ".join(f"{n!r} [{u.name if u else 'no unit'}]"
                         for n, u in zip(names, self.variable_units, strict=True))


def master_unit(name: str | None) -> Unit | None:
    """The SI unit called ``name`` (``rad``, ``N.m``); None for None."""
    if name is None:
        return None
    unit = KNOWN_UNITS.get(name)
    if unit is None or unit.factor != 1.0 or unit.offset != 0.0:
        raise UnitError(f"{name!r} is not a coherent SI unit the master can work in")
    return unit


def resolve_port(model: FMUModel, where: str, names: Sequence[str],
                 explicit: Sequence[str | None] | None = None,
                 port_unit: str | None = None) -> PortUnits:
    """Units and conversion of a port of FMU variables ``names``.

    Parameters
    ----------
    model : FMUModel
        the FMU
    where : str
        the port, for messages (``plant.q``)
    names : sequence of str
        FMU variable names
    explicit : sequence of (str or None), optional
        units stated in the mapping, one per variable (None: the FMU's)
    port_unit : str, optional
        the SI unit the master expects on this port (``rad``); default the SI unit of
        the variables' dimension

    Raises
    ------
    UnitError
        an unknown unit, variables of different dimensions, or a variable whose unit
        does not fit the port's unit (naming both)
    """
    explicit = list(explicit) if explicit is not None else [None] * len(names)
    units = [_variable_unit(model, where, n, u) for n, u in zip(names, explicit, strict=True)]
    master = master_unit(port_unit)
    known = [u for u in units if u is not None]
    if master is None and known:
        master = si_unit(known[0])
    scales, offsets = np.ones(len(names)), np.zeros(len(names))
    for j, (name, unit) in enumerate(zip(names, units, strict=True)):
        if unit is None:
            if master is not None and explicit[j] is None:
                warnings.warn(f"{where}: FMU {model.model_name!r} variable {name!r} has no "
                              f"unit; assumed to be in {master.name!r} (state it in the "
                              f"mapping, e.g. {{name: {name}, unit: {master.name}}})",
                              FMUWarning, stacklevel=3)
            units[j] = master
            continue
        if not unit.compatible(master):
            raise UnitError(f"{where}: FMU {model.model_name!r} variable {name!r} is in "
                            f"{unit.name!r} [{unit.dimension}], which cannot be converted "
                            f"to the port's {master.name!r} [{master.dimension}]")
        scales[j], offsets[j] = conversion(unit, master)
    return PortUnits(master, tuple(units), (scales, offsets))


def _variable_unit(model: FMUModel, where: str, name: str, explicit: str | None
                   ) -> Unit | None:
    declared = model.variables[name].unit
    stated = explicit if explicit is not None else declared
    if stated is None:
        return None
    unit = model.units.resolve(stated)
    if unit is None:
        source = "stated in the mapping" if explicit is not None else "declared by the FMU"
        raise UnitError(f"{where}: unit {stated!r} of FMU {model.model_name!r} variable "
                        f"{name!r} ({source}) is unknown: neither defined in its "
                        f"UnitDefinitions nor one of {sorted(n for n in KNOWN_UNITS if n)}")
    if explicit is not None and declared is not None and declared != explicit:
        warnings.warn(f"{where}: FMU {model.model_name!r} declares {name!r} in "
                      f"{declared!r}, the mapping says {explicit!r}: using {explicit!r}",
                      FMUWarning, stacklevel=3)
    return unit


def parameter_value(model: FMUModel, name: str, value: float, unit: str | None) -> float:
    """``value`` given in ``unit`` converted to the unit FMU variable ``name`` is in.

    Raises
    ------
    UnitError
        unknown unit, or one that does not fit the variable's unit
    """
    if unit is None:
        return value
    given = model.units.resolve(unit)
    if given is None:
        raise UnitError(f"parameter {name!r} of FMU {model.model_name!r}: unknown unit "
                        f"{unit!r}")
    declared = model.variables[name].unit
    target = model.units.resolve(declared) if declared else si_unit(given)
    if target is None:
        raise UnitError(f"parameter {name!r} of FMU {model.model_name!r}: its unit "
                        f"{declared!r} is unknown, so {unit!r} cannot be converted")
    if not given.compatible(target):
        raise UnitError(f"parameter {name!r} of FMU {model.model_name!r} is in "
                        f"{target.name!r} [{target.dimension}], not convertible from "
                        f"{unit!r} [{given.dimension}]")
    return convert(value, given, target)
