"""Changing an experiment by key path: ``controllers[1].params.Mbar``, ``plant.parameters.tau_c``.

A key path is the path of a value in the experiment's YAML form: names joined by dots,
list items by ``[i]``; ``[*]`` stands for every item (``controllers[*].params.Mbar`` sets
Mbar of every controller). In a free-form mapping (``plant.parameters``,
``controllers[i].params``, the trajectory's keys) a missing last key is added, and a key
that itself contains dots or brackets (an FMU variable ``q_start[1]``) is taken as it is.

The key ``controllers`` with a list of labels keeps only those controllers, in that
order (applied after the other overrides, whose indices refer to the full list).

Every change re-validates the whole experiment, so a bad value gives the experiment's
own error message naming the key path.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from typing import Any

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
    data = experiment_data(experiment)
    where = experiment.source or "<experiment>"
    labels = None
    for path, value in overrides.items():
        if is_selection(path, value):
            labels = list(value)
        else:
            set_path(data, path, copy.deepcopy(value), where=where)
    if labels is not None:
        data["controllers"] = _select(data["controllers"], labels, where)
    return experiment_from_dict(data, source=experiment.source)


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
            _set(items[i], tail, at, copy.deepcopy(value), what)
        else:
            items[i] = copy.deepcopy(value)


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
