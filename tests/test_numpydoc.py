"""numpydoc's validation of the public API, with the checks chosen in pyproject.toml.

The public API is each formal package's ``__all__`` plus the public
functions of the modules the API reference documents by module path.
``See Also`` must link the siblings a reader moves between.
"""

from __future__ import annotations

import importlib
import inspect
import tomllib
from pathlib import Path

import pytest
from numpydoc.docscrape import FunctionDoc
from numpydoc.validate import validate

REPO = Path(__file__).resolve().parents[1]
CHECKS = set(
    tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"][
        "numpydoc_validation"
    ]["checks"]
)
#: Checks that do not apply to classes (fields are documented as Attributes).
FUNCTION_ONLY = {"PR01", "RT01"}
#: Modules whose own public functions are documented by module path.
MODULES = (
    "reversibility.definition",
    "reversibility.kinds",
    "reversibility.reversals",
    "reversibility.returns",
    "reversibility.classification",
)
#: Siblings whose See Also sections must name each other.
SIBLINGS = (
    ("reversibility.holds", "reversibility.is_reversible", "reversibility.classify"),
    (
        "reversibility.shortest_reversal",
        "reversibility.conformant_reversal",
        "reversibility.return_strategy",
    ),
)


def _public_api() -> list[str]:
    names: set[str] = set()
    for package in ("reversibility", "refinement"):
        mod = importlib.import_module(package)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                names.add(f"{package}.{name}")
    for module in MODULES:
        mod = importlib.import_module(module)
        for name in getattr(mod, "__all__", ()):
            if inspect.isfunction(getattr(mod, name)):
                names.add(f"{module}.{name}")
    names.add("lts.compile")
    return sorted(names)


API = _public_api()


@pytest.mark.parametrize("name", API)
def test_docstring_passes_the_chosen_checks(name: str) -> None:
    obj = validate(name)
    module, _, attr = name.rpartition(".")
    is_class = inspect.isclass(getattr(importlib.import_module(module), attr))
    chosen = CHECKS - FUNCTION_ONLY if is_class else CHECKS
    failed = [f"{code}: {message}" for code, message in obj["errors"] if code in chosen]
    assert failed == []


@pytest.mark.parametrize("group", SIBLINGS, ids=lambda g: "-".join(n.split(".")[-1] for n in g))
def test_siblings_link_each_other(group: tuple[str, ...]) -> None:
    for name in group:
        module, _, attr = name.rpartition(".")
        doc = FunctionDoc(getattr(importlib.import_module(module), attr))
        linked = {ref for refs, _ in doc["See Also"] for ref, _ in refs}
        others = {n.split(".")[-1] for n in group if n != name}
        assert others <= {ref.split(".")[-1] for ref in linked}, name


def test_the_checks_catch_a_bad_docstring(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "numpydoc_probe.py").write_text(
        "def bad(x, y):\n"
        '    """Do something.\n\n'
        "    Parameters\n    ----------\n    x : int\n        A number.\n"
        '    """\n'
        "    return x + y\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    codes = {code for code, _ in validate("numpydoc_probe.bad")["errors"]}
    assert {"PR01", "RT01"} <= codes & CHECKS
