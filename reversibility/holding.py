"""Reversibilities and their holding, weak and strong (paper §II, SPEC §2.3).

A reversibility ``r = ((s, a), (s', ā))`` claims that after ``a`` takes ``s``
to ``s'``, ``ā`` takes it back. With tolerances ``ε`` (how close to ``s`` the
return must land) and ``ε'`` (which forward outcomes count as being at
``s'``), let ``X = {x ∈ post(s, a) | d(x, s') ≤ ε'}``. Then ``r`` holds

* **weakly** iff some ``x ∈ X`` has some ``y ∈ post(x, ā)`` with ``d(y, s) ≤ ε``;
* **strongly** iff ``X ≠ ∅`` and every ``x ∈ X`` has ``post(x, ā) ≠ ∅`` and
  every ``y ∈ post(x, ā)`` with ``d(y, s) ≤ ε``.

``ā`` may be an :class:`lts.Path`, a sequence of actions; ``post`` is then
over completed executions, except in the path world, where a path that
labels a transition is one action (see :func:`post`).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any, NamedTuple

import networkx as nx

import lts
from lts.metrics import discrete
from reversibility.definition import STRENGTHS, check_hold
from reversibility.errors import (
    ModelError,
    ModelTypeError,
    check_metric,
    check_option,
    check_tolerance,
)

__all__ = [
    "STRENGTHS",
    "Metric",
    "Reversibility",
    "as_reversibility",
    "forward_outcomes",
    "holds",
    "holds_strongly",
    "holds_weakly",
    "post_action",
]

Metric = Callable[[Any, Any], float]


class Reversibility(NamedTuple):
    """The claim ``((source, action), (target, reverse))``.

    ``reverse`` is one action or an :class:`lts.Path` of actions; a plain
    tuple is one action, because the robot's actions are pairs ``(m1, m2)``.

    Examples
    --------
    >>> r = Reversibility((0, 0, 15), (10, 10), (10, 10, 5), (-10, -10))
    >>> r.action, r.reverse
    ((10, 10), (-10, -10))
    >>> Reversibility.from_pairs((("s", "a"), ("t", "b")))
    Reversibility(source='s', action='a', target='t', reverse='b')
    """

    source: Hashable
    action: Hashable
    target: Hashable
    reverse: Hashable

    @classmethod
    def from_pairs(cls, pairs: tuple[tuple[Any, Any], tuple[Any, Any]]) -> Reversibility:
        """Build from the paper's notation ``((s, a), (s', ā))``.

        Parameters
        ----------
        pairs : tuple
            ``((source, action), (target, reverse))``.

        Returns
        -------
        Reversibility
            The same claim as a named tuple.

        Raises
        ------
        ModelTypeError
            If ``pairs`` has not that shape.
        """
        try:
            (s, a), (t, b) = pairs
        except (TypeError, ValueError) as err:
            raise ModelTypeError(
                f"{pairs!r} is not a reversibility in the paper's notation ((s, a), (s', ā))"
            ) from err
        return cls(s, a, t, b)


def as_reversibility(r: Any) -> Reversibility:
    """Return ``r`` as a :class:`Reversibility`.

    Accepts a :class:`Reversibility`, a 4-tuple ``(s, a, s', ā)`` or the
    paper's notation ``((s, a), (s', ā))``.

    Parameters
    ----------
    r : Reversibility or tuple
        The claim, in one of the three forms.

    Returns
    -------
    Reversibility
        ``r`` itself if it is one, else a new one.

    Raises
    ------
    ModelError
        If ``r`` has neither form.

    Examples
    --------
    >>> as_reversibility((((0, 0, 15), (10, 10)), ((10, 10, 5), (-10, -10))))
    Reversibility(source=(0, 0, 15), action=(10, 10), target=(10, 10, 5), reverse=(-10, -10))
    >>> as_reversibility(("s", "a"))
    Traceback (most recent call last):
    ...
    reversibility.errors.ModelError: ('s', 'a') is not a reversibility: ...
    """
    if isinstance(r, Reversibility):
        return r
    if isinstance(r, tuple) and len(r) == 4:
        return Reversibility(*r)
    if (
        isinstance(r, tuple)
        and len(r) == 2
        and all(isinstance(half, tuple) and len(half) == 2 for half in r)
    ):
        return Reversibility.from_pairs(r)
    raise ModelError(f"{r!r} is not a reversibility: expected (s, a, s', ā) or ((s, a), (s', ā))")


def post_action(G: nx.MultiDiGraph, x: Any, a: Any) -> set[Any]:
    """``post(x, a)``, where a label of the world at ``x`` is one action, even a :class:`lts.Path`.

    In the path world (:func:`lts.path_closure`) the labels themselves are
    paths; :func:`lts.post` would read such a label as a sequence of the
    world's own labels and find nothing. Here a value that labels a
    transition at ``x`` is that action; any other :class:`lts.Path` is a
    sequence (completed executions), and any other value one action.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    x : hashable
        The state.
    a : hashable
        One action, or an :class:`lts.Path` of actions.

    Returns
    -------
    set
        The outcomes.

    Raises
    ------
    LtsError
        If ``x`` is not a state of ``G``.

    Examples
    --------
    >>> G = lts.from_transitions([(0, "a", 1), (1, "b", 2)])
    >>> P = lts.path_closure(G, 2)
    >>> post_action(P, 0, lts.Path("ab")), lts.post(P, 0, lts.Path("ab"))
    ({2}, set())
    >>> post_action(G, 0, lts.Path("ab"))
    {2}
    """
    if isinstance(a, lts.Path) and isinstance(G, nx.MultiDiGraph):
        try:
            present = x in G
        except TypeError:  # unhashable: lts.post says so
            present = False
        if present:
            found = {t for t, keys in G.succ[x].items() if a in keys}
            if found:
                return found
    return lts.post(G, x, a)


def _metric(metric: Metric | None) -> Metric:
    check_metric("metric", metric)
    return discrete if metric is None else metric


def _claim(r: Any, metric: Metric | None, eps: Any) -> tuple[Reversibility, Metric, float]:
    """The claim, the metric and the tolerance of one holding question, validated."""
    return as_reversibility(r), _metric(metric), check_tolerance("eps", eps)


def forward_outcomes(
    G: nx.MultiDiGraph, r: Reversibility, *, metric: Metric | None = None, eps_prime: float = 0.0
) -> set[Any]:
    """The forward outcomes that count: ``X = {x ∈ post(s, a) | d(x, s') ≤ ε'}``.

    With the discrete metric and a finite ``ε'`` this is ``{s'}`` when
    ``s'`` is an outcome and empty otherwise; with ``ε' = inf`` it is all
    of ``post(s, a)`` (the target is ignored).

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    r : Reversibility
        The claim; its source, action and target are used.
    metric : callable, optional
        ``d(x, y)``; default :data:`lts.metrics.discrete`.
    eps_prime : float
        Which forward outcomes count as ``r.target``.

    Returns
    -------
    set
        The outcomes ``x`` of ``(r.source, r.action)`` with ``d(x, r.target) ≤ ε'``.

    Raises
    ------
    LtsError
        If ``r.source`` is not a state of ``G``.
    OptionError
        If ``eps_prime`` is negative or not a number.

    Examples
    --------
    >>> G = lts.from_transitions([(0, "a", 1), (0, "a", 2)])
    >>> sorted(forward_outcomes(G, Reversibility(0, "a", 1, "b")))
    [1]
    >>> sorted(forward_outcomes(G, Reversibility(0, "a", 1, "b"), eps_prime=float("inf")))
    [1, 2]
    """
    r = as_reversibility(r)
    d = _metric(metric)
    ep = check_tolerance("eps_prime", eps_prime)
    return {x for x in post_action(G, r.source, r.action) if d(x, r.target) <= ep}


def holds_weakly(
    G: nx.MultiDiGraph,
    r: Reversibility,
    *,
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
) -> bool:
    """Whether ``r`` holds weakly in ``G``: some counted outcome has some return within ``ε``.

    ``∃ x ∈ X, ∃ y ∈ post(x, ā): d(y, s) ≤ ε`` with
    ``X = {x ∈ post(s, a) | d(x, s') ≤ ε'}`` (SPEC §2.3). Errors are
    those of :func:`holds`.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    r : Reversibility
        The claim ``((s, a), (s', ā))``, in any form :func:`as_reversibility` accepts.
    metric : callable, optional
        ``d(x, y)``; default :data:`lts.metrics.discrete`.
    eps : float
        How close to ``s`` a return must land (closed ball).
    eps_prime : float
        Which forward outcomes count as ``s'``.

    Returns
    -------
    bool
        Whether ``r`` holds weakly in ``G``.

    See Also
    --------
    holds : Either strength, by name.
    holds_strongly : The other strength.

    Examples
    --------
    ``b`` from ``1`` may go back to ``0`` or on to ``2``: some return exists.

    >>> G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "b", 2)])
    >>> holds_weakly(G, Reversibility(0, "a", 1, "b"))
    True
    """
    r, d, e = _claim(r, metric, eps)
    s = r.source
    return any(
        d(y, s) <= e
        for x in forward_outcomes(G, r, metric=d, eps_prime=eps_prime)
        for y in post_action(G, x, r.reverse)
    )


def holds_strongly(
    G: nx.MultiDiGraph,
    r: Reversibility,
    *,
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
) -> bool:
    """Whether ``r`` holds strongly: every counted outcome, and one at least, returns surely.

    ``X ≠ ∅`` and every ``x ∈ X`` has ``post(x, ā) ≠ ∅`` and
    ``d(y, s) ≤ ε`` for every ``y ∈ post(x, ā)`` (SPEC §2.3). Errors are
    those of :func:`holds`.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    r : Reversibility
        The claim ``((s, a), (s', ā))``, in any form :func:`as_reversibility` accepts.
    metric : callable, optional
        ``d(x, y)``; default :data:`lts.metrics.discrete`.
    eps : float
        How close to ``s`` a return must land (closed ball).
    eps_prime : float
        Which forward outcomes count as ``s'``.

    Returns
    -------
    bool
        Whether ``r`` holds strongly in ``G``.

    See Also
    --------
    holds : Either strength, by name.
    holds_weakly : The other strength.

    Examples
    --------
    ``b`` from ``1`` may go on to ``2`` instead of back to ``0``:

    >>> G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "b", 2)])
    >>> holds_strongly(G, Reversibility(0, "a", 1, "b"))
    False
    """
    r, d, e = _claim(r, metric, eps)
    X = forward_outcomes(G, r, metric=d, eps_prime=eps_prime)
    if not X:
        return False
    s = r.source
    for x in X:
        ys = post_action(G, x, r.reverse)
        # "every y has d(y, s) ≤ ε", not "no y has d(y, s) > ε": the two
        # differ on a NaN distance (inf - inf under Manhattan), which must fail.
        if not ys or not all(d(y, s) <= e for y in ys):
            return False
    return True


def holds(
    G: nx.MultiDiGraph,
    r: Reversibility,
    *,
    hold: str | None = None,
    strength: str | None = None,
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
) -> bool:
    """Whether the reversibility ``r`` holds in the world ``G`` (SPEC §2.3).

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    r : Reversibility
        The claim ``((s, a), (s', ā))``; ``ā`` may be an :class:`lts.Path`.
        A 4-tuple or the paper's notation ``((s, a), (s', ā))`` is accepted.
    hold : {"strong", "weak"}
        Which holding (default ``"strong"``).
    strength : {"strong", "weak"}
        The same option under the name SPEC §4 gives it; give at most one of
        ``hold`` and ``strength``.
    metric : callable, optional
        ``d(x, y)``; default :data:`lts.metrics.discrete`.
    eps : float
        How close to ``s`` a return must land (closed ball).
    eps_prime : float
        Which forward outcomes count as ``s'``; ``math.inf`` ignores ``s'``,
        as the paper's experiments do.

    Returns
    -------
    bool
        Whether ``r`` holds with the given strength and tolerances.


    Raises
    ------
    LtsError
        If ``r.source`` is not a state of ``G``, ``r`` is not a
        reversibility, or the metric cannot compare two states.
    OptionError
        On an unknown ``hold`` or a negative tolerance (an
        :class:`~reversibility.errors.OptionTypeError` when both ``hold`` and
        ``strength`` are given).

    See Also
    --------
    is_reversible : Whether some reversibility of a pair holds, for each outcome.
    classify : Every enabled pair at once.

    Notes
    -----
    ``O(|post(s, a)| · |post(x, ā)|)`` metric evaluations; for a path
    reverse of length ``k`` the post is computed one action at a time.

    References
    ----------
    Kruusmaa, Gavshin, Eppendahl, "Don't Do Things You Can't Undo", §II.

    Examples
    --------
    The paper's Case 1 (approach and retreat) and Case 2 (the pushed object),
    in a world with the one transition each case observed:

    >>> from lts.metrics import manhattan
    >>> G = lts.from_transitions([
    ...     ((0, 0, 15), (10, 10), (10, 10, 5)), ((10, 10, 5), (-10, -10), (0, 0, 15)),
    ...     ((0, 0, 8), (10, 10), (10, 10, 0)), ((10, 10, 0), (-10, -10), (0, 0, 10))])
    >>> ok = Reversibility((0, 0, 15), (10, 10), (10, 10, 5), (-10, -10))
    >>> push = Reversibility((0, 0, 8), (10, 10), (10, 10, 0), (-10, -10))
    >>> holds(G, ok, metric=manhattan, eps=1), holds(G, push, metric=manhattan, eps=1)
    (True, False)

    A sequence reverse is an :class:`lts.Path`; only completed executions count:

    >>> H = lts.from_transitions([(0, "a", 1), (1, "b", 2), (2, "c", 0)])
    >>> holds(H, Reversibility(0, "a", 1, lts.Path("bc"))), holds(H, ((0, "a"), (1, "b")))
    (True, False)
    >>> holds(H, ((0, "a"), (1, "b")), hold="weak"), holds(H, ((0, "a"), (1, "b")), strength="weak")
    (False, False)
    """
    given = check_hold(hold, alias="strength", value=strength)
    if check_option("strength" if strength is not None else "hold", given, STRENGTHS) == "strong":
        return holds_strongly(G, r, metric=metric, eps=eps, eps_prime=eps_prime)
    return holds_weakly(G, r, metric=metric, eps=eps, eps_prime=eps_prime)
