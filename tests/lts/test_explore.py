"""Tests of lts.explore: exact worlds of puzzles, bounds, frontier, keys, errors."""

from __future__ import annotations

import importlib
import io
import math
from collections import deque
from typing import Any

import networkx as nx
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
from reversibility.examples import counter, hanoi, lava_grid, migrations, sliding_puzzle

# The module lts.exploration holds the progress constants.
explore_module = importlib.import_module("lts.exploration")


def reference_bfs(
    initial: list[Any], successors: Any
) -> tuple[set[Any], set[tuple[Any, Any, Any]]]:
    """States and transitions reachable from ``initial``, by a plain dict + deque loop."""
    seen = dict.fromkeys(initial)
    queue = deque(seen)
    ts = set()
    while queue:
        x = queue.popleft()
        for a, y in successors(x):
            ts.add((x, a, y))
            if y not in seen:
                seen[y] = None
                queue.append(y)
    return set(seen), ts


class TestClosedForms:
    def test_sliding_puzzle_2x3_has_half_the_permutations(self) -> None:
        start, successors = sliding_puzzle(2, 3)
        G = lts.explore(start, successors)
        assert G.number_of_nodes() == math.factorial(6) // 2 == 360
        assert G.graph["frontier"] == frozenset()
        assert G.graph["initial"] == frozenset([start])

    @pytest.mark.parametrize("discs", [1, 2, 3, 4, 5])
    def test_hanoi_has_three_to_the_n_states(self, discs: int) -> None:
        start, successors = hanoi(discs)
        G = lts.explore(start, successors)
        assert G.number_of_nodes() == 3**discs
        # Every state but the three "all on one peg" has three moves; those have two.
        assert G.number_of_edges() == 3 * (3**discs - 3) + 2 * 3

    @pytest.mark.parametrize("n", [1, 2, 7])
    def test_counter_modulo_n(self, n: int) -> None:
        start, successors = counter(n)
        G = lts.explore(start, successors)
        assert sorted(G) == list(range(n))
        assert sorted(lts.transitions(G)) == sorted(
            [(x, "inc", (x + 1) % n) for x in range(n)] + [(x, "reset", 0) for x in range(n)]
        )

    def test_the_world_is_the_reference_bfs(self) -> None:
        start, successors = sliding_puzzle(2, 3)
        G = lts.explore(start, successors)
        states, ts = reference_bfs([start], successors)
        H = lts.from_transitions(ts, states=states)
        assert set(G) == states
        assert set(lts.transitions(G)) == ts
        assert set(G.edges(keys=True)) == set(H.edges(keys=True))
        assert {x: set(G.pred[x]) for x in G} == {x: set(H.pred[x]) for x in H}

    def test_the_world_is_a_usable_networkx_graph(self) -> None:
        start, successors = hanoi(3)
        G = lts.explore(start, successors)
        assert nx.is_strongly_connected(G)
        u, v, a = next(iter(G.edges(keys=True)))
        assert G.has_edge(u, v, key=a)
        assert u in G.pred[v] and a in G.pred[v][u]
        assert sum(d for _, d in G.in_degree()) == G.number_of_edges()
        G.add_edge(u, "elsewhere", key="new")  # still mutable in the ordinary way
        assert "elsewhere" in G.succ[u]

    def test_migrations_and_the_lava_grid(self) -> None:
        start, successors = migrations(3)
        # versions 0..3 × confirmed, plus the purged state with the guard either way.
        assert lts.explore(start, successors).number_of_nodes() == 4 * 2 + 2
        env, step, key = lava_grid()
        G = lts.explore(env, step, key=key)
        # 5 floor cells × 4 headings, and lava entered heading east or north.
        assert G.number_of_nodes() == 5 * 4 + 2
        assert env.state() == ((1, 1), 0, False), "exploring copies; the environment is untouched"


class TestOptions:
    def test_several_initial_states_in_a_list(self) -> None:
        G = lts.explore([0, 10], lambda x: [("inc", x + 1)] if x % 10 < 2 else [])
        assert G.graph["initial"] == frozenset({0, 10})
        assert sorted(G) == [0, 1, 2, 10, 11, 12]

    def test_a_tuple_is_one_state(self) -> None:
        G = lts.explore((0, 0), lambda x: [])
        assert list(G) == [(0, 0)]

    def test_nondeterminism_same_action_several_states(self) -> None:
        G = lts.explore("s", lambda x: [("go", "a"), ("go", "b"), ("go", "a")] if x == "s" else [])
        assert lts.post(G, "s", "go") == {"a", "b"}
        assert G.number_of_edges() == 2, "a repeated pair is one transition"

    def test_key_canonicalises_states(self) -> None:
        # States are (x, history); the key forgets the history.
        def successors(state: tuple[int, tuple[int, ...]]) -> list[tuple[str, Any]]:
            x, hist = state
            return [("inc", ((x + 1) % 3, (*hist, x)))]

        calls: list[Any] = []

        def counted(state: Any) -> Any:
            calls.append(state)
            return successors(state)

        G = lts.explore((0, ()), counted, key=lambda s: s[0])
        assert sorted(G) == [0, 1, 2]
        assert len(calls) == 3, "one call per key"
        assert calls[1] == (1, (0,)), "successors gets the first state seen with the key"

    def test_max_depth_leaves_the_last_level_as_frontier(self) -> None:
        start, successors = counter(10)
        G = lts.explore(start, lambda x: [("inc", (x + 1) % 10)], max_depth=3)
        assert sorted(G) == [0, 1, 2, 3]
        assert G.graph["frontier"] == frozenset({3})
        assert not G.succ[3]
        assert lts.explore(start, successors, max_depth=0).graph["frontier"] == {0}

    def test_max_states_bounds_the_world_and_keeps_expanded_states_complete(self) -> None:
        start, successors = hanoi(4)
        full = lts.explore(start, successors)
        for cap in (1, 5, 17, 40):
            G = lts.explore(start, successors, max_states=cap)
            assert G.number_of_nodes() <= cap
            F = G.graph["frontier"]
            assert F
            for x in G:
                if x in F:
                    assert not G.succ[x]
                else:
                    assert set(G.edges(x, keys=True)) == set(full.edges(x, keys=True))

    def test_a_bound_that_is_not_reached_leaves_no_frontier(self) -> None:
        start, successors = counter(4)
        assert lts.explore(start, successors, max_states=4, max_depth=4).graph["frontier"] == set()

    @pytest.mark.parametrize(
        "options", [{"max_states": -1}, {"max_depth": 1.5}, {"max_states": True}]
    )
    def test_bad_bounds_are_refused(self, options: dict[str, Any]) -> None:
        with pytest.raises(lts.LtsError, match="must be None or an integer"):
            lts.explore(0, lambda x: [], **options)

    def test_fewer_max_states_than_initial_states(self) -> None:
        with pytest.raises(lts.LtsError, match="fewer than the 2 initial states"):
            lts.explore([0, 1], lambda x: [], max_states=1)


class TestErrors:
    def test_an_exception_names_the_state_and_a_shortest_trace(self) -> None:
        def successors(x: int) -> list[tuple[str, int]]:
            if x == 5:
                raise RuntimeError("boom")
            return [("inc", x + 1), ("double", 2 * x)]

        with pytest.raises(lts.ExplorationError) as info:
            lts.explore(1, successors)
        err = info.value
        assert err.state == 5
        assert isinstance(err.trace, lts.Path) and len(err.trace) == 3  # 1 -> 2 -> 4 -> 5
        assert isinstance(err.__cause__, RuntimeError)
        assert "successors(5)" in str(err) and "boom" in str(err)
        assert isinstance(err, lts.ReversibilityError)
        # the trace replays to the state
        x = 1
        for a in err.trace:
            x = dict(successors(x))[a]
        assert x == 5

    def test_an_initial_state_that_fails(self) -> None:
        with pytest.raises(lts.ExplorationError, match="initial state") as info:
            lts.explore(0, lambda x: 1 / 0)
        assert info.value.trace == lts.Path()

    @pytest.mark.parametrize(
        "bad",
        [lambda x: [("a",)], lambda x: 3, lambda x: [("a", [1])], lambda x: [([1], 2)]],
    )
    def test_malformed_successors(self, bad: Any) -> None:
        with pytest.raises(lts.ExplorationError):
            lts.explore(0, bad)

    def test_an_unhashable_key(self) -> None:
        with pytest.raises(lts.ExplorationError, match="unhashable"):
            lts.explore([1], lambda x: [], key=lambda s: [s])
        with pytest.raises(lts.ExplorationError):
            lts.explore(1, lambda x: [("a", x + 1)], key=lambda s: s if s < 2 else [s])


class TestProgress:
    def test_no_bar_off_a_terminal(self, capsys: pytest.CaptureFixture[str]) -> None:
        start, successors = sliding_puzzle(2, 3)
        lts.explore(start, successors)
        assert capsys.readouterr().err == ""

    def test_a_bar_when_asked_for_large_explorations(self, monkeypatch: pytest.MonkeyPatch) -> None:
        monkeypatch.setattr(explore_module, "PROGRESS_AFTER", 10)
        monkeypatch.setattr(explore_module, "_PROGRESS_EVERY", 10)
        stream = io.StringIO()
        import tqdm.auto

        real = tqdm.auto.tqdm
        monkeypatch.setattr(tqdm.auto, "tqdm", lambda **kw: real(file=stream, **kw))
        start, successors = sliding_puzzle(2, 3)
        G = lts.explore(start, successors, progress=True)
        assert G.number_of_nodes() == 360
        assert "explore" in stream.getvalue()


@st.composite
def successor_tables(draw: st.DrawFn) -> dict[int, list[tuple[str, int]]]:
    """A random finite system on states 0..n-1: shrinks towards few states and moves."""
    n = draw(st.integers(1, 8))
    return {
        x: draw(st.lists(st.tuples(st.sampled_from("abc"), st.integers(0, n - 1)), max_size=4))
        for x in range(n)
    }


class TestAgainstTheReference:
    @given(successor_tables(), st.integers(0, 7))
    def test_explore_equals_the_reference_bfs(
        self, table: dict[int, list[tuple[str, int]]], start: int
    ) -> None:
        start %= len(table)
        G = lts.explore(start, table.__getitem__)
        states, ts = reference_bfs([start], table.__getitem__)
        assert set(G) == states
        assert set(lts.transitions(G)) == ts
        assert G.graph["frontier"] == frozenset()

    @given(successor_tables(), st.integers(0, 4))
    def test_depth_bounds_see_exactly_the_states_within_that_distance(
        self, table: dict[int, list[tuple[str, int]]], depth: int
    ) -> None:
        G = lts.explore(0, table.__getitem__, max_depth=depth)
        full = lts.explore(0, table.__getitem__)
        dist = nx.single_source_shortest_path_length(full, 0)
        assert set(G) == {x for x, d in dist.items() if d <= depth}
        assert G.graph["frontier"] == {x for x, d in dist.items() if d == depth}
        for x in G:
            expected = set() if x in G.graph["frontier"] else set(full.edges(x, keys=True))
            assert set(G.edges(x, keys=True)) == expected


def test_the_garbage_collector_is_restored() -> None:
    import gc

    assert gc.isenabled()
    lts.explore(0, lambda x: [("inc", (x + 1) % 5)])
    assert gc.isenabled()
    with pytest.raises(lts.ExplorationError):
        lts.explore(0, lambda x: 1 / 0)
    assert gc.isenabled()
    gc.disable()
    try:
        lts.explore(0, lambda x: [])
        assert not gc.isenabled(), "a collector the caller paused stays paused"
    finally:
        gc.enable()
