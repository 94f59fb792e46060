"""The single-action kind of reverse: any action of the world, or a model's (paper §II, SPEC §2.4).

The pair ``(s, a)`` with ``post(s, a) ≠ ∅`` is *strongly* reversible when
**every** outcome ``s'`` has a candidate reverse ``ā``
(:func:`~reversibility.candidate_reverses`) making ``((s, a), (s', ā))``
hold, *weakly* reversible when **some** outcome has; "hold" is itself weak
or strong, for four definitions in all. A whole compiled world is answered
on arrays (:func:`reversibility.bulk.classify_compiled`) where the metric
allows it, and by the per-pair reference otherwise.

This module is one kind of the dispatch (:mod:`reversibility.kinds`): it
implements the two entry points of :class:`~reversibility.definition.Kind`
and nothing else.
"""

from __future__ import annotations

from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS
from reversibility.bulk import classify_compiled
from reversibility.candidates import candidate_reverses
from reversibility.definition import STRENGTHS, Definition, Kind
from reversibility.holding import Reversibility, holds, post_action

__all__ = ["KIND"]


def _answer_pair(G: nx.MultiDiGraph, s: Any, a: Any, d: Definition) -> bool:
    """Single actions or a model's reverses on one pair: the readable reference.

    Reads only ``G.succ`` of ``s``, of its outcomes and of where their
    reverses lead. This is :func:`~reversibility.is_reversible` once the
    options are validated into ``d``.

    Notes
    -----
    With ``c = |post(s, a)|`` outcomes this evaluates ``O(c)`` candidate
    sets and, per candidate, :func:`~reversibility.holds`.

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> from reversibility.kinds import KINDS
    >>> _answer_pair(slippery_ledge(), "safe", "step", Definition.build(KINDS["actions"]))
    False
    """
    outcomes = post_action(G, s, a)
    if not outcomes:
        return False
    reverses = "actions" if d.model is None else d.model

    def undoable(t: Any) -> bool:
        return any(
            holds(
                G,
                Reversibility(s, a, t, b),
                hold=d.hold,
                metric=d.metric,
                eps=d.eps,
                eps_prime=d.eps_prime,
            )
            for b in candidate_reverses(
                G, s, a, t, reverses=reverses, metric=d.metric, eps_prime=d.eps_prime
            )
        )

    if d.pair == "strong":
        return all(undoable(t) for t in outcomes)
    return any(undoable(t) for t in outcomes)


def _classify_world(
    C: CompiledLTS, d: Definition, graph: nx.MultiDiGraph | None
) -> npt.NDArray[np.bool_]:
    """Single actions or a model on a compiled world, on arrays where it can.

    The bulk path (:func:`reversibility.bulk.classify_compiled`) answers the
    discrete and Manhattan metrics; anything else is answered by
    :func:`_answer_pair` pair by pair on ``graph`` (or ``C.to_graph()``).

    Examples
    --------
    >>> import lts
    >>> from lts.examples import door
    >>> from reversibility.kinds import KINDS
    >>> _classify_world(lts.compile(door()), Definition.build(KINDS["actions"]), None).tolist()
    [True, False, True]
    """
    result = classify_compiled(C, d)
    if result is not None:
        return result
    G = C.to_graph() if graph is None else graph
    ps, pa, _ = C.pairs()
    st, ac = C.states, C.actions
    return np.fromiter(
        (_answer_pair(G, st[s], ac[a], d) for s, a in zip(ps.tolist(), pa.tolist(), strict=True)),
        dtype=bool,
        count=len(ps),
    )


#: Single actions and models: the kind of reverse of the paper's §II (:mod:`reversibility.kinds`).
KIND = Kind(
    name="actions",
    holds=STRENGTHS,
    length="none",
    no_length="single actions and models take no length bound",
    classify=_classify_world,
    answer=_answer_pair,
    reach="step",
)
