"""Controllers by name: the built-in ones, or any class given by import path ``module:Class``.

A config chooses what code runs: ``class: "mypkg.ctrl:MyController"`` imports ``mypkg.ctrl``
and uses its ``MyController``, which must subclass
:class:`tdcim_cosim.controllers.base.DiscreteController`.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any

from tdcim_cosim.controllers.base import DiscreteController
from tdcim_cosim.controllers.pid import PD, PID
from tdcim_cosim.controllers.tdc import TDC
from tdcim_cosim.controllers.tdcim import TDCIM

BUILTIN_CONTROLLERS: dict[str, type[DiscreteController]] = {
    "tdc": TDC,
    "tdcim": TDCIM,
    "pd": PD,
    "pid": PID,
}


def resolve_controller(spec: str, *, search: Sequence[Path] = ()) -> type[DiscreteController]:
    """The controller class named by ``spec``: a built-in name or ``module:Class``.

    A module that is not installed is looked for in the folders ``search`` (the
    experiment file's folder): ``mycontrol.py`` beside the experiment is importable as
    ``mycontrol:MyController``.

    Raises ValueError with what was expected when it cannot be found or is no controller.
    """
    if spec in BUILTIN_CONTROLLERS:
        return BUILTIN_CONTROLLERS[spec]
    if ":" not in spec:
        raise ValueError(
            f"unknown controller {spec!r}; expected one of {sorted(BUILTIN_CONTROLLERS)} "
            "or an import path 'module:Class'"
        )
    module_name, _, attr = spec.partition(":")
    try:
        module = _import(module_name, search)
    except ImportError as err:
        where = " or ".join(str(f) for f in search) or "the working folder"
        raise ValueError(f"controller {spec!r}: cannot import module {module_name!r}: {err} "
                         f"(put {module_name.split('.')[0]}.py beside the experiment file, "
                         f"in {where}, or install the package that has it)") from None
    cls = getattr(module, attr, None)
    if cls is None:
        raise ValueError(f"controller {spec!r}: module {module_name!r} has no {attr!r}")
    if not (inspect.isclass(cls) and issubclass(cls, DiscreteController)):
        raise ValueError(
            f"controller {spec!r}: {attr!r} is not a subclass of "
            "tdcim_cosim.controllers.base.DiscreteController"
        )
    return cls


def _import(module_name: str, search: Sequence[Path]):
    """Import ``module_name``; when its top-level package is not found, from the first of
    ``search`` that has it (that folder is put on ``sys.path``)."""
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        top = module_name.split(".")[0]
        if err.name != top:
            raise
        for folder in search:
            if (Path(folder) / f"{top}.py").is_file() or (Path(folder) / top).is_dir():
                sys.path.insert(0, str(folder))
                importlib.invalidate_caches()
                return importlib.import_module(module_name)
        raise


def make_controller(spec: str, params: dict[str, Any], *, n: int) -> DiscreteController:
    """An instance of controller ``spec`` for n joints with keyword parameters ``params``.

    Unknown or missing parameters and bad values raise ValueError naming them.
    """
    cls = resolve_controller(spec)
    kwargs = {"n": n, **params}
    error = _name_error(cls, tuple(kwargs))
    if error is not None:
        raise ValueError(f"controller {spec!r}: {error}")
    try:
        return cls(**kwargs)
    except TypeError as err:  # e.g. a required parameter of a base class is missing
        raise ValueError(f"controller {spec!r}: {err}; accepted parameters: "
                         f"{_accepted_parameters(cls)}") from None


@cache
def _name_error(cls: type, names: tuple[str, ...]) -> str | None:
    """Why keyword arguments called ``names`` do not fit the constructor of ``cls``, or
    None (a question of the names only: asked once per class and names)."""
    accepted = _accepted_parameters(cls)
    missing = [p.name for p in _signature(cls).parameters.values() if p.name not in names
               and p.default is p.empty and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    if missing:  # in these words on every Python (3.12's inspect says "keyword-only")
        return f"missing a required argument: {missing[0]!r}; accepted parameters: {accepted}"
    try:
        _signature(cls).bind(**dict.fromkeys(names))
    except TypeError as err:
        return f"{err}; accepted parameters: {accepted}"
    # A constructor taking **kwargs (TDCIM, PID) binds anything: check the names against
    # the keyword-only parameters of the whole class hierarchy as well.
    unknown = [name for name in names if name not in accepted]
    if unknown and _takes_var_keyword(cls):
        return (f"got an unexpected keyword argument {unknown[0]!r}; accepted parameters: "
                f"{accepted}")
    return None


@cache
def _signature(cls: type) -> inspect.Signature:
    return inspect.signature(cls)


@cache
def _takes_var_keyword(cls: type) -> bool:
    params = _signature(cls).parameters.values()
    return any(p.kind is p.VAR_KEYWORD for p in params)


@cache
def _accepted_parameters(cls: type) -> list[str]:
    names: list[str] = []
    for klass in cls.__mro__:
        if klass is object:
            continue
        for p in inspect.signature(klass.__init__).parameters.values():
            if p.kind is p.KEYWORD_ONLY and p.name not in names:
                names.append(p.name)
    return names
