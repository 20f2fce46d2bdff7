"""One-line messages from YAML and pydantic errors: the key path (``controllers[0].params.Mbar``),
what was expected, and for a misspelt key the closest allowed one."""

from __future__ import annotations

import difflib
import typing
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError, ValidationInfo

from tdcim_cosim.errors import ExperimentError, short_repr


def key_error(info: ValidationInfo | None, path: str, message: str) -> ExperimentError:
    """An ExperimentError for key ``path`` of the experiment being validated (its file
    from the validation context); not a ValueError, so pydantic lets it through."""
    source = (info.context or {}).get("source") if info is not None else None
    return ExperimentError(f"{source or '<experiment>'}: {path}: {message}")


def yaml_message(err: yaml.YAMLError) -> str:
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None) or str(err)
    if mark is None:
        return f"YAML syntax error: {problem}"
    return f"YAML syntax error at line {mark.line + 1}, column {mark.column + 1}: {problem}"


def first_error(err: ValidationError, model: type[BaseModel]) -> tuple[str, str]:
    """(key path, message) of the first error of a ValidationError; an unknown key comes
    first, since a misspelt key also makes the intended one missing."""
    errors = err.errors(include_url=False)
    e = next((x for x in errors if x["type"] == "extra_forbidden"), errors[0])
    loc = [part for part in e["loc"] if not _is_union_tag(part)]
    path = _key_path(loc)
    if e["type"] == "extra_forbidden":
        allowed = _allowed_keys(model, loc[:-1])
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        keys = ", ".join(allowed)
        if close:
            hint = f"; did you mean {close[0]!r}? (expected one of: {keys})"
        else:
            hint = f"; expected one of: {keys}" if allowed else ""
        return path, f"unknown key {loc[-1]!r}{hint}"
    message = "required key is missing" if e["type"] == "missing" else e["msg"]
    if e["type"] not in ("missing", "value_error") and "input" in e:
        message += f", got {short_repr(e['input'])}"
    if e["type"] == "value_error":
        message = message.removeprefix("Value error, ")
    return path or "<top level>", message


_TYPE_TAGS = {"float", "int", "str", "bool", "none", "is-instance", "lax-or-strict"}


def _is_union_tag(part: object) -> bool:
    """Whether a loc part names a member of a union (pydantic's tag), not a key."""
    return isinstance(part, str) and (part in _TYPE_TAGS or "[" in part or "-" in part)


def _key_path(loc: list[object]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _allowed_keys(model: type[BaseModel], loc: list[object]) -> list[str]:
    """Field names (aliases) of the model found at ``loc`` inside ``model``."""
    current: Any = model
    for part in loc:
        if isinstance(part, int):
            current = _inner(current)
            continue
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return []
        field = current.model_fields.get(part)
        if field is None:
            return []
        current = _inner(field.annotation)
    if isinstance(current, type) and issubclass(current, BaseModel):
        return [f.alias or name for name, f in current.model_fields.items()]
    return []


def _inner(annotation: Any) -> Any:
    """The model inside ``list[M]``, ``M | None``."""
    for arg in typing.get_args(annotation) or ():
        if isinstance(arg, type) and issubclass(arg, BaseModel):
            return arg
        inner = _inner(arg)
        if inner is not None:
            return inner
    return annotation if isinstance(annotation, type) else None
