"""The candidate reverses of one outcome: which single actions could undo it (paper §II).

For a pair ``(s, a)`` and an outcome ``t``, only an action enabled at some
forward outcome that counts as ``t`` can make ``((s, a), (t, ā))`` hold; a
reversibility model offers its own reverses instead. The single-action kind
(:mod:`reversibility.kinds.actions`) tries exactly these.
"""

from __future__ import annotations

from typing import Any

import networkx as nx

import lts
from reversibility.errors import OptionError, OptionTypeError, check_metric, check_tolerance
from reversibility.holding import Metric, post_action
from reversibility.model import ModelBase

__all__ = ["candidate_reverses"]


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
        For a kind of reverse without a finite set of candidates (an
        :class:`~reversibility.errors.OptionTypeError` when ``reverses`` is
        neither a string nor a model).

    Examples
    --------
    >>> G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 1)])
    >>> sorted(candidate_reverses(G, 0, "a", 1))
    ['b', 'c']
    """
    if isinstance(reverses, ModelBase):
        return reverses.reverses_for(s, a, t)
    if reverses != "actions":
        cls = OptionError if isinstance(reverses, str) else OptionTypeError
        raise cls(
            f"reverses={reverses!r} has no finite set of candidates; candidate_reverses "
            "lists single actions ('actions') or a model's reverses (a reversibility.ModelBase)"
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
