"""The Modelica reference model beside each built-in FMU (fmus/<name>/<name>.mo) is valid
Modelica syntax and declares the FMU's interface: the same parameters, inputs and
outputs, with the same shapes, types, units and literal default values.

No Modelica tool runs here, so the models are not simulated; this keeps their interface
from drifting away from the FMU's (the models are read with the Modelica grammar of
modelica-builder)."""

from __future__ import annotations

import re

import pytest
from modelica_interface import Declaration, fmu_interface, parse, public_declarations

from tdcim_cosim.experiment.fmubuild import builtin_fmu
from tdcim_cosim.paths import PROJECT_ROOT

MODELS = ("Link1DOF", "Scara2DOF", "Drive")
NUMBER = r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"


def _fmu_interface(name: str, version: int) -> dict[str, Declaration]:
    """Name -> what the built-in FMU declares (see :func:`fmu_interface`)."""
    return fmu_interface(builtin_fmu(name, version))


def _literal(text: str | None) -> list[float] | None:
    """The numbers of a literal default (``1e-4``, ``{0.35,0.29}``), None for an
    expression."""
    if text is None:
        return None
    items = text[1:-1].split(",") if text.startswith("{") and text.endswith("}") else [text]
    if not all(re.fullmatch(NUMBER, i) for i in items):
        return None
    return [float(i) for i in items]


@pytest.mark.parametrize("name", MODELS)
def test_reference_model_is_valid_modelica(name):
    _, errors = parse(PROJECT_ROOT / "fmus" / name / f"{name}.mo")
    assert errors == []


def test_a_syntax_error_is_found(tmp_path):
    """The check above can fail: a missing parenthesis and a missing ';' are reported."""
    path = tmp_path / "Bad.mo"
    path.write_text("model Bad\n  Real x(;\nequation\n  der(x) = -x\nend Bad;\n")
    _, errors = parse(path)
    assert [e.split(":")[1] for e in errors] == ["2", "5"]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", MODELS)
def test_reference_model_declares_the_fmu_interface(name, version):
    tree, _ = parse(PROJECT_ROOT / "fmus" / name / f"{name}.mo")
    model = public_declarations(tree, name)
    fmu = _fmu_interface(name, version)
    assert sorted(set(fmu) - set(model)) == [], "in the FMU, not in the .mo"
    assert sorted(set(model) - set(fmu)) == [], "in the .mo, not in the FMU"
    compared = 0
    for key, f in fmu.items():
        m = model[key]
        assert (m.kind, m.base, m.type, m.shape, m.unit) == (f.kind, f.base, f.type,
                                                               f.shape, f.unit), key
        literal = _literal(m.default)
        if f.kind == "parameter" and literal is not None:
            assert literal == pytest.approx(_literal(f.default), rel=1e-12), key
            compared += 1
    assert compared >= sum(d.kind == "parameter" for d in fmu.values()) - 1
