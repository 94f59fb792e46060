"""rv.check on compiled worlds: the same report as the graph, shortest witnesses, the attributes.

The graph path and the compiled path of :func:`reversibility.check` share one
engine on arrays; these tests hold it to the graph result (every
definition, bounded explorations, drawn worlds), to an independent
breadth-first search written here, and to ``classify`` on the whole world.
They also pin what ``G.graph["initial"]`` and ``G.graph["frontier"]`` may be
(issue 27, item 12) and that a report builds no tuple of pairs until one is
read.
"""

from __future__ import annotations

import math
import tracemalloc
from collections import deque
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.examples import door, pushing_corridor, slippery_ledge
from lts.strategies import worlds
from reversibility._kernels import forward_search, reach_mask, restrict
from reversibility.checking import initial_states
from reversibility.examples import counter, lava_grid, migrations, sliding_puzzle
from tests.reversibility.test_check import DEFINITIONS, systems

#: Every definition of the truncation tests, and the probability kind.
ALL_DEFINITIONS = [*DEFINITIONS, {"reverses": "probability", "threshold": 0.5}]


def same_report(a: rv.CheckReport, b: rv.CheckReport) -> None:
    """Two reports say the same: verdicts in order, sets, sizes, witnesses, text."""
    assert a.reversible == b.reversible
    assert a.irreversible == b.irreversible
    assert a.unknown == b.unknown
    assert a.initial == b.initial
    assert a.frontier == b.frontier
    assert (a.n_states, a.n_transitions) == (b.n_states, b.n_transitions)
    assert a.summary() == b.summary()
    assert str(a) == str(b)
    assert a.to_dict() == b.to_dict()
    for s, x in a.reversible + a.irreversible + a.unknown:
        assert a.verdict(s, x) == b.verdict(s, x)
        assert a.witness(s, x) == b.witness(s, x)
        assert a.start(s) == b.start(s)
        assert a.format_witness(s, x) == b.format_witness(s, x)


def bfs(G: nx.MultiDiGraph, starts: Any) -> dict[Any, int]:
    """Breadth-first distances from ``starts``, written without the library."""
    dist = dict.fromkeys(starts, 0)
    queue = deque(dist)
    while queue:
        u = queue.popleft()
        for v in G.succ[u]:
            if v not in dist:
                dist[v] = dist[u] + 1
                queue.append(v)
    return dist


def with_probabilities(G: nx.MultiDiGraph) -> nx.MultiDiGraph:
    """``G`` with every outcome of a pair equally likely."""
    H = G.copy()
    for s in H:
        outs: dict[Any, list[Any]] = {}
        for t, keys in H.succ[s].items():
            for a in keys:
                outs.setdefault(a, []).append(t)
        for a, ts in outs.items():
            for t in ts:
                H.edges[s, t, a]["prob"] = 1.0 / len(ts)
    return H


def random_compiled(m: int, seed: int, *, integer_labels: bool) -> lts.CompiledLTS:
    """About ``m`` transitions, a part of them out of reach of state 0, some nondeterminism."""
    rng = np.random.default_rng(seed)
    n = max(m // 3, 2)
    src = rng.integers(0, n, m)
    dst = rng.integers(0, n, m)
    # States of the upper half never lead down: the lower half cannot reach them.
    low = src < n // 2
    dst[low] = dst[low] % max(n // 2, 1)
    act = rng.integers(0, 3, m)
    states = range(n) if integer_labels else [f"s{i}" for i in range(n)]
    return lts.CompiledLTS.from_arrays(
        n, src, act, dst, states=states, actions=["a", "b", "c"], graph={"initial": states[0]}
    )


class TestTheCompiledPathEqualsTheGraphPath:
    @pytest.mark.parametrize("options", ALL_DEFINITIONS, ids=str)
    @pytest.mark.parametrize("bound", [{}, {"max_depth": 3}, {"max_states": 5}], ids=str)
    @pytest.mark.parametrize("name", ["counter", "migrations", "sliding_puzzle"])
    def test_example_systems(
        self, name: str, bound: dict[str, int], options: dict[str, Any]
    ) -> None:
        start, successors = {
            "counter": lambda: counter(6),
            "migrations": lambda: migrations(3),
            "sliding_puzzle": lambda: sliding_puzzle(2, 2),
        }[name]()
        G = lts.explore(start, successors, **bound)
        if options["reverses"] == "probability":
            G = with_probabilities(G)
        same_report(rv.check(G, **options), rv.check(lts.compile(G), **options))

    @pytest.mark.parametrize("world", [door, slippery_ledge, pushing_corridor])
    @pytest.mark.parametrize("initial", [None, "every"])
    def test_shipped_worlds(self, world: Any, initial: str | None) -> None:
        G = world()
        if initial == "every":
            del G.graph["initial"]
        for options in DEFINITIONS[:9]:
            same_report(rv.check(G, **options), rv.check(lts.compile(G), **options))

    @given(worlds(max_transitions=14), st.data(), st.sampled_from(DEFINITIONS))
    def test_drawn_worlds_and_initial_states(
        self, G: nx.MultiDiGraph, data: Any, options: dict[str, Any]
    ) -> None:
        starts = data.draw(st.sets(st.sampled_from(sorted(G)), max_size=2)) if G else set()
        C = lts.compile(G)
        same_report(rv.check(G, initial=starts, **options), rv.check(C, initial=starts, **options))

    @given(systems(), st.sampled_from(DEFINITIONS), st.integers(0, 4))
    def test_drawn_bounded_explorations(
        self, table: dict[int, list[tuple[str, int]]], options: dict[str, Any], depth: int
    ) -> None:
        G = lts.explore(0, table.__getitem__, max_depth=depth)
        same_report(rv.check(G, **options), rv.check(lts.compile(G), **options))

    def test_the_lava_grid_with_a_bound(self) -> None:
        env, successors, key = lava_grid()
        G = lts.explore(env, successors, key=key, max_depth=3)
        options = {"reverses": "sequences", "hold": "weak"}
        same_report(rv.check(G, **options), rv.check(lts.compile(G), **options))


class TestAnExploredWorld:
    """Issue 23, criterion 5: an explored world checks the same as a graph and compiled."""

    @pytest.mark.parametrize("options", ALL_DEFINITIONS[:9], ids=str)
    @pytest.mark.parametrize("bound", [{}, {"max_depth": 2}, {"max_states": 7}], ids=str)
    def test_the_compiled_world_of_an_exploration(
        self, bound: dict[str, int], options: dict[str, Any]
    ) -> None:
        start, successors = migrations(4)
        G = lts.explore(start, successors, **bound)
        C = lts.compile(G)  # keeps G.graph: the initial states and the frontier
        assert C.graph["initial"] == G.graph["initial"]
        assert C.graph["frontier"] == G.graph["frontier"]
        same_report(rv.check(G, **options), rv.check(C, **options))

    @given(systems(), st.sampled_from(DEFINITIONS), st.integers(1, 6))
    def test_drawn_systems_bounded_by_states(
        self, table: dict[int, list[tuple[str, int]]], options: dict[str, Any], most: int
    ) -> None:
        G = lts.explore(0, table.__getitem__, max_states=most)
        same_report(rv.check(G, **options), rv.check(lts.compile(G), **options))


class TestShortestWitnessesOnArrays:
    @pytest.mark.parametrize("integer_labels", [True, False])
    @pytest.mark.parametrize("seed", range(4))
    def test_against_an_independent_search_and_classify(
        self, seed: int, integer_labels: bool
    ) -> None:
        C = random_compiled(600, seed, integer_labels=integer_labels)
        G = C.to_graph()
        start = C.states[0]
        dist = bfs(G, [start])
        for options in DEFINITIONS[:9]:
            report = rv.check(C, **options)
            whole = rv.classify(C, **options)
            reachable = {p: ok for p, ok in whole.items() if p[0] in dist}
            assert report.n_states == len(dist) < C.n_states
            assert set(report.reversible) == {p for p, ok in reachable.items() if ok}
            assert set(report.irreversible) == {p for p, ok in reachable.items() if not ok}
            assert len(report.reversible) + len(report.irreversible) == len(reachable)
            for s, a in report.reversible + report.irreversible:
                w = report.witness(s, a)
                assert len(w) == dist[s] + 1
                assert report.start(s) == start
                assert s in lts.post_sequence(G, [start], w[:-1])
                assert w[-1] == a and lts.post(G, s, a)

    def test_the_report_lists_states_in_breadth_first_order(self) -> None:
        C = random_compiled(2000, 7, integer_labels=True)
        report = rv.check(C, pair="weak", hold="weak")
        dist = bfs(C.to_graph(), [0])
        for pairs in (report.reversible, report.irreversible):
            seen = [dist[s] for s, _ in pairs]
            assert seen == sorted(seen)

    @given(worlds(max_transitions=20), st.data())
    @settings(max_examples=60)
    def test_forward_search_is_a_breadth_first_search(self, G: nx.MultiDiGraph, data: Any) -> None:
        if not G:
            return
        C = lts.compile(G)
        starts = data.draw(st.sets(st.integers(0, C.n_states - 1), min_size=1, max_size=3))
        found = forward_search(C, sorted(starts))
        dist = bfs(G, [C.states[i] for i in starts])
        assert sorted(found.order.tolist()) == sorted(C.state_index(x) for x in dist)
        assert found.order[: len(starts)].tolist() == sorted(starts)
        depth = {int(x): 0 for x in starts}
        for x in found.order.tolist():
            u = int(found.parent[x])
            if x in starts:
                assert u == -1 and found.action[x] == -1
                continue
            depth[x] = depth[u] + 1  # the parent came earlier in the order
            a = int(found.action[x])
            assert x in C.post(u, a).tolist()
            assert depth[x] == dist[C.states[x]]
        levels = [depth[x] for x in found.order.tolist()]
        assert levels == sorted(levels)

    @given(worlds(max_transitions=20), st.data())
    @settings(max_examples=60)
    def test_restrict_and_reach_mask(self, G: nx.MultiDiGraph, data: Any) -> None:
        if not G:
            return
        C = lts.compile(G)
        keep = np.array(
            data.draw(st.lists(st.booleans(), min_size=C.n_states, max_size=C.n_states))
        )
        H = restrict(C, keep)
        kept = [C.states[i] for i in np.flatnonzero(keep).tolist()]
        assert list(H.states) == kept
        expected = {(u, a, v) for u, v, a in G.edges(keys=True) if u in kept and v in kept}
        got = {
            (H.states[s], H.actions[a], H.states[t])
            for s, a, t in zip(H.src, H.act, H.dst, strict=True)
        }
        assert got == expected
        goal = keep
        reaching = {x for x in G if any(nx.has_path(G, x, y) for y in kept)}
        mask = reach_mask(C, goal)
        assert {C.states[i] for i in np.flatnonzero(mask).tolist()} == reaching
        assert (goal == keep).all(), "the goal mask is not changed"


class TestTheAttributes:
    """Issue 27, item 12: ``graph["frontier"]`` and ``graph["initial"]`` of a wrong kind."""

    @pytest.fixture(params=["graph", "compiled"])
    def world(self, request: pytest.FixtureRequest) -> Any:
        G = door()
        return G if request.param == "graph" else lts.compile(G)

    def test_a_number_as_frontier_is_a_type_error(self, world: Any) -> None:
        world.graph["frontier"] = 5
        with pytest.raises(lts.LtsTypeError, match=r"graph\['frontier'\] = 5 must be a collection"):
            rv.check(world)

    def test_a_string_as_frontier_is_a_type_error_not_its_characters(self, world: Any) -> None:
        world.graph["frontier"] = "closed"
        with pytest.raises(
            lts.LtsTypeError, match=r"graph\['frontier'\].*frozenset\(\{'closed'\}\)"
        ):
            rv.check(world)

    def test_a_frontier_of_non_states_names_the_attribute(self, world: Any) -> None:
        world.graph["frontier"] = ["nowhere", "open"]
        with pytest.raises(lts.LtsError, match=r"graph\['frontier'\] holds 'nowhere'") as info:
            rv.check(world)
        assert not isinstance(info.value, TypeError)
        world.graph["frontier"] = [["open"]]
        with pytest.raises(lts.LtsTypeError, match=r"graph\['frontier'\] holds \['open'\]"):
            rv.check(world)

    def test_a_frontier_of_states_is_read(self, world: Any) -> None:
        world.graph["frontier"] = ["broken"]
        report = rv.check(world, reverses="sequences", hold="weak")
        assert report.frontier == {"broken"}
        assert report.unknown == [("closed", "break")]
        world.graph["frontier"] = None
        assert rv.check(world).frontier == frozenset()

    def test_initial_states_of_a_wrong_kind(self, world: Any) -> None:
        world.graph["initial"] = ["nowhere"]
        with pytest.raises(lts.LtsError, match=r"graph\['initial'\] holds 'nowhere'"):
            rv.check(world)
        world.graph["initial"] = 5
        with pytest.raises(lts.LtsError, match=r"graph\['initial'\] = 5 is not a state") as info:
            rv.check(world)
        assert not isinstance(info.value, TypeError)
        world.graph["initial"] = {"open": 1}
        with pytest.raises(lts.LtsTypeError, match=r"graph\['initial'\] = \{'open': 1\}"):
            rv.check(world)
        with pytest.raises(lts.LtsTypeError, match=r"graph\['initial'\]"):
            initial_states(world)
        with pytest.raises(lts.LtsError, match="initial= holds 'nowhere'"):
            rv.check(world, initial=["nowhere"])

    def test_integer_codes_held_in_arrays(self) -> None:
        # 0 -0-> 1 -0-> {0, 2}, 0 -1-> 5 (a dead end); 3 -0-> 4 is out of reach.
        C = lts.CompiledLTS.from_arrays(
            6, [0, 1, 1, 3, 0], [0, 0, 0, 0, 1], [1, 0, 2, 4, 5], graph={"initial": np.array([0])}
        )
        C.graph["frontier"] = np.array([4, 2])
        report = rv.check(C, reverses="sequences", hold="weak")
        assert report.initial == {0} and report.frontier == {2}
        assert report.reversible == [(0, 0)]
        assert report.irreversible == [(0, 1)]
        assert report.unknown == [(1, 0)]
        C.graph["frontier"] = np.array([9])
        with pytest.raises(lts.LtsError, match=r"C.graph\['frontier'\] holds 9"):
            rv.check(C)


class TestTheReportKeepsArrays:
    def test_no_tuple_of_pairs_until_one_is_read(self) -> None:
        C = random_compiled(150_000, 3, integer_labels=True)
        report = rv.check(C)
        H = report.world
        s, a = H.states[int(H.pairs().src[-1])], H.actions[int(H.pairs().act[-1])]
        tracemalloc.start()
        try:
            report.summary(), repr(report), bool(report), report.verdict(s, a)
            report.witness(s, a), report.trace(s), str(report)
            small, _ = tracemalloc.get_traced_memory()
            report.irreversible  # noqa: B018
            large, _ = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        pairs = len(report.codes)
        assert len(report.irreversible) > 20_000
        assert small < 24 * pairs and large - small > 50 * pairs
        assert report.codes.dtype == np.int8 and not report.codes.flags.writeable

    def test_the_report_is_read_only(self) -> None:
        report = rv.check(door())
        with pytest.raises(AttributeError, match="read-only"):
            report.irreversible = ()  # type: ignore[misc]
        with pytest.raises(ValueError, match="read-only"):
            report.codes[0] = 1


class TestAnInfiniteBall:
    """With ``ε = inf`` every ball is every state: one search serves every source."""

    @given(worlds(max_transitions=12), st.sampled_from([0.0, 1.0, math.inf]))
    @settings(max_examples=40)
    def test_sequences_and_strategies_with_a_metric(
        self, G: nx.MultiDiGraph, eps_prime: float
    ) -> None:
        def metric(x: Any, y: Any) -> float:
            return float(abs(hash(x) % 7 - hash(y) % 7))

        for options in (
            {"reverses": "sequences", "hold": "weak"},
            {"reverses": "sequences", "hold": "strong", "max_length": 2},
            {"reverses": "strategies", "hold": "weak"},
            {"reverses": "strategies", "hold": "strong"},
            {"reverses": "strategies", "hold": "strong-cyclic"},
        ):
            for pair in ("strong", "weak"):
                asked = {**options, "pair": pair, "metric": metric, "eps": math.inf}
                asked["eps_prime"] = eps_prime
                assert rv.classify(G, **asked) == rv.classify_reference(G, **asked)
