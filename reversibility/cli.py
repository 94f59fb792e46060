"""The ``check`` subcommand of the ``reversibility`` command line (SPEC §4).

Responsibility: the formal subcommand's arguments and its report. The
command itself — the parser, the other subcommands and the handling of every
error — is :mod:`reversibility_cli`'s, the module above the four packages;
this one only registers ``check`` (:func:`register`) and imports nothing
above :mod:`reversibility`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

import networkx as nx

import lts
from lts.examples import EXAMPLES
from reversibility.checking import add_check_options, run_check, system_worlds
from reversibility.definition import GUARANTEES, PAIRS
from reversibility.errors import OptionError, OptionTypeError
from reversibility.kinds import KINDS, REVERSES

__all__ = ["register"]


def _load_world(source: str) -> nx.MultiDiGraph:
    read_aut: Callable[..., nx.MultiDiGraph] | None = getattr(lts, "read_aut", None)
    if read_aut is None:  # pragma: no cover - read_aut ships with the interchange module
        raise lts.LtsError(f"cannot read {source!r}: .aut reading is not available")
    try:
        return read_aut(source)
    except OSError as err:
        raise lts.LtsError(f"cannot read {source!r}: {err.strerror or err}") from err
    except lts.LtsError as err:
        raise lts.LtsError(f"{source}: {err}") from err


def _check_flags(args: argparse.Namespace) -> None:
    """Flag combinations ``classify`` refuses, said in flags."""
    if args.hold not in KINDS[args.reverses].holds:
        accepting = " or ".join(name for name, kind in KINDS.items() if args.hold in kind.holds)
        raise OptionError(
            f"--hold {args.hold} needs --reverses {accepting}, got --reverses {args.reverses}"
        )


def _check(args: argparse.Namespace) -> int:
    _check_flags(args)
    worlds: list[tuple[str, nx.MultiDiGraph]] = []
    for name in args.example or ():
        worlds.append((f"example {name}", EXAMPLES[name]()))
    for path in args.files:
        worlds.append((path, _load_world(path)))
    worlds.extend(system_worlds(args))
    if not worlds:
        worlds.append(("example door", EXAMPLES["door"]()))
    return max(run_check(args, G, label=label) for label, G in worlds)


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {value}")
    return value


def register(sub: Any) -> None:
    """Add the ``check`` subcommand to the ``reversibility`` command's subparsers.

    Examples
    --------
    >>> parser = argparse.ArgumentParser(prog="reversibility")
    >>> register(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["check", "--example", "door", "--show", "3"])
    >>> args.example, args.pair, args.show
    (['door'], 'strong', 3)
    """
    if not callable(getattr(sub, "add_parser", None)):
        raise OptionTypeError(f"sub={sub!r} is not the subparsers of an argparse parser")
    check = sub.add_parser(
        "check",
        help="which actions of an LTS can be undone",
        description="Classify every enabled state-action pair of .aut "
        "files or shipped example worlds.",
    )
    check.add_argument("files", nargs="*", metavar="FILE.aut", help="Aldebaran .aut files")
    check.add_argument(
        "--example",
        action="append",
        choices=sorted(EXAMPLES),
        help="a world shipped with the package (repeatable); the default "
        "when no file is given is 'door'",
    )
    check.add_argument("--pair", choices=PAIRS, default="strong", help="(default: %(default)s)")
    check.add_argument(
        "--hold",
        choices=GUARANTEES,
        default="strong",
        help="how a return must hold; strong-cyclic needs --reverses strategies "
        "(default: %(default)s)",
    )
    check.add_argument(
        "--reverses",
        choices=REVERSES,
        default="actions",
        help="what may undo an action (default: %(default)s)",
    )
    check.add_argument(
        "--max-length",
        type=_count,
        default=None,
        help="bound on reverse sequences, with --reverses sequences (default: no bound)",
    )
    check.add_argument(
        "--threshold",
        type=float,
        default=None,
        metavar="P",
        help="with --reverses probability: the least probability of getting back that "
        "counts as reversible (default: none)",
    )
    check.add_argument(
        "--show",
        type=_count,
        default=20,
        help="irreversible pairs to list, 0 for none (default: %(default)s)",
    )
    add_check_options(check)
    check.set_defaults(func=_check)


#: Names of the command line that moved to :mod:`reversibility_cli`, kept here
#: for one release (deprecated).
_MOVED = ("main", "build_parser", "EXIT_OK", "EXIT_ERROR", "EXIT_USAGE", "FORMAL_COMMANDS")


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        import importlib
        import warnings

        warnings.warn(
            f"reversibility.cli.{name} is deprecated; use reversibility_cli.{name}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module("reversibility_cli"), name)
    raise AttributeError(f"module 'reversibility.cli' has no attribute {name!r}")
