"""The package's layers import one way (README, "Layout"): no module imports one of a later
layer, and no two modules import each other (imports under TYPE_CHECKING are annotations
only and not counted)."""

from __future__ import annotations

import ast
import itertools
from pathlib import Path

import tdcim_cosim

PACKAGE = Path(tdcim_cosim.__file__).parent
LAYERS = ["master", "experiment", "outputs", "sweep", "analysis", "commands", "cli", "api"]
"""In import order; errors, paths and the controllers come before all of them."""


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts).removesuffix(".__init__")


def _runtime_imports(path: Path, known: set[str]) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    type_only = {id(n) for node in ast.walk(tree)
                 if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
                 for n in ast.walk(node)}
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in type_only:
            continue
        if isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return {m for m in found if m in known}


def _graph() -> dict[str, set[str]]:
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: _runtime_imports(p, set(files)) - {name} for name, p in files.items()}


def _layer(module: str) -> int:
    part = module.split(".")[1] if "." in module else ""
    return LAYERS.index(part) if part in LAYERS else -1


def test_the_graph_is_read():
    graph = _graph()
    assert "tdcim_cosim.master.slave" in graph["tdcim_cosim.experiment.runner"]
    assert len(graph) > 40


def test_no_import_of_a_later_layer():
    upward = [(a, b) for a, deps in _graph().items() for b in deps if _layer(b) > _layer(a)]
    assert upward == []


def test_no_two_modules_import_each_other():
    graph = _graph()
    mutual = [(a, b) for a, b in itertools.combinations(sorted(graph), 2)
              if b in graph[a] and a in graph[b]]
    assert mutual == []
