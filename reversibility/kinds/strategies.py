"""The strategies kind of reverse: closed-loop return strategies (SPEC §2.4, §2.7).

For an outcome ``t`` of ``(s, a)`` let ``X = {x ∈ post(s, a) | d(x, t) ≤ ε'}``;
``t`` is undoable iff some ``x ∈ X`` (``hold="weak"``) or every ``x ∈ X``
(``"strong"``, ``"strong-cyclic"``) wins the ``hold`` return game to
``B(s, ε)`` (:func:`~reversibility.return_strategy`). A return of length zero
counts. ``pair="strong"`` asks this of every outcome, ``"weak"`` of some.

With the discrete metric and finite ``ε`` the target of each source is
``{s}``, and a whole world is classified without one game per source:

* ``hold="weak"``: an outcome wins iff it shares ``s``'s strongly connected
  component (as for sequences), ``O(n + m)``;
* ``hold="strong-cyclic"`` with every outcome asked (``pair="strong"``, or
  ``ε' = inf``): the pair is reversible iff it belongs to an end component
  of the world (if every outcome returns with probability 1 under some
  policy, playing ``a`` at ``s`` and that policy elsewhere keeps a closed
  recurrent set through ``s``; conversely inside an end component every
  state reaches every other with probability 1), so one maximal end
  component decomposition answers every pair
  (``probability._fixpoints.end_components``);
* otherwise the games run per component ``K`` on its internal pairs, for
  all its targets at once as bitsets (``O(r · m_K · ⌈|K| / 64⌉)`` word
  operations for ``r`` sweeps). For ``hold="strong"`` only targets with a
  *deterministic entrance* (a pair ``(x, b)``, ``x ≠ s``, whose only
  outcome is ``s``) can be reached back at all — without one the first
  step of the attractor is empty — so only their bits are played, and a
  world with none (every move may slip) needs no component at all.

With another metric, one game per distinct source
(``probability._fixpoints.solve``): ``O(n · k · (n + m))``.

This module is one kind of the dispatch (:mod:`reversibility.kinds`): it
implements the two entry points of :class:`~reversibility.definition.Kind`
and nothing else.
"""

from __future__ import annotations

import math
from functools import reduce
from operator import and_, or_
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS
from reversibility._kernels import (
    ball_mask,
    outcome_groups,
    pair_outcomes,
    pair_verdicts,
    ranges,
    same_component,
    scc_labels,
    verdict,
)
from reversibility.definition import GUARANTEES, Definition, Kind
from reversibility.probability._arrays import world_arrays
from reversibility.probability._fixpoints import end_components, solve

__all__ = ["KIND"]

BoolArray = npt.NDArray[np.bool_]


def _classify_world(C: CompiledLTS, d: Definition, graph: nx.MultiDiGraph | None) -> BoolArray:
    """The strategies kind on a compiled world: a bool array aligned with ``C.pairs()``.

    Works on the arrays alone (``graph`` is not needed).

    Examples
    --------
    >>> import lts
    >>> from lts.examples import slippery_ledge
    >>> d = Definition.build(KIND, hold="weak")
    >>> _classify_world(lts.compile(slippery_ledge()), d, None).tolist()
    [False, True, True]
    """
    if C.n_transitions == 0:
        return np.zeros(0, dtype=bool)
    if d.discrete and not math.isinf(d.eps):
        return pair_verdicts(
            C, _outcomes_won(C, d), hold=d.hold, pair=d.pair, eps_prime=d.eps_prime
        )
    mdp = world_arrays(C)
    ps, _, ptr = C.pairs()
    dst = C.dst.tolist()
    solved: dict[int, BoolArray] = {}
    values = []
    # With ε = inf every ball is every state: one game serves every source.
    same = math.isinf(d.eps)
    for k, s in enumerate(ps.tolist()):
        key = -1 if same else s
        win = solved.get(key)
        if win is None:
            win = solved[key] = solve(mdp, ball_mask(C, s, d.metric, d.eps), d.hold)[0]
        groups = outcome_groups(C, dst[ptr[k] : ptr[k + 1]], d.metric, d.eps_prime)
        values.append(verdict(groups, win.__getitem__, d.hold, d.pair))
    return np.asarray(values, dtype=bool)


def _outcomes_won(C: CompiledLTS, d: Definition) -> BoolArray:
    """Per transition ``(s, a, x)``: does ``x`` win the ``d.hold`` game back to ``{s}``?

    (Where every outcome is asked of a strong-cyclic return, whether the
    pair's outcomes all do, which is the same verdict.)
    """
    if d.hold == "weak":
        return same_component(C)
    home = C.dst == C.src
    if d.hold == "strong-cyclic" and (d.pair == "strong" or math.isinf(d.eps_prime)):
        mdp = world_arrays(C)
        internal = end_components(mdp, np.ones(C.n_states, dtype=bool))[1]
        return np.asarray(internal[mdp.pair_of_edge])
    ps, _, ptr = C.pairs()
    labels = scc_labels(C)
    inside = labels[C.src] == labels[C.dst]
    kept = np.logical_and.reduceat(inside, ptr[:-1])  # pairs staying in their component
    if d.hold == "strong":
        # Only a target with a deterministic entrance from another state of
        # its component can be returned to from elsewhere (see the module notes).
        single = kept & (np.diff(ptr) == 1)
        entry = C.dst[ptr[:-1][single]]
        entry = entry[entry != ps[single]]
        targets = np.zeros(C.n_states, dtype=bool)
        targets[entry] = True
    else:
        targets = np.ones(C.n_states, dtype=bool)
    # Components where some target is reached by an outcome other than itself.
    need = inside & ~home & targets[C.src]
    if not need.any():
        return home
    return home | _component_games(C, labels, kept, targets, np.unique(labels[C.src[need]]), d)


def _component_games(
    C: CompiledLTS,
    labels: npt.NDArray[np.int32],
    kept: BoolArray,
    targets: BoolArray,
    comps: npt.NDArray[np.int32],
    d: Definition,
) -> BoolArray:
    """The games of the components ``comps``, all targets at once: who wins, per transition.

    Python lists are made for one component at a time (its games and
    bitsets), never for the whole world.
    """
    ps, _, ptr = C.pairs()
    won = np.zeros(C.n_transitions, dtype=bool)
    order = np.argsort(labels, kind="stable")
    sorted_labels = labels[order]
    first = np.searchsorted(sorted_labels, comps, "left")
    last = np.searchsorted(sorted_labels, comps, "right")
    kept_pairs = np.flatnonzero(kept)
    kept_by_comp = labels[ps[kept_pairs]]
    korder = np.argsort(kept_by_comp, kind="stable")
    kept_pairs, kept_by_comp = kept_pairs[korder], kept_by_comp[korder]
    kfirst = np.searchsorted(kept_by_comp, comps, "left")
    klast = np.searchsorted(kept_by_comp, comps, "right")
    local = np.full(C.n_states, -1, dtype=np.int64)  # a state's place in its component
    out_ptr, dst = C.out_ptr, C.dst
    for lo, hi, klo, khi in zip(
        first.tolist(), last.tolist(), kfirst.tolist(), klast.tolist(), strict=True
    ):
        members = order[lo:hi]
        local[members] = np.arange(len(members))
        aim = targets[members]
        bit = np.cumsum(aim) - 1  # the bit of each target, in member order
        unit = [1 << b if t else 0 for b, t in zip(bit.tolist(), aim.tolist(), strict=True)]
        pairs = kept_pairs[klo:khi]
        # Kept pairs stay in the component: every outcome has a local index.
        outs = local[dst[ranges(ptr[pairs], ptr[pairs + 1])]].tolist()
        ends = np.cumsum(ptr[pairs + 1] - ptr[pairs])
        begins = ends - (ptr[pairs + 1] - ptr[pairs])
        games = [
            (i, outs[c0:c1])
            for i, c0, c1 in zip(
                local[ps[pairs]].tolist(), begins.tolist(), ends.tolist(), strict=True
            )
        ]
        wins = _bitsets(unit, games, d.hold)
        # The transitions of the component's targets: does outcome x win back to s?
        sources = members[aim]
        edges = ranges(out_ptr[sources], out_ptr[sources + 1])
        if len(edges):
            owner = np.repeat(bit[aim], out_ptr[sources + 1] - out_ptr[sources]).tolist()
            x = dst[edges]
            at = np.where(labels[x] == labels[members[0]], local[x], -1).tolist()
            won[edges] = [
                i >= 0 and bool((wins[i] >> b) & 1) for i, b in zip(at, owner, strict=True)
            ]
        local[members] = -1
    return won


def _bitsets(unit: list[int], games: list[tuple[int, list[int]]], hold: str) -> list[int]:
    """Per local state of one component, the bitset of the targets it returns to.

    Bit ``j`` of the result for local state ``i`` says whether ``i`` wins the
    ``hold`` game to the target of bit ``j`` (``unit[i]`` is that target's
    own bit, or ``0`` for a state that is no target); all targets at once,
    by Gauss–Seidel sweeps of the fixpoint over Python integers.
    """
    if hold == "strong":
        return _sweep(unit[:], games, None)
    full = reduce(or_, unit, 0)
    W = [full] * len(unit)
    while True:
        safe = [reduce(and_, (W[o] for o in outs)) for _, outs in games]
        S = _sweep(unit[:], games, safe)
        if S == W:
            return W
        W = S


def _sweep(Y: list[int], games: list[tuple[int, list[int]]], safe: list[int] | None) -> list[int]:
    """Iterate ``Y[i] |= AND(Y[outs])`` (or ``OR(Y[outs]) & safe``) to the least fixpoint."""
    order = list(range(len(games)))
    changed = True
    while changed:
        changed = False
        for p in order:
            i, outs = games[p]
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
    win = solve(world_arrays(C), ball_mask(C, i, d.metric, d.eps), d.hold)[0]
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
