"""The ``reversibility`` command line (SPEC §4).

``check`` is formal and imports nothing of :mod:`robot`; the robot's
subcommands are registered lazily by :func:`_robot_commands`, so that
``reversibility check`` never loads pymunk or pyserial.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys
from collections.abc import Callable, Sequence
from typing import Any

import networkx as nx

import lts
from lts.examples import EXAMPLES
from reversibility.checking import add_check_options, run_check, system_worlds
from reversibility.definition import GUARANTEES, PAIRS
from reversibility.kinds import REVERSES

__all__ = ["build_parser", "main"]

#: Exit codes: success, an error in the input or the run, bad arguments (argparse's).
EXIT_OK, EXIT_ERROR, EXIT_USAGE = 0, 1, 2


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


def _check(args: argparse.Namespace) -> int:
    worlds: list[tuple[str, nx.MultiDiGraph]] = []
    for name in args.example or ():
        worlds.append((f"example {name}", EXAMPLES[name]()))
    for path in args.files:
        worlds.append((path, _load_world(path)))
    worlds.extend(system_worlds(args))
    if not worlds:
        worlds.append(("example door", EXAMPLES["door"]()))
    return max(run_check(args, G, label=label) for label, G in worlds)


#: Subcommands that are formal: they are parsed without importing :mod:`robot`.
FORMAL_COMMANDS = ("check",)


def build_parser(*, with_robot: bool = True) -> argparse.ArgumentParser:
    """The argument parser of the ``reversibility`` command.

    With ``with_robot=False`` only the formal subcommands are registered, so
    that nothing of :mod:`robot` (pyserial, pymunk) is imported.
    """
    parser = argparse.ArgumentParser(
        prog="reversibility",
        description="Which actions can be undone, and how: reversibility models.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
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
    check.add_argument("--pair", choices=PAIRS, default="strong")
    check.add_argument("--hold", choices=GUARANTEES, default="strong")
    check.add_argument("--reverses", choices=REVERSES, default="actions")
    check.add_argument(
        "--max-length",
        type=int,
        default=None,
        help="bound on reverse sequences (reverses=sequences, hold=strong)",
    )
    check.add_argument("--show", type=int, default=20, help="irreversible pairs to list")
    add_check_options(check)
    check.set_defaults(func=_check)
    if with_robot:
        _robot_commands(sub)
    return parser


def _robot_commands(sub: Any) -> None:
    """Register the robot subcommands if the robot's command module is installed."""
    if importlib.util.find_spec("robot.sweep") is not None:  # `sweep`, light to import
        importlib.import_module("robot.sweep").register(sub)
    try:
        spec = importlib.util.find_spec("robot.commands")
    except (ImportError, ValueError):  # pragma: no cover
        spec = None
    if spec is None:
        return
    # robot.commands only imports the heavy modules inside its handlers.
    module = importlib.import_module("robot.commands")
    module.register(sub)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Examples
    --------
    >>> main(["check", "--example", "door"])
    example door: 3 states, 3 transitions, 3 enabled pairs; 2 reversible, 1 irreversible \
(strong pairs, strong holding, reverses=actions)
      irreversible: state 'closed', action 'break'
    0
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    # A formal subcommand never loads the robot package (SPEC §3).
    parser = build_parser(with_robot=not (argv and argv[0] in FORMAL_COMMANDS))
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except lts.ReversibilityError as err:
        print(f"reversibility {args.command}: error: {err}", file=sys.stderr)
        return EXIT_ERROR
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
