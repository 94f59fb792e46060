"""Tests of reversibility.reversals: the path world, shortest and conformant reversals.

The second computations here are independent of the library: breadth-first
search on a successor table built from the transitions, and brute-force
enumeration of every action sequence up to a bound with an explicit
simulation of every execution (blocking included).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections import deque
from collections.abc import Iterable
from typing import Any

import gymnasium as gym
import networkx as nx
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.examples import door, pushing_corridor, slippery_ledge, sokoban
from lts.metrics import manhattan
from lts.strategies import vector_worlds, worlds
from reversibility.errors import OptionError

# --------------------------------------------------------------------------- references


@functools.lru_cache(maxsize=16)  # keyed by the graph object; the tests never mutate one
def successors(G: Any) -> dict[Any, dict[Any, set[Any]]]:
    table: dict[Any, dict[Any, set[Any]]] = {s: {} for s in G.nodes}
    for s, a, t in lts.transitions(G):
        table[s].setdefault(a, set()).add(t)
    return table


def distances(G: Any, source: Any) -> dict[Any, int]:
    """Breadth-first distances from ``source`` over any action."""
    succ = successors(G)
    dist = {source: 0}
    queue = deque([source])
    while queue:
        x = queue.popleft()
        for outs in succ[x].values():
            for y in outs:
                if y not in dist:
                    dist[y] = dist[x] + 1
                    queue.append(y)
    return dist


def execute(G: Any, starts: Iterable[Any], b: Iterable[Any]) -> tuple[set[Any], bool]:
    """Every execution of ``b``: the end states of the completed ones, and whether one blocks."""
    succ = successors(G)
    current = set(starts)
    blocked = False
    for a in b:
        nxt = set()
        for x in current:
            outs = succ[x].get(a)
            if outs:
                nxt |= outs
            else:
                blocked = True
        current = nxt
    return current, blocked


def sequences(G: Any, max_length: int) -> Iterable[tuple[Any, ...]]:
    acts = sorted(lts.actions(G), key=repr)
    for k in range(max_length + 1):
        yield from itertools.product(acts, repeat=k)


def conformant(G: Any, starts: Iterable[Any], goal: set[Any], b: Iterable[Any]) -> bool:
    ends, blocked = execute(G, starts, b)
    return not blocked and bool(ends) and ends <= goal


def ball(G: Any, s: Any, metric: Any, eps: float) -> set[Any]:
    d = lts.metrics.discrete if metric is None else metric
    return {x for x in G.nodes if d(x, s) <= eps}


def ref_classify(
    G: Any,
    *,
    pair: str,
    hold: str,
    metric: Any = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
    max_length: int = 3,
) -> dict[tuple[Any, Any], bool]:
    d = lts.metrics.discrete if metric is None else metric
    result = {}
    for s, acts in successors(G).items():
        goal = ball(G, s, metric, eps)
        for a, outs in acts.items():
            verdicts = []
            for t in outs:
                X = {x for x in outs if d(x, t) <= eps_prime}
                if hold == "weak":
                    verdicts.append(any(set(distances(G, x)) & goal for x in X))
                else:
                    verdicts.append(
                        any(conformant(G, X, goal, b) for b in sequences(G, max_length))
                    )
            result[s, a] = all(verdicts) if pair == "strong" else any(verdicts)
    return result


def pairs_of(G: Any) -> list[tuple[Any, Any]]:
    return sorted({(s, a) for s, a, _ in lts.transitions(G)}, key=repr)


# --------------------------------------------------------------------------- laws 9 and 10


class TestLaw9:
    """``((s, a), (s', b))`` holds weakly in ``Path G`` iff ``G`` loops through ``s`` by ``a·b``."""

    @given(G=worlds(min_transitions=1), data=st.data())
    def test_reversibilities_of_the_path_world_are_loops(self, G: Any, data: st.DataObject) -> None:
        s, a, t = data.draw(st.sampled_from(sorted(lts.transitions(G), key=repr)))
        k = 3
        P = lts.path_closure(G, k)
        loops = set(lts.loops(G, s, max_length=k + 1))
        for b in (lts.Path(b) for b in sequences(G, k) if b):
            r = rv.Reversibility(s, a, t, b)
            via_t = P.has_edge(t, s, key=b)  # the loop s -a-> t -b-> s
            assert rv.holds(G, r, strength="weak") == via_t
            # ignoring s' (eps' = inf) the reversibility is exactly a loop labelled a·b
            ignoring = rv.holds(G, r, strength="weak", eps_prime=math.inf)
            assert ignoring == (lts.Path((a, *b)) in loops)


class TestLaw10:
    """Weakly reversible over sequences iff source and outcome share a component."""

    @given(G=worlds(min_transitions=1))
    def test_components(self, G: Any) -> None:
        comp = {x: i for i, c in enumerate(nx.strongly_connected_components(G)) for x in c}
        got_strong = rv.classify(G, reverses="sequences", hold="weak", pair="strong")
        got_weak = rv.classify(G, reverses="sequences", hold="weak", pair="weak")
        for (s, a), value in got_strong.items():
            outs = lts.post(G, s, a)
            assert value == all(comp[t] == comp[s] for t in outs)
            assert got_weak[s, a] == any(comp[t] == comp[s] for t in outs)

    @given(G=worlds(min_transitions=1))
    def test_every_transition(self, G: Any) -> None:
        # For one transition (s, a, s'): some sequence b makes ((s, a), (s', b)) hold
        # weakly (b empty when s' = s) iff s' reaches s, checked by the BFS reference.
        for s, a, t in lts.transitions(G):
            reachable = s in distances(G, t)
            same = any(s in c and t in c for c in nx.strongly_connected_components(G))
            assert reachable == same
            deterministic_pair = lts.post(G, s, a) == {t}
            if deterministic_pair:
                assert rv.is_reversible(G, s, a, reverses="sequences", hold="weak") == same

    @given(G=worlds(min_transitions=1), pair=st.sampled_from(["strong", "weak"]))
    def test_agrees_with_breadth_first_search(self, G: Any, pair: str) -> None:
        assert rv.classify(G, reverses="sequences", hold="weak", pair=pair) == ref_classify(
            G, pair=pair, hold="weak"
        )

    @given(G=worlds(min_transitions=1))
    def test_compiled_input_gives_an_array_in_pair_order(self, G: Any) -> None:
        C = lts.compile(G)
        ps, pa, _ = C.pairs()
        keys = [(C.states[s], C.actions[a]) for s, a in zip(ps, pa, strict=True)]
        answer = rv.classify(G, reverses="sequences", hold="weak")
        assert list(answer) == keys
        assert rv.classify(C, reverses="sequences", hold="weak").array.tolist() == list(
            answer.values()
        )


# --------------------------------------------------------------------------- classification


class TestClassifySequences:
    @given(
        G=vector_worlds(min_transitions=1),
        pair=st.sampled_from(["strong", "weak"]),
        eps=st.sampled_from([0.0, 1.0, 3.0, math.inf]),
        eps_prime=st.sampled_from([0.0, 1.0, math.inf]),
    )
    def test_weak_with_the_manhattan_metric(
        self, G: Any, pair: str, eps: float, eps_prime: float
    ) -> None:
        kw = {"metric": manhattan, "eps": eps, "eps_prime": eps_prime}
        got = rv.classify(G, reverses="sequences", pair=pair, hold="weak", **kw)
        assert got == ref_classify(G, pair=pair, hold="weak", **kw)

    @given(
        G=worlds(min_transitions=1, max_transitions=8),
        pair=st.sampled_from(["strong", "weak"]),
        eps_prime=st.sampled_from([0.0, math.inf]),
    )
    def test_strong_is_a_bounded_conformant_search(
        self, G: Any, pair: str, eps_prime: float
    ) -> None:
        got = rv.classify(
            G, reverses="sequences", pair=pair, hold="strong", eps_prime=eps_prime, max_length=3
        )
        assert got == ref_classify(G, pair=pair, hold="strong", eps_prime=eps_prime, max_length=3)

    @given(G=vector_worlds(min_transitions=1, max_transitions=8), eps=st.sampled_from([0.0, 2.0]))
    def test_strong_with_the_manhattan_metric(self, G: Any, eps: float) -> None:
        kw = {"metric": manhattan, "eps": eps, "eps_prime": 1.0, "max_length": 2}
        got = rv.classify(G, reverses="sequences", hold="strong", **kw)
        assert got == ref_classify(G, pair="strong", hold="strong", **kw)

    @given(G=worlds(min_transitions=1), hold=st.sampled_from(["strong", "weak"]))
    def test_single_pairs_agree_with_the_bulk_answer(self, G: Any, hold: str) -> None:
        k = 2 if hold == "strong" else None
        bulk = rv.classify(G, reverses="sequences", hold=hold, max_length=k)
        for (s, a), value in bulk.items():
            assert rv.is_reversible(G, s, a, reverses="sequences", hold=hold, max_length=k) == value

    @given(G=worlds(min_transitions=1))
    def test_strong_implies_weak(self, G: Any) -> None:
        strong = rv.classify(G, reverses="sequences", hold="strong", max_length=3)
        weak = rv.classify(G, reverses="sequences", hold="weak")
        assert all(weak[p] for p, v in strong.items() if v)

    def test_strong_needs_a_bound(self) -> None:
        with pytest.raises(OptionError, match="max_length is required"):
            rv.classify(door(), reverses="sequences", hold="strong")
        with pytest.raises(OptionError, match="max_length=-1"):
            rv.classify(door(), reverses="sequences", hold="strong", max_length=-1)
        with pytest.raises(OptionError, match="hold='strong-cyclic'"):
            rv.classify(door(), reverses="sequences", hold="strong-cyclic")
        with pytest.raises(OptionError, match="max_length=3 only applies to hold='strong'"):
            rv.classify(door(), reverses="sequences", hold="weak", max_length=3)

    def test_budget_exhaustion_is_an_error_in_classification(self) -> None:
        with pytest.raises(rv.SearchBudgetExceeded, match="budget of 2 belief states") as info:
            rv.classify(
                pushing_corridor(), reverses="sequences", hold="strong", max_length=12, budget=2
            )
        assert info.value.result.status == "exhausted"

    def test_door(self) -> None:
        got = rv.classify(door(), reverses="sequences", hold="weak")
        assert got == {
            ("closed", "open"): True,
            ("closed", "break"): False,
            ("open", "close"): True,
        }

    def test_sokoban_level(self) -> None:
        G = sokoban()
        got = rv.classify(G, reverses="sequences", hold="weak")
        assert got == ref_classify(G, pair="strong", hold="weak")
        assert 0 < sum(not v for v in got.values()) < len(got)
        # deterministic: the conformant search finds the shortest way back
        strong = rv.classify(G, reverses="sequences", hold="strong", max_length=30)
        assert strong == got
        # bounded, against brute force over every sequence of length <= 2
        short = rv.classify(G, reverses="sequences", hold="strong", max_length=2)
        assert short == ref_classify(G, pair="strong", hold="strong", max_length=2)
        assert sum(short.values()) < sum(strong.values())
        start = G.graph["initial"]
        lost = 0
        for x in sorted(G.nodes):
            b = rv.shortest_reversal(G, x, start)
            d = distances(G, x).get(start)
            assert (b is None) == (d is None)
            lost += b is None
            if b is not None:
                assert len(b) == d and start in execute(G, [x], b)[0]
        assert 0 < lost < G.number_of_nodes()


# --------------------------------------------------------------------------- shortest


class TestShortestReversal:
    @given(G=worlds(min_transitions=1), data=st.data())
    def test_some_execution_returns_and_nothing_shorter_does(
        self, G: Any, data: st.DataObject
    ) -> None:
        nodes = sorted(G.nodes)
        x = data.draw(st.sampled_from(nodes))
        y = data.draw(st.sampled_from(nodes))
        b = rv.shortest_reversal(G, x, y)
        dist = distances(G, x)
        if b is None:
            assert y not in dist
        else:
            assert y in execute(G, [x], b)[0]
            assert len(b) == dist[y]
            # no shorter sequence has an execution reaching y, by brute force
            for c in sequences(G, len(b) - 1):
                assert y not in execute(G, [x], c)[0]

    @given(G=vector_worlds(min_transitions=1), data=st.data())
    def test_with_a_tolerance(self, G: Any, data: st.DataObject) -> None:
        nodes = sorted(G.nodes)
        x, y = data.draw(st.sampled_from(nodes)), data.draw(st.sampled_from(nodes))
        eps = data.draw(st.sampled_from([0.0, 1.0, 2.0]))
        goal = ball(G, y, manhattan, eps)
        b = rv.shortest_reversal(G, x, y, metric=manhattan, eps=eps)
        dist = distances(G, x)
        best = min((dist[z] for z in goal if z in dist), default=None)
        if b is None:
            assert best is None
        else:
            assert len(b) == best
            assert execute(G, [x], b)[0] & goal

    @given(G=worlds(min_transitions=1), data=st.data())
    def test_max_length(self, G: Any, data: st.DataObject) -> None:
        x, y = data.draw(st.sampled_from(sorted(G.nodes))), data.draw(st.sampled_from(sorted(G)))
        k = data.draw(st.integers(0, 3))
        b = rv.shortest_reversal(G, x, y, max_length=k)
        d = distances(G, x).get(y)
        assert (b is None) == (d is None or d > k)

    def test_pushing_corridor_detour(self) -> None:
        G = pushing_corridor()
        b = rv.shortest_reversal(G, (1, 0, 2), (0, 0, 1))
        assert b is not None and len(b) == 9
        assert lts.post(G, (1, 0, 2), b) == {(0, 0, 1)}
        assert rv.shortest_reversal(G, (0, 0, 1), (0, 0, 1)) == lts.Path()

    def test_errors(self) -> None:
        with pytest.raises(lts.LtsError, match="target 'nowhere' is not a state"):
            rv.shortest_reversal(door(), "open", "nowhere")
        with pytest.raises(OptionError, match="eps=-1"):
            rv.shortest_reversal(door(), "open", "closed", eps=-1)


# --------------------------------------------------------------------------- conformant


class TestConformantReversal:
    @given(G=worlds(min_transitions=1, max_transitions=10), data=st.data())
    def test_every_execution_returns_and_it_is_shortest(self, G: Any, data: st.DataObject) -> None:
        nodes = sorted(G.nodes)
        starts = data.draw(st.sets(st.sampled_from(nodes), min_size=1, max_size=3))
        y = data.draw(st.sampled_from(nodes))
        source: Any = frozenset(starts) if len(starts) > 1 else next(iter(starts))
        r = rv.conformant_reversal(G, source, y, max_length=3)
        lengths = [len(b) for b in sequences(G, 3) if conformant(G, starts, {y}, b)]
        if r.status == "found":
            assert r.path is not None and r
            assert conformant(G, starts, {y}, r.path)
            assert len(r.path) == min(lengths)
        else:
            assert r.status == "none" and r.path is None and not lengths
            if r.complete:  # the whole belief space was searched: none at any length
                assert not any(conformant(G, starts, {y}, b) for b in sequences(G, 5))

    @given(G=vector_worlds(min_transitions=1, max_transitions=10), data=st.data())
    def test_with_a_tolerance(self, G: Any, data: st.DataObject) -> None:
        nodes = sorted(G.nodes)
        x, y = data.draw(st.sampled_from(nodes)), data.draw(st.sampled_from(nodes))
        goal = ball(G, y, manhattan, 2.0)
        r = rv.conformant_reversal(G, x, y, max_length=3, metric=manhattan, eps=2.0)
        lengths = [len(b) for b in sequences(G, 3) if conformant(G, [x], goal, b)]
        assert r.found == bool(lengths)
        if r.found:
            assert r.path is not None and conformant(G, [x], goal, r.path)
            assert len(r.path) == min(lengths)

    def test_blocking_executions_do_not_count(self) -> None:
        # From 0, "a" reaches 1 or 2; "b" returns from 1 but is not enabled at 2.
        G = lts.from_transitions([(0, "a", 1), (0, "a", 2), (1, "b", 0), (2, "c", 0)])
        r = rv.conformant_reversal(G, frozenset({1, 2}), 0, max_length=3)
        assert r.status == "none" and r.complete
        # holds() looks at completed executions only: the path reverse "b" holds strongly
        rev = rv.Reversibility(0, "a", 1, lts.Path("b"))
        assert rv.holds(G, rev, strength="strong")

    def test_pushing_corridor(self) -> None:
        G = pushing_corridor()
        s = (0, 0, 1)
        assert not rv.classify(G)[s, "forward"]  # the one-step reverse fails
        pushed = frozenset(lts.post(G, s, "forward"))
        r = rv.conformant_reversal(G, pushed, s, max_length=12)
        assert r.status == "found" and r.path is not None and len(r.path) == 11
        assert conformant(G, pushed, {s}, r.path)
        assert not any(conformant(G, pushed, {s}, b) for b in sequences(G, 6))
        short = rv.conformant_reversal(G, pushed, s, max_length=10)
        assert short.status == "none" and not short.complete

    def test_budget(self) -> None:
        G = pushing_corridor()
        r = rv.conformant_reversal(G, (1, 0, 3), (0, 0, 1), max_length=12, budget=3)
        assert r.status == "exhausted" and r.path is None and r.explored == 3
        assert not r

    def test_errors(self) -> None:
        G = door()
        with pytest.raises(TypeError):
            rv.conformant_reversal(G, "open", "closed")  # type: ignore[call-arg]
        with pytest.raises(OptionError, match="max_length is required"):
            rv.conformant_reversal(G, "open", "closed", max_length=None)  # type: ignore[arg-type]
        with pytest.raises(OptionError, match="budget=0"):
            rv.conformant_reversal(G, "open", "closed", max_length=2, budget=0)
        with pytest.raises(lts.LtsError, match="source 'ajar' is not a state"):
            rv.conformant_reversal(G, "ajar", "closed", max_length=2)
        with pytest.raises(lts.LtsError, match="empty"):
            rv.conformant_reversal(G, frozenset(), "closed", max_length=2)

    def test_slippery_ledge_has_no_conformant_return_after_a_fall(self) -> None:
        G = slippery_ledge()
        pushed = frozenset(lts.post(G, "safe", "step"))
        assert rv.conformant_reversal(G, pushed, "safe", max_length=4).status == "none"
        assert rv.conformant_reversal(G, "edge", "safe", max_length=4).path == lts.Path(["back"])


# --------------------------------------------------------------------------- Gymnasium


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}),
        ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True}),
        ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}),
        ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}),
        ("CliffWalking-v1", {}),
    ],
)
def test_gymnasium_sequences_agree_with_breadth_first_search(
    env_id: str, kwargs: dict[str, Any]
) -> None:
    env = gym.make(env_id, **kwargs)
    try:
        G = lts.from_gymnasium(env)
    finally:
        env.close()
    for pair in ("strong", "weak"):
        assert rv.classify(G, reverses="sequences", hold="weak", pair=pair) == ref_classify(
            G, pair=pair, hold="weak"
        )
    start = G.graph["initial"]
    for x in G.nodes:
        b = rv.shortest_reversal(G, x, start)
        d = distances(G, x).get(start)
        assert (b is None) == (d is None)
        if b is not None:
            assert len(b) == d and start in execute(G, [x], b)[0]


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}),
        ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True}),
        ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}),
        ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}),
        ("CliffWalking-v1", {}),
    ],
)
def test_gymnasium_conformant_classification_agrees_with_brute_force(
    env_id: str, kwargs: dict[str, Any]
) -> None:
    G = lts.from_gymnasium(env_id, env_kwargs=kwargs)
    got = rv.classify(G, reverses="sequences", hold="strong", max_length=2)
    assert got == ref_classify(G, pair="strong", hold="strong", max_length=2)
    start = G.graph["initial"]
    for x in sorted(G.nodes)[:16]:
        r = rv.conformant_reversal(G, x, start, max_length=3)
        lengths = [len(b) for b in sequences(G, 3) if conformant(G, [x], {start}, b)]
        assert r.found == bool(lengths)
        if r.path is not None:
            assert len(r.path) == min(lengths) and conformant(G, [x], {start}, r.path)


# --------------------------------------------------------------------------- dispatch


class TestClassifyDispatch:
    """``rv.classify`` and ``rv.is_reversible`` with ``reverses="sequences"``."""

    @given(G=worlds(min_transitions=1, max_transitions=8), hold=st.sampled_from(["strong", "weak"]))
    def test_classify_and_is_reversible_answer_with_sequences(self, G: Any, hold: str) -> None:
        k = 2 if hold == "strong" else None
        expected = ref_classify(G, pair="weak", hold=hold, max_length=2)
        assert rv.classify(G, reverses="sequences", pair="weak", hold=hold, max_length=k) == (
            expected
        )
        C = lts.compile(G)
        got = rv.classify(C, reverses="sequences", pair="weak", hold=hold, max_length=k)
        assert got.array.tolist() == list(
            expected[p]
            for p in rv.classify(G, reverses="sequences", pair="weak", hold=hold, max_length=k)
        )
        for (s, a), value in expected.items():
            kw = {"pair": "weak", "hold": hold, "max_length": k}
            assert rv.is_reversible(G, s, a, reverses="sequences", **kw) == value

    def test_options(self) -> None:
        G = pushing_corridor()
        with pytest.raises(OptionError, match="max_length is required"):
            rv.classify(G, reverses="sequences")  # hold defaults to "strong"
        with pytest.raises(OptionError, match="hold='strong-cyclic'"):
            rv.is_reversible(G, (0, 0, 1), "forward", reverses="sequences", hold="strong-cyclic")
        assert rv.is_reversible(G, (0, 0, 1), "forward", reverses="sequences", max_length=11)
        assert not rv.is_reversible(G, (0, 0, 1), "forward")


class TestPathWorldLabels:
    """In a path world (``lts.path_closure``) a ``Path`` label is one action."""

    @given(G=worlds(min_transitions=1, max_transitions=6))
    def test_single_pairs_agree_with_the_bulk_answer(self, G: Any) -> None:
        P = lts.path_closure(G, 2)
        comp = {x: i for i, c in enumerate(nx.strongly_connected_components(P)) for x in c}
        seq = rv.classify(P, reverses="sequences", hold="weak")
        strat = rv.classify(P, reverses="strategies", hold="strong-cyclic")
        for (s, b), value in seq.items():
            assert isinstance(b, lts.Path)
            assert value == all(comp[t] == comp[s] for t in P.successors(s) if P.has_edge(s, t, b))
            assert rv.is_reversible(P, s, b, reverses="sequences", hold="weak") == value
            assert (
                rv.is_reversible(P, s, b, reverses="strategies", hold="strong-cyclic")
                == strat[s, b]
            )
