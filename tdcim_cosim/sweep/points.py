"""The points of a sweep: expanded from the spec, then prepared (overridden, checked, keyed).

A point is a mapping key path -> value. Preparing it applies the overrides to a copy of
the base experiment (:func:`tdcim_cosim.sweep.overrides.apply_overrides`), checks the
plant parameters against the FMU, and derives the point's key: the SHA-256 of the
canonical JSON of the experiment that will run (without ``name``, ``description``,
``outputs``, ``sweep`` and ``execution``, which do not change results), the package version
and the SHA-256 of each file it opens (the FMUs, a table trajectory's CSV).
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from tdcim_cosim import __version__
from tdcim_cosim.errors import ExperimentError, UserError
from tdcim_cosim.experiment.fmu_checks import check_plant_variables
from tdcim_cosim.experiment.runner import fmu_source
from tdcim_cosim.experiment.schema import Experiment, load_experiment
from tdcim_cosim.sweep.files import (
    PLANT,
    experiment_files,
    file_hash,
    fmu_files,
    trajectory_files,
)
from tdcim_cosim.sweep.overrides import SELECT, Overrider, experiment_data
from tdcim_cosim.sweep.spec import SweepSpec, axis_values, parse_sweep

_NOT_RESULTS = ("name", "description", "outputs", "sweep", "execution", "process")


@dataclass(frozen=True)
class PreparedPoint:
    """A point ready to run, or the reason it cannot.

    Attributes
    ----------
    overrides : dict
        key path -> value
    key : str
        store key (64 hex digits)
    experiment : Experiment or None
        the experiment to run; None when the overrides are invalid
    error : str or None
        why the overrides are invalid
    """

    overrides: dict[str, Any]
    key: str
    experiment: Experiment | None
    error: str | None = None


def expand(spec: SweepSpec) -> list[dict[str, Any]]:
    """All points of a sweep: the product of its grid, zip and random sections.

    In the grid the first key varies slowest. With ``controllers`` in the spec, every
    point also selects those controllers (key ``controllers``).
    """
    factors: list[list[dict[str, Any]]] = []
    if spec.grid:
        axes = {k: axis_values(v, f"grid.{k}") for k, v in spec.grid.items()}
        factors.append([dict(zip(axes, combo, strict=True))
                        for combo in itertools.product(*axes.values())])
    if spec.zip_:
        axes = {k: axis_values(v, f"zip.{k}") for k, v in spec.zip_.items()}
        factors.append([dict(zip(axes, combo, strict=True))
                        for combo in zip(*axes.values(), strict=True)])
    if spec.random:
        factors.append(random_points(spec))
    points = [{k: v for part in combo for k, v in part.items()}
              for combo in itertools.product(*factors)]
    if spec.controllers:
        points = [{**p, SELECT: list(spec.controllers)} for p in points]
    return points


def random_points(spec: SweepSpec) -> list[dict[str, Any]]:
    """The ``n`` points of the random section (one generator, keys in file order)."""
    section = spec.random
    rng = np.random.default_rng(section.seed)
    columns = {key: d.sample(rng, section.n) for key, d in section.params.items()}
    return [{key: values[i] for key, values in columns.items()} for i in range(section.n)]


def check_values(base: Experiment, spec: SweepSpec) -> None:
    """Check every swept value alone against ``base`` (and the controller selection).

    Raises
    ------
    ExperimentError
        ``<file>: sweep.grid.<key path>: item i (value): <why>``
    """
    where = base.source or "<experiment>"
    preparer = Preparer(base)
    if spec.controllers:
        _check(preparer, {SELECT: list(spec.controllers)}, f"{where}: sweep.controllers")
    for section, axes in spec.axes().items():
        for key, axis in axes.items():
            values = (list(axis.bounds) if section == "random"
                      else axis_values(axis, f"{section}.{key}"))
            for i, value in enumerate(values):
                what = "bound" if section == "random" else "item"
                _check(preparer, {key: value},
                       f"{where}: sweep.{section}.{key}: {what} {i} ({value!r})")


def _check(preparer: Preparer, overrides: dict[str, Any], prefix: str) -> None:
    try:
        preparer.experiment(overrides)
    except ExperimentError as err:
        raise ExperimentError(f"{prefix}: {_unsourced(str(err), preparer.base)}") from None


def _unsourced(message: str, base: Experiment) -> str:
    return message.removeprefix(f"{base.source or '<experiment>'}: ")


def prepare_experiment(base: Experiment, overrides: Mapping[str, Any]) -> Experiment:
    """``base`` with ``overrides`` applied, its plant parameters checked against the FMU.

    Raises
    ------
    ExperimentError
        naming the key path
    """
    return Preparer(base).experiment(overrides)


def prepare(base: Experiment, overrides: Mapping[str, Any]) -> PreparedPoint:
    """The experiment and store key of one point (an error instead when it is invalid)."""
    return Preparer(base).prepare(overrides)


class Preparer:
    """:func:`prepare` for many points of one base experiment (a sweep's): the overrides
    applied by one :class:`~tdcim_cosim.sweep.overrides.Overrider` (each distinct section
    validated once), the plant's parameters checked against its FMU once per plant, each
    file hashed once. Same experiments, errors and keys as :func:`prepare` point by point.

    Parameters
    ----------
    base : Experiment
        the experiment the overrides apply to
    """

    def __init__(self, base: Experiment) -> None:
        self.base = base
        self._overrider = Overrider(base)
        self._checked: dict[int, Any] = {}  # id -> plant checked (kept: ids stay unique)
        self._fmus: dict[tuple[int, ...], tuple[tuple[Any, ...], dict[str, Path]]] = {}
        self._sha256: dict[Path, str] = {}
        self._base_data: dict[str, Any] | None = None

    def experiment(self, overrides: Mapping[str, Any]) -> Experiment:
        """As :func:`prepare_experiment`."""
        experiment = self._overrider.apply(overrides)
        plant = experiment.plant
        if self._checked.get(id(plant)) is not plant:
            check_plant_variables(plant, fmu_variables(experiment), source=experiment.source)
            self._checked[id(plant)] = plant
        return experiment

    def prepare(self, overrides: Mapping[str, Any]) -> PreparedPoint:
        """As :func:`prepare`."""
        overrides = dict(overrides)
        try:
            experiment = self.experiment(overrides)
        except UserError as err:
            if self._base_data is None:
                self._base_data = result_data(self.base)
            seed = {"base": self._base_data, "overrides": overrides, "version": __version__}
            return PreparedPoint(overrides, "invalid-" + _sha(seed), None,
                                 _unsourced(str(err), self.base))
        return PreparedPoint(overrides, _key(experiment, self._hashes(experiment)),
                             experiment)

    def files(self, experiment: Experiment) -> dict[str, Path]:
        """As :func:`~tdcim_cosim.sweep.files.experiment_files`, the FMUs looked up once
        per plant and components."""
        parts = (experiment.plant, *experiment.components)
        ids = tuple(id(p) for p in parts)
        known = self._fmus.get(ids)
        if known is None or any(a is not b for a, b in zip(known[0], parts, strict=True)):
            known = parts, fmu_files(experiment)
            self._fmus[ids] = known
        return {**known[1], **trajectory_files(experiment.trajectory)}

    def _hashes(self, experiment: Experiment) -> dict[str, str]:
        """Role -> SHA-256 of every file the experiment opens (each file hashed once)."""
        return {role: self._hash(path) for role, path in self.files(experiment).items()}

    def _hash(self, path: Path) -> str:
        if path not in self._sha256:
            self._sha256[path] = file_hash(path)
        return self._sha256[path]


def result_data(experiment: Experiment) -> dict[str, Any]:
    """What determines the results of an experiment, JSON-ready."""
    data = experiment_data(experiment)
    return {k: v for k, v in data.items() if k not in _NOT_RESULTS}


def point_key(experiment: Experiment) -> str:
    """The store key of an experiment: SHA-256 [hex] of its canonical JSON, the package
    version and the SHA-256 of every file it opens (the plant's FMU; the components' FMUs
    and the trajectory's files where it has them)."""
    return _key(experiment, file_hashes(experiment))


def file_hashes(experiment: Experiment) -> dict[str, str]:
    """Role -> SHA-256 [hex] of every file a run of ``experiment`` opens."""
    return {role: file_hash(path) for role, path in experiment_files(experiment).items()}


def _key(experiment: Experiment, hashes: dict[str, str]) -> str:
    hashes = dict(hashes)
    data = {"experiment": result_data(experiment), "version": __version__,
            "fmu": hashes.pop(PLANT)}
    if hashes:
        data["files"] = hashes
    return _sha(data)


def _sha(data: Any) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def fmu_variables(experiment: Experiment) -> dict[str, Any]:
    """Variable name -> :class:`tdcim_cosim.master.slave.Variable` of the plant's FMU, loaded as a
    run loads it (:func:`tdcim_cosim.experiment.runner.fmu_source`; cached per file and options)."""
    path, options = fmu_source(experiment.plant)
    stat = path.stat()
    return _fmu_variables(str(path), stat.st_size, stat.st_mtime_ns,
                          tuple(sorted(options.items())))


@lru_cache(maxsize=16)
def _fmu_variables(path: str, size: int, mtime_ns: int,
                   options: tuple[tuple[str, Any], ...]) -> dict[str, Any]:
    from tdcim_cosim.master.slave import FMUModel

    return FMUModel(path, **dict(options)).variables


def sweep_id(base: Experiment, spec: SweepSpec) -> str:
    """Identity of a sweep [hex]: its base experiment and its sweep section."""
    return _sha({"experiment": result_data(base), "name": base.name,
                 "sweep": spec.model_dump(mode="json", by_alias=True)})


def load_sweep(path: str | Path) -> tuple[Experiment, SweepSpec]:
    """Read an experiment file with a ``sweep`` section; check every swept value.

    Parameters
    ----------
    path : path-like
        the YAML file

    Returns
    -------
    (Experiment, SweepSpec)
        the base experiment and its sweep

    Raises
    ------
    ExperimentError
        naming the file and the key path (``sweep.grid.controllers[1].params.Mbar``)
    """
    experiment = load_experiment(path)
    return experiment, sweep_of(experiment)


def sweep_of(experiment: Experiment) -> SweepSpec:
    """The experiment's ``sweep`` section, validated, every swept value checked.

    Raises
    ------
    ExperimentError
        naming the file and the key path, or saying that there is no ``sweep`` section
    """
    where = experiment.source or experiment.name
    if experiment.sweep is None:
        raise ExperimentError(f"{where}: sweep: required key is missing (a section with "
                              "'grid', 'zip' or 'random')")
    spec = parse_sweep(experiment.sweep, source=where)
    check_values(experiment, spec)
    return spec
