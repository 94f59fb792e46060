"""Reversals in the path world: shortest and conformant returns (SPEC §2.7).

When a one-step reverse fails, the paper (§II) looks for another way back in
``Path W``: "go behind the object and push it back". This module finds such
ways back between given states:

* :func:`shortest_reversal` — a shortest sequence with *some* execution from
  a source into the ball ``B(target, ε)`` (breadth-first search);
* :func:`conformant_reversal` — a shortest open-loop sequence *every*
  execution of which completes and ends in ``B(target, ε)`` (breadth-first
  search over sets of states, bounded by a length and a budget).

Classifying every pair with sequences as reverses is the sequences kind,
``classify(G, reverses="sequences")`` (:mod:`reversibility.kinds.sequences`).
A return of length zero counts: an outcome already inside ``B(s, ε)`` needs
no undoing.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import Any

import networkx as nx

import lts
from lts._validate import require_state
from reversibility._kernels import belief_search, reachable_world, state_index
from reversibility.definition import DEFAULT_BUDGET, check_budget, check_length
from reversibility.errors import check_metric, check_tolerance
from reversibility.holding import Metric

__all__ = ["ConformantResult", "conformant_reversal", "shortest_reversal"]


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
    found = belief_search(
        C, start, lambda i: d(states[i], target) <= e, max_length=bound, budget=cap
    )
    path = None if found.actions is None else lts.Path(C.actions[a] for a in found.actions)
    return ConformantResult(found.status, path, found.explored, bound, cap, found.complete)
