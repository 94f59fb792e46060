"""The command line's argument types and shared options, written once.

Responsibility: what every subcommand's parser shares — the argument types
(:func:`positive_int`, :func:`count`, :func:`seed`,
:func:`non_negative_float`, :func:`probability`), the options that several subcommands take
(``--no-progress``), the one way a subcommand joins the parser
(:func:`add_command`) and the hint an interrupted run prints
(:func:`resume_hint`). Nothing here imports a package above :mod:`lts`, so a
formal subcommand stays light.

An argument type refuses a value with :class:`ArgumentValueError`, which
argparse turns into a usage error (exit code 2) with the message as written.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

from lts.errors import LtsTypeError, ReversibilityError

__all__ = [
    "ArgumentValueError",
    "add_command",
    "add_no_progress",
    "count",
    "non_negative_float",
    "positive_int",
    "probability",
    "resume_hint",
    "seed",
    "show_progress",
]


class ArgumentValueError(ReversibilityError, argparse.ArgumentTypeError, ValueError):
    """A command-line argument that its type refuses: argparse's usage error, with this message.

    An :class:`argparse.ArgumentTypeError` (argparse reports its message and
    exits with status 2), a :class:`ValueError` and a
    :class:`~lts.errors.ReversibilityError`.

    Examples
    --------
    >>> err = ArgumentValueError("expected a positive integer, got 0")
    >>> isinstance(err, argparse.ArgumentTypeError), isinstance(err, ValueError)
    (True, True)
    """


def _text(text: Any) -> str:
    if not isinstance(text, str):
        raise LtsTypeError(f"a command-line argument is a str, got {text!r}")
    return text


def _whole(text: str) -> int:
    text = _text(text)
    try:
        return int(text)
    except ValueError:
        raise ArgumentValueError(f"expected a whole number, got {text!r}") from None


def positive_int(text: str) -> int:
    """An argument type: a whole number of at least 1 (``--steps``, ``--jobs``, ``--seeds``).

    Parameters
    ----------
    text : str
        The argument as typed.

    Returns
    -------
    int

    Raises
    ------
    ArgumentValueError
        On anything but a whole number of at least 1.

    Examples
    --------
    >>> positive_int("30")
    30
    >>> positive_int("0")
    Traceback (most recent call last):
    ...
    reversibility_cli.options.ArgumentValueError: expected a positive integer, got 0
    """
    text = _text(text)
    try:
        value = int(text)
    except ValueError:
        raise ArgumentValueError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise ArgumentValueError(f"expected a positive integer, got {value}")
    return value


def count(least: int = 0) -> Callable[[str], int]:
    """An argument type: a whole number of at least ``least`` (``--show``, ``--workers``).

    Parameters
    ----------
    least : int
        The smallest number accepted.

    Returns
    -------
    callable
        ``parse(text) -> int``, raising :class:`ArgumentValueError`.

    Examples
    --------
    >>> count()("3"), count(1)("1")
    (3, 1)
    >>> count()("-1")
    Traceback (most recent call last):
    ...
    reversibility_cli.options.ArgumentValueError: expected a number >= 0, got -1
    """
    if isinstance(least, bool) or not isinstance(least, int):
        raise LtsTypeError(f"least must be an int, got {least!r}")

    def parse(text: str) -> int:
        value = _whole(text)
        if value < least:
            raise ArgumentValueError(f"expected a number >= {least}, got {value}")
        return value

    return parse


def seed(text: str) -> int:
    """An argument type: a random seed, a whole number ``>= 0`` (``--seed``).

    Parameters
    ----------
    text : str

    Returns
    -------
    int

    Examples
    --------
    >>> seed("7")
    7
    >>> seed("-1")
    Traceback (most recent call last):
    ...
    reversibility_cli.options.ArgumentValueError: a seed is a number >= 0, got -1
    """
    value = _whole(text)
    if value < 0:
        raise ArgumentValueError(f"a seed is a number >= 0, got {value}")
    return value


def non_negative_float(text: str) -> float:
    """An argument type: a finite number ``>= 0`` (``--delta``, ``--eps``).

    Parameters
    ----------
    text : str

    Returns
    -------
    float

    Examples
    --------
    >>> non_negative_float("60")
    60.0
    >>> non_negative_float("inf")
    Traceback (most recent call last):
    ...
    reversibility_cli.options.ArgumentValueError: expected a finite number >= 0, got inf
    """
    text = _text(text)
    try:
        value = float(text)
    except ValueError:
        raise ArgumentValueError(f"expected a number, got {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise ArgumentValueError(f"expected a finite number >= 0, got {value}")
    return value


def probability(text: str) -> float:
    """An argument type: a probability, a number in ``[0, 1]`` (``--garble``, ``--drop``).

    Parameters
    ----------
    text : str

    Returns
    -------
    float

    Examples
    --------
    >>> probability("0.01")
    0.01
    >>> probability("2")
    Traceback (most recent call last):
    ...
    reversibility_cli.options.ArgumentValueError: expected a probability in [0, 1], got 2.0
    """
    text = _text(text)
    try:
        value = float(text)
    except ValueError:
        raise ArgumentValueError(f"expected a number, got {text!r}") from None
    if not 0 <= value <= 1:  # NaN fails too
        raise ArgumentValueError(f"expected a probability in [0, 1], got {value}")
    return value


def add_command(sub: Any, name: str, **options: Any) -> argparse.ArgumentParser:
    """Add one subcommand to the ``reversibility`` command's subparsers.

    Parameters
    ----------
    sub : argparse subparsers
        What :meth:`argparse.ArgumentParser.add_subparsers` returned.
    name : str
        The subcommand.
    **options
        For :meth:`add_parser` (``help``, ``description``).

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser.

    Raises
    ------
    lts.errors.LtsTypeError
        If ``sub`` is not the subparsers of an argparse parser.

    Examples
    --------
    >>> parser = argparse.ArgumentParser(prog="reversibility")
    >>> add_command(parser.add_subparsers(), "hello", help="say hello").prog
    'reversibility hello'
    """
    if not callable(getattr(sub, "add_parser", None)):
        raise LtsTypeError(f"sub={sub!r} is not the subparsers of an argparse parser")
    if not isinstance(name, str):
        raise LtsTypeError(f"a subcommand's name is a str, got {name!r}")
    parser: argparse.ArgumentParser = sub.add_parser(name, **options)
    return parser


def add_no_progress(parser: argparse.ArgumentParser, *, runs: bool = True) -> None:
    """Add ``--no-progress``: say nothing while running.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    runs : bool
        The command runs a batch of runs, so that off a terminal it says a
        line per finished run; otherwise it shows a bar on a terminal only.

    Examples
    --------
    >>> parser = argparse.ArgumentParser()
    >>> add_no_progress(parser)
    >>> parser.parse_args(["--no-progress"]).no_progress
    True
    """
    if not isinstance(parser, argparse.ArgumentParser):
        raise LtsTypeError(f"parser={parser!r} is not an argparse.ArgumentParser")
    if runs:
        text = (
            "say nothing while running (default: a bar on a terminal, otherwise a line "
            "per finished run)"
        )
    else:
        text = "no progress bar (default: a bar on a terminal)"
    parser.add_argument("--no-progress", action="store_true", help=text)


def show_progress(args: argparse.Namespace) -> bool:
    """Whether to draw a progress bar: not ``--no-progress``, and stderr is a terminal.

    Parameters
    ----------
    args : argparse.Namespace
        With ``no_progress``.

    Returns
    -------
    bool

    Examples
    --------
    >>> show_progress(argparse.Namespace(no_progress=True))
    False
    """
    if not isinstance(args, argparse.Namespace):
        raise LtsTypeError(f"args={args!r} is not an argparse.Namespace")
    return not args.no_progress and sys.stderr.isatty()


def resume_hint(args: argparse.Namespace) -> str:
    """What an interrupted batch of runs says after ``interrupted``: where its runs are kept.

    Parameters
    ----------
    args : argparse.Namespace
        With ``out``, the output folder (or ``None``).

    Returns
    -------
    str

    Examples
    --------
    >>> resume_hint(argparse.Namespace(out="sweep-x"))
    'the finished runs are kept in sweep-x; run the same command again to resume'
    """
    if not isinstance(args, argparse.Namespace):
        raise LtsTypeError(f"args={args!r} is not an argparse.Namespace")
    where = getattr(args, "out", None) or "the output folder"
    return f"the finished runs are kept in {where}; run the same command again to resume"
