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
