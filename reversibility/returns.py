"""Closed-loop returns: weak, strong and strong-cyclic return strategies (SPEC §2.7).

An open-loop sequence is not the only way back. A *return strategy* picks
the next action from the state actually reached, so it can react to how the
world resolved its non-determinism. For a set of targets ``G`` and
``Exec(x, a) = post(x, a)``, the three classical guarantees of planning in
nondeterministic domains (Cimatti, Pistore, Roveri, Traverso 2003) are the
fixpoints

* **weak** — ``μY. G ∪ {x | ∃a: Exec(x,a) ∩ Y ≠ ∅}`` (CTL ``EF G``): some
  resolution of the non-determinism returns;
* **strong** — ``μY. G ∪ {x | ∃a: ∅ ≠ Exec(x,a) ⊆ Y}`` (CTL ``AF G``):
  every resolution returns, within a bounded number of steps;
* **strong-cyclic** — ``νW. μS. G ∪ {x | ∃a: Exec(x,a) ∩ S ≠ ∅ ∧ ∅ ≠
  Exec(x,a) ⊆ W}`` (CTL ``AG EF G`` under the policy): every resolution
  stays where a return remains possible, so a fair world returns with
  probability one.

:func:`return_strategy` computes the winning region, a policy and a rank;
:func:`classify_strategies` is ``classify(G, reverses="strategies")``.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass, field
from functools import reduce
from operator import and_, or_
from types import MappingProxyType
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

import lts
from lts._validate import require_hashable
from lts.compiled import CompiledLTS
from reversibility._kernels import (
    Game,
    answer,
    ball_mask,
    compiled,
    coreachable_world,
    outcome_groups,
    pair_outcomes,
    solve,
    verdict,
)
from reversibility.definition import GUARANTEES, Definition, Kind
from reversibility.errors import check_metric, check_option
from reversibility.holding import Metric
from reversibility.reversals import scc_labels

__all__ = [
    "GUARANTEES",
    "KIND",
    "Strategy",
    "classify_strategies",
    "is_reversible_by_strategies",
    "return_strategy",
]


@dataclass(frozen=True, repr=False)
class Strategy:
    """A closed-loop return strategy and where it wins.

    Attributes
    ----------
    guarantee : {"weak", "strong", "strong-cyclic"}
        What the strategy guarantees from a winning state.
    targets : frozenset
        The states to return to.
    winning : frozenset
        The winning region: the states from which the guarantee holds
        (targets included).
    policy : Mapping
        A read-only ``state -> action`` for every winning state that is not a target.
        For ``"strong"`` every outcome of the action is winning with a
        smaller rank; for ``"strong-cyclic"`` every outcome is winning and
        some outcome has a smaller rank; for ``"weak"`` some outcome has a
        smaller rank.
    rank : Mapping
        A read-only ``state -> int`` on the winning region, ``0`` on the targets. For
        ``"strong"``: the worst-case number of steps to a target under the
        policy, over every resolution of the non-determinism (the least
        such bound). For ``"weak"``: the length of a shortest path to a
        target (the best case). For ``"strong-cyclic"``: the length of the
        shortest path to a target that the policy can take (the best case;
        no worst-case bound exists in general, as the world may loop).

    Examples
    --------
    >>> import reversibility as rv
    >>> from lts.examples import slippery_ledge
    >>> s = rv.return_strategy(slippery_ledge(), {"safe"}, guarantee="strong")
    >>> s
    Strategy(guarantee='strong', targets=1, winning=2)
    >>> sorted(s.winning), dict(s.policy), s.rank["edge"], "fallen" in s
    (['edge', 'safe'], {'edge': 'back'}, 1, False)
    """

    guarantee: str
    targets: frozenset[Any]
    winning: frozenset[Any]
    policy: Mapping[Any, Any] = field(default_factory=dict)
    rank: Mapping[Any, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        # Frozen means frozen: a policy handed in as a dict is copied behind a read-only view.
        for name in ("policy", "rank"):
            value = getattr(self, name)
            if not isinstance(value, MappingProxyType):
                object.__setattr__(self, name, MappingProxyType(dict(value)))

    def __contains__(self, x: object) -> bool:
        return x in self.winning

    def __repr__(self) -> str:
        return (
            f"Strategy(guarantee={self.guarantee!r}, targets={len(self.targets)}, "
            f"winning={len(self.winning)})"
        )


def _check_targets(G: Any, targets: Any) -> frozenset[Any]:
    if not isinstance(targets, set | frozenset) and _is_state(G, targets):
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
        if not _is_state(G, x):
            raise lts.LtsError(f"target {x!r} is not a state of the world")
    return found


def _is_state(G: Any, x: Any) -> bool:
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


def return_strategy(
    G: nx.MultiDiGraph | CompiledLTS, targets: Iterable[Hashable], *, guarantee: str = "strong"
) -> Strategy:
    """A closed-loop strategy returning to ``targets``, with its winning region.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world. A graph is read only where it can reach ``targets``; a
        compiled world is solved on its arrays, without networkx.
    targets : collection of states
        Where to return (pass ``{s}`` for one state ``s``; a ball
        ``B(s, ε)`` is the set ``{x | d(x, s) ≤ ε}``).
    guarantee : {"weak", "strong", "strong-cyclic"}
        See the module docstring: some resolution returns (``EF``), every
        resolution returns in bounded time (``AF``), or every resolution
        keeps a return possible, so a fair world returns with probability 1.

    Returns
    -------
    Strategy
        ``winning``, ``policy`` (``state -> action``), ``rank`` (see
        :class:`Strategy`), ``guarantee`` and ``targets``.

    Raises
    ------
    LtsError
        If a target is not a state, or ``targets`` is a single state.
    OptionError
        On an unknown guarantee.

    See Also
    --------
    shortest_reversal : An open-loop sequence with some execution that returns.
    conformant_reversal : One open-loop sequence every execution of which returns.

    Notes
    -----
    ``"weak"`` and ``"strong"``: ``O(n + m)`` (a backward breadth-first
    search; for ``"strong"`` with a counter of unsettled outcomes per pair,
    the classical attractor). ``"strong-cyclic"``: ``O(k · (n + m))`` where
    ``k ≤ n`` is the number of outer iterations of the greatest fixpoint
    (small in practice), for the ``n`` states and ``m`` transitions that
    can reach a target (the rest of a graph is never read). The policy is
    memoryless and deterministic.

    References
    ----------
    A. Cimatti, M. Pistore, M. Roveri, P. Traverso, "Weak, strong, and
    strong cyclic planning via symbolic model checking", Artificial
    Intelligence 147 (2003).

    Examples
    --------
    In the slippery ledge a step may fall; from the edge ``"back"`` returns.
    Nothing returns from ``"fallen"``, so ``"safe"``'s step is not strongly
    undoable, but the edge is:

    >>> import reversibility as rv
    >>> from lts.examples import slippery_ledge
    >>> G = slippery_ledge()
    >>> s = rv.return_strategy(G, {"safe"}, guarantee="strong")
    >>> sorted(s.winning), s.policy["edge"]
    (['edge', 'safe'], 'back')

    A world that may loop before it returns is strong-cyclic, not strong:

    >>> H = lts.from_transitions([(0, "try", 0), (0, "try", 1), (1, "go", 2)])
    >>> [sorted(rv.return_strategy(H, {2}, guarantee=g).winning)
    ...  for g in ("weak", "strong", "strong-cyclic")]
    [[0, 1, 2], [1, 2], [0, 1, 2]]
    >>> H.add_edge(1, 3, key="go")
    'go'
    >>> [sorted(rv.return_strategy(H, {2}, guarantee=g).winning)
    ...  for g in ("weak", "strong", "strong-cyclic")]
    [[0, 1, 2], [2], [2]]
    """
    if not isinstance(G, CompiledLTS):
        lts.check_world(G)
    check_option("guarantee", guarantee, GUARANTEES)
    goal = _check_targets(G, targets)
    # Only states that reach a target can win: the rest is never compiled.
    C = G if isinstance(G, CompiledLTS) else coreachable_world(G, goal)
    mask = np.zeros(C.n_states, dtype=bool)
    for x in goal:
        mask[C.state_index(x)] = True
    game = Game(C)
    win, rank, choice = solve(game, mask, guarantee)
    st, ac, pa = C.states, C.actions, game.pa.tolist()
    winners = np.flatnonzero(win).tolist()
    return Strategy(
        guarantee=guarantee,
        targets=goal,
        winning=frozenset(st[i] for i in winners),
        policy=MappingProxyType({st[i]: ac[pa[choice[i]]] for i in winners if choice[i] >= 0}),
        rank=MappingProxyType({st[i]: rank[i] for i in winners}),
    )


# --------------------------------------------------------------------------- classification


def _scc_bitsets(k: int, kept: list[tuple[int, list[int]]], hold: str) -> list[int]:
    """Per state of one component, the bitset of component targets it returns to.

    Bit ``j`` of the result for local state ``i`` says whether ``i`` wins the
    ``hold`` game with target ``{j}``; all targets at once, one bit
    each, by Gauss–Seidel sweeps of the fixpoint over Python integers.
    """
    unit = [1 << i for i in range(k)]
    if hold == "strong":
        Y = unit[:]
        return _sweep(Y, kept, None)
    full = (1 << k) - 1
    W = [full] * k
    while True:
        safe = [reduce(and_, (W[o] for o in outs)) for _, outs in kept]
        S = _sweep(unit[:], kept, safe)
        if S == W:
            return W
        W = S


def _sweep(Y: list[int], kept: list[tuple[int, list[int]]], safe: list[int] | None) -> list[int]:
    """Iterate ``Y[i] |= AND(Y[outs])`` (or ``OR(Y[outs]) & safe``) to the least fixpoint."""
    order = list(range(len(kept)))
    changed = True
    while changed:
        changed = False
        for p in order:
            i, outs = kept[p]
            if safe is None:
                gain = reduce(and_, (Y[o] for o in outs))
            else:
                if not safe[p]:
                    continue
                gain = reduce(or_, (Y[o] for o in outs)) & safe[p]
            new = Y[i] | gain
            if new != Y[i]:
                Y[i] = new
                changed = True
        order.reverse()  # alternate the sweep direction: both ways propagate fast
    return Y


def classify_strategies(
    G: Any,
    *,
    pair: str = "strong",
    hold: str = "strong",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
) -> Any:
    """Classify every enabled pair with closed-loop return strategies as reverses.

    This is ``rv.classify(G, reverses="strategies", ...)``. For an outcome
    ``t`` of ``(s, a)`` let ``X = {x ∈ post(s, a) | d(x, t) ≤ ε'}``; ``t``
    is undoable iff some ``x ∈ X`` (``hold="weak"``) or every ``x ∈ X``
    (``"strong"``, ``"strong-cyclic"``) is in the winning region of a
    ``hold`` return strategy to ``B(s, ε)`` (:func:`return_strategy`). A
    return of length zero counts. ``pair="strong"`` asks this of every
    outcome, ``"weak"`` of some outcome.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world.
    pair : {"strong", "weak"}
    hold : {"weak", "strong", "strong-cyclic"}
    metric, eps, eps_prime
        As for :func:`~reversibility.holds`.

    Returns
    -------
    dict or numpy.ndarray
        For a graph, ``{(s, a): bool}`` for every enabled pair, in the
        compiled order; for a :class:`~lts.CompiledLTS`, a bool array aligned
        with ``G.pairs()`` (as :func:`~reversibility.classify`).

    Notes
    -----
    With the discrete metric and finite ``ε`` the target of each source is
    ``{s}``, and a return to ``s`` from an outcome (which ``s`` reaches)
    never leaves ``s``'s strongly connected component; actions with an
    outcome outside it can never be part of a strong or strong-cyclic
    return. So the games run per component ``K`` on its ``m_K`` internal
    pairs, for all ``|K|`` targets at once as bitsets:
    ``O(r · m_K · ⌈|K| / 64⌉)`` word operations, ``r`` the number of sweeps
    (about the component's diameter; times the outer iterations for
    strong-cyclic). ``hold="weak"`` is ``O(n + m)`` by components alone.
    Worlds of many moderate components classify in linear time; one huge
    nondeterministic component costs ``O(r · m · n / 64)``. With another
    metric: one :func:`return_strategy`-style game per distinct source,
    ``O(n · k · (n + m))``.

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> G = slippery_ledge()
    >>> sorted(classify_strategies(G).items())
    [(('edge', 'back'), False), (('edge', 'wait'), True), (('safe', 'step'), False)]

    Going back is undone only weakly: from ``"safe"`` the step to the edge
    may fall instead.

    >>> classify_strategies(G, hold="weak")["edge", "back"]
    True
    >>> classify_strategies(G, pair="weak")["safe", "step"]
    True
    >>> classify_strategies(lts.compile(G)).tolist()
    [False, False, True]
    """
    d = Definition.build(
        KIND,
        pair=pair,
        hold=hold,
        metric=check_metric("metric", metric),
        eps=eps,
        eps_prime=eps_prime,
    )
    C = compiled(G)
    return answer(G, C, _classify_world(C, d, None))


def _classify_world(
    C: CompiledLTS, d: Definition, graph: nx.MultiDiGraph | None
) -> npt.NDArray[np.bool_]:
    """The strategies kind on a compiled world: a bool array aligned with ``C.pairs()``.

    Works on the arrays alone (``graph`` is not needed).

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> d = Definition.build(KIND, hold="weak")
    >>> _classify_world(lts.compile(slippery_ledge()), d, None).tolist()
    [False, True, True]
    """
    if d.discrete and not math.isinf(d.eps):
        values = _classify_by_components(C, pair=d.pair, hold=d.hold, eps_prime=d.eps_prime)
        return np.asarray(values, dtype=bool)
    game = Game(C)
    ps, _, ptr = C.pairs()
    dst = C.dst.tolist()
    solved: dict[int, npt.NDArray[np.bool_]] = {}
    values = []
    for k, s in enumerate(ps.tolist()):
        win = solved.get(s)
        if win is None:
            win = solved[s] = solve(game, ball_mask(C, s, d.metric, d.eps), d.hold)[0]
        groups = outcome_groups(C, dst[ptr[k] : ptr[k + 1]], d.metric, d.eps_prime)
        values.append(verdict(groups, win.__getitem__, d.hold, d.pair))
    return np.asarray(values, dtype=bool)


def _classify_by_components(
    C: CompiledLTS, *, pair: str, hold: str, eps_prime: float
) -> list[bool]:
    ps, _, ptr = C.pairs()
    if len(ps) == 0:
        return []
    labels = scc_labels(C)
    src, dst = C.src, C.dst
    inside = labels[src] == labels[dst]
    starts = ptr[:-1]
    wins_of: dict[int, list[int]] = {}
    local = np.zeros(C.n_states, dtype=np.int64)
    if hold != "weak":
        # Components where some outcome differs from its source but shares its
        # component: only there does a game have to be played.
        need = inside & (src != dst)
        comps = np.unique(labels[src[need]])
        order = np.argsort(labels, kind="stable")
        sorted_labels = labels[order]
        first = np.searchsorted(sorted_labels, comps, "left")
        last = np.searchsorted(sorted_labels, comps, "right")
        kept_pairs = np.flatnonzero(np.logical_and.reduceat(inside, starts))
        kept_by_comp = labels[ps[kept_pairs]]
        korder = np.argsort(kept_by_comp, kind="stable")
        kept_pairs, kept_by_comp = kept_pairs[korder], kept_by_comp[korder]
        kfirst = np.searchsorted(kept_by_comp, comps, "left")
        klast = np.searchsorted(kept_by_comp, comps, "right")
        ptr_l, dst_l, ps_l = ptr.tolist(), dst.tolist(), ps.tolist()
        for c, lo, hi, klo, khi in zip(
            comps.tolist(),
            first.tolist(),
            last.tolist(),
            kfirst.tolist(),
            klast.tolist(),
            strict=True,
        ):
            members = order[lo:hi].tolist()
            pos = {x: i for i, x in enumerate(members)}
            for x, i in pos.items():
                local[x] = i
            kept = [
                (pos[ps_l[p]], [pos[t] for t in dst_l[ptr_l[p] : ptr_l[p + 1]]])
                for p in kept_pairs[klo:khi].tolist()
            ]
            wins_of[c] = _scc_bitsets(len(members), kept, hold)
    lab = labels.tolist()
    loc = local.tolist()
    dst_l = dst.tolist()
    values = []
    for k, s in enumerate(ps.tolist()):
        outs = dst_l[ptr[k] : ptr[k + 1]]
        groups = [[t] for t in outs] if not math.isinf(eps_prime) else [outs] * len(outs)
        ls = lab[s]
        if hold == "weak":
            won = [lab[x] == ls for x in outs]
        else:
            bits = wins_of.get(ls)
            won = [
                x == s or (bits is not None and lab[x] == ls and bool((bits[loc[x]] >> loc[s]) & 1))
                for x in outs
            ]
        result = dict(zip(outs, won, strict=True))
        values.append(verdict(groups, result.__getitem__, hold, pair))
    return values


def is_reversible_by_strategies(
    G: nx.MultiDiGraph,
    s: Hashable,
    a: Hashable,
    *,
    pair: str = "strong",
    hold: str = "strong",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
) -> bool:
    """Whether one pair is reversible with return strategies as reverses.

    This is ``rv.is_reversible(G, s, a, reverses="strategies", ...)`` with the
    meaning of :func:`classify_strategies`. A pair whose action is not
    enabled is not reversible.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        The world; of a graph only the part reachable from ``s`` is read.
    s, a : hashable
        The pair.
    pair, hold, metric, eps, eps_prime
        As for :func:`classify_strategies`.

    Returns
    -------
    bool
        Whether the pair is reversible with return strategies.

    Raises
    ------
    LtsError
        If ``s`` is not a state of ``G``.

    Notes
    -----
    One game to ``B(s, ε)``: ``O(n + m)``, or ``O(k · (n + m))`` for
    strong-cyclic.

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> G = slippery_ledge()
    >>> [is_reversible_by_strategies(G, "safe", "step", pair=p) for p in ("strong", "weak")]
    [False, True]
    """
    d = Definition.build(
        KIND,
        pair=pair,
        hold=hold,
        metric=check_metric("metric", metric),
        eps=eps,
        eps_prime=eps_prime,
    )
    return _answer_pair(G, s, a, d)


def _answer_pair(G: Any, s: Any, a: Any, d: Definition) -> bool:
    """The strategies kind on one pair, over the part of ``G`` reachable from ``s``.

    Examples
    --------
    >>> from lts.examples import slippery_ledge
    >>> _answer_pair(slippery_ledge(), "safe", "step", Definition.build(KIND, pair="weak"))
    True
    """
    C, i, outs = pair_outcomes(G, s, a)
    if not outs:
        return False
    win = solve(Game(C), ball_mask(C, i, d.metric, d.eps), d.hold)[0]
    groups = outcome_groups(C, outs, d.metric, d.eps_prime)
    return verdict(groups, win.__getitem__, d.hold, d.pair)


#: The strategies kind of reverse (:mod:`reversibility.kinds`).
KIND = Kind(
    name="strategies",
    holds=GUARANTEES,
    length="none",
    no_length="return strategies take no length bound",
    classify=_classify_world,
    answer=_answer_pair,
)
