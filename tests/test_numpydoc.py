"""numpydoc's validation of the public API, with the checks chosen in pyproject.toml.

The public API is each formal package's ``__all__`` plus every public
function, class and method of the public modules of ``lts``, ``refinement``
and ``reversibility``. ``See Also`` must link the siblings a reader moves
between.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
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
    names.add("lts.compile")
    return sorted(names)


def _package_api(packages: tuple[str, ...]) -> list[str]:
    """Every public function, class and public method of the packages' public modules.

    A module is public when no part of its name starts with ``_``; its API
    is its ``__all__``, each name taken in the module that defines it, and
    the methods and properties each public class defines itself.
    """
    names: set[str] = set()
    for package in packages:
        root = importlib.import_module(package)
        found = [root] + [
            importlib.import_module(m.name)
            for m in pkgutil.walk_packages(root.__path__, f"{package}.")
            if not any(part.startswith("_") for part in m.name.split("."))
        ]
        for mod in found:
            for name in getattr(mod, "__all__", ()):
                obj = getattr(mod, name)
                if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                    continue
                if not obj.__module__.startswith(f"{package}."):
                    continue
                home = f"{obj.__module__}.{obj.__qualname__}"
                names.add(home)
                if inspect.isclass(obj):
                    names.update(
                        f"{home}.{attr}"
                        for attr, value in vars(obj).items()
                        if not attr.startswith("_")
                        and (
                            inspect.isfunction(value)
                            or isinstance(value, classmethod | staticmethod | property)
                        )
                    )
    return sorted(names)


#: The formal packages whose every public function, class and method is validated.
WHOLE_PACKAGES = ("lts", "refinement", "reversibility")

API = sorted(set(_public_api()) | set(_package_api(WHOLE_PACKAGES)))


@pytest.mark.parametrize("name", API)
def test_docstring_passes_the_chosen_checks(name: str) -> None:
    obj = validate(name)
    # Classes and properties document their fields under Attributes.
    chosen = CHECKS - FUNCTION_ONLY if obj["type"] in ("type", "property") else CHECKS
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


def test_the_whole_packages_include_methods_and_submodules() -> None:
    api = set(_package_api(WHOLE_PACKAGES))
    assert {
        "lts.core.post",
        "lts.compiled.CompiledLTS.state_index",
        "lts.metrics.Manhattan.batch",
        "refinement.maps.Refinement.fibre",
        "refinement.strategies.lifts",
    } <= api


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
