"""The command line lives in ``reversibility_cli`` alone, above the four packages.

* No module of ``lts``, ``reversibility``, ``refinement`` or ``robot``
  imports :mod:`argparse`: parsing arguments is the command line's, and the
  packages below it take values (issue 22).
* No module of those packages imports ``reversibility_cli``, by name or by
  :mod:`importlib`: the entry point sits on top (STYLE.md, "Seams").
"""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("lts", "reversibility", "refinement", "robot")


def _imports(path: Path) -> set[str]:
    """The top-level names of every module ``path`` imports, wherever the import stands."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def _importing(name: str) -> list[str]:
    return [
        str(path.relative_to(REPO))
        for package in PACKAGES
        for path in sorted((REPO / package).rglob("*.py"))
        if name in _imports(path)
    ]


def test_no_package_below_the_command_line_imports_argparse() -> None:
    assert _importing("argparse") == []


def test_no_package_below_the_command_line_imports_it() -> None:
    assert _importing("reversibility_cli") == []
    mentions = [
        f"{path.relative_to(REPO)}:{n}"
        for package in PACKAGES
        for path in sorted((REPO / package).rglob("*.py"))
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if "import_module" in line and "reversibility_cli" in line
    ]
    assert mentions == []


def test_the_checker_sees_an_argparse_import_anywhere(tmp_path: Path) -> None:
    path = tmp_path / "m.py"
    path.write_text("def f():\n    from argparse import Namespace\n    import json, argparse\n")
    assert {"argparse", "json"} <= _imports(path)


def test_the_command_line_is_one_module_per_subcommand() -> None:
    from reversibility_cli import build_parser

    parser = build_parser()
    [sub] = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    for name in sub.choices:  # type: ignore[attr-defined]
        assert (REPO / "reversibility_cli" / f"{name}.py").exists(), name
