"""The layout rules of the project, checked on its source (issue 13, STYLE.md "Seams").

* No module of the packages or the benchmarks imports another module's
  underscore name (``from m import _x`` or ``m._x``): what is shared lives
  in a private module under a public name (``reversibility/_kernels.py``).
  Tests may look inside the module they test (white-box tests of private
  helpers), so they are not held to it.
* No public class or function is defined in two modules of the packages.
* The option tuples of a reversibility question are spelled once
  (:mod:`reversibility.definition`), and nothing but :mod:`reversibility.kinds`
  compares ``reverses`` with a kind's name.
* Importing the formal packages loads none of the heavy optional libraries.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("lts", "reversibility", "refinement", "robot")
SOURCES = [
    p
    for top in (*PACKAGES, "tests", "benchmarks")
    for p in sorted((REPO / top).rglob("*.py"))
    if ".venv" not in p.parts
]
#: Entry points are conventionally called ``main``.
#: ``main`` and ``register`` (a subcommand module's hook into the one parser)
#: are one protocol that several modules implement.
MAY_REPEAT = {"main", "register"}


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _public(name: str) -> bool:
    return not name.startswith("_")


def _modules_of_project() -> set[str]:
    found = set()
    for p in SOURCES:
        rel = p.relative_to(REPO).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        found.add(".".join(parts))
    return found


def _underscore_imports(path: Path, project: set[str]) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    aliases: dict[str, str] = {}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] in PACKAGES:
                    aliases[a.asname or a.name.split(".")[0]] = a.name
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] not in (*PACKAGES, "tests"):
                continue
            for a in node.names:
                if _private(a.name):
                    found.append(f"{path.name}:{node.lineno} from {node.module} import {a.name}")
                elif f"{node.module}.{a.name}" in project:
                    aliases[a.asname or a.name] = f"{node.module}.{a.name}"
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and _private(node.attr)
            and isinstance(node.value, ast.Name)
            and node.value.id in aliases
        ):
            found.append(f"{path.name}:{node.lineno} {node.value.id}.{node.attr}")
    return found


def test_no_module_imports_an_underscore_name_of_another() -> None:
    project = _modules_of_project()
    held = [p for p in SOURCES if p.relative_to(REPO).parts[0] != "tests"]
    found = [hit for p in held for hit in _underscore_imports(p, project)]
    assert found == []


def test_the_checker_sees_an_underscore_import(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text(
        "from reversibility.bulk import _Distances\n"
        "import reversibility.bulk as b\n"
        "b._segment_any\n"
        "from reversibility._kernels import ball_mask\n"
    )
    found = _underscore_imports(bad, {"reversibility.bulk"})
    assert found == [
        "bad.py:1 from reversibility.bulk import _Distances",
        "bad.py:3 b._segment_any",
    ]


def test_no_public_name_is_defined_in_two_modules() -> None:
    where: dict[str, set[str]] = defaultdict(set)
    for p in SOURCES:
        top = p.relative_to(REPO).parts[0]
        if top not in PACKAGES:
            continue
        for node in ast.parse(p.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.FunctionDef | ast.ClassDef) and _public(node.name):
                where[node.name].add(str(p.relative_to(REPO)))
    twice = {name: sorted(files) for name, files in where.items() if len(files) > 1}
    for name in MAY_REPEAT:
        twice.pop(name, None)
    assert twice == {}


def test_the_option_tuples_and_the_dispatch_exist_once() -> None:
    tuples: list[str] = []
    compares: list[str] = []
    kinds = {"actions", "sequences", "strategies", "probability"}
    for p in (REPO / "reversibility").rglob("*.py"):
        tree = ast.parse(p.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Tuple)
                and len(node.elts) > 1
                and all(
                    isinstance(e, ast.Constant) and e.value in ("strong", "weak", "strong-cyclic")
                    for e in node.elts
                )
            ):
                tuples.append(f"{p.name}:{node.lineno}")
            if isinstance(node, ast.Compare) and any(
                isinstance(c, ast.Constant) and c.value in kinds for c in node.comparators
            ):
                left = node.left
                if isinstance(left, ast.Name) and left.id == "reverses":
                    compares.append(f"{p.name}:{node.lineno}")
    # PAIRS, STRENGTHS, GUARANTEES and the two Literal types.
    assert sorted(t.split(":")[0] for t in tuples) == ["definition.py"] * 5
    assert [c.split(":")[0] for c in compares] == [
        "candidates.py"  # candidate_reverses: only "actions" has a finite set of candidates
    ]


@pytest.mark.parametrize("package", ["lts", "reversibility", "refinement"])
def test_importing_a_formal_package_loads_no_heavy_library(package: str) -> None:
    heavy = ("pymunk", "serial", "matplotlib", "hypothesis")
    code = f"import sys, {package}; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
