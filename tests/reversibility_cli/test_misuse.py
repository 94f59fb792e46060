"""Every public function of ``reversibility_cli`` refuses bad values.

The design is :mod:`tests.lts.test_misuse`'s. The sweep enumerates
``__all__`` of ``reversibility_cli`` and of each of its submodules, so a new
public function without a case here fails
:func:`test_every_public_callable_has_a_case`. Each case calls a function
with one bad value and names the kind of error expected:

* ``TYPE``: a :class:`~lts.errors.ReversibilityError` that is also a :class:`TypeError`;
* ``VALUE``: a :class:`~lts.errors.ReversibilityError` that is also a :class:`ValueError`.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import reversibility_cli
from lts.examples import door
from reversibility_cli import check, emulator, options, plot, reproduce, run, sweep
from tests.misuse import (
    assert_every_callable_has_a_case,
    assert_exempt_take_no_parameters,
    assert_misuse,
    case_params,
    public_callables,
)

TYPE, VALUE = "type", "value"


def _modules() -> list[types.ModuleType]:
    """``reversibility_cli`` and every public submodule (not ``__main__``)."""
    found = [reversibility_cli]
    for info in pkgutil.walk_packages(reversibility_cli.__path__, "reversibility_cli."):
        if not info.name.rsplit(".", 1)[-1].startswith("_"):
            found.append(importlib.import_module(info.name))
    return found


MODULES = _modules()


def _check_args(**values: Any) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    check.add_check_options(parser)
    args = parser.parse_args([])
    for k, v in values.items():
        setattr(args, k, v)
    return args


# Public callables that take no value that could be bad, with the reason.
NO_BAD_VALUES: dict[str, str] = {}

# Public callables known to accept bad values, each with the strict xfail test
# that fails once they are fixed (and then moves into CASES).
KNOWN_GAPS: dict[str, str] = {}

# name -> list of (description, call, kind)
CASES: dict[str, list[tuple[str, Callable[[], Any], str]]] = {
    "reversibility_cli.build_parser": [
        ("with_robot a string", lambda: reversibility_cli.build_parser(with_robot="no"), TYPE),
    ],
    "reversibility_cli.main": [
        ("argv a string", lambda: reversibility_cli.main("check"), TYPE),
        ("argv of ints", lambda: reversibility_cli.main([5]), TYPE),
    ],
    # check
    "reversibility_cli.check.add_check_options": [
        ("None", lambda: check.add_check_options(None), TYPE),
    ],
    "reversibility_cli.check.load_system": [
        ("not a str", lambda: check.load_system(5), TYPE),
        ("no such system", lambda: check.load_system("nonsense"), VALUE),
        ("no such file", lambda: check.load_system("nowhere.py:x"), VALUE),
        ("no such name", lambda: check.load_system("reversibility.examples:nope"), VALUE),
    ],
    "reversibility_cli.check.register": [("None", lambda: check.register(None), TYPE)],
    "reversibility_cli.check.run_check": [
        ("args None", lambda: check.run_check(None, door(), label="x"), TYPE),
        ("world None", lambda: check.run_check(_check_args(), None, label="x"), TYPE),
    ],
    "reversibility_cli.check.system_worlds": [
        ("args None", lambda: check.system_worlds(None), TYPE),
    ],
    # the robot's subcommands
    "reversibility_cli.emulator.register": [("None", lambda: emulator.register(None), TYPE)],
    "reversibility_cli.plot.register": [("None", lambda: plot.register(None), TYPE)],
    "reversibility_cli.reproduce.register": [("None", lambda: reproduce.register(None), TYPE)],
    "reversibility_cli.run.register": [("None", lambda: run.register(None), TYPE)],
    "reversibility_cli.sweep.register": [("a parser", lambda: sweep.register(PARSER), TYPE)],
    # options
    "reversibility_cli.options.add_command": [
        ("sub None", lambda: options.add_command(None, "x"), TYPE),
        ("name a number", lambda: options.add_command(_subparsers(), 5), TYPE),
    ],
    "reversibility_cli.options.add_no_progress": [
        ("None", lambda: options.add_no_progress(None), TYPE),
    ],
    "reversibility_cli.options.count": [
        ("least a float", lambda: options.count(0.5), TYPE),
        ("below least", lambda: options.count(1)("0"), VALUE),
        ("not a number", lambda: options.count()("x"), VALUE),
        ("not a str", lambda: options.count()(3), TYPE),
    ],
    "reversibility_cli.options.non_negative_float": [
        ("negative", lambda: options.non_negative_float("-1"), VALUE),
        ("NaN", lambda: options.non_negative_float("nan"), VALUE),
        ("not a number", lambda: options.non_negative_float("x"), VALUE),
        ("not a str", lambda: options.non_negative_float(None), TYPE),
    ],
    "reversibility_cli.options.positive_int": [
        ("zero", lambda: options.positive_int("0"), VALUE),
        ("a float", lambda: options.positive_int("1.5"), VALUE),
        ("not a str", lambda: options.positive_int(3), TYPE),
    ],
    "reversibility_cli.options.probability": [
        ("above 1", lambda: options.probability("1.5"), VALUE),
        ("NaN", lambda: options.probability("nan"), VALUE),
        ("not a number", lambda: options.probability("often"), VALUE),
        ("not a str", lambda: options.probability(0.5), TYPE),
    ],
    "reversibility_cli.options.resume_hint": [
        ("a dict", lambda: options.resume_hint({"out": "x"}), TYPE),
    ],
    "reversibility_cli.options.seed": [
        ("negative", lambda: options.seed("-1"), VALUE),
        ("not a number", lambda: options.seed("seven"), VALUE),
    ],
    "reversibility_cli.options.show_progress": [
        ("None", lambda: options.show_progress(None), TYPE),
    ],
}
PARSER = argparse.ArgumentParser()


def _subparsers() -> Any:
    return argparse.ArgumentParser().add_subparsers()


def test_every_public_callable_has_a_case() -> None:
    assert_every_callable_has_a_case(
        dict(public_callables(MODULES)),
        CASES,
        NO_BAD_VALUES,
        KNOWN_GAPS,
        globals(),
        package="reversibility_cli",
    )


def test_the_exempt_ones_take_no_bad_values() -> None:
    assert_exempt_take_no_parameters(dict(public_callables(MODULES)), NO_BAD_VALUES)


ALL_CASES = case_params(CASES)


@pytest.mark.parametrize(("call", "kind"), ALL_CASES)
def test_misuse_raises_the_projects_error(
    call: Callable[[], Any], kind: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # nothing a case might write lands in the worktree
    assert_misuse(call, kind)


def test_the_cli_parser_is_an_argparse_parser() -> None:
    # The sweep's cases fail for their argument, not always.
    assert isinstance(reversibility_cli.build_parser(with_robot=False), argparse.ArgumentParser)


def test_an_argument_type_error_is_argparse_s_usage_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    parser = argparse.ArgumentParser(prog="p")
    parser.add_argument("--n", type=options.positive_int)
    with pytest.raises(SystemExit) as exc:
        parser.parse_args(["--n", "0"])
    assert exc.value.code == 2
    assert "argument --n: expected a positive integer, got 0" in capsys.readouterr().err
