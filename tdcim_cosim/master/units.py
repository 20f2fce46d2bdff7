"""Physical units as FMI defines them: SI base-unit exponents, a factor and an offset.

A value ``v`` in a unit is ``factor * v + offset`` in the SI base units of its
dimension (FMI 2.0 section 2.2.2, FMI 3.0 section 2.4.3). The master works in SI
(rad, rad/s, N.m); a port of an FMU whose variables are in other units gets a scale and
an offset per variable, computed once by :func:`conversion` when the system is built.

Unit names are resolved by :class:`UnitCatalog`: first the FMU's own
``<UnitDefinitions>`` (a ``<Unit>`` with a ``<BaseUnit>``, or one of its
``<DisplayUnit>`` elements), then the table :data:`KNOWN_UNITS` of common units
(``deg``, ``deg/s``, ``rpm``, ``mN.m``, ...).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

BASE_NAMES = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
"""The SI base units of FMI's ``<BaseUnit>``, in the order of :attr:`Unit.exponents`."""

Exponents = tuple[int, int, int, int, int, int, int, int]


@dataclass(frozen=True)
class Unit:
    """A unit: SI dimension and the affine map to SI.

    Attributes
    ----------
    name : str
        e.g. ``deg``
    exponents : tuple of int, length 8
        exponents of kg, m, s, A, K, mol, cd, rad
    factor, offset : float
        value in SI = factor * value + offset
    """

    name: str
    exponents: Exponents
    factor: float = 1.0
    offset: float = 0.0

    @property
    def dimension(self) -> str:
        """The SI dimension as text, e.g. ``kg.m2.s-2`` (``1`` if dimensionless)."""
        parts = [f"{b}{'' if e == 1 else e}" for b, e in zip(BASE_NAMES, self.exponents,
                                                               strict=True) if e]
        return ".".join(parts) or "1"

    def compatible(self, other: Unit) -> bool:
        """Whether both units have the same SI dimension."""
        return self.exponents == other.exponents

    def __str__(self) -> str:
        return self.name


def _dim(**exponents: int) -> Exponents:
    return tuple(exponents.get(b, 0) for b in BASE_NAMES)  # type: ignore[return-value]


_ANGLE, _VELOCITY, _ACCEL = _dim(rad=1), _dim(rad=1, s=-1), _dim(rad=1, s=-2)
_TORQUE = _dim(kg=1, m=2, s=-2)
_DEG = math.pi / 180.0


def _units(dimension: Exponents, table: dict[str, float]) -> dict[str, Unit]:
    return {name: Unit(name, dimension, factor) for name, factor in table.items()}


KNOWN_UNITS: dict[str, Unit] = {
    **_units(_ANGLE, {"rad": 1.0, "deg": _DEG, "rev": 2 * math.pi, "mrad": 1e-3}),
    **_units(_VELOCITY, {"rad/s": 1.0, "deg/s": _DEG, "rpm": 2 * math.pi / 60,
                         "rev/min": 2 * math.pi / 60, "1/min": 2 * math.pi / 60,
                         "rev/s": 2 * math.pi}),
    **_units(_ACCEL, {"rad/s2": 1.0, "rad/s^2": 1.0, "deg/s2": _DEG, "deg/s^2": _DEG}),
    **_units(_TORQUE, {"N.m": 1.0, "Nm": 1.0, "N*m": 1.0, "mN.m": 1e-3, "mNm": 1e-3,
                       "kN.m": 1e3, "N.cm": 1e-2}),
    **_units(_dim(s=1), {"s": 1.0, "ms": 1e-3, "us": 1e-6}),
    **_units(_dim(m=1), {"m": 1.0, "mm": 1e-3, "cm": 1e-2}),
    **_units(_dim(kg=1), {"kg": 1.0, "g": 1e-3}),
    **_units(_dim(kg=1, m=2), {"kg.m2": 1.0, "kg.m^2": 1.0, "g.cm2": 1e-7}),
    **_units(_dim(A=1), {"A": 1.0, "mA": 1e-3}),
    **_units(_dim(), {"1": 1.0, "": 1.0}),
}
"""Common units by name, used when an FMU does not define a unit it (or the mapping) names."""


class UnitCatalog:
    """The units an FMU defines, with :data:`KNOWN_UNITS` as fallback.

    Parameters
    ----------
    unit_definitions : iterable
        fmpy ``Unit`` objects (``ModelDescription.unitDefinitions``)
    """

    def __init__(self, unit_definitions: Iterable[object] = ()) -> None:
        self._units: dict[str, Unit] = {}
        self._display: dict[str, Unit] = {}
        for u in unit_definitions:
            base = getattr(u, "baseUnit", None)
            if base is None:
                continue
            unit = Unit(u.name, tuple(int(getattr(base, b, 0)) for b in BASE_NAMES),
                        float(base.factor), float(base.offset))
            self._units[unit.name] = unit
            for d in getattr(u, "displayUnits", ()):
                self._display.setdefault(d.name, _display_unit(unit, d))

    def resolve(self, name: str | None) -> Unit | None:
        """The unit called ``name``; None when unknown (or ``name`` is None).

        Order: an FMU ``<Unit>``, an FMU ``<DisplayUnit>``, :data:`KNOWN_UNITS`.
        """
        if name is None:
            return None
        return self._units.get(name) or self._display.get(name) or KNOWN_UNITS.get(name)


def _display_unit(unit: Unit, d: object) -> Unit:
    """A ``<DisplayUnit>`` of ``unit`` as a unit: display = df * value + do, value in unit."""
    df, do = float(getattr(d, "factor", 1.0)), float(getattr(d, "offset", 0.0))
    return Unit(d.name, unit.exponents, unit.factor / df, unit.offset - unit.factor * do / df)


def conversion(fmu_unit: Unit, master_unit: Unit) -> tuple[float, float]:
    """(scale, offset) with master value = scale * FMU value + offset.

    Parameters
    ----------
    fmu_unit : Unit
        the unit of the FMU variable
    master_unit : Unit
        the unit of the master's port (SI: factor 1, offset 0)

    Raises
    ------
    ValueError
        when the dimensions differ
    """
    if not fmu_unit.compatible(master_unit):
        raise ValueError(f"{fmu_unit.name!r} [{fmu_unit.dimension}] cannot be converted to "
                         f"{master_unit.name!r} [{master_unit.dimension}]")
    scale = fmu_unit.factor / master_unit.factor
    return scale, (fmu_unit.offset - master_unit.offset) / master_unit.factor


def si_unit(unit: Unit) -> Unit:
    """The coherent SI unit of ``unit``'s dimension (factor 1, offset 0), named by the
    first name of that dimension in :data:`KNOWN_UNITS` (``rad``, ``N.m``)."""
    names = [n for n, u in KNOWN_UNITS.items() if u.exponents == unit.exponents
             and u.factor == 1.0 and n]
    return Unit(names[0] if names else unit.dimension, unit.exponents)


def convert(value: float, source: Unit, target: Unit) -> float:
    """``value`` given in ``source`` expressed in ``target`` (same dimension)."""
    scale, offset = conversion(source, target)
    return scale * value + offset
