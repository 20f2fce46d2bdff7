"""Controllers as FMU slaves: an experiment's controller entry with ``fmu: builtin`` (the
built-in controller FMU of its ``class``, :mod:`tdcim_cosim.experiment.controller_fmus`) or
``fmu: path`` (a user's controller FMU). The slave ``ctrl`` takes the place of the Python
controller block; having direct feedthrough, it is evaluated at t_k before the plant steps
(:mod:`tdcim_cosim.master.system`), so it adds no delay.

A user's controller FMU has the ports of ours unless ``ports`` says otherwise: inputs
``q_d[i]``, ``qd_d[i]``, ``qdd_d[i]``, ``q[i]`` (and ``qd[i]``, ``qdd[i]`` when it has
them and the plant measures them), output ``tau[i]``, i = 1..n for the plant's n joints.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from pydantic import ValidationInfo

from tdcim_cosim.errors import FMUError
from tdcim_cosim.experiment.controller_fmus import INPUTS, fmu_name, fmu_ports
from tdcim_cosim.experiment.schema_errors import key_error as _fail
from tdcim_cosim.master.slave import FMUModel

REQUIRED_PORTS = ("q_d", "qd_d", "qdd_d", "q", "tau")
_INDEXED = re.compile(r"^(\w+)\[(\d+)\]$")


def check_controller_fmu(spec, plant, info: ValidationInfo | None, where: str) -> None:
    """Check a controller entry's ``fmu``, ``fmi_version``, ``strict`` and ``ports``
    against the plant; ExperimentError naming the key."""
    if spec.fmu is None:
        if spec.class_ is None:
            raise _fail(info, where, "expected 'class' (a controller class) or 'fmu' "
                        "('builtin' with a class, or a controller FMU file)")
        for key in ("fmi_version", "ports"):
            if getattr(spec, key) is not None:
                raise _fail(info, f"{where}.{key}", "only for a controller FMU ('fmu:')")
        if not spec.feedthrough:
            raise _fail(info, f"{where}.feedthrough", "only for a controller FMU ('fmu:')")
        return
    if spec.builtin_fmu:
        _check_builtin(spec, info, where)
        return
    if spec.class_ is not None:
        raise _fail(info, f"{where}.class", "not with a controller FMU file: the FMU is the "
                    "controller, its parameters go to 'params'")
    if spec.fmi_version is not None:
        raise _fail(info, f"{where}.fmi_version", "only with 'fmu: builtin'; an FMU file "
                    "has its own FMI version")
    try:
        model = FMUModel(spec.fmu_file, strict=spec.strict)
    except FMUError as err:
        raise _fail(info, f"{where}.fmu", str(err)) from None
    try:
        check_ports(spec, model, plant, info, where)
    finally:
        model.close()


def _check_builtin(spec, info: ValidationInfo | None, where: str) -> None:
    if spec.class_ is None:
        raise _fail(info, f"{where}.class", "'fmu: builtin' runs the built-in controller "
                    "FMU of a class: give class tdc, tdcim, pd or pid")
    if spec.ports is not None:
        raise _fail(info, f"{where}.ports", "only for a controller FMU file")
    from tdcim_cosim.controllers.registry import resolve_controller

    try:
        cls = resolve_controller(spec.class_)
        fmu_name(cls)
    except ValueError as err:
        raise _fail(info, f"{where}.fmu", str(err)) from None


def ports_of(spec, model: FMUModel, n: int, *, velocity: bool,
             acceleration: bool) -> dict[str, list[str]]:
    """Port -> FMU variables of controller ``spec``'s FMU for a plant of n joints (the
    entry's ``ports``, else ours where the FMU has them)."""
    if spec.ports is not None:
        return {p: [v.name for v in names] for p, names in spec.ports.items()}
    ports = fmu_ports(n, velocity=velocity, acceleration=acceleration)
    return {p: names for p, names in ports.items()
            if p in REQUIRED_PORTS or all(name in model.variables for name in names)}


def check_ports(spec, model: FMUModel, plant, info: ValidationInfo | None, where: str) -> None:
    """The FMU's ports match the plant's n joints; its parameters exist."""
    n, fmu = plant.n, model.model_name
    ports = ports_of(spec, model, n, velocity=plant.port_map.qd is not None,
                     acceleration=plant.port_map.qdd is not None)
    for port in REQUIRED_PORTS:
        if port not in ports:
            raise _fail(info, f"{where}.ports", f"port {port!r} missing (needed: "
                        f"{', '.join(REQUIRED_PORTS)})")
    for port, names in ports.items():
        key = f"{where}.ports.{port}" if spec.ports is not None else f"{where}.fmu"
        if len(names) != n:
            raise _fail(info, key, f"expected {n} variables (one per plant joint), got "
                        f"{len(names)}")
        wanted = "output" if port == "tau" else "input"
        for name in names:
            var = model.variables.get(name)
            if var is None or var.causality != wanted:
                raise _fail(info, key, f"FMU {fmu!r} has no {wanted} {name!r} (port {port} "
                            f"for the plant's {n} joint(s))")
    torques = [m for m in (_INDEXED.match(v) for v in model.variables) if m and m[1] == "tau"]
    if spec.ports is None and "n" not in model.variables and len(torques) != n:
        raise _fail(info, f"{where}.fmu", f"FMU {fmu!r} has {len(torques)} torque outputs "
                    f"tau[i], the plant has {n} joint(s)")
    for name in spec.params:
        var = model.variables.get(name)
        if var is None or var.causality != "parameter":
            raise _fail(info, f"{where}.params.{name}", f"FMU {fmu!r} has no parameter "
                        f"{name!r}")


def controller_fmu_path(spec, plant_n: int) -> Path:
    """The FMU file of controller entry ``spec`` (the built-in one built first)."""
    if spec.fmu_file is not None:
        return spec.fmu_file
    from tdcim_cosim.experiment.fmubuild import builtin_fmu

    return builtin_fmu(fmu_name(spec.make(plant_n)), spec.version)


def open_controller_fmu(spec, plant_n: int) -> FMUModel:
    """The controller FMU of entry ``spec``, loaded (built-ins are not validated again)."""
    path = controller_fmu_path(spec, plant_n)
    if spec.builtin_fmu:
        return FMUModel(path, validate=False)
    return FMUModel(path, strict=spec.strict)


def slave_parameters(spec, n: int, *, velocity: bool, step: float) -> dict[str, Any]:
    """FMU parameters of controller entry ``spec``: those of the Python controller it
    stands for (``fmu: builtin``, :func:`~tdcim_cosim.experiment.controller_fmus.
    fmu_parameters`), or the entry's ``params`` (a user's FMU)."""
    if spec.builtin_fmu:
        from tdcim_cosim.experiment.controller_fmus import fmu_parameters

        return fmu_parameters(spec.make(n), velocity=velocity, step=step)
    return dict(spec.params)


__all__ = ["INPUTS", "check_controller_fmu", "controller_fmu_path", "open_controller_fmu",
           "ports_of", "slave_parameters"]
