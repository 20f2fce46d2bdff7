"""Controllers by name: the built-in ones, or any class given by import path ``module:Class``.

A config chooses what code runs: ``class: "mypkg.ctrl:MyController"`` imports ``mypkg.ctrl``
and uses its ``MyController``, which must subclass
:class:`tdcim_cosim.controllers.base.DiscreteController`.
"""

from __future__ import annotations

import importlib
import inspect
from functools import cache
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


def resolve_controller(spec: str) -> type[DiscreteController]:
    """The controller class named by ``spec``: a built-in name or ``module:Class``.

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
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise ValueError(f"controller {spec!r}: cannot import module {module_name!r}: {err}") \
            from None
    cls = getattr(module, attr, None)
    if cls is None:
        raise ValueError(f"controller {spec!r}: module {module_name!r} has no {attr!r}")
    if not (inspect.isclass(cls) and issubclass(cls, DiscreteController)):
        raise ValueError(
            f"controller {spec!r}: {attr!r} is not a subclass of "
            "tdcim_cosim.controllers.base.DiscreteController"
        )
    return cls


def make_controller(spec: str, params: dict[str, Any], *, n: int) -> DiscreteController:
    """An instance of controller ``spec`` for n joints with keyword parameters ``params``.

    Unknown or missing parameters and bad values raise ValueError naming them.
    """
    cls = resolve_controller(spec)
    kwargs = {"n": n, **params}
    accepted = _accepted_parameters(cls)
    try:
        _signature(cls).bind(**kwargs)
    except TypeError as err:
        raise ValueError(f"controller {spec!r}: {err}; accepted parameters: {accepted}") \
            from None
    # A constructor taking **kwargs (TDCIM, PID) binds anything: check the names against
    # the keyword-only parameters of the whole class hierarchy as well.
    unknown = [name for name in kwargs if name not in accepted]
    if unknown and _takes_var_keyword(cls):
        raise ValueError(f"controller {spec!r}: got an unexpected keyword argument "
                         f"{unknown[0]!r}; accepted parameters: {accepted}")
    try:
        return cls(**kwargs)
    except TypeError as err:  # e.g. a required parameter of a base class is missing
        raise ValueError(f"controller {spec!r}: {err}; accepted parameters: {accepted}") \
            from None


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
