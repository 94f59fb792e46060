"""Classification and per-pair reversibility, through the one dispatch (SPEC §2.4).

:func:`is_reversible` answers one pair, :func:`classify` every enabled pair
at once, for every kind of reverse: the options become one
:class:`~reversibility.definition.Definition` (:func:`reversibility.kinds.define`),
and the kind of reverse answers it (:data:`reversibility.kinds.KINDS`).
:func:`classify_reference` asks :func:`is_reversible` pair by pair: the
readable reference the tests compare the bulk paths against.
"""

from __future__ import annotations

from typing import Any

import networkx as nx

import lts
from lts.compiled import CompiledLTS
from reversibility._kernels import classify_world
from reversibility.definition import DEFAULT_BUDGET
from reversibility.holding import Metric
from reversibility.kinds import define
from reversibility.views import Verdicts

__all__ = ["classify", "classify_reference", "enabled_pairs", "is_reversible"]


def enabled_pairs(G: nx.MultiDiGraph) -> list[tuple[Any, Any]]:
    """The enabled pairs ``(s, a)`` of ``G`` in the order of ``lts.compile(G).pairs()``.

    States in node order; at each state, actions in the order they first
    appear among the world's edges. This is the order of :func:`classify`'s
    dictionary.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.

    Returns
    -------
    list of tuple
        The pairs ``(s, a)`` with ``post(s, a) ≠ ∅``.

    Examples
    --------
    >>> G = lts.from_transitions([(1, "b", 0), (0, "a", 1), (0, "b", 0), (0, "a", 0)])
    >>> enabled_pairs(G)
    [(1, 'b'), (0, 'b'), (0, 'a')]
    """
    lts.check_world(G)
    first: dict[Any, int] = {}
    for _, _, a in G.edges(keys=True):
        first.setdefault(a, len(first))
    result: list[tuple[Any, Any]] = []
    for s in G:
        acts = {a for keys in G.succ[s].values() for a in keys}
        result.extend((s, a) for a in sorted(acts, key=first.__getitem__))
    return result


def classify_reference(
    G: nx.MultiDiGraph,
    *,
    reverses: Any = "actions",
    pair: str = "strong",
    hold: str = "strong",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    max_length: int | None = None,
    budget: int = DEFAULT_BUDGET,
    threshold: float | None = None,
) -> dict[tuple[Any, Any], bool]:
    """The per-pair reference: :func:`~reversibility.is_reversible` for each enabled pair.

    Readable and slow (``O(m)`` calls of :func:`~reversibility.holds` per
    outcome); :func:`classify` must agree with it on every world, which the
    test suite checks.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    reverses, pair, hold, metric, eps, eps_prime, max_length, budget, threshold
        As for :func:`classify`.

    Returns
    -------
    dict
        ``{(s, a): bool}`` for every enabled pair, in the order of :func:`enabled_pairs`.

    See Also
    --------
    classify : The same answers, on arrays.
    is_reversible : One pair.

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> classify_reference(slippery_ledge(), pair="weak", hold="weak")
    {('safe', 'step'): True, ('edge', 'back'): True, ('edge', 'wait'): True}
    """
    # Every option is checked once, even on a world without enabled pairs.
    kind, d = define(
        reverses=reverses,
        pair=pair,
        hold=hold,
        metric=metric,
        eps=eps,
        eps_prime=eps_prime,
        max_length=max_length,
        budget=budget,
        threshold=threshold,
    )
    return {(s, a): kind.answer(G, s, a, d) for s, a in enabled_pairs(G)}


def classify(
    G: nx.MultiDiGraph | CompiledLTS,
    *,
    reverses: Any = "actions",
    pair: str = "strong",
    hold: str = "strong",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    max_length: int | None = None,
    budget: int = DEFAULT_BUDGET,
    threshold: float | None = None,
) -> Verdicts:
    """Whether each enabled pair ``(s, a)`` of ``G`` is reversible.

    Parameters
    ----------
    G : networkx.MultiDiGraph or CompiledLTS
        The world, as a graph or in array form.
    reverses : {"actions", "sequences", "strategies", "probability"} or ModelBase
        The candidate reverses (:data:`reversibility.kinds.KINDS`): any
        single action of the world, or only a model's reversibilities (any
        :class:`~reversibility.ModelBase`); ``"sequences"``, any action
        sequence (the path world; ``hold="weak"`` is reachability,
        ``"strong"`` one conformant sequence, see
        :func:`~reversibility.conformant_reversal`); ``"strategies"``,
        closed-loop returns (``hold`` also ``"strong-cyclic"``, see
        :func:`~reversibility.return_strategy`); ``"probability"``, a return
        with probability at least ``threshold``. Other values raise
        :class:`~reversibility.OptionError` listing the accepted ones.
    pair : {"strong", "weak"}
        Every outcome (strong) or some outcome (weak) must be undoable.
    hold : {"strong", "weak", "strong-cyclic"}
        How each reversibility must hold (``"strong-cyclic"`` for strategies).
    metric, eps, eps_prime
        As for :func:`~reversibility.holds`.
    max_length : int, optional
        Required by ``reverses="sequences"`` with ``hold="strong"`` (it
        bounds the conformant search); elsewhere it must stay ``None``.
    budget : int
        The belief states each conformant search may store (sequences,
        strong holding); past it :class:`~reversibility.SearchBudgetExceeded`
        is raised.
    threshold : float, optional
        Required by ``reverses="probability"`` (a pair is reversible when
        the best probability of getting back after it is at least
        ``threshold``, :func:`~reversibility.reversibility_probability`);
        otherwise it must stay ``None``.

    Returns
    -------
    Verdicts
        A read-only mapping ``{(s, a): bool}`` for every enabled pair, in the
        order of :func:`enabled_pairs`, for a graph and a compiled world
        alike; ``.array`` is the bool array aligned with
        ``.world.pairs()`` (for a :class:`~lts.CompiledLTS`, ``G.pairs()``).

    Raises
    ------
    OptionError
        On an unknown option value, a negative tolerance or a misplaced
        ``max_length``.
    LtsError
        If ``G`` is not a world, or the metric cannot compare its states.
    SearchBudgetExceeded
        If a conformant search cannot decide within ``budget``.

    See Also
    --------
    is_reversible : One pair.
    holds : Whether one reversibility holds.
    classify_reference : The per-pair reference.
    return_strategy : The closed-loop way back behind ``reverses="strategies"``.

    Notes
    -----
    The bulk path (:mod:`reversibility.bulk`) covers the discrete metric on
    any states and :data:`lts.metrics.manhattan` /
    :func:`lts.metrics.weighted_manhattan` on flat numeric tuple states,
    with ``reverses="actions"`` or a model whose reverses are single
    actions. For single actions and the discrete metric it costs
    ``O(m log m)`` for ``m`` transitions. Any other metric, states the
    metric cannot stack into an array, or a model with
    :class:`lts.Path` reverses are answered by :func:`classify_reference`
    (for a :class:`~lts.CompiledLTS` through :meth:`~lts.CompiledLTS.to_graph`).
    The other kinds' costs are in their modules (:mod:`reversibility.kinds`).
    The answer holds no Python object per pair until one is looked up.

    References
    ----------
    Kruusmaa, Gavshin, Eppendahl, "Don't Do Things You Can't Undo", §II.

    Examples
    --------
    >>> from lts.examples import door, slippery_ledge
    >>> sorted(classify(door()).items())
    [(('closed', 'break'), False), (('closed', 'open'), True), (('open', 'close'), True)]

    ``step`` may slip over the ledge, and ``back`` is only weakly undone by ``step``:

    >>> classify(slippery_ledge())
    {('safe', 'step'): False, ('edge', 'back'): False, ('edge', 'wait'): True}
    >>> classify(slippery_ledge(), pair="weak", hold="weak")
    {('safe', 'step'): True, ('edge', 'back'): True, ('edge', 'wait'): True}
    >>> C = lts.compile(door())
    >>> classify(C).array.tolist()
    [True, False, True]

    Sequences and strategies as reverses:

    >>> from lts.examples import pushing_corridor
    >>> classify(pushing_corridor(), reverses="sequences", hold="weak")[(0, 0, 1), "forward"]
    True
    >>> classify(slippery_ledge(), reverses="strategies", hold="weak")["edge", "back"]
    True
    """
    kind, d = define(
        reverses=reverses,
        pair=pair,
        hold=hold,
        metric=metric,
        eps=eps,
        eps_prime=eps_prime,
        max_length=max_length,
        budget=budget,
        threshold=threshold,
    )
    return classify_world(G, kind, d)


def is_reversible(
    G: nx.MultiDiGraph,
    s: Any,
    a: Any,
    *,
    pair: str = "strong",
    hold: str = "strong",
    reverses: Any = "actions",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    max_length: int | None = None,
    budget: int = DEFAULT_BUDGET,
    threshold: float | None = None,
) -> bool:
    """Whether the state-action pair ``(s, a)`` is reversible (SPEC §2.4).

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    s, a : hashable
        The pair. If ``a`` is not enabled at ``s`` the answer is ``False``:
        there is nothing to undo.
    pair : {"strong", "weak"}
        Every outcome (strong) or some outcome (weak) must be undoable.
    hold : {"strong", "weak"}
        How each reversibility must hold (:func:`~reversibility.holds`);
        with ``reverses="strategies"`` also ``"strong-cyclic"``.
    reverses : {"actions", "sequences", "strategies", "probability"} or ModelBase
        The candidate reverses, as for :func:`classify`.
    metric, eps, eps_prime
        As for :func:`~reversibility.holds`.
    max_length : int, optional
        Required by ``reverses="sequences"`` with ``hold="strong"``; otherwise
        it must stay ``None``.
    budget : int
        As for :func:`classify`.
    threshold : float, optional
        Required by ``reverses="probability"``: the least probability of
        getting back that counts; otherwise it must stay ``None``.

    Returns
    -------
    bool
        Whether every outcome (``pair="strong"``) or some outcome
        (``"weak"``) of ``(s, a)`` can be undone.

    Raises
    ------
    LtsError
        If ``s`` is not a state of ``G``.
    OptionError
        On an unknown option value, a negative tolerance, or ``max_length``
        given where it does not apply.

    See Also
    --------
    holds : Whether one reversibility holds.
    classify : Every enabled pair at once.

    Notes
    -----
    Local: only the part of ``G`` the question reaches is read. With single
    actions, ``G.succ`` of ``s``, its outcomes and where their reverses
    lead (``O(c)`` candidate sets for ``c = |post(s, a)|`` outcomes, each
    checked with :func:`~reversibility.holds`); with sequences or
    strategies, the part reachable from ``s``, compiled, ``O(n_s + m_s)``.

    References
    ----------
    Kruusmaa, Gavshin, Eppendahl, "Don't Do Things You Can't Undo", §II
    ("a total of four definitions").

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> G = slippery_ledge()
    >>> is_reversible(G, "safe", "step", pair="weak"), is_reversible(G, "safe", "step")
    (True, False)
    >>> is_reversible(G, "fallen", "step")
    False
    >>> is_reversible(G, "safe", "step", reverses="strategies", hold="strong-cyclic")
    False
    """
    kind, d = define(
        reverses=reverses,
        pair=pair,
        hold=hold,
        metric=metric,
        eps=eps,
        eps_prime=eps_prime,
        max_length=max_length,
        budget=budget,
        threshold=threshold,
    )
    return kind.answer(G, s, a, d)
