"""``reversibility check``: which actions of an LTS can be undone (SPEC §4, §9).

Responsibility: the formal subcommand's arguments and its report. It reads
``.aut`` files, shipped example worlds and systems given as code, and asks
the public API (:func:`reversibility.check`, :mod:`reversibility.drawing`);
it imports nothing of :mod:`robot` (a test holds it), so it runs without
pymunk, pyserial or matplotlib.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from typing import Any

import networkx as nx

import lts
import reversibility as rv
from lts.examples import EXAMPLES
from reversibility.definition import GUARANTEES, PAIRS
from reversibility.errors import OptionError, OptionTypeError
from reversibility.kinds import KINDS, REVERSES
from reversibility_cli.options import add_command, count

__all__ = ["EXIT_IRREVERSIBLE", "add_check_options", "register", "run_check", "system_worlds"]

#: Exit status of ``reversibility check --fail-on-irreversible`` when a pair is irreversible.
EXIT_IRREVERSIBLE = 3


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


def register(sub: Any) -> None:
    """Add the ``check`` subcommand to the ``reversibility`` command's subparsers.

    Parameters
    ----------
    sub : argparse subparsers
        What :meth:`argparse.ArgumentParser.add_subparsers` returned.

    Raises
    ------
    lts.errors.LtsTypeError
        If ``sub`` is not the subparsers of an argparse parser.

    Examples
    --------
    >>> parser = argparse.ArgumentParser(prog="reversibility")
    >>> register(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["check", "--example", "door", "--show", "3"])
    >>> args.example, args.pair, args.show
    (['door'], 'strong', 3)
    """
    check = add_command(
        sub,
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
        type=count(),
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
        type=count(),
        default=20,
        help="irreversible pairs to list, 0 for none (default: %(default)s)",
    )
    add_check_options(check)
    check.set_defaults(func=_check)


def add_check_options(parser: argparse.ArgumentParser) -> None:
    """Add the witness, drawing, system and verdict options of ``reversibility check``.

    The options live beside :func:`run_check` and :func:`system_worlds`,
    which read them.

    Parameters
    ----------
    parser : argparse.ArgumentParser

    Raises
    ------
    reversibility.errors.OptionTypeError
        If ``parser`` is not an argparse parser.

    Examples
    --------
    >>> parser = argparse.ArgumentParser()
    >>> add_check_options(parser)
    >>> args = parser.parse_args(["--witness", "--system", "counter", "--max-depth", "3"])
    >>> args.witness, args.system, args.max_depth, args.fail_on_irreversible
    (True, ['counter'], 3, False)
    """
    if not isinstance(parser, argparse.ArgumentParser):
        raise OptionTypeError(f"parser={parser!r} is not an argparse.ArgumentParser")
    parser.add_argument(
        "--witness",
        action="store_true",
        help="print a shortest trace to each irreversible pair (default: off)",
    )
    parser.add_argument(
        "--json", action="store_true", help="print the report as JSON (default: off)"
    )
    parser.add_argument(
        "--dot", metavar="OUT", help="write the world as Graphviz DOT (default: none)"
    )
    parser.add_argument(
        "--png", metavar="OUT", help="draw the world as a PNG, small worlds (default: none)"
    )
    from reversibility.examples import SYSTEMS

    parser.add_argument(
        "--system",
        action="append",
        choices=sorted(SYSTEMS),
        help="a system given as code (reversibility.examples), explored with lts.explore "
        "(repeatable; default: none)",
    )
    parser.add_argument(
        "--max-states", type=int, help="bound on explored states, with --system (default: none)"
    )
    parser.add_argument(
        "--max-depth", type=int, help="bound on explored depth, with --system (default: none)"
    )
    parser.add_argument(
        "--fail-on-irreversible",
        action="store_true",
        help="exit with status 3 when a reachable pair is irreversible (default: off)",
    )


def system_worlds(args: argparse.Namespace) -> list[tuple[str, nx.MultiDiGraph]]:
    """The worlds of the ``--system`` options, explored under ``--max-states``/``--max-depth``.

    Parameters
    ----------
    args : argparse.Namespace
        With ``system``, ``max_states`` and ``max_depth``.

    Returns
    -------
    list of (str, networkx.MultiDiGraph)
        A label and the explored world, per system.

    Raises
    ------
    reversibility.errors.OptionTypeError
        If ``args`` is not an argparse namespace.

    Examples
    --------
    >>> args = argparse.Namespace(system=["counter"], max_states=None, max_depth=2)
    >>> [(label, sorted(G), sorted(G.graph["frontier"])) for label, G in system_worlds(args)]
    [('system counter', [0, 1, 2], [2])]
    """
    _require_namespace(args)
    from reversibility.examples import SYSTEMS

    worlds = []
    for name in getattr(args, "system", None) or ():
        initial, successors, key = SYSTEMS[name]()
        G = lts.explore(
            initial, successors, key=key, max_states=args.max_states, max_depth=args.max_depth
        )
        worlds.append((f"system {name}", G))
    return worlds


def run_check(args: argparse.Namespace, G: nx.MultiDiGraph, *, label: str) -> int:
    """Check one world for the command line: print, draw, and return the exit status.

    ``args`` holds ``pair``, ``hold``, ``reverses``, ``max_length``, ``show``
    and the options of :func:`add_check_options`. With ``--json`` it prints
    one JSON object per world. The status is ``0``, or
    :data:`EXIT_IRREVERSIBLE` under ``--fail-on-irreversible`` when a
    reachable pair is irreversible.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``reversibility check``.
    G : networkx.MultiDiGraph
        The world.
    label : str
        How the report names the world.

    Returns
    -------
    int
        The exit status.

    Raises
    ------
    reversibility.errors.OptionTypeError
        If ``args`` is not an argparse namespace.
    lts.LtsError
        If ``G`` is not a world.

    Examples
    --------
    >>> from lts.examples import door
    >>> args = argparse.Namespace(
    ...     pair="strong", hold="strong", reverses="actions", max_length=None, show=5,
    ...     witness=True, json=False, dot=None, png=None, fail_on_irreversible=True)
    >>> run_check(args, door(), label="door")
    door: 3 states, 3 transitions, 3 enabled pairs; 2 reversible, 1 irreversible (strong pairs, \
strong holding, reverses=actions)
      irreversible: state 'closed', action 'break'
        witness: 'break'
        'closed'
          --'break'--> {'broken'}   (irreversible here)
    3
    """
    _require_namespace(args)
    lts.check_world(G)
    report = rv.check(
        G,
        reverses=args.reverses,
        pair=args.pair,
        hold=args.hold,
        max_length=getattr(args, "max_length", None),
        threshold=getattr(args, "threshold", None),
    )
    if args.json:
        print(json.dumps({"world": label, **report.to_dict()}, default=repr))
    else:
        print(f"{label}: {report.summary()}")
        show = args.show
        for s, a in report.irreversible[:show]:
            print(f"  irreversible: state {s!r}, action {a!r}")
            if args.witness:
                print(f"    witness: {' '.join(repr(b) for b in report.witness(s, a))}")
                print(report.format_witness(s, a))
        if len(report.irreversible) > show:
            print(f"  ... and {len(report.irreversible) - show} more (--show N to list more)")
    if args.dot or args.png:
        from reversibility import drawing

        if args.dot:
            drawing.write_dot(G, args.dot, report=report)
        if args.png:
            drawing.draw_png(G, args.png, report=report)
    if args.fail_on_irreversible and not report:
        return EXIT_IRREVERSIBLE
    return 0


def _require_namespace(args: Any) -> None:
    if not isinstance(args, argparse.Namespace):
        raise OptionTypeError(
            f"args={args!r} is {type(args).__name__}, expected the argparse.Namespace of "
            "the check command"
        )
