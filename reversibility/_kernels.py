"""Kernels shared by the kinds of reverse: balls, local worlds, outcome groups, games.

Private to :mod:`reversibility` (the module name carries the underscore, its
names do not): :mod:`~reversibility.reversals`, :mod:`~reversibility.returns`,
:mod:`~reversibility.plans` and :mod:`~reversibility.classification` import
from here, never each other's private helpers. Everything works on the
compiled form (:class:`lts.CompiledLTS`, state and action indices).

The *local worlds* (:func:`reachable_world`, :func:`coreachable_world`) are
what make per-pair answers local: a question about ``(s, a)`` only ever
follows transitions forward from ``s``, and a return to a set of targets
only involves states that can reach it, so those parts are compiled, not
the whole world.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Collection, Hashable, Iterable
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

import lts
from lts._validate import require_hashable, require_state
from lts.compiled import CompiledLTS
from lts.errors import ReversibilityError
from lts.metrics import Discrete

__all__ = [
    "Game",
    "Succ",
    "answer",
    "backward",
    "ball_mask",
    "compiled",
    "coreachable_world",
    "is_discrete",
    "outcome_groups",
    "pair_outcomes",
    "reach_mask",
    "reachable_world",
    "solve",
    "state_index",
    "verdict",
]

BoolArray = npt.NDArray[np.bool_]


# --------------------------------------------------------------------------- worlds


def compiled(G: Any) -> CompiledLTS:
    """``G`` as a :class:`~lts.CompiledLTS` (compiling a networkx world whole)."""
    if isinstance(G, CompiledLTS):
        return G
    return lts.compile(lts.check_world(G))


def _from_edges(
    G: nx.MultiDiGraph, states: list[Hashable], src: list[int], dst: list[int], labels: list[Any]
) -> CompiledLTS:
    aidx = {a: j for j, a in enumerate(dict.fromkeys(labels))}
    act = np.fromiter(map(aidx.__getitem__, labels), dtype=np.int32, count=len(labels))
    return CompiledLTS(
        states,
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
    succ = G._succ  # networkx's adjacency, without the view wrappers
    index: dict[Hashable, int] = {}
    order: list[Hashable] = []
    for r in roots:
        if r not in index:
            index[r] = len(order)
            order.append(r)
    src: list[int] = []
    dst: list[int] = []
    labels: list[Any] = []
    k = 0
    while k < len(order):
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
    return _from_edges(G, order, src, dst, labels)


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
    index: dict[Hashable, int] = {}
    order: list[Hashable] = []
    for x in targets:
        if x not in index:
            index[x] = len(order)
            order.append(x)
    k = 0
    while k < len(order):
        y, k = order[k], k + 1
        for u in pred[y]:
            if u not in index:
                index[u] = len(order)
                order.append(u)
    inside = len(order)
    succ = G._succ
    src: list[int] = []
    dst: list[int] = []
    labels: list[Any] = []
    for i in range(inside):
        for t, keys in succ[order[i]].items():
            j = index.get(t)
            if j is None:
                j = index[t] = len(order)
                order.append(t)
            for a in keys:
                src.append(i)
                dst.append(j)
                labels.append(a)
    return _from_edges(G, order, src, dst, labels)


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
    """States that reach ``goal`` (length zero included): backward BFS."""
    seen = goal.copy()
    queue = deque(np.flatnonzero(goal).tolist())
    in_ptr, in_src = C.in_ptr, C.in_src
    while queue:
        y = queue.popleft()
        for u in in_src[in_ptr[y] : in_ptr[y + 1]].tolist():
            if not seen[u]:
                seen[u] = True
                queue.append(u)
    return seen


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


# --------------------------------------------------------------------------- answers


def answer(G: Any, C: CompiledLTS, values: Any) -> Any:
    """A bool array for a compiled world, else ``{(s, a): bool}`` (as ``classify``)."""
    truth = np.asarray(values, dtype=bool).reshape(-1)
    return truth if isinstance(G, CompiledLTS) else C.pair_dict(truth)


def verdict(groups: list[list[int]], wins: Callable[[int], Any], hold: str, pair: str) -> bool:
    """Whether a pair is reversible, given its outcome groups and who wins."""
    if hold == "weak":
        verdicts = (any(wins(x) for x in g) for g in groups)
    else:
        verdicts = (all(wins(x) for x in g) for g in groups)
    return all(verdicts) if pair == "strong" else any(verdicts)


# --------------------------------------------------------------------------- games


class Game:
    """The pairs of a compiled world arranged for the backward fixpoints."""

    def __init__(self, C: CompiledLTS) -> None:
        ps, pa, ptr = C.pairs()
        self.C = C
        self.ps = ps
        self.pa = pa
        self.ptr = ptr
        self.n_out = np.diff(ptr)
        pair_of_edge = np.repeat(np.arange(len(ps), dtype=np.int64), self.n_out)
        self.pair_of_edge = pair_of_edge
        order = np.argsort(C.dst, kind="stable")
        self.in_pairs = pair_of_edge[order].tolist()
        self.in_ptr = C.in_ptr.tolist()
        self.ps_list = ps.tolist()

    def all_outcomes_in(self, mask: BoolArray) -> BoolArray:
        """Per pair: is every outcome in ``mask``?"""
        if len(self.ps) == 0:
            return np.zeros(0, dtype=bool)
        return np.logical_and.reduceat(mask[self.C.dst], self.ptr[:-1])


def backward(
    game: Game, target: BoolArray, *, usable: BoolArray | None, counting: bool
) -> tuple[BoolArray, list[int], list[int]]:
    """Backward breadth-first fixpoint from ``target``.

    ``counting=False``: a pair qualifies when one outcome is in (weak); with
    ``usable``, only usable pairs count (the inner loop of strong-cyclic).
    ``counting=True``: when every outcome is in (the strong attractor).
    States are settled in non-decreasing rank, so ranks are least.
    """
    n = game.C.n_states
    win = target.copy()
    rank = [-1] * n
    choice = [-1] * n
    queue: deque[int] = deque()
    for y in np.flatnonzero(target).tolist():
        rank[y] = 0
        queue.append(y)
    in_ptr, in_pairs, ps = game.in_ptr, game.in_pairs, game.ps_list
    count = game.n_out.tolist() if counting else None
    ok = usable.tolist() if usable is not None else None
    while queue:
        y = queue.popleft()
        r = rank[y] + 1
        for p in in_pairs[in_ptr[y] : in_ptr[y + 1]]:
            if count is not None:
                count[p] -= 1
                if count[p]:
                    continue
            elif ok is not None and not ok[p]:
                continue
            x = ps[p]
            if not win[x]:
                win[x] = True
                rank[x] = r
                choice[x] = p
                queue.append(x)
    return win, rank, choice


def solve(game: Game, target: BoolArray, guarantee: str) -> tuple[BoolArray, list[int], list[int]]:
    """Winning region, rank and chosen pair (or ``-1``) per state index."""
    if guarantee == "weak":
        return backward(game, target, usable=None, counting=False)
    if guarantee == "strong":
        return backward(game, target, usable=None, counting=True)
    # strong-cyclic: νW. μS. — start from W = EF (the first inner fixpoint
    # with W = all states) and shrink until stable.
    win, rank, choice = backward(game, target, usable=None, counting=False)
    while True:
        usable = game.all_outcomes_in(win)
        new, rank, choice = backward(game, target, usable=usable, counting=False)
        if np.array_equal(new, win):
            return win, rank, choice
        win = new
