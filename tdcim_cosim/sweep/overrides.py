"""Changing an experiment by key path: ``controllers[1].params.Mbar``, ``plant.parameters.tau_c``.

A key path is the path of a value in the experiment's YAML form: names joined by dots,
list items by ``[i]``; ``[*]`` stands for every item (``controllers[*].params.Mbar`` sets
Mbar of every controller). In a free-form mapping (``plant.parameters``,
``controllers[i].params``, the trajectory's keys) a missing last key is added, and a key
that itself contains dots or brackets (an FMU variable ``q_start[1]``) is taken as it is.

The key ``controllers`` with a list of labels keeps only those controllers, in that
order (applied after the other overrides, whose indices refer to the full list).

Every change re-validates the experiment, so a bad value gives the experiment's own error
message naming the key path. Many points of one base (a sweep) go through one
:class:`Overrider`, which validates each distinct section value once (see there).
"""

from __future__ import annotations

import copy
import json
import re
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from tdcim_cosim.errors import ExperimentError
from tdcim_cosim.experiment.schema import Experiment, experiment_from_dict

SELECT = "controllers"
"""The key whose value, a list of labels, selects the controllers that run."""

_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[(?:\d+|\*)\])*)$")
_INDEX = re.compile(r"\[(\d+|\*)\]")


def experiment_data(experiment: Experiment) -> dict[str, Any]:
    """The experiment as a JSON-ready dict in its YAML form, without a ``sweep`` section."""
    return experiment.model_dump(mode="json", by_alias=True, exclude={"sweep"})


def is_selection(path: str, value: Any) -> bool:
    """Whether ``{path: value}`` selects controllers by label (see :data:`SELECT`)."""
    return (path == SELECT and isinstance(value, (list, tuple))
            and all(isinstance(v, str) for v in value))


def apply_overrides(experiment: Experiment, overrides: Mapping[str, Any]) -> Experiment:
    """A re-validated copy of ``experiment`` with the values at the key paths replaced.

    Parameters
    ----------
    experiment : Experiment
        the base experiment (not changed)
    overrides : mapping of str to value
        key path -> new value (JSON-like: numbers, strings, lists, mappings)

    Returns
    -------
    Experiment
        validated, with the same source file as ``experiment``

    Raises
    ------
    ExperimentError
        naming the key path, when a path does not exist or the result is invalid
    """
    return Overrider(experiment).apply(overrides)


PLAIN = (str, int, float, bool, type(None))
"""The types of a JSON scalar (exact types: a subclass may validate differently)."""
MAX_PARTS = 4096
"""Most validated sections an :class:`Overrider` keeps (then it starts anew)."""


class Overrider:
    """:func:`apply_overrides` for many points of one base experiment (a sweep's).

    The base's YAML form is made once, and each section of it (the plant, the list of
    controllers, the trajectory, ...) validated once per distinct set of overrides that
    change it: a point whose plant is overridden as that of an earlier point (the same
    key paths, in the same order, to the same values) gets that point's validated plant,
    which pydantic takes as it is; only its other sections are overridden and validated,
    and the experiment's own checks, those that tie the sections together, always run. A
    section is validated from its value and the base's file alone, so the experiment, and
    the error of an invalid point, are those of validating the whole point anew.

    Parameters
    ----------
    base : Experiment
        the experiment the overrides apply to (not changed)
    """

    def __init__(self, base: Experiment) -> None:
        self.base = base
        self.where = base.source or "<experiment>"
        self._data = experiment_data(base)
        self._base_dir = Path(base.source).resolve().parent if base.source else None
        # (section, its overrides: ((key path, value as text), ...)) -> validated section
        self._parts: dict[tuple[str, tuple], Any] = {}
        self._of_path: dict[str, list[str]] = {}  # key path -> top-level keys it may change

    def apply(self, overrides: Mapping[str, Any]) -> Experiment:
        """``base`` with ``overrides`` (key path -> value) applied, validated (as
        :func:`apply_overrides`, which says what is raised)."""
        changes = self._changes(overrides)
        if changes is None:
            return self._from_dict(self._overridden(overrides))
        known = {name: self._parts.get((name, change)) for name, change in changes.items()}
        todo = {name for name, part in known.items() if part is None}
        data = self._overridden(overrides, todo)
        experiment = self._from_dict(
            {**data, **{name: part for name, part in known.items() if part is not None}})
        if len(self._parts) > MAX_PARTS:
            self._parts.clear()
        for name in todo:
            self._parts[name, changes[name]] = getattr(experiment, _SECTIONS[name])
        return experiment

    def _changes(self, overrides: Mapping[str, Any]) -> dict[str, tuple] | None:
        """Section -> the overrides that change it, as ((key path, value as text), ...),
        for every section (the empty tuple for those left as they are); None when a
        value is not plain JSON, or the whole plant is replaced (an SSP package to expand
        changes other sections too)."""
        changes: dict[str, list] = {name: [] for name in _SECTIONS if name in self._data}
        for path, value in overrides.items():
            text = _text(value)
            if text is None or path == "plant":  # a new plant may be an SSP package
                return None
            name = self._section(path)
            if name is not None:
                changes[name].append((path, text))
        return {name: tuple(change) for name, change in changes.items()}

    def _section(self, path: str) -> str | None:
        """The section (of :data:`_SECTIONS`) that setting ``path`` may change, if any."""
        return next((k for k in self._keys(path) if k in _SECTIONS), None)

    def _keys(self, path: str) -> list[str]:
        """The top-level keys of the base's YAML form that setting ``path`` may change."""
        if path not in self._of_path:
            self._of_path[path] = [k for k in self._data if _under(path, k)]
        return self._of_path[path]

    def _overridden(self, overrides: Mapping[str, Any], sections: set[str] | None = None
                    ) -> dict[str, Any]:
        """The point's YAML form; with ``sections``, the overrides of the other sections
        are left out (their validated objects replace them)."""
        data = dict(self._data)
        copied: set[str] = set()
        labels = None
        for path, value in overrides.items():
            if is_selection(path, value):
                labels = list(value)
                continue
            section = self._section(path)
            if sections is not None and section is not None and section not in sections:
                continue
            for key in self._keys(path):
                if key not in copied:
                    data[key] = _copy(data[key])
                    copied.add(key)
            set_path(data, path, _copy(value), where=self.where)
        if labels is not None and (sections is None or "controllers" in sections):
            data["controllers"] = _select(data["controllers"], labels, self.where)
        return data

    def _from_dict(self, data: dict[str, Any]) -> Experiment:
        return experiment_from_dict(data, source=self.base.source, base_dir=self._base_dir)


def _sections() -> dict[str, str]:
    """YAML key -> field name, of the fields of Experiment that are models (``plant``)
    or lists of models (``controllers``): the sections validated once per change."""
    sections = {}
    for name, info in Experiment.model_fields.items():
        kind, args = info.annotation, typing.get_args(info.annotation)
        if typing.get_origin(kind) is list:
            kind = args[0]
        if isinstance(kind, type) and issubclass(kind, BaseModel):
            sections[info.alias or name] = name
    return sections


_SECTIONS = _sections()


def _text(value: Any) -> str | None:
    """A value as text that tells it from any other (repr of a scalar, JSON of a plain
    container); None for other values (a tuple, a numpy number: they read as JSON like
    a list or a float but may validate differently)."""
    if type(value) in PLAIN:
        return repr(value)
    return json.dumps(value, separators=(",", ":")) if _plain(value) else None


def _plain(value: Any) -> bool:
    """Whether ``value`` is plain JSON: dicts with string keys, lists and exact JSON
    scalars."""
    if type(value) is dict:
        return all(type(k) is str and _plain(v) for k, v in value.items())
    if type(value) is list:
        return all(_plain(v) for v in value)
    return type(value) in PLAIN


def _under(path: str, key: str) -> bool:
    """Whether setting ``path`` may change the top-level section ``key``."""
    return path == key or path.startswith((f"{key}.", f"{key}["))


def _copy(value: Any) -> Any:
    """A deep copy of a JSON-like value (plain containers copied by hand: faster)."""
    if type(value) is dict:
        return {k: _copy(v) for k, v in value.items()}
    if type(value) is list:
        return [_copy(v) for v in value]
    return value if type(value) in PLAIN else copy.deepcopy(value)


def set_path(data: dict[str, Any], path: str, value: Any, *, where: object = "<experiment>"
             ) -> None:
    """Set ``value`` at key path ``path`` in the nested dict ``data`` (in place).

    Raises
    ------
    ExperimentError
        ``<where>: <path>: ...`` when the path is malformed or leads nowhere
    """
    if not path:
        raise ExperimentError(f"{where}: empty key path")
    _set(data, path, "", value, f"{where}: {path}")


def _set(node: Any, rest: str, done: str, value: Any, what: str) -> None:
    if not isinstance(node, dict):
        raise ExperimentError(f"{what}: {done or 'the experiment'} is not a mapping")
    head, _, tail = rest.partition(".")
    m = _SEGMENT.match(head)
    if m is None and rest not in node:
        raise ExperimentError(f"{what}: malformed key {head!r} (expected name, name[i] or "
                              "name[*])")
    indices = _INDEX.findall(m[2]) if m else []
    name = m[1] if m else None
    if rest in node or name not in node or (indices and not isinstance(node[name], list)):
        node[rest] = value  # a literal key (the experiment rejects it if it is unknown)
        return
    here = f"{done}.{name}" if done else name
    if indices:
        _set_items(node, name, indices, tail, here, value, what)
    elif tail:
        _set(node[name], tail, here, value, what)
    else:
        node[name] = value


def _set_items(node: dict, name: str, indices: list[str], tail: str, here: str, value: Any,
               what: str) -> None:
    """Walk ``node[name][i][j]...`` and set ``tail`` under each item ([*] = every item)."""
    targets: list[tuple[list, int, str]] = []
    parents: list[tuple[Any, Any, str]] = [(node, name, here)]
    for index in indices:
        targets = []
        for parent, key, at in parents:
            items = parent[key]
            if not isinstance(items, list):
                raise ExperimentError(f"{what}: {at} is not a list")
            chosen = range(len(items)) if index == "*" else [int(index)]
            for i in chosen:
                if i >= len(items):
                    raise ExperimentError(f"{what}: {at} has {len(items)} item(s), no "
                                          f"index {i}")
                targets.append((items, i, f"{at}[{i}]"))
        parents = targets
    for items, i, at in targets:
        if tail:
            _set(items[i], tail, at, _copy(value), what)
        else:
            items[i] = _copy(value)


def _select(controllers: list[dict[str, Any]], labels: list[str], where: object
            ) -> list[dict[str, Any]]:
    by_label = {c["label"]: c for c in controllers}
    for label in labels:
        if label not in by_label:
            raise ExperimentError(f"{where}: {SELECT}: no controller labelled {label!r} "
                                  f"(labels: {', '.join(by_label)})")
    if not labels:
        raise ExperimentError(f"{where}: {SELECT}: expected at least one label")
    return [by_label[label] for label in labels]
