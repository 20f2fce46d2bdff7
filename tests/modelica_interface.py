"""The public interface of a Modelica model, read with the Modelica grammar of
modelica-builder (ANTLR): syntax errors, and the parameters, inputs and outputs that the
top-level model declares, to compare with the FMU's variables."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from antlr4 import CommonTokenStream, InputStream
from antlr4.error.ErrorListener import ErrorListener
from antlr4.tree.Tree import TerminalNode
from fmpy import read_model_description
from modelica_builder.modelica_parser.modelicaLexer import modelicaLexer
from modelica_builder.modelica_parser.modelicaParser import modelicaParser

CONNECTORS = {"RealInput": ("input", "real"), "RealOutput": ("output", "real"),
              "IntegerInput": ("input", "integer"), "IntegerOutput": ("output", "integer")}


@dataclass(frozen=True)
class Declaration:
    """One public component of the model.

    Attributes
    ----------
    name : str
    kind : {'parameter', 'input', 'output'}
    base : {'real', 'integer'}
    type : str
        the type's last name: ``Torque`` for ``SI.Torque``, ``Real``, ``RealInput``
    shape : tuple of int
        array dimensions, () for a scalar
    unit : str or None
        the ``unit`` (or ``each unit``) modifier, for connectors
    default : str or None
        the text of the binding expression, ``= ...``
    """

    name: str
    kind: str
    base: str
    type: str
    shape: tuple[int, ...]
    unit: str | None
    default: str | None


class _Collect(ErrorListener):
    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path, self.errors = path, []

    def syntaxError(self, recognizer, offendingSymbol, line, column, msg, e):  # noqa: N802
        self.errors.append(f"{self.path.name}:{line}:{column}: {msg}")


def parse(path: Path):
    """(tree, syntax errors) of the Modelica file ``path``."""
    listener = _Collect(path)
    lexer = modelicaLexer(InputStream(path.read_text(encoding="utf-8")))
    lexer.removeErrorListeners()
    lexer.addErrorListener(listener)
    parser = modelicaParser(CommonTokenStream(lexer))
    parser.removeErrorListeners()
    parser.addErrorListener(listener)
    return parser.stored_definition(), listener.errors


def public_declarations(tree, model: str) -> dict[str, Declaration]:
    """Name -> declaration of the parameters (not final), inputs and outputs of the
    top-level class ``model`` (its public sections; nested classes left out)."""
    composition = next(c.class_specifier().long_class_specifier().composition()
                       for c in tree.class_definition()
                       if c.class_specifier().long_class_specifier().IDENT(0).getText() == model)
    found: dict[str, Declaration] = {}
    public = True
    for child in composition.getChildren():
        if isinstance(child, TerminalNode) and child.getText() in ("public", "protected"):
            public = child.getText() == "public"
        elif isinstance(child, modelicaParser.Element_listContext) and public:
            for element in child.element():
                found.update(_declarations(element))
    return found


def _declarations(element) -> dict[str, Declaration]:
    clause = element.component_clause()
    if clause is None or any(isinstance(c, TerminalNode) and c.getText() == "final"
                             for c in element.getChildren()):
        return {}
    type_name = clause.type_specifier().getText().split(".")[-1]
    if "parameter" in clause.type_prefix().getText():
        kind, base = "parameter", "integer" if type_name == "Integer" else "real"
    elif type_name in CONNECTORS:
        kind, base = CONNECTORS[type_name]
    else:
        return {}
    out = {}
    for component in clause.component_list().component_declaration():
        d = component.declaration()
        subscripts = d.array_subscripts()
        shape = tuple(int(s.getText()) for s in subscripts.subscript()) if subscripts else ()
        modification = d.modification()
        text = modification.getText() if modification is not None else ""
        unit = re.search(r'(?:^|[(,])(?:each)?unit="([^"]*)"', text)
        default = modification.expression() if modification is not None else None
        out[d.IDENT().getText()] = Declaration(
            d.IDENT().getText(), kind, base, type_name, shape, unit and unit.group(1),
            default.getText() if default is not None else None)
    return out


def fmu_interface(path: Path) -> dict[str, Declaration]:
    """Name -> what the FMU declares, in the shape of a Modelica declaration; default =
    the start values as a Modelica literal."""
    md = read_model_description(str(path))
    groups: dict[str, list] = {}
    for v in md.modelVariables:
        if v.causality in ("parameter", "input", "output"):
            groups.setdefault(v.name.split("[")[0], []).append(v)
    out = {}
    for base_name, variables in groups.items():
        v = variables[0]
        indices = [tuple(int(i) for i in re.findall(r"\d+", x.name[len(base_name):]))
                   for x in variables]
        shape = tuple(max(ix[d] for ix in indices) for d in range(len(indices[0])))
        declared = v.declaredType.name if v.declaredType is not None else None
        base = "integer" if v.type in ("Integer", "Int32", "Enumeration") else "real"
        if v.causality == "parameter":
            type_name = declared or ("Integer" if base == "integer" else "Real")
        else:
            type_name = {("input", "real"): "RealInput", ("output", "real"): "RealOutput",
                         ("input", "integer"): "IntegerInput",
                         ("output", "integer"): "IntegerOutput"}[(v.causality, base)]
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
        starts = [float(x.start) for x in variables if x.start is not None]
        default = None
        if v.causality == "parameter" and len(starts) == len(variables):
            default = repr(starts[0]) if not shape else "{" + ",".join(map(repr, starts)) + "}"
        out[base_name] = Declaration(base_name, v.causality, base, type_name, shape,
                                     unit if v.causality != "parameter" else None, default)
    return out
