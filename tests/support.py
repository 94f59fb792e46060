"""Helpers shared by the test packages."""

from __future__ import annotations

import importlib
import os
from types import ModuleType

import pytest


def require(module: str, *, reason: str | None = None) -> ModuleType:
    """Import ``module``; skip when it is missing, except under CI (``CI=true``), where it fails.

    The suite's rule is that a missing dependency fails under CI: a silent
    skip there would report a green run that tested nothing.
    """
    if os.environ.get("CI") == "true":
        try:
            return importlib.import_module(module)
        except ImportError as err:
            pytest.fail(f"{module} is required under CI ({reason or 'a test extra'}): {err}")
    return pytest.importorskip(module, reason=reason)
