"""The sequences kind of reverse: any action sequence of the path world (SPEC §2.4, §2.6).

For an outcome ``t`` of ``(s, a)`` let ``X = {x ∈ post(s, a) | d(x, t) ≤ ε'}``.
Then ``t`` is undoable

* for ``hold="weak"`` iff some ``x ∈ X`` reaches ``B(s, ε)`` by some
  execution of some sequence (length zero included): with the discrete
  metric and finite ``ε``, iff ``x`` lies in ``s``'s strongly connected
  component (SPEC law 10), so a whole world classifies in ``O(n + m)``;
* for ``hold="strong"`` iff one sequence of length ``≤ max_length`` is
  conformant from all of ``X`` into ``B(s, ε)`` (every execution completes
  and lands in the ball, as :func:`~reversibility.conformant_reversal`):
  one bounded search over beliefs per outcome group, exponential in
  ``max_length`` in the worst case.

``pair="strong"`` asks this of every outcome, ``"weak"`` of some outcome.

This module is one kind of the dispatch (:mod:`reversibility.kinds`): it
implements the two entry points of :class:`~reversibility.definition.Kind`
and nothing else.
"""

from __future__ import annotations

import math
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS
from reversibility._kernels import (
    Succ,
    ball_mask,
    belief_search,
    outcome_groups,
    pair_outcomes,
    pair_verdicts,
    reach_mask,
    same_component,
)
from reversibility.definition import STRENGTHS, Definition, Kind
from reversibility.errors import SearchBudgetExceeded
from reversibility.reversals import ConformantResult

__all__ = ["KIND"]

BoolArray = npt.NDArray[np.bool_]


def _undoable_strong(
    C: CompiledLTS, s: int, group: list[int], ball: BoolArray, d: Definition, succ: Succ
) -> bool:
    assert d.max_length is not None  # Definition.build requires it for hold="strong"
    found = belief_search(
        C, frozenset(group), ball.__getitem__, max_length=d.max_length, budget=d.budget, succ=succ
    )
    if found.status == "exhausted":
        sources = sorted((C.states[x] for x in group), key=repr)
        raise SearchBudgetExceeded(
            f"the conformant search from {sources!r} back to "
            f"{C.states[s]!r} stored its budget of {d.budget} belief states before deciding; "
            "raise budget= or lower max_length=",
            ConformantResult("exhausted", None, found.explored, d.max_length, d.budget),
        )
    return found.status == "found"


def _undoable(
    C: CompiledLTS,
    s: int,
    outs: list[int],
    ball: BoolArray,
    reach: Any,
    d: Definition,
    succ: Succ,
) -> bool:
    """Whether one pair of source ``s`` and outcomes ``outs`` is reversible."""
    groups = outcome_groups(C, outs, d.metric, d.eps_prime)
    if d.hold == "weak":
        r = reach()
        verdicts = (any(r[x] for x in g) for g in groups)
    else:
        verdicts = (_undoable_strong(C, s, g, ball, d, succ) for g in groups)
    return all(verdicts) if d.pair == "strong" else any(verdicts)


def _classify_world(C: CompiledLTS, d: Definition, graph: nx.MultiDiGraph | None) -> BoolArray:
    """The sequences kind on a compiled world: a bool array aligned with ``C.pairs()``.

    ``d`` is a validated :class:`~reversibility.definition.Definition`;
    ``graph`` is not needed.

    Examples
    --------
    >>> import lts
    >>> from lts.examples import slippery_ledge
    >>> d = Definition.build(KIND, hold="weak")
    >>> _classify_world(lts.compile(slippery_ledge()), d, None).tolist()
    [False, True, True]
    """
    if d.hold == "weak" and d.discrete and not math.isinf(d.eps):
        # Law 10: undone by some sequence iff the outcome shares the source's component.
        return pair_verdicts(C, same_component(C), hold="weak", pair=d.pair, eps_prime=d.eps_prime)
    ps, _, ptr = C.pairs()
    dst = C.dst.tolist()
    succ = Succ(C)
    balls: dict[int, BoolArray] = {}
    reach: dict[int, BoolArray] = {}
    values: list[bool] = []
    # With ε = inf every ball is every state: one ball (and one search back) for all sources.
    every = ball_mask(C, 0, d.metric, d.eps) if math.isinf(d.eps) else None
    for k, s in enumerate(ps.tolist()):
        ball = balls.get(s) if every is None else every
        if ball is None:
            ball = balls[s] = ball_mask(C, s, d.metric, d.eps)

        def reach_of(s: int = s if every is None else -1, ball: BoolArray = ball) -> BoolArray:
            r = reach.get(s)
            if r is None:
                r = reach[s] = reach_mask(C, ball)
            return r

        values.append(_undoable(C, s, dst[ptr[k] : ptr[k + 1]], ball, reach_of, d, succ))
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
    return _undoable(C, i, outs, ball, lambda: reach_mask(C, ball), d, Succ(C))


#: The sequences kind of reverse (:mod:`reversibility.kinds`).
KIND = Kind(
    name="sequences",
    holds=STRENGTHS,
    length="strong",
    no_length="",
    classify=_classify_world,
    answer=_answer_pair,
)
