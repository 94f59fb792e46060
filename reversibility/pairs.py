"""Reversible state-action pairs: the four definitions (paper §II, SPEC §2.4).

The pair ``(s, a)`` with ``post(s, a) ≠ ∅`` is *strongly* reversible when
**every** outcome ``s'`` has a candidate reverse ``ā`` making
``((s, a), (s', ā))`` hold, *weakly* reversible when **some** outcome has;
"hold" is itself weak or strong, for four definitions in all.
"""

from __future__ import annotations

import warnings
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

import lts
from lts.compiled import CompiledLTS
from reversibility.bulk import classify_compiled
from reversibility.definition import STRENGTHS, Definition, Kind
from reversibility.errors import OptionError, check_metric, check_tolerance
from reversibility.holding import Metric, Reversibility, holds, post_action
from reversibility.model import ModelBase

__all__ = ["KIND", "candidate_reverses"]


def candidate_reverses(
    G: nx.MultiDiGraph,
    s: Any,
    a: Any,
    t: Any,
    *,
    reverses: Any = "actions",
    metric: Metric | None = None,
    eps_prime: float = 0.0,
) -> set[Any]:
    """The reverses worth trying for the outcome ``t`` of ``(s, a)``.

    For ``reverses="actions"`` these are the actions enabled at some
    forward outcome that counts as ``t`` (no other single action can make
    the reversibility hold); for a model, the model's reverses.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    s, a, t : hashable
        The pair and one of its outcomes.
    reverses : "actions" or ModelBase
        Single actions of the world, or a model's reverses.
    metric : callable, optional
        ``d(x, y)``; default :data:`lts.metrics.discrete`.
    eps_prime : float
        Which forward outcomes count as ``t``.

    Returns
    -------
    set
        The candidate reverses ``ā``.

    Raises
    ------
    OptionError
        For a kind of reverse without a finite set of candidates.

    Examples
    --------
    >>> G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 1)])
    >>> sorted(candidate_reverses(G, 0, "a", 1))
    ['b', 'c']
    """
    from reversibility.kinds import kind_of  # the registry imports this module

    kind_of(reverses)
    if isinstance(reverses, ModelBase):
        return reverses.reverses_for(s, a, t)
    if reverses != "actions":
        raise OptionError(
            f"reverses={reverses!r} has no finite set of candidates; "
            "candidate_reverses lists single actions or a model's reverses"
        )
    check_metric("metric", metric)
    d = lts.metrics.discrete if metric is None else metric
    ep = check_tolerance("eps_prime", eps_prime)
    found: set[Any] = set()
    for x in post_action(G, s, a):
        if d(x, t) <= ep:
            for keys in G.succ[x].values():
                found.update(keys)
    return found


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
                strength=d.hold,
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
    >>> from lts.examples import door
    >>> from reversibility.kinds import KINDS
    >>> _classify_world(lts.compile(door()), Definition.build(KINDS["actions"]), None).tolist()
    [True, False, True]
    """
    result = classify_compiled(
        C,
        reverses="actions" if d.model is None else d.model,
        pair=d.pair,
        hold=d.hold,
        metric=d.metric,
        eps=d.eps,
        eps_prime=d.eps_prime,
    )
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


def __getattr__(name: str) -> Any:
    # Deprecated aliases, kept for one release.
    if name == "is_reversible":
        warnings.warn(
            "reversibility.pairs.is_reversible moved to reversibility.is_reversible",
            DeprecationWarning,
            stacklevel=2,
        )
        from reversibility.classification import is_reversible

        return is_reversible
    if name in ("PAIRS", "REVERSES"):
        warnings.warn(
            f"reversibility.pairs.{name} moved to reversibility.kinds",
            DeprecationWarning,
            stacklevel=2,
        )
        from reversibility import kinds

        return getattr(kinds, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
