"""The ``sweep`` section of an experiment file, validated into typed objects.

Example::

    sweep:
      grid:                                   # cartesian product of the axes
        controllers[*].params.Mbar: {start: 0.05, stop: 2.5, step: 0.05}
        plant.parameters.tau_c: [0.0, 5.0]
      zip:                                    # lists of equal length, varied together
        controllers[*].params.KD: [10, 20, 40]
        controllers[*].params.KP: [25, 100, 400]
      random:                                 # n samples, reproducible from the seed
        n: 20
        seed: 1
        params:
          trajectory.acceleration: {uniform: [0.5, 2.0]}
          controllers[0].params.filter_time_constant: {loguniform: [1.0e-4, 1.0e-2]}
      controllers: [TDC, TDCIM]               # labels of the controllers to run (default all)
      metric: max_abs_error_deg               # default metric of the plots
      plots:                                  # default: curves against the first swept key
        - {x: controllers[*].params.Mbar}                          # 1-D, one curve per label
        - {x: controllers[*].params.Mbar, y: plant.parameters.tau_c, metric: rms_error_deg}
      stability_map:                          # largest bounded parameter / inertia per curve
        parameter: controllers[*].params.Mbar
        inertia: 1.0                          # M [kg.m2]
        series: plant.parameters.tau_c        # one bar per value

The sections present among ``grid``, ``zip`` and ``random`` are combined by cartesian
product. An axis is a list of values or a range ``{start, stop, step}`` (stop included
when it falls on the grid) or ``{start, stop, num, log}``. Keys are key paths (see
:mod:`tdcim_cosim.sweep.overrides`). Errors name the file and the key path, e.g.
``exp.yaml: sweep.grid.controllers[1].params.Mbar: item 3 (-1): ...``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PositiveFloat,
    PositiveInt,
    ValidationError,
    ValidationInfo,
    model_validator,
)

from tdcim_cosim.errors import ExperimentError, short_repr
from tdcim_cosim.experiment.metrics import METRICS as METRIC_REGISTRY

Metric = Literal[tuple(METRIC_REGISTRY)]  # type: ignore[valid-type]  # from the registry
METRICS: tuple[str, ...] = tuple(METRIC_REGISTRY)
SECTIONS = ("grid", "zip", "random")


def _fail(info: ValidationInfo | None, path: str, message: str) -> ExperimentError:
    """An ExperimentError for ``sweep.<path>``; not a ValueError, so pydantic lets it through."""
    source = (info.context or {}).get("source") if info is not None else None
    return ExperimentError(f"{source or '<experiment>'}: sweep.{path}: {message}")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class Distribution(_Strict):
    """One random axis: ``{uniform: [low, high]}`` or ``{loguniform: [low, high]}``."""

    uniform: tuple[float, float] | None = None
    loguniform: tuple[PositiveFloat, PositiveFloat] | None = None

    @model_validator(mode="after")
    def _one(self) -> Distribution:
        if (self.uniform is None) == (self.loguniform is None):
            raise ValueError("expected exactly one of 'uniform' or 'loguniform'")
        low, high = self.bounds
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"expected finite bounds with low < high, got [{low}, {high}]")
        return self

    @property
    def bounds(self) -> tuple[float, float]:
        """(low, high)."""
        return self.uniform if self.uniform is not None else self.loguniform

    def sample(self, rng: np.random.Generator, n: int) -> list[float]:
        """n values drawn with ``rng``."""
        low, high = self.bounds
        if self.uniform is not None:
            return [float(v) for v in rng.uniform(low, high, n)]
        return [float(v) for v in np.exp(rng.uniform(math.log(low), math.log(high), n))]


class RandomSection(_Strict):
    """``n`` points drawn from the distributions of ``params``, reproducible from ``seed``."""

    n: PositiveInt
    seed: int = 0
    params: dict[str, Distribution] = Field(min_length=1)


class PlotSpec(_Strict):
    """A figure: ``metric`` against ``x`` (curves per label) or over ``x`` and ``y`` (heat map).

    ``joint`` (1-based) picks a joint; the default is the largest value over the joints.
    """

    x: str
    y: str | None = None
    metric: Metric | None = None
    joint: PositiveInt | None = None


class StabilityMapSpec(_Strict):
    """Per controller curve, the largest ``parameter / inertia`` that stayed bounded."""

    parameter: str = "controllers[*].params.Mbar"
    inertia: PositiveFloat = 1.0
    series: str | None = None


class SweepSpec(_Strict):
    """A validated sweep section (see the module docstring)."""

    grid: dict[str, Any] | None = Field(default=None, min_length=1)
    zip_: dict[str, Any] | None = Field(default=None, alias="zip", min_length=1)
    random: RandomSection | None = None
    controllers: list[str] | None = Field(default=None, min_length=1)
    metric: Metric = "max_abs_error_deg"
    plots: list[PlotSpec] | None = None
    stability_map: StabilityMapSpec | None = None

    @model_validator(mode="after")
    def _consistent(self, info: ValidationInfo) -> SweepSpec:
        if self.grid is None and self.zip_ is None and self.random is None:
            raise _fail(info, "grid", "expected at least one of 'grid', 'zip' or 'random'")
        seen: dict[str, str] = {}
        for section, axes in self.axes().items():
            for key in axes:
                if key in seen:
                    raise _fail(info, f"{section}.{key}", f"also swept in '{seen[key]}'")
                seen[key] = section
        self._check_zip(info)
        self._check_references(info, list(seen))
        return self

    def axes(self) -> dict[str, dict[str, Any]]:
        """Section -> key path -> its raw axis (list, range or distribution)."""
        sections = {"grid": self.grid, "zip": self.zip_,
                    "random": self.random.params if self.random else None}
        return {name: dict(axes) for name, axes in sections.items() if axes}

    def _check_zip(self, info: ValidationInfo) -> None:
        lengths = {key: len(axis_values(v, f"zip.{key}", info))
                   for key, v in (self.zip_ or {}).items()}
        for key, v in (self.grid or {}).items():
            axis_values(v, f"grid.{key}", info)
        if len(set(lengths.values())) > 1:
            listed = ", ".join(f"{k}: {n}" for k, n in lengths.items())
            raise _fail(info, "zip", f"expected lists of equal length, got {listed}")

    def _check_references(self, info: ValidationInfo, swept: list[str]) -> None:
        refs = [(f"plots[{i}].{axis}", getattr(p, axis)) for i, p in enumerate(self.plots or [])
                for axis in ("x", "y")]
        if self.stability_map is not None:
            refs += [("stability_map.parameter", self.stability_map.parameter),
                     ("stability_map.series", self.stability_map.series)]
        for path, key in refs:
            if key is not None and key not in swept:
                raise _fail(info, path, f"{key!r} is not a swept key path (swept: "
                            f"{', '.join(swept)})")


def axis_values(axis: Any, path: str, info: ValidationInfo | None = None) -> list[Any]:
    """The values of a grid/zip axis: a non-empty list, or a range mapping.

    Parameters
    ----------
    axis : list or dict
        ``[v0, v1, ...]``, ``{start, stop, step}`` or ``{start, stop, num[, log]}``
    path : str
        ``grid.<key>``, for messages
    """
    if isinstance(axis, list) and axis:
        return list(axis)
    if isinstance(axis, dict):
        try:
            return Range.model_validate(axis).values()
        except ValidationError as err:
            where, message = error_location(err)
            raise _fail(info, f"{path}{'.' + where if where else ''}", message) from None
        except ValueError as err:
            raise _fail(info, path, str(err)) from None
    raise _fail(info, path, "expected a non-empty list of values or a range "
                      f"{{start, stop, step}} / {{start, stop, num}}, got {short_repr(axis)}")


class Range(_Strict):
    """``{start, stop, step}``: start, start + step, ... up to stop (included when on the
    grid); ``{start, stop, num, log}``: num values, evenly spaced (geometric with log)."""

    start: float
    stop: float
    step: PositiveFloat | None = None
    num: PositiveInt | None = None
    log: bool = False

    def values(self) -> list[float]:
        """The axis values, rounded to 12 significant digits (0.15, not 0.15000000000000002)."""
        if (self.step is None) == (self.num is None):
            raise ValueError("expected exactly one of 'step' or 'num'")
        if self.step is not None:
            if self.log:
                raise ValueError("'log' needs 'num', not 'step'")
            count = math.floor((self.stop - self.start) / self.step + 1e-9) + 1
            if count < 1:
                raise ValueError(f"stop {self.stop} is below start {self.start}")
            raw = [self.start + i * self.step for i in range(count)]
        elif self.log:
            if self.start <= 0 or self.stop <= 0:
                raise ValueError("'log' needs positive start and stop")
            raw = list(np.geomspace(self.start, self.stop, self.num))
        else:
            raw = list(np.linspace(self.start, self.stop, self.num))
        return [float(f"{v:.12g}") for v in raw]


def error_location(err: ValidationError) -> tuple[str, str]:
    """(key path, message) of the first error of a ValidationError."""
    e = err.errors(include_url=False)[0]
    path = ""
    for part in e["loc"]:
        path += f"[{part}]" if isinstance(part, int) else (f".{part}" if path else str(part))
    if e["type"] == "extra_forbidden":
        return path, "unknown key"
    message = "required key is missing" if e["type"] == "missing" else e["msg"]
    if e["type"] not in ("missing", "value_error") and "input" in e:
        message += f", got {short_repr(e['input'])}"
    return path, message.removeprefix("Value error, ")


def parse_sweep(raw: Any, *, source: str | Path | None = None) -> SweepSpec:
    """Validate a sweep section given as a dict (as read from YAML).

    Raises
    ------
    ExperimentError
        ``<source>: sweep.<key path>: <message>``
    """
    where = source or "<experiment>"
    if not isinstance(raw, dict):
        raise ExperimentError(f"{where}: sweep: expected a mapping with 'grid', 'zip' or "
                              f"'random', got {short_repr(raw)}")
    try:
        return SweepSpec.model_validate(raw, context={"source": str(where)})
    except ValidationError as err:
        path, message = error_location(err)
        raise ExperimentError(f"{where}: sweep{'.' + path if path else ''}: {message}") \
            from None
