"""Tests of reversibility.returns: return strategies and classification over strategies.

Every guarantee is checked against a second computation written here, on
purpose naive and independent of the library: reachability by iterated
expansion (weak), the iterated attractor with its layers (strong), and
probability-one reachability by value iteration under uniform outcome
probabilities (strong-cyclic). Policies are checked by simulation.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.examples import pushing_corridor, slippery_ledge, sokoban
from lts.metrics import manhattan
from lts.strategies import vector_worlds, worlds
from reversibility.errors import OptionError

GUARANTEES = ("weak", "strong", "strong-cyclic")

# --------------------------------------------------------------------------- references


@functools.lru_cache(maxsize=16)  # keyed by the graph object; the tests never mutate one
def successors(G: Any) -> dict[Any, dict[Any, set[Any]]]:
    """``{s: {a: post(s, a)}}`` built from the transitions alone."""
    table: dict[Any, dict[Any, set[Any]]] = {s: {} for s in G.nodes}
    for s, a, t in lts.transitions(G):
        table[s].setdefault(a, set()).add(t)
    return table


def ref_weak(G: Any, targets: Iterable[Any]) -> set[Any]:
    """EF targets: grow the set until no state has an action with an outcome in it."""
    succ = successors(G)
    Y = set(targets)
    grown = True
    while grown:
        grown = False
        for x, acts in succ.items():
            if x not in Y and any(outs & Y for outs in acts.values()):
                Y.add(x)
                grown = True
    return Y


def ref_strong(G: Any, targets: Iterable[Any]) -> tuple[set[Any], dict[Any, int]]:
    """The iterated attractor, layer by layer; the layer is the worst-case rank."""
    succ = successors(G)
    Y = set(targets)
    rank = dict.fromkeys(Y, 0)
    layer = 0
    while True:
        layer += 1
        new = {
            x
            for x, acts in succ.items()
            if x not in Y and any(outs and outs <= Y for outs in acts.values())
        }
        if not new:
            return Y, rank
        for x in new:
            rank[x] = layer
        Y |= new


def ref_strong_cyclic_many(G: Any, target_sets: list[set[Any]]) -> list[set[Any]]:
    """Probability-one reachability by value iteration, uniform outcome probabilities.

    One column of values per target set, iterated together until the values
    stop changing; a state wins when its value is 1 (up to ``1e-6``; the
    values of losing states in the worlds tested stay below ``0.9999``).
    """
    states = list(G.nodes)
    index = {s: i for i, s in enumerate(states)}
    if not target_sets:
        return []
    goal = np.zeros((len(states), len(target_sets)), dtype=bool)
    for j, targets in enumerate(target_sets):
        for x in targets:
            goal[index[x], j] = True
    outcomes: dict[tuple[int, Any], list[int]] = {}
    for s, a, t in lts.transitions(G):
        outcomes.setdefault((index[s], a), []).append(index[t])
    V = goal.astype(float)
    if outcomes:
        keys = list(outcomes)
        owner = np.array([i for i, _ in keys])
        counts = np.array([len(outcomes[k]) for k in keys])
        ends = np.array([t for k in keys for t in outcomes[k]])
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        for _ in range(1_000_000):
            Q = np.add.reduceat(V[ends], starts, axis=0) / counts[:, None]
            new = np.zeros_like(V)
            np.maximum.at(new, owner, Q)
            new[goal] = 1.0
            change = np.max(np.abs(new - V))
            V = new
            if change < 1e-13:
                break
    return [{states[i] for i in np.flatnonzero(V[:, j] > 1 - 1e-6)} for j in range(len(goal[0]))]


def ref_strong_cyclic(G: Any, targets: Iterable[Any]) -> set[Any]:
    return ref_strong_cyclic_many(G, [set(targets)])[0]


REFERENCE: dict[str, Callable[[Any, Iterable[Any]], set[Any]]] = {
    "weak": ref_weak,
    "strong": lambda G, T: ref_strong(G, T)[0],
    "strong-cyclic": ref_strong_cyclic,
}


def ball(G: Any, s: Any, metric: Any, eps: float) -> set[Any]:
    d = lts.metrics.discrete if metric is None else metric
    return {x for x in G.nodes if d(x, s) <= eps}


def ref_regions(G: Any, hold: str, metric: Any = None, eps: float = 0.0) -> dict[Any, set[Any]]:
    """For every state ``s``, the winning region of ``hold`` returns to ``B(s, eps)``."""
    states = list(G.nodes)
    balls = [ball(G, s, metric, eps) for s in states]
    if hold == "strong-cyclic":
        return dict(zip(states, ref_strong_cyclic_many(G, balls), strict=True))
    return {s: REFERENCE[hold](G, b) for s, b in zip(states, balls, strict=True)}


def ref_classify(
    G: Any,
    *,
    pair: str,
    hold: str,
    metric: Any = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    regions: dict[Any, set[Any]] | None = None,
) -> dict[tuple[Any, Any], bool]:
    """The definition of SPEC §2.4 with the winning regions of the references."""
    d = lts.metrics.discrete if metric is None else metric
    won = ref_regions(G, hold, metric, eps) if regions is None else regions
    result = {}
    for s, acts in successors(G).items():
        for a, outs in acts.items():
            verdicts = []
            for t in outs:
                X = [x for x in outs if d(x, t) <= eps_prime]
                if hold == "weak":
                    verdicts.append(any(x in won[s] for x in X))
                else:
                    verdicts.append(all(x in won[s] for x in X))
            result[s, a] = all(verdicts) if pair == "strong" else any(verdicts)
    return result


# --------------------------------------------------------------------------- policy checks


def check_policy(G: Any, strategy: rv.Strategy, *, seed: int = 0) -> None:
    """Simulate the policy from every winning state against the non-determinism."""
    succ = successors(G)
    targets = strategy.targets
    for x in strategy.winning:
        if x in targets:
            assert strategy.rank[x] == 0
            continue
        assert x in strategy.policy, f"winning state {x!r} has no action"
    if strategy.guarantee == "strong":
        # Every resolution: the set of states not yet home after k steps.
        for x in strategy.winning:
            current = {x} - targets
            for _ in range(strategy.rank[x]):
                nxt = set()
                for y in current:
                    outs = succ[y].get(strategy.policy[y], set())
                    assert outs, f"the policy's action blocks at {y!r}"
                    nxt |= outs
                current = nxt - targets
            assert not current, f"from {x!r} some execution is not home within its rank"
    elif strategy.guarantee == "strong-cyclic":
        # A fair random resolution returns; every outcome stays winning.
        rng = np.random.default_rng(seed)
        for x in strategy.winning:
            y, steps = x, 0
            while y not in targets:
                outs = sorted(succ[y][strategy.policy[y]], key=repr)
                assert set(outs) <= strategy.winning, f"the policy leaves the region at {y!r}"
                y = outs[rng.integers(len(outs))]
                steps += 1
                assert steps < 100_000, f"no return from {x!r} in 100000 fair steps"
    else:
        # Weak: some resolution (the one with a smaller rank) returns within the rank.
        for x in strategy.winning:
            y = x
            for _ in range(strategy.rank[x]):
                if y in targets:
                    break
                outs = succ[y][strategy.policy[y]]
                y = min(outs, key=lambda t: strategy.rank.get(t, math.inf))
            assert y in targets


# --------------------------------------------------------------------------- return_strategy


class TestReturnStrategy:
    @pytest.mark.parametrize("guarantee", GUARANTEES)
    @given(G=worlds(min_transitions=1), data=st.data())
    def test_agrees_with_the_reference_and_the_policy_works(
        self, guarantee: str, G: Any, data: st.DataObject
    ) -> None:
        targets = data.draw(st.sets(st.sampled_from(sorted(G.nodes)), min_size=1, max_size=2))
        strategy = rv.return_strategy(G, targets, guarantee=guarantee)
        assert strategy.winning == REFERENCE[guarantee](G, targets)
        assert strategy.targets == targets
        assert strategy.guarantee == guarantee
        check_policy(G, strategy)

    @given(G=worlds(min_transitions=1), data=st.data())
    def test_strong_rank_is_the_worst_case_layer(self, G: Any, data: st.DataObject) -> None:
        targets = data.draw(st.sets(st.sampled_from(sorted(G.nodes)), min_size=1, max_size=2))
        _, rank = ref_strong(G, targets)
        assert rv.return_strategy(G, targets, guarantee="strong").rank == rank

    @given(G=worlds(min_transitions=1), data=st.data())
    def test_guarantees_are_ordered(self, G: Any, data: st.DataObject) -> None:
        targets = data.draw(st.sets(st.sampled_from(sorted(G.nodes)), min_size=1, max_size=2))
        weak, strong, cyclic = (
            rv.return_strategy(G, targets, guarantee=g).winning for g in GUARANTEES
        )
        assert targets <= strong <= cyclic <= weak

    def test_loop_before_return_is_strong_cyclic_but_not_strong(self) -> None:
        G = lts.from_transitions([(0, "try", 0), (0, "try", 1), (1, "go", 2)])
        assert 0 not in rv.return_strategy(G, {2}, guarantee="strong")
        cyclic = rv.return_strategy(G, {2}, guarantee="strong-cyclic")
        assert cyclic.policy == {0: "try", 1: "go"}
        assert cyclic.rank == {2: 0, 1: 1, 0: 2}

    def test_a_single_state_is_refused_as_targets(self) -> None:
        G = pushing_corridor()
        with pytest.raises(lts.LtsError, match=r"pass \{\(0, 0, 1\)\}"):
            rv.return_strategy(G, (0, 0, 1))

    def test_unknown_target_and_guarantee(self) -> None:
        with pytest.raises(lts.LtsError, match="not a state"):
            rv.return_strategy(slippery_ledge(), {"nowhere"})
        with pytest.raises(OptionError, match="guarantee='sure'"):
            rv.return_strategy(slippery_ledge(), {"safe"}, guarantee="sure")


# --------------------------------------------------------------------------- classification


class TestClassifyStrategies:
    @pytest.mark.parametrize("hold", GUARANTEES)
    @given(G=worlds(min_transitions=1), pair=st.sampled_from(["strong", "weak"]))
    def test_agrees_with_the_reference(self, hold: str, G: Any, pair: str) -> None:
        got = rv.classify(G, reverses="strategies", pair=pair, hold=hold)
        assert got == ref_classify(G, pair=pair, hold=hold)

    @pytest.mark.parametrize("hold", GUARANTEES)
    @given(
        G=worlds(min_transitions=1),
        pair=st.sampled_from(["strong", "weak"]),
        eps_prime=st.sampled_from([0.0, math.inf]),
    )
    def test_ignoring_the_target_state(
        self, hold: str, G: Any, pair: str, eps_prime: float
    ) -> None:
        got = rv.classify(G, reverses="strategies", pair=pair, hold=hold, eps_prime=eps_prime)
        assert got == ref_classify(G, pair=pair, hold=hold, eps_prime=eps_prime)

    @pytest.mark.parametrize("hold", GUARANTEES)
    @given(
        G=vector_worlds(min_transitions=1),
        pair=st.sampled_from(["strong", "weak"]),
        eps=st.sampled_from([0.0, 1.0, 2.0]),
        eps_prime=st.sampled_from([0.0, 1.0, math.inf]),
    )
    def test_with_the_manhattan_metric(
        self, hold: str, G: Any, pair: str, eps: float, eps_prime: float
    ) -> None:
        kw = {"metric": manhattan, "eps": eps, "eps_prime": eps_prime}
        got = rv.classify(G, reverses="strategies", pair=pair, hold=hold, **kw)
        assert got == ref_classify(G, pair=pair, hold=hold, **kw)

    @given(G=worlds(min_transitions=1))
    def test_compiled_input_gives_an_array_in_pair_order(self, G: Any) -> None:
        C = lts.compile(G)
        ps, pa, _ = C.pairs()
        keys = [(C.states[s], C.actions[a]) for s, a in zip(ps, pa, strict=True)]
        for hold in GUARANTEES:
            answer = rv.classify(G, reverses="strategies", hold=hold)
            assert list(answer) == keys
            assert rv.classify(C, reverses="strategies", hold=hold).array.tolist() == list(
                answer.values()
            )

    @given(G=worlds(min_transitions=1), hold=st.sampled_from(GUARANTEES))
    def test_single_pairs_agree_with_the_bulk_answer(self, G: Any, hold: str) -> None:
        bulk = rv.classify(G, reverses="strategies", hold=hold, pair="weak")
        for (s, a), value in bulk.items():
            assert rv.is_reversible(G, s, a, reverses="strategies", hold=hold, pair="weak") == value

    def test_sokoban_level(self) -> None:
        G = sokoban()
        for hold in GUARANTEES:
            got = rv.classify(G, reverses="strategies", hold=hold)
            assert got == ref_classify(G, pair="strong", hold=hold)
            # deterministic: all three guarantees are plain reachability
            assert got == rv.classify(G, reverses="sequences", hold="weak")
        assert not all(got.values())

    @pytest.mark.parametrize("guarantee", GUARANTEES)
    def test_sokoban_return_strategies(self, guarantee: str) -> None:
        G = sokoban()
        for targets in (G.graph["goal"], {G.graph["initial"]}):
            strategy = rv.return_strategy(G, targets, guarantee=guarantee)
            assert strategy.winning == REFERENCE[guarantee](G, targets)
            assert strategy.winning != set(G.nodes)  # some pushes lose the box for good
            check_policy(G, strategy, seed=3)


# --------------------------------------------------------------------------- Gymnasium

GYM_WORLDS = {
    "FrozenLake4x4": ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}),
    "FrozenLake4x4-slippery": ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True}),
    "FrozenLake8x8": ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}),
    "FrozenLake8x8-slippery": ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}),
    "CliffWalking": ("CliffWalking-v1", {}),
    "CliffWalking-slippery": ("CliffWalkingSlippery-v1", {}),
}


def gym_world(name: str) -> Any:
    env_id, kwargs = GYM_WORLDS[name]
    env = gym.make(env_id, **kwargs)
    try:
        return lts.from_gymnasium(env)
    finally:
        env.close()


@pytest.mark.parametrize("name", sorted(GYM_WORLDS))
class TestGymnasium:
    def test_classification_agrees_with_the_references(self, name: str) -> None:
        G = gym_world(name)
        for hold in GUARANTEES:
            regions = ref_regions(G, hold)
            for pair in ("strong", "weak"):
                got = rv.classify(G, reverses="strategies", pair=pair, hold=hold)
                assert got == ref_classify(G, pair=pair, hold=hold, regions=regions), (hold, pair)

    def test_return_strategies_home_and_to_the_goal(self, name: str) -> None:
        G = gym_world(name)
        start = G.graph["initial"]
        rewarded = {t for _, t, r in G.edges(data="reward") if r is not None and r > 0}
        goals = rewarded or set(G.graph["terminal"])
        for targets in ({start}, goals):
            for guarantee in GUARANTEES:
                strategy = rv.return_strategy(G, targets, guarantee=guarantee)
                assert strategy.winning == REFERENCE[guarantee](G, targets), guarantee
                check_policy(G, strategy, seed=7)

    def test_holes_close_the_way_home(self, name: str) -> None:
        G = gym_world(name)
        start = G.graph["initial"]
        weak = rv.return_strategy(G, {start}, guarantee="weak")
        for x in G.graph["terminal"]:
            if x != start:
                assert x not in weak


# --------------------------------------------------------------------------- dispatch


class TestClassifyDispatch:
    """``rv.classify`` and ``rv.is_reversible`` with ``reverses="strategies"``."""

    @given(G=worlds(min_transitions=1), hold=st.sampled_from(GUARANTEES))
    def test_classify_and_is_reversible_answer_with_strategies(self, G: Any, hold: str) -> None:
        expected = ref_classify(G, pair="strong", hold=hold)
        assert rv.classify(G, reverses="strategies", hold=hold) == expected
        assert rv.classify(lts.compile(G), reverses="strategies", hold=hold).array.tolist() == list(
            rv.classify(G, reverses="strategies", hold=hold).values()
        )
        for (s, a), value in expected.items():
            assert rv.is_reversible(G, s, a, reverses="strategies", hold=hold) == value

    def test_strategies_take_no_length_bound(self) -> None:
        G = slippery_ledge()
        with pytest.raises(OptionError, match="return strategies take no length bound"):
            rv.classify(G, reverses="strategies", max_length=3)
        with pytest.raises(OptionError, match="return strategies take no length bound"):
            rv.is_reversible(G, "safe", "step", reverses="strategies", max_length=3)
        with pytest.raises(OptionError, match="hold='firm'"):
            rv.classify(G, reverses="strategies", hold="firm")
