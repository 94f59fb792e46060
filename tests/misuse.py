"""The machinery of the misuse sweeps (``tests/*/test_misuse.py``), written once.

Each package's sweep lists its modules, its ``CASES`` (name -> list of
``(description, call, kind)``), the callables that take no bad value
(``NO_BAD_VALUES``, with the reason) and the known gaps (``KNOWN_GAPS``,
name -> the strict xfail test that pins each). This module enumerates the
public callables of the modules, checks that every one has a case, and
checks what one case raises.
"""

from __future__ import annotations

import inspect
import types
import typing
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

import pytest
from hypothesis.errors import InvalidArgument

from lts.errors import ReversibilityError

#: The kinds of error a case may expect: also a TypeError, or also a ValueError
#: (and not a TypeError); Hypothesis's InvalidArgument, for strategies that
#: follow Hypothesis's API style. A sweep may add kinds of its own, each a
#: class the error must be an instance of.
TYPE, VALUE, HYPOTHESIS = "type", "value", "hypothesis"

Cases = Mapping[str, list[tuple[str, Callable[[], Any], str]]]


def _alias(obj: Any) -> bool:
    """A type alias (``Action = tuple[int, int]``, a ``Literal``): nothing to call."""
    return isinstance(obj, types.GenericAlias) or typing.get_origin(obj) is not None


def public_callables(modules: Iterable[types.ModuleType]) -> Iterator[tuple[str, Any]]:
    """Every public callable of ``modules``, named where it is defined, with class methods."""
    seen: set[str] = set()
    for module in modules:
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if isinstance(obj, types.ModuleType) or not callable(obj) or _alias(obj):
                continue
            if inspect.isclass(obj) and issubclass(obj, BaseException):
                continue  # the errors themselves
            if inspect.isclass(obj) or inspect.isfunction(obj):
                key = f"{obj.__module__}.{obj.__qualname__}"
            else:  # an instance (such as lts.metrics.discrete) or an alias
                key = f"{module.__name__}.{name}"
            if key in seen:
                continue
            seen.add(key)
            yield key, obj
            if inspect.isclass(obj):
                for attr, value in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if isinstance(value, types.FunctionType | classmethod | staticmethod):
                        yield f"{key}.{attr}", value


def assert_every_callable_has_a_case(
    names: Mapping[str, Any],
    cases: Cases,
    no_bad_values: Mapping[str, str],
    known_gaps: Mapping[str, str],
    tests: Mapping[str, Any],
    *,
    package: str,
) -> None:
    """Every public callable has a case, an exemption or a known gap, and nothing is stale."""
    missing = sorted(set(names) - set(cases) - set(no_bad_values) - set(known_gaps))
    assert not missing, f"public callables of {package} without a misuse case: {missing}"
    assert all(cases.values()), "every entry of CASES holds a case"
    assert all(test in tests for test in known_gaps.values())
    stale = sorted((set(cases) | set(no_bad_values) | set(known_gaps)) - set(names))
    assert not stale, f"cases for names that are not public callables of {package}: {stale}"


def assert_exempt_take_no_parameters(
    names: Mapping[str, Any], no_bad_values: Mapping[str, str]
) -> None:
    """The callables exempt as taking no parameters indeed take none."""
    for key, reason in no_bad_values.items():
        if reason == "takes no parameters":
            params = [p for p in inspect.signature(names[key]).parameters if p != "self"]
            assert params == [], (key, params)


def case_params(cases: Cases) -> list[Any]:
    """One pytest parameter per case, named by the callable and the description."""
    return [
        pytest.param(call, kind, id=f"{name}: {what}")
        for name, entries in cases.items()
        for what, call, kind in entries
    ]


def assert_misuse(
    call: Callable[[], Any], kind: str, kinds: Mapping[str, type[BaseException]] | None = None
) -> None:
    """``call()`` raises the project's error of ``kind``, with a message."""
    if kind == HYPOTHESIS:
        with pytest.raises(InvalidArgument):
            call()
        return
    with pytest.raises(ReversibilityError) as info:
        call()
    err = info.value
    if kind == TYPE:
        assert isinstance(err, TypeError), repr(err)
    elif kind == VALUE:
        assert isinstance(err, ValueError) and not isinstance(err, TypeError), repr(err)
    else:
        assert kinds is not None and kind in kinds, f"unknown kind of case {kind!r}"
        assert isinstance(err, kinds[kind]), repr(err)
    assert str(err), "the message says what was expected"
