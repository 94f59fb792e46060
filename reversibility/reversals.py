"""Reversals in the path world: shortest and conformant returns, sequence classification.

When a one-step reverse fails, the paper (§II) looks for another way back in
``Path W``: "go behind the object and push it back". This module finds such
ways back and classifies every pair of a world with sequences as candidate
reverses (SPEC §2.4, §2.6 laws 9–10, §2.7):

* :func:`shortest_reversal` — a shortest sequence with *some* execution from
  a source into the ball ``B(target, ε)`` (breadth-first search);
* :func:`conformant_reversal` — a shortest open-loop sequence *every*
  execution of which completes and ends in ``B(target, ε)`` (breadth-first
  search over sets of states, bounded by a length and a budget);
* :func:`classify_sequences` — ``classify(G, reverses="sequences")``: with
  ``hold="weak"`` through strongly connected components in linear time
  (law 10), with ``hold="strong"`` through the conformant search.

A return of length zero counts: an outcome already inside ``B(s, ε)`` needs
no undoing.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

import lts
from lts._validate import require_state
from lts.compiled import CompiledLTS
from reversibility._kernels import (
    Succ,
    answer,
    ball_mask,
    compiled,
    outcome_groups,
    pair_outcomes,
    reach_mask,
    reachable_world,
    state_index,
)
from reversibility.definition import (
    DEFAULT_BUDGET,
    PAIRS,
    STRENGTHS,
    Definition,
    Kind,
    check_budget,
    check_length,
)
from reversibility.errors import SearchBudgetExceeded, check_metric, check_option, check_tolerance
from reversibility.holding import Metric

__all__ = [
    "DEFAULT_BUDGET",
    "KIND",
    "ConformantResult",
    "SearchBudgetExceeded",
    "classify_sequences",
    "conformant_reversal",
    "is_reversible_by_sequences",
    "scc_labels",
    "sequence_reversible_mask",
    "shortest_reversal",
]


@dataclass(frozen=True)
class ConformantResult:
    """The outcome of :func:`conformant_reversal`.

    Attributes
    ----------
    status : {"found", "none", "exhausted"}
        ``"found"``: ``path`` is a shortest conformant reversal.
        ``"none"``: no conformant sequence of length ``≤ max_length`` exists
        (if ``complete``, none of any length). ``"exhausted"``: the search
        stored ``budget`` belief states before deciding; nothing is known.
    path : lts.Path or None
        The sequence when found.
    explored : int
        Belief states (sets of states) stored by the search.
    max_length : int
        The length bound used.
    budget : int
        The budget used.
    complete : bool
        Whether the search covered every reachable belief state, so that
        ``"none"`` holds at any length.

    Examples
    --------
    >>> r = ConformantResult("none", None, 3, 2, 100, True)
    >>> r.found, bool(r)
    (False, False)
    """

    status: str
    path: lts.Path | None
    explored: int
    max_length: int
    budget: int
    complete: bool = False

    @property
    def found(self) -> bool:
        """Whether a conformant reversal was found."""
        return self.status == "found"

    def __bool__(self) -> bool:
        return self.found


# --------------------------------------------------------------------------- components


def scc_labels(G: Any) -> npt.NDArray[np.int32]:
    """The strongly connected component of every state, as an array of labels.

    ``labels[i] == labels[j]`` iff states ``i`` and ``j`` (indices of the
    compiled form) reach each other.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world.

    Returns
    -------
    numpy.ndarray of int32
        One component label per state index.

    Notes
    -----
    ``O(n + m)`` (scipy's Pearce algorithm on a CSR matrix).

    Examples
    --------
    >>> import lts
    >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 2)]))
    >>> labels = scc_labels(C)
    >>> bool(labels[0] == labels[1]), bool(labels[1] == labels[2])
    (True, False)
    """
    C = compiled(G)
    n = C.n_states
    if n == 0:
        return np.zeros(0, dtype=np.int32)
    M = csr_matrix((np.ones(C.n_transitions, dtype=np.int8), (C.src, C.dst)), shape=(n, n))
    _, labels = connected_components(M, directed=True, connection="strong")
    return labels.astype(np.int32, copy=False)


# --------------------------------------------------------------------------- reversals


def shortest_reversal(
    G: nx.MultiDiGraph,
    source: Hashable,
    target: Hashable,
    *,
    metric: Metric | None = None,
    eps: float = 0.0,
    max_length: int | None = None,
) -> lts.Path | None:
    """A shortest sequence with *some* execution from ``source`` into ``B(target, ε)``.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    source, target : state
        Where the return starts and where it must land.
    metric : callable, optional
        ``d(x, y)``; default the discrete metric.
    eps : float
        The tolerance of the (closed) ball around ``target``.
    max_length : int, optional
        Do not look beyond this length; ``None`` means no bound (the search
        is linear anyway).

    Returns
    -------
    lts.Path or None
        The sequence (``Path()`` when ``source`` is already within ``eps``
        of ``target``), or ``None`` when there is none (up to ``max_length``).

    Raises
    ------
    LtsError
        If ``source`` or ``target`` is not a state of ``G``.
    OptionError
        On a negative tolerance or a bad bound.

    See Also
    --------
    conformant_reversal : One sequence every execution of which returns.
    return_strategy : A closed-loop way back, reacting to the state reached.

    Notes
    -----
    Breadth-first search: ``O(n + m)`` steps and at most one metric
    evaluation per visited state. Ties are broken by the world's edge order.

    Examples
    --------
    The paper's pushing case: after pushing the object, stepping back does
    not restore the state, but going around the object does.

    >>> import reversibility as rv
    >>> from lts.examples import pushing_corridor
    >>> G = pushing_corridor()
    >>> rv.shortest_reversal(G, (1, 0, 2), (0, 0, 1))
    Path(('up', 'forward', 'forward', 'down', 'back', 'up', 'back', 'back', 'down'))
    >>> rv.shortest_reversal(G, (1, 0, 2), (0, 0, 1), max_length=4) is None
    True
    """
    lts.check_world(G)
    e = check_tolerance("eps", eps)
    bound = check_length("max_length", max_length, required=False)
    for what, x in (("source", source), ("target", target)):
        require_state(G, x, what)
    check_metric("metric", metric)
    d = lts.metrics.discrete if metric is None else metric

    def inside(x: Any) -> bool:
        return bool(d(x, target) <= e)

    if inside(source):
        return lts.Path()
    parent: dict[Any, tuple[Any, Any]] = {source: (None, None)}
    frontier = [source]
    depth = 0
    while frontier and (bound is None or depth < bound):
        depth += 1
        nxt = []
        for x in frontier:
            for y, keys in G.succ[x].items():
                if y in parent:
                    continue
                parent[y] = (x, next(iter(keys)))
                if inside(y):
                    steps = []
                    while y != source:
                        y, a = parent[y]
                        steps.append(a)
                    return lts.Path(reversed(steps))
                nxt.append(y)
        frontier = nxt
    return None


def _belief_search(
    C: CompiledLTS,
    start: frozenset[int],
    goal: Any,
    *,
    max_length: int,
    budget: int,
    succ: Succ | None = None,
) -> ConformantResult:
    """Breadth-first search over beliefs for a sequence taking all of ``start`` into ``goal``.

    ``goal(i) -> bool`` tests one state index. An action may be used only if
    it is enabled at every state of the belief: no execution blocks.
    """
    succ = Succ(C) if succ is None else succ
    memo: dict[int, bool] = {}

    def inside(i: int) -> bool:
        v = memo.get(i)
        if v is None:
            v = memo[i] = bool(goal(i))
        return v

    if all(inside(i) for i in start):
        return ConformantResult("found", lts.Path(), 1, max_length, budget, False)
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
                    steps = [C.actions[a]]
                    node: frozenset[int] | None = belief
                    while node is not None and node != start:
                        node, b = parent[node]
                        steps.append(C.actions[b])
                    return ConformantResult(
                        "found", lts.Path(reversed(steps)), len(parent), max_length, budget
                    )
                if len(parent) >= budget:
                    return ConformantResult("exhausted", None, len(parent), max_length, budget)
                parent[new] = (belief, a)
                nxt.append(new)
        frontier = nxt
    return ConformantResult("none", None, len(parent), max_length, budget, not frontier)


def conformant_reversal(
    G: nx.MultiDiGraph,
    source: Any,
    target: Hashable,
    *,
    max_length: int,
    metric: Metric | None = None,
    eps: float = 0.0,
    budget: int = DEFAULT_BUDGET,
) -> ConformantResult:
    """A shortest open-loop sequence every execution of which returns to ``B(target, ε)``.

    The sequence ``b`` must be *conformant*: every execution of ``b`` from
    ``source`` **completes** (at each step the next action is enabled in
    every state the execution may be in; no execution blocks) and ends
    within ``eps`` of ``target``. This is stricter than strong holding of a
    :class:`~lts.Path` reverse with :func:`~reversibility.holds`, which looks
    only at completed executions; the two agree on single actions and in
    deterministic worlds.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    source : state or frozenset of states
        Where the return starts. A ``frozenset`` (or ``set``) of states that
        is not itself a state is a *belief*: the one sequence must work from
        each of them (e.g. every outcome of a nondeterministic action).
    target : state
        Where the return must land.
    max_length : int
        Required: the longest sequence considered.
    metric : callable, optional
        ``d(x, y)``; default the discrete metric.
    eps : float
        The tolerance of the closed ball around ``target``.
    budget : int
        The most belief states (sets of states, the start included) the
        search may store; when it needs one more, it stops as
        ``"exhausted"``.

    Returns
    -------
    ConformantResult
        ``status`` is ``"found"`` (with ``path``), ``"none"`` (no conformant
        sequence up to ``max_length``; with ``complete`` true, of any length)
        or ``"exhausted"`` (the budget ran out first; nothing is known).

    Raises
    ------
    LtsError
        If a source or the target is not a state of ``G``.
    OptionError
        If ``max_length`` is missing or not a non-negative integer, or on a
        bad ``budget`` or tolerance.

    See Also
    --------
    shortest_reversal : A sequence with some execution that returns.
    return_strategy : A closed-loop way back, reacting to the state reached.

    Notes
    -----
    Breadth-first search over beliefs (sets of states): exponential in the
    worst case, so bounded by ``max_length`` and ``budget``. Each expansion
    costs ``O(|belief| · |A|)``. The first sequence found is a shortest one.

    Examples
    --------
    In the pushing corridor the object may slide one or two cells when
    pushed. One sequence undoes the push whichever happened: go around the
    object, push it back against the first cell where the two cases agree,
    and return.

    >>> import reversibility as rv
    >>> from lts.examples import pushing_corridor
    >>> G = pushing_corridor()
    >>> pushed = frozenset(lts.post(G, (0, 0, 1), "forward"))
    >>> sorted(pushed)
    [(1, 0, 2), (1, 0, 3)]
    >>> r = rv.conformant_reversal(G, pushed, (0, 0, 1), max_length=12)
    >>> r.status, len(r.path)
    ('found', 11)
    >>> sorted(lts.post_sequence(G, pushed, r.path))
    [(0, 0, 1)]
    >>> rv.conformant_reversal(G, pushed, (0, 0, 1), max_length=8).status
    'none'
    >>> rv.conformant_reversal(G, pushed, (0, 0, 1), max_length=12, budget=5).status
    'exhausted'
    """
    lts.check_world(G)
    e = check_tolerance("eps", eps)
    bound = check_length("max_length", max_length, required=True)
    assert bound is not None
    cap = check_budget(budget)
    if isinstance(source, set | frozenset) and source not in G:
        if not source:
            raise lts.LtsError("the source belief is empty; expected at least one state")
        sources = list(source)
    else:
        sources = [source]
    for x in sources:
        require_state(G, x, "source")
    require_state(G, target, "target")
    # Every execution stays among the states reachable from the sources.
    C = reachable_world(G, sources)
    start = frozenset(state_index(C, x, "source") for x in sources)
    check_metric("metric", metric)
    d = lts.metrics.discrete if metric is None else metric
    states = C.states
    return _belief_search(
        C,
        start,
        lambda i: d(states[i], target) <= e,
        max_length=bound,
        budget=cap,
    )


# --------------------------------------------------------------------------- classification


def sequence_reversible_mask(
    C: CompiledLTS, *, pair: str = "strong", eps_prime: float = 0.0
) -> npt.NDArray[np.bool_]:
    """Weak reversibility over sequences of every pair, by components (law 10).

    With the discrete metric and ``ε`` finite, an outcome ``t`` of ``(s, a)``
    can be undone by a sequence iff ``t`` reaches ``s``, i.e. (as ``s``
    reaches ``t``) iff both lie in one strongly connected component.

    Parameters
    ----------
    C : lts.CompiledLTS
        The world in compiled form.
    pair : {"strong", "weak"}
        Every outcome, or some outcome, must be undoable.
    eps_prime : float
        With the discrete metric only ``0`` (or any finite value) and ``inf``
        (every outcome counts as every other, so strong and weak coincide)
        differ.

    Returns
    -------
    numpy.ndarray of bool
        One entry per pair of :meth:`lts.CompiledLTS.pairs`, in that order.

    Notes
    -----
    ``O(n + m)``, all in array code.

    Examples
    --------
    >>> import lts
    >>> from lts.examples import slippery_ledge
    >>> C = lts.compile(slippery_ledge())
    >>> ps, pa, _ = C.pairs()
    >>> [(C.states[s], C.actions[a]) for s, a in zip(ps, pa)]
    [('safe', 'step'), ('edge', 'back'), ('edge', 'wait')]
    >>> sequence_reversible_mask(C).tolist(), sequence_reversible_mask(C, pair="weak").tolist()
    ([False, True, True], [True, True, True])
    """
    if not isinstance(C, CompiledLTS):
        raise lts.LtsTypeError(f"C={C!r} is {type(C).__name__}, expected a CompiledLTS")
    check_option("pair", pair, PAIRS)
    ep = check_tolerance("eps_prime", eps_prime)
    ptr = C.pairs().ptr
    if C.n_transitions == 0:
        return np.zeros(0, dtype=bool)
    labels = scc_labels(C)
    ok = labels[C.src] == labels[C.dst]
    starts = ptr[:-1]
    if pair == "strong" and not math.isinf(ep):
        return np.logical_and.reduceat(ok, starts)
    return np.logical_or.reduceat(ok, starts)


def _undoable_strong(
    C: CompiledLTS,
    s: int,
    group: list[int],
    ball: npt.NDArray[np.bool_],
    max_length: int,
    budget: int,
    succ: Succ,
) -> bool:
    result = _belief_search(
        C, frozenset(group), ball.__getitem__, max_length=max_length, budget=budget, succ=succ
    )
    if result.status == "exhausted":
        sources = sorted((C.states[x] for x in group), key=repr)
        raise SearchBudgetExceeded(
            f"the conformant search from {sources!r} back to "
            f"{C.states[s]!r} stored its budget of {budget} belief states before deciding; "
            "raise budget= or lower max_length=",
            result,
        )
    return result.found


def classify_sequences(
    G: Any,
    *,
    pair: str = "strong",
    hold: str = "weak",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    max_length: int | None = None,
    budget: int = DEFAULT_BUDGET,
) -> Any:
    """Classify every enabled pair with action sequences as candidate reverses.

    This is ``rv.classify(G, reverses="sequences", ...)``. For an outcome
    ``t`` of ``(s, a)`` let ``X = {x ∈ post(s, a) | d(x, t) ≤ ε'}``. Then
    ``t`` is undoable

    * for ``hold="weak"`` iff some ``x ∈ X`` reaches ``B(s, ε)`` by some
      execution of some sequence (length zero included);
    * for ``hold="strong"`` iff one sequence of length ``≤ max_length`` is
      conformant from all of ``X`` into ``B(s, ε)`` (every execution
      completes and lands in the ball; see :func:`conformant_reversal`).

    ``pair="strong"`` asks this of every outcome, ``"weak"`` of some outcome.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world.
    pair : {"strong", "weak"}
        Every outcome, or some outcome, must be undoable.
    hold : {"weak", "strong"}
        Some execution of some sequence returns, or one sequence all of
        whose executions complete and return.
    metric, eps, eps_prime
        As for :func:`~reversibility.holds`.
    max_length : int
        Required for ``hold="strong"``; must be ``None`` for ``"weak"``.
    budget : int
        Belief states each conformant search may store.

    Returns
    -------
    dict or numpy.ndarray
        For a graph, ``{(s, a): bool}`` for every enabled pair, in the
        compiled order; for a :class:`~lts.CompiledLTS`, a bool array aligned
        with ``G.pairs()`` (as :func:`~reversibility.classify`).

    Raises
    ------
    OptionError
        On a bad option, or ``hold="strong"`` without ``max_length``.
    SearchBudgetExceeded
        If a conformant search cannot decide within ``budget``.

    Notes
    -----
    ``hold="weak"`` with the discrete metric (the default) and finite ``ε``:
    ``O(n + m)`` in array code, by SPEC law 10 (an outcome can be undone iff
    it lies in the source's strongly connected component). With another
    metric, one ball and one backward search per distinct source:
    ``O(n · (n + m))``. ``hold="strong"`` runs one bounded conformant search
    per outcome group (exponential in ``max_length`` in the worst case).

    Examples
    --------
    >>> from lts.examples import slippery_ledge, pushing_corridor
    >>> sorted(classify_sequences(slippery_ledge()).items())
    [(('edge', 'back'), True), (('edge', 'wait'), True), (('safe', 'step'), False)]
    >>> G = pushing_corridor()
    >>> classify_sequences(G)[(0, 0, 1), "forward"]
    True
    >>> [classify_sequences(G, hold="strong", max_length=k)[(0, 0, 1), "forward"]
    ...  for k in (10, 11)]
    [False, True]
    >>> classify_sequences(lts.compile(slippery_ledge())).tolist()
    [False, True, True]
    """
    d = Definition.build(
        KIND,
        pair=pair,
        hold=hold,
        metric=check_metric("metric", metric),
        eps=eps,
        eps_prime=eps_prime,
        max_length=max_length,
        budget=budget,
    )
    C = compiled(G)
    return answer(G, C, _classify_world(C, d, None))


def _classify_world(C: CompiledLTS, d: Definition, graph: nx.MultiDiGraph | None) -> Any:
    """The sequences kind on a compiled world: a bool array aligned with ``C.pairs()``.

    ``d`` is a validated :class:`~reversibility.definition.Definition`;
    ``graph`` is not needed.

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> d = Definition.build(KIND, hold="weak")
    >>> _classify_world(lts.compile(slippery_ledge()), d, None).tolist()
    [False, True, True]
    """
    if d.hold == "weak" and d.discrete and not math.isinf(d.eps):
        return sequence_reversible_mask(C, pair=d.pair, eps_prime=d.eps_prime)
    ps, _, ptr = C.pairs()
    dst = C.dst.tolist()
    succ = Succ(C)
    balls: dict[int, npt.NDArray[np.bool_]] = {}
    reach: dict[int, npt.NDArray[np.bool_]] = {}
    values: list[bool] = []
    for k, s in enumerate(ps.tolist()):
        outs = dst[ptr[k] : ptr[k + 1]]
        ball = balls.get(s)
        if ball is None:
            ball = balls[s] = ball_mask(C, s, d.metric, d.eps)
        groups = outcome_groups(C, outs, d.metric, d.eps_prime)
        if d.hold == "weak":
            r = reach.get(s)
            if r is None:
                r = reach[s] = reach_mask(C, ball)
            verdicts = (any(r[x] for x in g) for g in groups)
        else:
            assert d.max_length is not None
            verdicts = (
                _undoable_strong(C, s, g, ball, d.max_length, d.budget, succ) for g in groups
            )
        values.append(all(verdicts) if d.pair == "strong" else any(verdicts))
    return np.asarray(values, dtype=bool)


def _answer_pair(G: Any, s: Any, a: Any, d: Definition) -> bool:
    """The sequences kind on one pair, over the part of ``G`` reachable from ``s``.

    Examples
    --------
    >>> from lts.examples import pushing_corridor
    >>> _answer_pair(pushing_corridor(), (0, 0, 1), "forward", Definition.build(KIND, hold="weak"))
    True
    """
    C, i, outs = pair_outcomes(G, s, a)
    if not outs:
        return False
    ball = ball_mask(C, i, d.metric, d.eps)
    groups = outcome_groups(C, outs, d.metric, d.eps_prime)
    if d.hold == "weak":
        r = reach_mask(C, ball)
        verdicts = (any(r[x] for x in g) for g in groups)
    else:
        assert d.max_length is not None
        succ = Succ(C)
        verdicts = (_undoable_strong(C, i, g, ball, d.max_length, d.budget, succ) for g in groups)
    return all(verdicts) if d.pair == "strong" else any(verdicts)


def is_reversible_by_sequences(
    G: nx.MultiDiGraph,
    s: Hashable,
    a: Hashable,
    *,
    pair: str = "strong",
    hold: str = "weak",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    max_length: int | None = None,
    budget: int = DEFAULT_BUDGET,
) -> bool:
    """Whether one pair ``(s, a)`` is reversible with sequences as reverses.

    This is ``rv.is_reversible(G, s, a, reverses="sequences", ...)``, with
    the meaning of :func:`classify_sequences`. A pair whose action is not
    enabled is not reversible.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world; of a graph only the part reachable from ``s`` is read.
    s, a : hashable
        The pair.
    pair, hold, metric, eps, eps_prime, max_length, budget
        As for :func:`classify_sequences`.

    Returns
    -------
    bool
        Whether the pair is reversible with sequences.

    Raises
    ------
    LtsError
        If ``s`` is not a state of ``G``.
    OptionError, SearchBudgetExceeded
        As for :func:`classify_sequences`.

    Notes
    -----
    ``hold="weak"``: one backward search, ``O(n + m)``; ``hold="strong"``:
    one bounded conformant search per outcome group.

    Examples
    --------
    >>> from lts.examples import pushing_corridor
    >>> G = pushing_corridor()
    >>> is_reversible_by_sequences(G, (0, 0, 1), "forward")
    True
    >>> is_reversible_by_sequences(G, (0, 0, 1), "forward", hold="strong", max_length=8)
    False
    """
    d = Definition.build(
        KIND,
        pair=pair,
        hold=hold,
        metric=check_metric("metric", metric),
        eps=eps,
        eps_prime=eps_prime,
        max_length=max_length,
        budget=budget,
    )
    return _answer_pair(G, s, a, d)


#: The sequences kind of reverse (:mod:`reversibility.kinds`).
KIND = Kind(
    name="sequences",
    holds=STRENGTHS,
    length="strong",
    no_length="",
    classify=_classify_world,
    answer=_answer_pair,
)
