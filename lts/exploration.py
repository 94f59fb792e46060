"""Turn a system given by a successor function into a world (SPEC §9).

Users have code, not graphs: a puzzle, a state machine, an environment whose
state can be copied. :func:`explore` runs a breadth-first search from the
initial states, calling ``successors(state)`` once per state it expands, and
records what it saw as a world (SPEC §2.1). Bounds stop it early; the states
it saw but did not expand are kept in ``G.graph["frontier"]`` so that
:func:`reversibility.check` never mistakes truncation for irreversibility.
"""

from __future__ import annotations

import gc
import sys
from collections.abc import Callable, Hashable, Iterable
from typing import Any

import networkx as nx

from lts._validate import require_hashable
from lts.errors import ExplorationError, LtsError, LtsTypeError
from lts.labels import Path

__all__ = ["explore"]

#: Explorations that expand more states than this show a progress bar on a terminal.
PROGRESS_AFTER = 10_000
#: The bar is updated once per this many expanded states (an update per state costs time).
_PROGRESS_EVERY = 1024


def _check_bound(name: str, value: Any, *, least: int) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        raise LtsTypeError(f"{name}={value!r} must be None or an integer of at least {least}")
    if value < least:
        raise LtsError(f"{name}={value!r} must be None or an integer of at least {least}")
    return value


def _shortest_trace(
    initial: Iterable[Hashable],
    pred: dict[Hashable, dict[Hashable, dict[Hashable, Any]]],
    target: Hashable,
) -> Path:
    """A shortest action sequence from an initial state to ``target`` in the part built so far.

    The search is breadth-first, so every seen state was reached by an
    expanded one along a shortest path; a backward BFS over the recorded
    predecessors finds it.
    """
    starts = set(initial)
    if target in starts:
        return Path()
    back: dict[Hashable, tuple[Hashable, Hashable]] = {}
    level = [target]
    seen = {target}
    while level:
        nxt = []
        for v in level:
            for u, keys in pred.get(v, {}).items():
                if u in seen:
                    continue
                seen.add(u)
                back[u] = (v, next(iter(keys)))
                if u in starts:
                    actions = []
                    x = u
                    while x != target:
                        x, a = back[x]
                        actions.append(a)
                    return Path(actions)
                nxt.append(u)
        level = nxt
    return Path()  # pragma: no cover - every seen state is reachable


class _Progress:
    """A tqdm bar that appears only on a terminal and only once an exploration is large."""

    def __init__(self, enabled: bool | None, total: int | None) -> None:
        if enabled is None:
            enabled = sys.stderr.isatty()
        self.enabled = enabled
        self.total = total
        self.bar: Any = None

    def update(self, expanded: int) -> None:
        if not self.enabled or expanded < PROGRESS_AFTER:
            return
        if self.bar is None:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=self.total, unit=" states", desc="explore", leave=False)
        self.bar.update(expanded - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def explore(
    initial: Any,
    successors: Callable[[Any], Iterable[tuple[Hashable, Any]]],
    *,
    max_states: int | None = None,
    max_depth: int | None = None,
    key: Callable[[Any], Hashable] | None = None,
    progress: bool | None = None,
) -> nx.MultiDiGraph:
    """Build the world reachable from ``initial`` by breadth-first search.

    Parameters
    ----------
    initial : state or list of states
        A :class:`list` holds several initial states; any other value (a
        tuple included, since robot states are tuples) is one state.
    successors : callable
        ``successors(state)`` returns an iterable of ``(action, next_state)``
        pairs. The same action with several next states is nondeterminism;
        a repeated pair is one transition.
    max_states : int, optional
        At most this many states in the world. A state whose new successors
        would exceed it is not expanded, and the search stops there.
    max_depth : int, optional
        States at this many steps from an initial state are not expanded.
    key : callable, optional
        Maps a state to the hashable value stored as the node (a canonical
        form). ``successors`` is called on the first state seen with each
        key. Without it the states themselves are the nodes.
    progress : bool, optional
        Show a tqdm progress bar once more than :data:`PROGRESS_AFTER`
        states are expanded. The default shows it only when standard error
        is a terminal.

    Returns
    -------
    networkx.MultiDiGraph
        The world, with actions as edge keys. ``G.graph["initial"]`` is the
        frozenset of initial states and ``G.graph["frontier"]`` the frozenset
        of states seen but not expanded because a bound stopped the search
        (empty when the exploration is complete). A frontier state has no
        outgoing transitions in ``G``; every other state has all of its own.

    Raises
    ------
    ExplorationError
        If ``successors`` (or ``key``) raises, returns something that is not
        an iterable of pairs, or gives an unhashable state or action. The
        message names the state and a shortest action sequence from an
        initial state to it; the original exception is the ``__cause__``.
    LtsTypeError
        If ``successors`` or ``key`` is not callable, a bound is not an
        integer, or an initial state is unhashable (without ``key=``).
    LtsError
        On a negative bound, or fewer ``max_states`` than initial states.

    See Also
    --------
    reversibility.check : classify the explored world, with witnesses.

    Notes
    -----
    ``O(n + m)`` for ``n`` states and ``m`` transitions, plus the calls of
    ``successors``: one per expanded state. The world is filled in
    networkx's own adjacency layout as the search goes, rather than through
    ``add_edge``, which would cost several times the search itself
    (``benchmarks/bench_explore.py``). Python's cyclic garbage collector is
    paused during the search (it would rescan the growing world again and
    again) and restored afterwards, also when ``successors`` raises.

    The frontier is what was *not expanded*: a state at the depth bound is
    in it even if it has no successors, since the search never asked.

    Examples
    --------
    A counter modulo 4 that can also be reset:

    >>> import lts
    >>> G = lts.explore(0, lambda x: [("inc", (x + 1) % 4), ("reset", 0)])
    >>> sorted(G.nodes), G.number_of_edges(), sorted(G.graph["frontier"])
    ([0, 1, 2, 3], 8, [])

    Stopped after two steps, the states at depth 2 are the frontier:

    >>> H = lts.explore(0, lambda x: [("inc", (x + 1) % 4)], max_depth=2)
    >>> sorted(H.edges(keys=True)), H.graph["frontier"]
    ([(0, 1, 'inc'), (1, 2, 'inc')], frozenset({2}))
    """
    if not callable(successors):
        raise LtsTypeError(f"successors={successors!r} must be a callable: state -> pairs")
    if key is not None and not callable(key):
        raise LtsTypeError(f"key={key!r} must be None or a callable: state -> hashable value")
    max_states = _check_bound("max_states", max_states, least=0)
    max_depth = _check_bound("max_depth", max_depth, least=0)
    starts = list(initial) if isinstance(initial, list) else [initial]
    G = nx.MultiDiGraph()
    # networkx's layout: node -> attrs; succ[u][v] is the {key: attrs} dict
    # that pred[v][u] shares (see networkx.MultiDiGraph.add_edge).
    node: dict[Hashable, dict[str, Any]] = G._node
    succ: dict[Hashable, dict[Hashable, dict[Hashable, Any]]] = G._succ
    pred: dict[Hashable, dict[Hashable, dict[Hashable, Any]]] = G._pred
    rep: dict[Hashable, Any] | None = None if key is None else {}
    level: list[Hashable] = []
    for x in starts:
        if key is None:
            require_hashable(x, "initial state")
        k = _key_of(key, x, Path(), None)
        if k not in node:
            node[k] = {}
            succ[k] = {}
            pred[k] = {}
            level.append(k)
            if rep is not None:
                rep[k] = x
    if max_states is not None and len(level) > max_states:
        raise LtsError(f"max_states={max_states} is fewer than the {len(level)} initial states")
    G.graph["initial"] = frozenset(level)
    frontier: list[Hashable] = []
    bar = _Progress(progress, max_states)
    expanded = 0
    depth = 0
    # The cyclic collector would rescan the growing world over and over (it
    # tripled the time at 10^6 transitions); it is paused during the search
    # and restored after it. The world itself holds no cycles to collect.
    collecting = gc.isenabled()
    gc.disable()
    try:
        while level:
            if max_depth is not None and depth >= max_depth:
                frontier.extend(level)
                break
            nxt: list[Hashable] = []
            for i, u in enumerate(level):
                state = u if rep is None else rep[u]
                try:
                    if key is None and max_states is None:
                        out = succ[u]
                        keys: dict[Hashable, Any]
                        # Ordered so that a new state is hashed as few times as possible
                        # (tuple states rehash on every lookup).
                        for a, v in successors(state):
                            if v not in node:
                                node[v] = {}
                                succ[v] = {}
                                out[v] = keys = {a: {}}
                                pred[v] = {u: keys}
                                nxt.append(v)
                            elif v in out:
                                keys = out[v]
                                if a not in keys:
                                    keys[a] = {}
                            else:
                                out[v] = pred[v][u] = {a: {}}
                        expanded += 1
                        if not expanded % _PROGRESS_EVERY:
                            bar.update(expanded)
                        continue
                    pairs = [(a, v, _key_of(key, v, None, u)) for a, v in successors(state)]
                    hash(tuple(a for a, _, _ in pairs))
                except ExplorationError:
                    raise
                except Exception as err:
                    _fail(G, u, err)
                if max_states is not None:
                    new = {k for _, _, k in pairs if k not in node}
                    if len(node) + len(new) > max_states:
                        frontier.extend(level[i:])
                        frontier.extend(nxt)
                        level = []
                        nxt = []
                        break
                out = succ[u]
                for a, v, k in pairs:
                    found = out.get(k)
                    if found is None:
                        if k not in node:
                            node[k] = {}
                            succ[k] = {}
                            pred[k] = {}
                            nxt.append(k)
                            if rep is not None:
                                rep[k] = v
                        out[k] = pred[k][u] = {a: {}}
                    elif a not in found:
                        found[a] = {}
                expanded += 1
                if not expanded % _PROGRESS_EVERY:
                    bar.update(expanded)
            level = nxt
            depth += 1
    finally:
        if collecting:
            gc.enable()
        bar.close()
    G.graph["frontier"] = frozenset(frontier)
    return G


def _key_of(key: Callable[[Any], Hashable] | None, x: Any, trace: Path | None, parent: Any) -> Any:
    """``key(x)``, checked to be hashable; failures name the state (initial ones here)."""
    k = x if key is None else key(x)
    try:
        hash(k)
    except TypeError as err:
        if trace is None:
            raise  # reported by the caller, which knows the parent's trace
        raise ExplorationError(
            f"initial state {x!r} has the unhashable key {k!r}; "
            "states (or their key=) must be hashable",
            state=k,
            trace=trace,
        ) from err
    return k


def _fail(G: nx.MultiDiGraph, u: Hashable, err: Exception) -> None:
    """Re-raise ``err`` from expanding ``u`` as an :class:`ExplorationError` with a trace."""
    trace = _shortest_trace(G.graph["initial"], G._pred, u)
    where = (
        "the state is reached from an initial state by " + " ".join(repr(a) for a in trace)
        if trace
        else "it is an initial state"
    )
    raise ExplorationError(
        f"successors({u!r}) failed with {type(err).__name__}: {err}; {where}",
        state=u,
        trace=trace,
    ) from err
