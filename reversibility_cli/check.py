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
from reversibility.explain import Explanation, explain
from reversibility.kinds import KINDS, REVERSES
from reversibility_cli.options import (
    add_command,
    add_no_progress,
    count,
    positive_int,
    show_progress,
)

__all__ = [
    "EXIT_IRREVERSIBLE",
    "add_check_options",
    "load_system",
    "register",
    "run_check",
    "system_worlds",
]

#: Exit status of ``reversibility check --fail-on-irreversible`` when a pair is irreversible.
EXIT_IRREVERSIBLE = 3
#: Worlds of at most this many states are drawn whole by ``--png`` (without ``--depth``).
_WHOLE_PICTURE = 30
#: Irreversible pairs explained in a report: those shown, and at most this many transitions.
_EXPLAIN_TRANSITIONS = 250_000


def _load_world(source: str) -> nx.MultiDiGraph | lts.CompiledLTS:
    """A world from a file: a folder :func:`lts.save` wrote, ``.drn`` (Storm's explicit
    format) by its extension, ``.aut`` otherwise."""
    from pathlib import Path as FilePath

    path = FilePath(source)
    try:
        if path.is_dir():
            return lts.load(path)
        if path.suffix.lower() == ".drn":
            return lts.read_drn(source)
        return lts.read_aut(source)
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
    worlds: list[tuple[str, nx.MultiDiGraph | lts.CompiledLTS]] = []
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
        description="Classify every enabled state-action pair of .aut or .drn files, saved "
        "worlds, shipped example worlds or systems given as code, and say for each "
        "irreversible pair shown which weaker definition undoes it.",
    )
    check.add_argument(
        "files",
        nargs="*",
        metavar="FILE",
        help="Aldebaran .aut files, Storm .drn files (by the extension) or folders of saved "
        "worlds (lts.save)",
    )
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
    check.add_argument(
        "--explain",
        nargs=2,
        metavar=("STATE", "ACTION"),
        help="say why one pair is (ir)reversible: its outcomes, the reverses tried and where "
        "each fails, and the weaker definitions; STATE and ACTION as the report prints them "
        "(default: none)",
    )
    add_check_options(check)
    add_no_progress(check, runs=False)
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
        "--png",
        metavar="OUT",
        help="draw the part that matters as a PNG: the witnesses of the irreversible pairs "
        "shown and their neighbourhood to --depth (default: none)",
    )
    parser.add_argument(
        "--depth",
        type=count(),
        default=None,
        metavar="K",
        help="with --png: the steps around the witnesses that are drawn; the whole world is "
        f"drawn when it has at most {_WHOLE_PICTURE} states (default: 1, or the whole world)",
    )
    from reversibility.examples import SYSTEMS

    parser.add_argument(
        "--system",
        action="append",
        metavar="SYSTEM",
        help="a system given as code, explored with lts.explore: MODULE:NAME or FILE.py:NAME "
        "(a callable returning (initial, successors) or (initial, successors, key), or an "
        "object with those attributes) or a shipped name: "
        f"{', '.join(sorted(SYSTEMS))} (repeatable; default: none)",
    )
    parser.add_argument(
        "--max-states", type=int, help="bound on explored states, with --system (default: none)"
    )
    parser.add_argument(
        "--max-depth", type=int, help="bound on explored depth, with --system (default: none)"
    )
    parser.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help="explore a --system in this many processes (default: in this one)",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="explore a --system on Dask: 'local-cluster' or a scheduler's address "
        "(default: local processes)",
    )
    parser.add_argument(
        "--fail-on-irreversible",
        action="store_true",
        help="exit with status 3 when a reachable pair is irreversible (default: off)",
    )


def load_system(spec: str) -> tuple[Any, Callable[[Any], Any], Callable[[Any], Any] | None]:
    """The system ``--system SPEC`` names: ``(initial, successors, key)``.

    ``SPEC`` is a shipped name (:data:`reversibility.examples.SYSTEMS`),
    ``MODULE:NAME`` (an importable module) or ``FILE.py:NAME`` (a file).
    ``NAME`` (dotted for an attribute of an attribute) is a callable that
    takes no argument and returns ``(initial, successors)``,
    ``(initial, successors, key)`` or an object with the attributes
    ``initial`` and ``successors`` (and optionally ``key``); or it is
    such an object itself.

    Parameters
    ----------
    spec : str
        What follows ``--system``.

    Returns
    -------
    (initial, successors, key)
        For :func:`lts.explore`; ``key`` is ``None`` when the system has none.

    Raises
    ------
    reversibility.errors.OptionTypeError
        If ``spec`` is not a string.
    reversibility.errors.OptionError
        If the file or module is not found, raises while it is imported, has
        no ``NAME``, or ``NAME`` raises or gives something else than a
        system; the message is one line naming the file and what went wrong.

    Examples
    --------
    >>> initial, successors, key = load_system("counter")
    >>> initial, list(successors(0)), key
    (0, [('inc', 1), ('reset', 0)], None)
    >>> initial, successors, key = load_system("reversibility.examples:counter")
    >>> initial, list(successors(4))
    (0, [('inc', 0), ('reset', 0)])
    """
    if not isinstance(spec, str):
        raise OptionTypeError(f"--system takes a str, got {spec!r}")
    from reversibility.examples import SYSTEMS

    if spec in SYSTEMS:
        return SYSTEMS[spec]()
    target, colon, name = spec.rpartition(":")
    if not colon or not target or not name:
        raise OptionError(
            f"--system {spec}: not a shipped system ({', '.join(sorted(SYSTEMS))}), "
            "MODULE:NAME or FILE.py:NAME"
        )
    module = _import_system_module(target, spec)
    found: Any = module
    for part in name.split("."):
        if not hasattr(found, part):
            raise OptionError(f"--system {spec}: {target} has no {name!r}")
        found = getattr(found, part)
    return _as_system(found, spec)


def _import_system_module(target: str, spec: str) -> Any:
    import importlib
    import importlib.util
    import sys
    from pathlib import Path as FilePath

    if target.endswith(".py") or "/" in target or "\\" in target:
        path = FilePath(target)
        if not path.is_file():
            raise OptionError(f"--system {spec}: no file {target}")
        module_name = f"_system_{path.stem}_{abs(hash(str(path.resolve()))):x}"
        loader_spec = importlib.util.spec_from_file_location(module_name, path)
        if loader_spec is None or loader_spec.loader is None:
            raise OptionError(f"--system {spec}: {target} is not a Python file")
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[module_name] = module
        try:
            loader_spec.loader.exec_module(module)
        except Exception as err:
            del sys.modules[module_name]
            raise OptionError(
                f"--system {spec}: importing {target} raised {_one_line(err)}"
            ) from err
        _pickle_by_value(module)
        return module
    try:
        return importlib.import_module(target)
    except ModuleNotFoundError as err:
        if err.name and target.startswith(err.name):
            raise OptionError(f"--system {spec}: no module named {target!r}") from err
        raise OptionError(f"--system {spec}: importing {target} raised {_one_line(err)}") from err
    except Exception as err:
        raise OptionError(f"--system {spec}: importing {target} raised {_one_line(err)}") from err


def _pickle_by_value(module: Any) -> None:
    """Let worker processes (``--workers``) receive the file's functions by value: the
    file is not importable by name there."""
    try:
        import cloudpickle
    except ImportError:  # pragma: no cover - cloudpickle comes with Dask
        return
    cloudpickle.register_pickle_by_value(module)


def _one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    where = ""
    tb = err.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code.co_filename != __file__:
            where = f" (line {tb.tb_lineno} of {tb.tb_frame.f_code.co_filename})"
        tb = tb.tb_next
    return f"{type(err).__name__}: {text}{where}" if text else f"{type(err).__name__}{where}"


def _as_system(
    found: Any, spec: str
) -> tuple[Any, Callable[[Any], Any], Callable[[Any], Any] | None]:
    shape = (
        "expected a callable returning (initial, successors), (initial, successors, key) "
        "or an object with .initial and .successors"
    )
    if not _has_system_attributes(found):
        if not callable(found):
            raise OptionError(f"--system {spec}: {type(found).__name__} is not a system; {shape}")
        try:
            found = found()
        except Exception as err:
            raise OptionError(f"--system {spec}: calling it raised {_one_line(err)}") from err
    if _has_system_attributes(found):
        initial, successors, key = found.initial, found.successors, getattr(found, "key", None)
    elif isinstance(found, tuple | list) and len(found) in (2, 3):
        initial, successors, key = (*found, None)[:3]
    else:
        raise OptionError(f"--system {spec}: it gave {_short(found)}; {shape}")
    if not callable(successors):
        raise OptionError(f"--system {spec}: successors is {_short(successors)}, not a callable")
    if key is not None and not callable(key):
        raise OptionError(f"--system {spec}: key is {_short(key)}, not a callable or None")
    return initial, successors, key


def _has_system_attributes(value: Any) -> bool:
    return not isinstance(value, type) and all(
        hasattr(value, name) for name in ("initial", "successors")
    )


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def system_worlds(args: argparse.Namespace) -> list[tuple[str, nx.MultiDiGraph]]:
    """The worlds of the ``--system`` options, explored under ``--max-states``/``--max-depth``.

    Each system is found by :func:`load_system` and explored by
    :func:`lts.explore`, in ``--workers`` processes or on ``--scheduler``
    when given.

    Parameters
    ----------
    args : argparse.Namespace
        With ``system``, ``max_states`` and ``max_depth`` (and optionally
        ``workers``, ``scheduler``, ``no_progress``).

    Returns
    -------
    list of (str, networkx.MultiDiGraph)
        A label and the explored world, per system.

    Raises
    ------
    reversibility.errors.OptionTypeError
        If ``args`` is not an argparse namespace.
    reversibility.errors.OptionError
        If a system cannot be loaded (see :func:`load_system`).

    Examples
    --------
    >>> args = argparse.Namespace(system=["counter"], max_states=None, max_depth=2)
    >>> [(label, sorted(G), sorted(G.graph["frontier"])) for label, G in system_worlds(args)]
    [('system counter', [0, 1, 2], [2])]
    """
    _require_namespace(args)
    worlds = []
    for spec in getattr(args, "system", None) or ():
        initial, successors, key = load_system(spec)
        G = lts.explore(
            initial,
            successors,
            key=key,
            max_states=args.max_states,
            max_depth=args.max_depth,
            workers=getattr(args, "workers", None),
            scheduler=getattr(args, "scheduler", None),
            progress=False if getattr(args, "no_progress", False) else None,
        )
        worlds.append((f"system {spec}", G))
    return worlds


def run_check(args: argparse.Namespace, G: nx.MultiDiGraph | lts.CompiledLTS, *, label: str) -> int:
    """Check one world for the command line: print, explain, draw; return the exit status.

    ``args`` holds ``pair``, ``hold``, ``reverses``, ``max_length``, ``show``
    and the options of :func:`add_check_options`. Each irreversible pair
    shown is followed by one line saying which weaker definition undoes it
    (:func:`reversibility.explain.explain`); with ``--reverses probability``
    by the probability of getting back. With ``--json`` it prints one JSON
    object per world, with the same data as fields. The status is ``0``, or
    :data:`EXIT_IRREVERSIBLE` under ``--fail-on-irreversible`` when a
    reachable pair is irreversible.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``reversibility check``.
    G : networkx.MultiDiGraph or lts.CompiledLTS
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
        If ``G`` is not a world, or ``--explain`` names no pair of it.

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
        why: 'break' at 'closed' is not undone by one action; no weaker definition undoes it \
(tried --reverses sequences, strategies and --hold weak)
    3
    """
    _require_namespace(args)
    if not isinstance(G, lts.CompiledLTS):
        lts.check_world(G)
    bar = _Steps(args, G)
    report = rv.check(
        G,
        reverses=args.reverses,
        pair=args.pair,
        hold=args.hold,
        max_length=getattr(args, "max_length", None),
        threshold=getattr(args, "threshold", None),
    )
    bar.step("checked")
    graph = _Graph(G)
    probabilities = None
    if args.reverses == "probability":
        probabilities = rv.reversibility_probability(G)
    shown = report.irreversible[: args.show]
    explanations = _explanations(args, graph, shown, probabilities, bar)
    account = _explain_one(args, graph, probabilities)
    if args.json:
        data: dict[str, Any] = {"world": label, **report.to_dict()}
        if probabilities is not None:
            data["probabilities"] = [[s, a, float(p)] for (s, a), p in probabilities.items()]
        data["explanations"] = [e.to_dict() for e in explanations.values()]
        if account is not None:
            data["explain"] = account.to_dict()
        bar.close()
        print(json.dumps(data, default=repr))
    else:
        bar.close()
        print(f"{label}: {report.summary()}")
        for s, a in shown:
            odds = ""
            if probabilities is not None:
                odds = f" (gets back with probability {float(probabilities[s, a]):.6g})"
            print(f"  irreversible: state {s!r}, action {a!r}{odds}")
            if args.witness:
                print(f"    witness: {' '.join(repr(b) for b in report.witness(s, a))}")
                print(report.format_witness(s, a))
            if (s, a) in explanations:
                print(f"    why: {explanations[s, a].line()}")
        if shown and not explanations:
            print(
                f"  (weaker definitions are tried in worlds of at most {_EXPLAIN_TRANSITIONS} "
                "transitions; --explain STATE ACTION tries them for one pair)"
            )
        hidden = len(report.irreversible) - len(shown)
        if hidden > 0 and args.show > 0:
            print(f"  ... and {hidden} more (--show N to list more)")
        if account is not None:
            print("\n".join(account.lines()))
    if getattr(args, "dot", None) or getattr(args, "png", None):
        from reversibility import drawing

        if args.dot:
            drawing.write_dot(graph.get(), args.dot, report=report)
        if args.png:
            depth = getattr(args, "depth", None)
            # The pair of --explain, else the first irreversible pairs shown.
            focus = [(account.state, account.action)] if account is not None else None
            focus = focus or list(shown[: drawing.FOCUS_PAIRS]) or None
            if depth is None and report.n_states > _WHOLE_PICTURE:
                depth = 1
            drawing.draw_png(
                graph.get(),
                args.png,
                report=report,
                pairs=focus,
                depth=depth,
            )
    if args.fail_on_irreversible and not report:
        return EXIT_IRREVERSIBLE
    return 0


class _Graph:
    """The world as a networkx graph, made from a compiled world only when asked for."""

    def __init__(self, G: nx.MultiDiGraph | lts.CompiledLTS) -> None:
        self._world = G
        self._graph = G if isinstance(G, nx.MultiDiGraph) else None

    @property
    def n_transitions(self) -> int:
        G = self._world
        return G.n_transitions if isinstance(G, lts.CompiledLTS) else G.number_of_edges()

    def get(self) -> nx.MultiDiGraph:
        if self._graph is None:
            graph: nx.MultiDiGraph = self._world.to_graph()
            self._graph = graph
        return self._graph


class _Steps:
    """A progress bar over the steps of a check of a large world, on a terminal only."""

    #: Worlds with fewer transitions than this are checked without a bar.
    AFTER = 100_000

    def __init__(self, args: argparse.Namespace, G: nx.MultiDiGraph | lts.CompiledLTS) -> None:
        self._bar: Any = None
        size = G.n_transitions if isinstance(G, lts.CompiledLTS) else G.number_of_edges()
        wanted = show_progress(args) if hasattr(args, "no_progress") else False
        if wanted and size >= self.AFTER:
            from tqdm import tqdm

            total = 1 + min(args.show, size)
            self._bar = tqdm(total=total, desc="check", unit="step", leave=False)

    def step(self, what: str) -> None:
        if self._bar is not None:
            self._bar.set_postfix_str(what)
            self._bar.update(1)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _explanations(
    args: argparse.Namespace,
    graph: _Graph,
    shown: Any,
    probabilities: Any,
    bar: _Steps,
) -> dict[tuple[Any, Any], Explanation]:
    if not shown or graph.n_transitions > _EXPLAIN_TRANSITIONS:
        return {}
    found = {}
    for s, a in shown:
        found[s, a] = explain(
            graph.get(),
            s,
            a,
            reverses=args.reverses,
            pair=args.pair,
            hold=args.hold,
            max_length=getattr(args, "max_length", None),
            threshold=getattr(args, "threshold", None),
            probabilities=probabilities,
        )
        bar.step("explained")
    return found


def _explain_one(args: argparse.Namespace, graph: _Graph, probabilities: Any) -> Explanation | None:
    wanted = getattr(args, "explain", None)
    if not wanted:
        return None
    G = graph.get()
    state_text, action_text = wanted
    s = _named(state_text, list(G), "state")
    a = _named(action_text, sorted(lts.enabled(G, s), key=repr), f"action at {s!r}")
    return explain(
        G,
        s,
        a,
        reverses=args.reverses,
        pair=args.pair,
        hold=args.hold,
        max_length=getattr(args, "max_length", None),
        threshold=getattr(args, "threshold", None),
        probabilities=probabilities,
    )


def _named(text: str, values: list[Any], what: str) -> Any:
    """The value whose ``repr`` (or ``str``) is ``text``: how the report prints it."""
    for shown in (repr, str):
        for value in values:
            if shown(value) == text:
                return value
    examples = ", ".join(repr(v) for v in values[:3])
    more = ", ..." if len(values) > 3 else ""
    raise lts.LtsError(
        f"--explain: no {what} {text!r} (as the report prints them: {examples}{more})"
    )


def _require_namespace(args: Any) -> None:
    if not isinstance(args, argparse.Namespace):
        raise OptionTypeError(
            f"args={args!r} is {type(args).__name__}, expected the argparse.Namespace of "
            "the check command"
        )
