"""Kernels shared by the kinds of reverse: local worlds, balls, outcome groups, segments.

Private to :mod:`reversibility` (the module name carries the underscore, its
names do not): the kinds (:mod:`reversibility.kinds`), the reversals, return
strategies, plans and the probability package import from here, never each
other's private helpers. Everything works on the compiled form
(:class:`lts.CompiledLTS`, state and action indices). The games themselves
(the three fixpoints of a return) are ``probability._fixpoints``.

The *local worlds* (:func:`reachable_world`, :func:`coreachable_world`) are
what make per-pair answers local: a question about ``(s, a)`` only ever
follows transitions forward from ``s``, and a return to a set of targets
only involves states that can reach it, so those parts are compiled, not
the whole world.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Hashable, Iterable
from typing import Any, NamedTuple

import networkx as nx
import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

import lts
from lts._validate import require_hashable, require_state
from lts.compiled import CompiledLTS, IntegerStates
from lts.errors import ReversibilityError
from lts.metrics import Discrete
from reversibility.views import Verdicts

__all__ = [
    "Belief",
    "Search",
    "Succ",
    "ball_mask",
    "belief_search",
    "check_targets",
    "classify_world",
    "compiled",
    "coreachable_world",
    "forward_search",
    "is_discrete",
    "is_state",
    "outcome_groups",
    "pair_outcomes",
    "pair_verdicts",
    "ranges",
    "reach_mask",
    "reachable_world",
    "restrict",
    "same_component",
    "scc_labels",
    "segment_all",
    "segment_any",
    "state_index",
    "state_mask",
    "verdict",
]

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]


# --------------------------------------------------------------------------- worlds


def compiled(G: Any) -> CompiledLTS:
    """``G`` as a :class:`~lts.CompiledLTS` (compiling a networkx world whole)."""
    if isinstance(G, CompiledLTS):
        return G
    return lts.compile(lts.check_world(G))


def _numbered(states: Iterable[Hashable]) -> tuple[dict[Hashable, int], list[Hashable]]:
    """The distinct ``states`` numbered in order of first appearance."""
    index: dict[Hashable, int] = {}
    order: list[Hashable] = []
    for x in states:
        if x not in index:
            index[x] = len(order)
            order.append(x)
    return index, order


def _compile_part(
    G: nx.MultiDiGraph, index: dict[Hashable, int], order: list[Hashable], inside: int | None
) -> CompiledLTS:
    """Compile the transitions of ``order[:inside]`` (every state ever added, for ``None``).

    Targets not yet numbered are added to ``order`` as they come; with
    ``inside=None`` their own transitions are then read too (a forward
    search), otherwise they stay states without transitions.
    """
    succ = G._succ  # networkx's adjacency, without the view wrappers
    src: list[int] = []
    dst: list[int] = []
    labels: list[Any] = []
    k = 0
    while k < (len(order) if inside is None else inside):
        i, k = k, k + 1
        for t, keys in succ[order[i]].items():
            j = index.get(t)
            if j is None:
                j = index[t] = len(order)
                order.append(t)
            for a in keys:
                src.append(i)
                dst.append(j)
                labels.append(a)
    aidx = {a: j for j, a in enumerate(dict.fromkeys(labels))}
    act = np.fromiter(map(aidx.__getitem__, labels), dtype=np.int32, count=len(labels))
    return CompiledLTS(
        order,
        list(aidx),
        np.asarray(src, dtype=np.int32),
        act,
        np.asarray(dst, dtype=np.int32),
        graph=dict(G.graph),
    )


def reachable_world(G: nx.MultiDiGraph, roots: Iterable[Hashable]) -> CompiledLTS:
    """The part of ``G`` reachable from ``roots``, compiled (roots first, then by discovery).

    Every transition of a reachable state is kept, so any question that only
    follows transitions forward from the roots has the same answer here as
    in the whole world. Costs ``O(n_r + m_r)`` for the reachable part.

    Examples
    --------
    >>> G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (2, "c", 0)])
    >>> C = reachable_world(G, [1])
    >>> C.states, C.n_transitions
    ([1, 0], 2)
    """
    index, order = _numbered(roots)
    return _compile_part(G, index, order, None)


def coreachable_world(G: nx.MultiDiGraph, targets: Collection[Hashable]) -> CompiledLTS:
    """The states of ``G`` that reach ``targets``, with all their transitions, compiled.

    A state outside this part can never return, so a return game to
    ``targets`` has the same winning region here as in the whole world.
    Outcomes that leave the part appear as states without transitions.

    Examples
    --------
    >>> G = lts.from_transitions([(0, "a", 1), (0, "a", 2), (1, "b", 0), (3, "c", 3)])
    >>> C = coreachable_world(G, {0})
    >>> sorted(C.states), C.n_transitions
    ([0, 1, 2], 3)
    """
    pred = G._pred
    index, order = _numbered(targets)
    k = 0
    while k < len(order):
        y, k = order[k], k + 1
        for u in pred[y]:
            if u not in index:
                index[u] = len(order)
                order.append(u)
    return _compile_part(G, index, order, len(order))


def state_index(C: CompiledLTS, s: Any, what: str) -> int:
    """The index of ``s`` in ``C``, or :class:`~lts.LtsError` naming ``what`` it is."""
    try:
        return C.state_index(s)
    except lts.LtsTypeError:
        raise
    except lts.LtsError:
        raise lts.LtsError(f"{what} {s!r} is not a state of the world") from None


def pair_outcomes(G: Any, s: Any, a: Any) -> tuple[CompiledLTS, int, list[int]]:
    """The world a question about ``(s, a)`` needs, the index of ``s`` and its outcomes.

    For a graph, the part reachable from ``s`` (:func:`reachable_world`); a
    :class:`~lts.CompiledLTS` is used as it is. Labels are opaque here: in a
    path world (:func:`lts.path_closure`) an :class:`lts.Path` label is one
    action, as it is for the bulk code.
    """
    require_hashable(a, "action")
    if isinstance(G, CompiledLTS):
        C = G
    else:
        require_state(lts.check_world(G), s)
        C = reachable_world(G, [s])
    i = state_index(C, s, "state")
    try:
        j = C.action_index(a)
    except lts.LtsError:
        return C, i, []  # not an action of the world: enabled nowhere
    return C, i, C.post(i, j).tolist()


# --------------------------------------------------------------------------- balls


def is_discrete(metric: Any) -> bool:
    """Whether ``metric`` is the discrete metric (``None`` stands for it)."""
    return metric is None or isinstance(metric, Discrete)


def ball_mask(C: CompiledLTS, s: int, metric: Any, eps: float) -> BoolArray:
    """``B(states[s], eps)`` as a boolean mask over the state indices."""
    n = C.n_states
    if math.isinf(eps):
        return np.ones(n, dtype=bool)
    mask = np.zeros(n, dtype=bool)
    if is_discrete(metric):
        mask[s] = True
        return mask
    centre = C.states[s]
    batch = getattr(metric, "batch", None)
    if batch is not None:
        try:
            dist = np.asarray(batch(C.states, [centre] * n), dtype=float)
            return dist <= eps
        except (ReversibilityError, TypeError, ValueError):
            pass  # states not in array form: fall back to the scalar metric
    for i, x in enumerate(C.states):
        mask[i] = metric(x, centre) <= eps
    return mask


def reach_mask(C: CompiledLTS, goal: BoolArray) -> BoolArray:
    """States that reach ``goal`` (length zero included): a backward search on arrays.

    Level by level over the backward index (``C.in_ptr``, ``C.in_src``),
    ``O(n + m)`` with a constant number of array passes per level and no
    Python object per state.

    Examples
    --------
    >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 2), (3, "c", 3)]))
    >>> reach_mask(C, np.array([False, True, False, False])).tolist()
    [True, True, False, False]
    """
    seen = np.array(goal, dtype=bool)  # a copy: the caller's mask stays as it is
    level = np.flatnonzero(seen)
    if not len(level) or C.n_transitions == 0:
        return seen
    in_ptr, in_src = C.in_ptr, C.in_src
    stamp = np.zeros(C.n_states, dtype=np.int64)
    while len(level):
        found = in_src[ranges(in_ptr[level], in_ptr[level + 1])]
        found = found[~seen[found]]
        if not len(found):
            break
        seen[found] = True
        # Each state expands once: of its repeats, the one whose position
        # the stamp kept (whichever write was last) stays. No sort.
        at = np.arange(len(found), dtype=np.int64)
        stamp[found] = at
        level = found[stamp[found] == at]
    return seen


class Search(NamedTuple):
    """A breadth-first search of a compiled world: the order and the parent of each state.

    ``order`` lists the states reached, the starts first, then level by
    level; within a level, in the order the search first met them. For a
    reached state ``x`` that is no start, ``parent[x] -action[x]-> x`` is the
    transition that met it, so following ``parent`` gives a shortest run
    from a start; ``parent`` and ``action`` are ``-1`` at the starts and at
    the states not reached.
    """

    order: IntArray
    parent: npt.NDArray[np.int32]
    action: npt.NDArray[np.int32]


def forward_search(C: CompiledLTS, starts: npt.ArrayLike) -> Search:
    """Breadth-first search from ``starts`` over the CSR arrays, with parent pointers.

    The order is that of the textbook queue: states are expanded in the
    order they were met, each over its transitions in ``(action, target)``
    order, and a state is met by the first transition that reaches it.
    Each level is one gather over the transitions of its states; the first
    transition into each new state is found with ``np.minimum.at``, so no
    Python object is made per state or transition.

    Parameters
    ----------
    C : lts.CompiledLTS
        The world.
    starts : array_like of int
        Distinct state indices, in the order they should come first.

    Returns
    -------
    Search
        ``order``, ``parent`` and ``action`` (see :class:`Search`).

    Notes
    -----
    ``O(n + m)`` for the reached part: every transition of a reached state is
    read once. Memory: ``12`` bytes per state for the results, plus the
    level's transitions while it is expanded.

    Examples
    --------
    >>> G = lts.from_transitions([(0, "a", 1), (0, "b", 2), (1, "a", 3), (2, "a", 3), (4, "a", 0)])
    >>> found = forward_search(lts.compile(G), [0])
    >>> found.order.tolist(), found.parent.tolist(), found.action.tolist()
    ([0, 1, 2, 3], [-1, 0, 0, 1, -1], [-1, 0, 1, 0, -1])
    """
    n = C.n_states
    level = np.asarray(starts, dtype=np.int64).reshape(-1)
    seen = np.zeros(n, dtype=bool)
    seen[level] = True
    parent = np.full(n, -1, dtype=np.int32)
    action = np.full(n, -1, dtype=np.int32)
    # The position in its level's gather of the first transition into each
    # state: a state is written only in the one level that meets it.
    first = np.zeros(n, dtype=np.int64)
    out_ptr, src, act, dst = C.out_ptr, C.src, C.act, C.dst
    levels = [level]
    while len(level):
        edges = ranges(out_ptr[level], out_ptr[level + 1])
        targets = dst[edges]
        fresh = ~seen[targets]
        edges, targets = edges[fresh], targets[fresh]
        if not len(targets):
            break
        at = np.arange(len(targets), dtype=np.int64)
        first[targets] = len(targets)
        np.minimum.at(first, targets, at)
        wins = first[targets] == at
        level = targets[wins].astype(np.int64)
        met = edges[wins]
        parent[level] = src[met]
        action[level] = act[met]
        seen[level] = True
        levels.append(level)
    return Search(np.concatenate(levels), parent, action)


def restrict(C: CompiledLTS, keep: BoolArray) -> CompiledLTS:
    """The sub-world of the states ``keep`` marks, renumbered by index arrays.

    The kept states keep their relative order (state ``i`` becomes the
    number of kept states before it), so the transitions stay sorted and
    are copied, not sorted again; a transition is kept when both its ends
    are. Integer labels stay one array; probabilities and graph attributes
    come along. ``C`` itself is returned when every state is kept.

    Parameters
    ----------
    C : lts.CompiledLTS
        The world.
    keep : numpy.ndarray of bool
        One flag per state.

    Returns
    -------
    lts.CompiledLTS
        The sub-world.

    Notes
    -----
    ``O(n + m)``: two passes over the transitions and one over the states;
    no Python object per state for integer labels (a list of the kept
    labels otherwise), none per transition.

    Examples
    --------
    >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0), (2, "c", 0)]))
    >>> H = restrict(C, np.array([True, True, False]))
    >>> H.states, H.src.tolist(), H.dst.tolist(), H.actions
    ([0, 1], [0, 1], [1, 0], ['a', 'b', 'c'])
    """
    keep = np.asarray(keep, dtype=bool)
    if bool(keep.all()):
        return C
    number = np.cumsum(keep, dtype=np.int64) - 1
    edges = keep[C.src] & keep[C.dst]
    kept = np.flatnonzero(keep)
    st = C.states
    labels: Any = (
        IntegerStates(st.array[kept])
        if isinstance(st, IntegerStates)
        else list(map(st.__getitem__, kept.tolist()))
    )
    H = CompiledLTS(
        labels,
        C.actions,
        number[C.src[edges]].astype(np.int32),
        C.act[edges],
        number[C.dst[edges]].astype(np.int32),
        graph=dict(C.graph),
        presorted=True,
    )
    if C.prob is not None:
        H.prob = C.prob[edges]
    return H


def outcome_groups(
    C: CompiledLTS, outs: list[int], metric: Any, eps_prime: float
) -> list[list[int]]:
    """For each outcome ``t``, the outcomes ``x`` with ``d(x, t) ≤ ε'``."""
    if is_discrete(metric) and not math.isinf(eps_prime):
        return [[t] for t in outs]
    if math.isinf(eps_prime):
        return [outs] * len(outs)
    st = C.states
    return [[x for x in outs if metric(st[x], st[t]) <= eps_prime] for t in outs]


class Succ:
    """Lazy per-state successor tables ``{action index: target indices}``."""

    def __init__(self, C: CompiledLTS) -> None:
        self.C = C
        self._cache: dict[int, dict[int, tuple[int, ...]]] = {}

    def __call__(self, x: int) -> dict[int, tuple[int, ...]]:
        table = self._cache.get(x)
        if table is None:
            C = self.C
            lo, hi = int(C.out_ptr[x]), int(C.out_ptr[x + 1])
            table = {}
            for a, t in zip(C.act[lo:hi].tolist(), C.dst[lo:hi].tolist(), strict=True):
                table.setdefault(a, ())
                table[a] = (*table[a], t)
            self._cache[x] = table
        return table


# --------------------------------------------------------------------------- beliefs


class Belief(NamedTuple):
    """What a conformant search found: ``status``, the action indices, the beliefs stored."""

    status: str  # "found", "none" or "exhausted"
    actions: list[int] | None
    explored: int
    complete: bool


def belief_search(
    C: CompiledLTS,
    start: frozenset[int],
    goal: Callable[[int], Any],
    *,
    max_length: int,
    budget: int,
    succ: Succ | None = None,
) -> Belief:
    """Breadth-first search over beliefs for a sequence taking all of ``start`` into ``goal``.

    ``goal(i) -> bool`` tests one state index. An action may be used only if
    it is enabled at every state of the belief: no execution blocks. At most
    ``budget`` beliefs are stored (the start included).
    """
    succ = Succ(C) if succ is None else succ
    memo: dict[int, bool] = {}

    def inside(i: int) -> bool:
        v = memo.get(i)
        if v is None:
            v = memo[i] = bool(goal(i))
        return v

    if all(inside(i) for i in start):
        return Belief("found", [], 1, False)
    parent: dict[frozenset[int], tuple[frozenset[int] | None, int]] = {start: (None, -1)}
    frontier = [start]
    depth = 0
    while frontier and depth < max_length:
        depth += 1
        nxt: list[frozenset[int]] = []
        for belief in frontier:
            tables = [succ(x) for x in belief]
            common = set(tables[0])
            for table in tables[1:]:
                common.intersection_update(table)
            for a in sorted(common):
                new = frozenset(t for table in tables for t in table[a])
                if new in parent:
                    continue
                if all(inside(i) for i in new):
                    steps = [a]
                    node: frozenset[int] | None = belief
                    while node is not None and node != start:
                        node, b = parent[node]
                        steps.append(b)
                    return Belief("found", steps[::-1], len(parent), False)
                if len(parent) >= budget:
                    return Belief("exhausted", None, len(parent), False)
                parent[new] = (belief, a)
                nxt.append(new)
        frontier = nxt
    return Belief("none", None, len(parent), not frontier)


# --------------------------------------------------------------------------- answers


def classify_world(G: Any, kind: Any, d: Any) -> Verdicts:
    """The verdicts of ``kind`` on every enabled pair of ``G`` (graph or compiled).

    A graph is compiled whole, with its probabilities only for the kinds that
    read them; ``kind.classify`` answers on the arrays, and the verdicts are
    aligned with the compiled world's pairs.
    """
    if isinstance(G, CompiledLTS):
        return Verdicts(G, kind.classify(G, d, None))
    C = lts.compile(lts.check_world(G), probabilities=kind.probabilities)
    return Verdicts(C, kind.classify(C, d, G))


def verdict(groups: list[list[int]], wins: Callable[[int], Any], hold: str, pair: str) -> bool:
    """Whether a pair is reversible, given its outcome groups and who wins."""
    if hold == "weak":
        verdicts = (any(wins(x) for x in g) for g in groups)
    else:
        verdicts = (all(wins(x) for x in g) for g in groups)
    return all(verdicts) if pair == "strong" else any(verdicts)


def pair_verdicts(
    C: CompiledLTS, won: BoolArray, *, hold: str, pair: str, eps_prime: float
) -> BoolArray:
    """:func:`verdict` for every pair at once, with the discrete metric.

    ``won[e]`` says whether the outcome of transition ``e`` is undone. With
    a finite ``ε'`` each outcome is its own group, so the pair asks every
    (``pair="strong"``) or some (``"weak"``) outcome; with ``ε' = inf`` the
    group is every outcome, which every (``hold`` strong or strong-cyclic)
    or some (``"weak"``) outcome must satisfy, whatever ``pair`` is.
    """
    starts = C.pairs().ptr[:-1]
    every = pair == "strong" if not math.isinf(eps_prime) else hold != "weak"
    return segment_all(won, starts) if every else segment_any(won, starts)


# --------------------------------------------------------------------------- segments


def segment_all(values: BoolArray, starts: IntArray) -> BoolArray:
    """Per segment ``starts[k]:starts[k+1]`` (the last to the end): are all ``values`` true?"""
    return np.logical_and.reduceat(values, starts) if len(values) else np.zeros(0, dtype=bool)


def segment_any(values: BoolArray, starts: IntArray) -> BoolArray:
    """Per segment ``starts[k]:starts[k+1]`` (the last to the end): is some value true?"""
    return np.logical_or.reduceat(values, starts) if len(values) else np.zeros(0, dtype=bool)


def ranges(lo: IntArray, hi: IntArray) -> IntArray:
    """The concatenated ranges ``lo[i]:hi[i]``."""
    lens = hi - lo
    offsets = np.arange(int(lens.sum())) - np.repeat(np.cumsum(lens) - lens, lens)
    return np.repeat(lo, lens) + offsets


def scc_labels(C: CompiledLTS) -> npt.NDArray[np.int32]:
    """The strongly connected component of every state index, as labels.

    ``labels[i] == labels[j]`` iff states ``i`` and ``j`` reach each other;
    ``O(n + m)`` (scipy's Pearce algorithm on the deduplicated adjacency).
    """
    n = C.n_states
    if n == 0:
        return np.zeros(0, dtype=np.int32)
    M = csr_matrix((np.ones(C.n_transitions, dtype=np.int8), (C.src, C.dst)), shape=(n, n))
    _, labels = connected_components(M, directed=True, connection="strong")
    return labels.astype(np.int32, copy=False)


def same_component(C: CompiledLTS) -> BoolArray:
    """Per transition: do its source and target lie in one strongly connected component?

    With the discrete metric an outcome ``t`` of ``(s, a)`` can reach ``s``
    back iff this holds (``s`` reaches ``t``): SPEC law 10.
    """
    labels = scc_labels(C)
    return np.asarray(labels[C.src] == labels[C.dst])


# --------------------------------------------------------------------------- targets


def is_state(G: Any, x: Any) -> bool:
    """Whether ``x`` is a state of ``G`` (a graph or a compiled world); unhashable is not."""
    if isinstance(G, CompiledLTS):
        try:
            G.state_index(x)
        except (lts.LtsError, TypeError):
            return False
        return True
    try:
        return x in G
    except TypeError:
        return False


def check_targets(G: Any, targets: Any) -> frozenset[Any]:
    """``targets`` as a frozenset of states of ``G``, or the error saying what is wrong.

    Raises
    ------
    LtsTypeError
        If ``targets`` is not an iterable of hashable values.
    LtsError
        If ``targets`` is itself one state, or a target is not a state.
    """
    if not isinstance(targets, set | frozenset) and is_state(G, targets):
        raise lts.LtsError(
            f"targets={targets!r} is a state; targets must be a collection of states "
            f"(to aim at one state, pass {{{targets!r}}})"
        )
    if isinstance(targets, str | bytes) or not isinstance(targets, Iterable):
        raise lts.LtsTypeError(
            f"targets={targets!r} must be an iterable of states, got {type(targets).__name__}"
        )
    found = frozenset(require_hashable(x, "target") for x in targets)
    for x in found:
        if not is_state(G, x):
            raise lts.LtsError(f"target {x!r} is not a state of the world")
    return found


def state_mask(C: CompiledLTS, states: Iterable[Hashable]) -> BoolArray:
    """The states of ``C`` as a mask over its state indices."""
    mask = np.zeros(C.n_states, dtype=bool)
    for x in states:
        mask[C.state_index(x)] = True
    return mask
