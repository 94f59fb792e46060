"""The import graph of the project: no circle, no upward arrow (docs/organisation.md).

The layers, lowest first: ``lts``, ``reversibility``, ``refinement``,
``robot``, and on top the console script's package ``reversibility_cli``,
the only one that may import every other. A module may import its own
package's modules and those of the layers below, never above (by name or
by ``importlib``). Within a package no modules import each other in a
loop. Every import counts, lazy ones inside functions included; imports
under ``if TYPE_CHECKING:`` do not (they never run).

A name imported from a package (``from reversibility import classify``) is
an arrow to the module that defines it; ``import lts`` is an arrow to the
package itself, which re-exports its modules.
"""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import networkx as nx
import pytest

REPO = Path(__file__).resolve().parents[1]
#: The layers, lowest first.
LAYERS = ("lts", "reversibility", "refinement", "robot", "reversibility_cli")


def _module_name(path: Path) -> str:
    rel = path.relative_to(REPO).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


MODULES = {
    _module_name(p): p
    for top in LAYERS
    for p in sorted((REPO / top).rglob("*.py"))
    if "__pycache__" not in p.parts
}


def _layer(module: str) -> int:
    return LAYERS.index(module.split(".")[0])


def _resolve(module: str, name: str | None) -> str | None:
    """The project module an import names: a submodule, the definer of a name, or the module."""
    if name is not None and f"{module}.{name}" in MODULES:
        return f"{module}.{name}"
    if module not in MODULES:
        return None
    if name is not None and module.split(".")[0] in LAYERS:
        try:
            value = getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError):
            return module
        home = getattr(value, "__module__", None) if not inspect.ismodule(value) else value.__name__
        if isinstance(home, str) and home in MODULES:
            return home
    return module


class _Imports(ast.NodeVisitor):
    def __init__(self, module: str, is_package: bool) -> None:
        self.module = module
        self.package = module if is_package else module.rpartition(".")[0]
        self.found: set[tuple[str, int]] = set()

    def visit_If(self, node: ast.If) -> None:
        test = node.test
        name = test.id if isinstance(test, ast.Name) else getattr(test, "attr", None)
        if name == "TYPE_CHECKING":
            for child in node.orelse:
                self.visit(child)
            return
        self.generic_visit(node)

    def _add(self, target: str | None, line: int) -> None:
        if target is not None and target != self.module:
            self.found.add((target, line))

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            name = alias.name
            while name and name not in MODULES:
                name = name.rpartition(".")[0]
            self._add(name or None, node.lineno)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level:
            base = self.package
            for _ in range(node.level - 1):
                base = base.rpartition(".")[0]
            module = f"{base}.{node.module}" if node.module else base
        else:
            module = node.module or ""
        for alias in node.names:
            self._add(_resolve(module, alias.name), node.lineno)

    def visit_Call(self, node: ast.Call) -> None:
        func = node.func
        called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
        if called in ("import_module", "__import__") and node.args:
            first = node.args[0]
            if isinstance(first, ast.Constant) and isinstance(first.value, str):
                self._add(_resolve(first.value, None), node.lineno)
        self.generic_visit(node)


def import_graph() -> nx.DiGraph:
    """Modules as nodes; ``a -> b`` when ``a`` imports ``b`` (edge ``lines``: where)."""
    graph = nx.DiGraph()
    graph.add_nodes_from(MODULES)
    for module, path in MODULES.items():
        visitor = _Imports(module, path.name == "__init__.py")
        visitor.visit(ast.parse(path.read_text(encoding="utf-8")))
        for target, line in visitor.found:
            graph.add_edge(module, target)
            graph.edges[module, target].setdefault("lines", []).append(line)
    return graph


GRAPH = import_graph()


def _where(a: str, b: str) -> str:
    return f"{a} -> {b} (line {min(GRAPH.edges[a, b]['lines'])})"


def test_no_module_imports_a_higher_layer() -> None:
    upward = [_where(a, b) for a, b in GRAPH.edges if _layer(b) > _layer(a)]
    assert upward == []


@pytest.mark.parametrize("package", LAYERS)
def test_no_modules_of_a_package_import_each_other_in_a_loop(package: str) -> None:
    inside = GRAPH.subgraph(m for m in MODULES if m.split(".")[0] == package)
    # A package's __init__ re-exports its modules: an arrow into it from one of
    # them is a loop only if that module's name is among what it re-exports,
    # which _resolve already turned into an arrow to the definer.
    circles = [
        sorted(c)
        for c in nx.strongly_connected_components(inside)
        if len(c) > 1 or any(inside.has_edge(m, m) for m in c)
    ]
    assert circles == []


def test_the_checker_sees_lazy_and_importlib_imports(tmp_path: Path) -> None:
    source = (
        "import importlib\n"
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    import robot\n"
        "def f():\n"
        "    from reversibility import kinds\n"
        "    return importlib.import_module('reversibility_cli')\n"
    )
    visitor = _Imports("lts.probe", False)
    visitor.visit(ast.parse(source))
    found = {target for target, _ in visitor.found}
    assert "reversibility_cli" in found and "reversibility.kinds" in found
    assert "robot" not in found
