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

:func:`return_strategy` computes the winning region, a policy and a rank,
by the fixpoints of ``probability._fixpoints`` on the world's
arrays. Classifying every pair with return strategies as reverses is the
strategies kind, ``classify(G, reverses="strategies")``
(:mod:`reversibility.kinds.strategies`).
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import networkx as nx
import numpy as np

import lts
from lts.compiled import CompiledLTS
from reversibility._kernels import check_targets, coreachable_world, state_mask
from reversibility.definition import GUARANTEES, check_hold
from reversibility.errors import check_option
from reversibility.probability._arrays import world_arrays
from reversibility.probability._fixpoints import solve
from reversibility.views import StateMapping

__all__ = ["GUARANTEES", "Strategy", "return_strategy"]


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
            if not isinstance(value, MappingProxyType | StateMapping):
                object.__setattr__(self, name, MappingProxyType(dict(value)))

    def __contains__(self, x: object) -> bool:
        return x in self.winning

    def __repr__(self) -> str:
        return (
            f"Strategy(guarantee={self.guarantee!r}, targets={len(self.targets)}, "
            f"winning={len(self.winning)})"
        )


def return_strategy(
    G: nx.MultiDiGraph | CompiledLTS,
    targets: Iterable[Hashable],
    *,
    hold: str | None = None,
    guarantee: str | None = None,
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
    hold : {"strong", "weak", "strong-cyclic"}
        The guarantee (default ``"strong"``; see the module docstring): some
        resolution returns (``EF``), every resolution returns in bounded time
        (``AF``), or every resolution keeps a return possible, so a fair world
        returns with probability 1.
    guarantee : {"strong", "weak", "strong-cyclic"}
        The same option under the name SPEC §2.7 gives it; give at most one
        of ``hold`` and ``guarantee``.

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
        On an unknown guarantee (an :class:`~reversibility.errors.OptionTypeError`
        when both ``hold`` and ``guarantee`` are given).

    See Also
    --------
    shortest_reversal : An open-loop sequence with some execution that returns.
    conformant_reversal : One open-loop sequence every execution of which returns.

    Notes
    -----
    ``"weak"`` and ``"strong"``: ``O(n + m)`` (a backward breadth-first
    search; for ``"strong"`` with a counter of unsettled outcomes per pair,
    the classical attractor, level by level on arrays). ``"strong-cyclic"``:
    ``O(k · (n + m))`` where ``k ≤ n`` is the number of outer iterations of
    the greatest fixpoint (small in practice: states left without a pair
    that stays are peeled off between them), for the ``n`` states and ``m``
    transitions that can reach a target (the rest of a graph is never read;
    a compiled world is solved whole, in scipy's breadth-first search).
    The policy is memoryless and deterministic; ``policy`` and ``rank``
    are read-only mappings over arrays, built without a Python object per
    state.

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
    >>> s = rv.return_strategy(G, {"safe"}, hold="strong")
    >>> sorted(s.winning), s.policy["edge"]
    (['edge', 'safe'], 'back')

    A world that may loop before it returns is strong-cyclic, not strong:

    >>> H = lts.from_transitions([(0, "try", 0), (0, "try", 1), (1, "go", 2)])
    >>> [sorted(rv.return_strategy(H, {2}, hold=h).winning)
    ...  for h in ("weak", "strong", "strong-cyclic")]
    [[0, 1, 2], [1, 2], [0, 1, 2]]
    >>> H.add_edge(1, 3, key="go")
    'go'
    >>> [sorted(rv.return_strategy(H, {2}, guarantee=g).winning)  # SPEC §2.7's name
    ...  for g in ("weak", "strong", "strong-cyclic")]
    [[0, 1, 2], [2], [2]]
    """
    if not isinstance(G, CompiledLTS):
        lts.check_world(G)
    given = check_hold(hold, alias="guarantee", value=guarantee)
    h = check_option("guarantee" if guarantee is not None else "hold", given, GUARANTEES)
    goal = check_targets(G, targets)
    # Only states that reach a target can win: the rest is never compiled.
    C = G if isinstance(G, CompiledLTS) else coreachable_world(G, goal)
    mdp = world_arrays(C)
    win, rank, choice = solve(mdp, state_mask(C, goal), h)
    winners = np.flatnonzero(win)
    chosen = winners[choice[winners] >= 0]
    st = C.states
    return Strategy(
        guarantee=h,
        targets=goal,
        winning=frozenset(map(st.__getitem__, winners.tolist())),
        policy=StateMapping(st, mdp.pa[choice[chosen]], where=chosen, labels=C.actions),
        rank=StateMapping(st, rank[winners], where=winners),
    )
