"""Each formal package's ``__all__`` is on the API reference page, and nothing there is stale."""

from __future__ import annotations

import importlib
import re
from pathlib import Path
from typing import Any

import pytest

PAGE = Path(__file__).resolve().parents[1] / "docs" / "api.md"
TEXT = PAGE.read_text(encoding="utf-8")


def _resolve(dotted: str) -> Any:
    """The object a dotted name of the page stands for (a module, or an attribute of one)."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for attr in parts[cut:]:
            obj = getattr(obj, attr)
        return obj
    raise LookupError(dotted)


def _documented() -> list[str]:
    names = re.findall(r"^\.\. auto\w+::\s+([\w.]+)", TEXT, flags=re.MULTILINE)
    for module, listed in re.findall(
        r"^\.\. automodule::\s+([\w.]+)\n[ \t]+:members:[ \t]*([^\n]*)", TEXT, flags=re.MULTILINE
    ):
        names += [f"{module}.{m.strip()}" for m in listed.split(",") if m.strip()]
    return names


def test_every_name_on_the_page_exists() -> None:
    for name in _documented():
        _resolve(name)  # raises for a stale entry


@pytest.mark.parametrize("package", ["lts", "reversibility", "refinement"])
def test_every_exported_name_is_on_the_page(package: str) -> None:
    shown = {id(_resolve(name)) for name in _documented()}
    mod = importlib.import_module(package)
    missing = [name for name in mod.__all__ if id(getattr(mod, name)) not in shown]
    assert missing == []
