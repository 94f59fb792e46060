"""Tests of lts.explore: exact worlds of puzzles, bounds, frontier, keys, errors."""

from __future__ import annotations

import gc
import importlib
import io
import itertools
import math
import sys
import tracemalloc
from collections import deque
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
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


class Counter:
    """A mutable state: successors that change it instead of returning a new one."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __hash__(self) -> int:
        return hash(self.n)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Counter) and other.n == self.n

    def __repr__(self) -> str:
        return f"Counter({self.n})"


def bump(x: Counter) -> list[tuple[str, Counter]]:
    """The issue's reproducer: the state given is changed and returned as its own successor."""
    x.n += 1
    return [("inc", x)] if x.n < 5 else []


class TestChangedStates:
    """Issue 27, item 2: a state whose hash changes after it was stored is reported."""

    @pytest.mark.parametrize(
        "options", [{}, {"max_states": 3}, {"key": lambda s: s}, {"compiled": True}], ids=str
    )
    def test_a_successor_that_changes_its_state(self, options: dict[str, Any]) -> None:
        with pytest.raises(lts.ExplorationError, match="changed the state it was given") as info:
            lts.explore(Counter(0), bump, **options)
        assert not isinstance(info.value, KeyError)
        assert info.value.trace == lts.Path()  # the initial state itself

    def test_a_state_changed_later_is_found_at_the_end(self) -> None:
        made: list[Counter] = []

        def successors(x: Counter) -> list[tuple[str, Counter]]:
            if x.n == 2:
                made[0].n = 40  # the state stored for 1, expanded already
            y = Counter(x.n + 1)
            made.append(y)
            return [("inc", y)] if x.n < 3 else []

        with pytest.raises(lts.ExplorationError, match="changed after it was stored") as info:
            lts.explore(Counter(0), successors)
        assert info.value.state == Counter(40)
        assert info.value.trace == lts.Path(["inc"])

    def test_no_duplicate_node_and_no_self_loop(self) -> None:
        # Without the check, Counter(1) was stored twice and linked to itself.
        try:
            G = lts.explore(Counter(0), bump)
        except lts.ExplorationError:
            return
        raise AssertionError(f"no error, and a world of {list(G.edges)}")  # pragma: no cover


class TestLazySuccessors:
    """Issue 27, item 3: successor iterables are consumed lazily against max_states."""

    def test_an_endless_generator_is_cut(self) -> None:
        pulled = []

        def successors(x: int) -> Any:
            if x != 0:
                return []
            for i in itertools.count():
                pulled.append(i)
                if i > 10_000:  # what listing the generator first did, stopped here
                    raise RuntimeError("consumed past any bound")
                yield (i, i)

        tracemalloc.start()
        try:
            G = lts.explore(0, successors, max_states=100)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert len(pulled) <= 101
        assert peak < 100 * 2**20
        assert list(G) == [0] and G.graph["frontier"] == {0}  # 0 would make 101 states

    def test_millions_of_finite_successors(self) -> None:
        pulled = []

        def successors(x: int) -> Any:
            if x != 0:
                return []
            for i in range(3_000_000):
                pulled.append(i)
                yield (i, i)

        G = lts.explore(0, successors, max_states=10, compiled=True)
        assert len(pulled) <= 11
        assert G.states == [0] and G.graph["frontier"] == {0}

    def test_a_cut_state_stays_in_the_frontier_without_transitions(self) -> None:
        def successors(x: int) -> list[tuple[str, int]]:
            return [("a", 1), ("a", 2), ("a", 3)] if x == 0 else [("b", 4)]

        cut = lts.explore(0, successors, max_states=3)
        assert list(cut) == [0] and not cut.succ[0] and cut.graph["frontier"] == {0}
        fits = lts.explore(0, successors, max_states=4)
        assert sorted(fits) == [0, 1, 2, 3] and fits.graph["frontier"] == {1, 2, 3}
        assert sorted(fits.edges(keys=True)) == [(0, 1, "a"), (0, 2, "a"), (0, 3, "a")]
        # rv.check's rule: no transitions at the frontier, all of them elsewhere.
        report = rv.check(fits)
        assert list(report.irreversible) == []
        assert sorted(report.unknown) == [(0, "a")]


class TestKeyErrors:
    """Issue 27, item 7: a failing key= is reported as key's, with the state and a trace."""

    def test_on_an_initial_state(self) -> None:
        with pytest.raises(lts.ExplorationError, match=r"^key\(0\) failed with ZeroDivisionError"):
            lts.explore(0, lambda x: [("a", x + 1)], key=lambda x: 1 / 0)

    def test_on_a_later_state(self) -> None:
        def key(x: int) -> int:
            if x == 3:
                raise ValueError("no canonical form")
            return x

        with pytest.raises(lts.ExplorationError) as info:
            lts.explore(0, lambda x: [("inc", x + 1)], key=key)
        err = info.value
        assert str(err).startswith("key(3) failed with ValueError: no canonical form")
        assert "successors" not in str(err)
        assert err.state == 3 and err.trace == lts.Path(["inc", "inc", "inc"])
        assert isinstance(err.__cause__, ValueError)


def coin(s: str) -> list[tuple[Any, ...]]:
    return [("flip", "heads", 0.5), ("flip", "tails", 0.5)] if s == "toss" else []


class TestProbabilisticSuccessors:
    """Issue 25: successors may give (action, next_state, probability)."""

    def test_prob_on_the_edges_and_in_the_compiled_world(self) -> None:
        G = lts.explore("toss", coin)
        assert G.edges["toss", "heads", "flip"] == {"prob": 0.5}
        C = lts.explore("toss", coin, compiled=True)
        assert C.prob.tolist() == [0.5, 0.5]
        assert rv.reversibility_probability(G) == {("toss", "flip"): 0.0}

    def test_pairs_and_triples_for_different_pairs(self) -> None:
        def mixed(s: str) -> list[tuple[Any, ...]]:
            return [*coin(s), ("look", "toss")] if s == "toss" else []

        C = lts.explore("toss", mixed, compiled=True)
        assert np.isnan(C.prob).tolist() == [False, False, True]

    @pytest.mark.parametrize(
        ("outcomes", "total"),
        [([("go", "a", 0.5)], 0.5), ([("go", "a", 0.5), ("go", "b", 0.75)], 1.25)],
    )
    def test_a_pair_that_does_not_sum_to_one(self, outcomes: Any, total: float) -> None:
        for compiled in (False, True):
            with pytest.raises(lts.OutcomeError, match=f"sum to {total}, not 1") as info:
                lts.explore("s", lambda s: outcomes if s == "s" else [], compiled=compiled)
            assert isinstance(info.value, lts.LtsError | ValueError)
            assert isinstance(info.value, lts.ExplorationError)

    def test_the_sum_is_checked_within_1e_9(self) -> None:
        third = 1 / 3
        G = lts.explore("s", lambda s: [("go", x, third) for x in "abc"] if s == "s" else [])
        assert G.number_of_edges() == 3
        with pytest.raises(lts.OutcomeError):
            lts.explore("s", lambda s: [("go", "a", 1 - 2e-9)] if s == "s" else [])

    def test_pairs_and_triples_for_one_pair_are_refused(self) -> None:
        with pytest.raises(lts.OutcomeError, match="both with and without a probability"):
            lts.explore("s", lambda s: [("go", "a"), ("go", "b", 1.0)] if s == "s" else [])

    @pytest.mark.parametrize(
        ("p", "error"),
        [
            ("0.5", lts.OutcomeTypeError),
            (True, lts.OutcomeTypeError),
            (None, lts.OutcomeTypeError),
            (0.5j, lts.OutcomeTypeError),
            ([0.5], lts.OutcomeTypeError),
            (1.5, lts.OutcomeError),
            (-0.25, lts.OutcomeError),
            (math.nan, lts.OutcomeError),
        ],
    )
    def test_a_probability_must_be_a_real_number_in_0_1(self, p: Any, error: type) -> None:
        with pytest.raises(error, match="must be a real number in") as info:
            lts.explore("s", lambda s: [("go", "a", p)] if s == "s" else [])
        assert info.value.state == "s"
        if error is lts.OutcomeTypeError:
            assert isinstance(info.value, TypeError)

    def test_numpy_numbers_are_real_numbers(self) -> None:
        G = lts.explore(
            "s",
            lambda s: (
                [("go", "a", np.float32(0.5)), ("go", "b", np.float64(0.5))] if s == "s" else []
            ),
        )
        assert G.edges["s", "a", "go"]["prob"] == 0.5

    def test_an_outcome_of_probability_zero_is_not_a_transition(self) -> None:
        G = lts.explore("s", lambda s: [("go", "a", 1.0), ("go", "never", 0.0)] if s == "s" else [])
        assert sorted(G) == ["a", "s"]
        assert rv.return_probability(G, {"a"})["s"] == 1.0

    def test_the_error_names_the_state_and_a_trace(self) -> None:
        def successors(x: int) -> list[tuple[Any, ...]]:
            return [("inc", x + 1, 1.0)] if x < 2 else [("bad", 0, 0.3)]

        with pytest.raises(lts.OutcomeError) as info:
            lts.explore(0, successors)
        assert info.value.state == 2 and info.value.trace == lts.Path(["inc", "inc"])


class TestProgressBar:
    def _capture(self, monkeypatch: pytest.MonkeyPatch) -> io.StringIO:
        monkeypatch.setattr(explore_module, "PROGRESS_AFTER", 10)
        monkeypatch.setattr(explore_module, "_PROGRESS_EVERY", 10)
        stream = io.StringIO()
        import tqdm.auto

        real = tqdm.auto.tqdm
        monkeypatch.setattr(tqdm.auto, "tqdm", lambda **kw: real(file=stream, mininterval=0, **kw))
        return stream

    def test_it_shows_states_transitions_and_level(self, monkeypatch: pytest.MonkeyPatch) -> None:
        stream = self._capture(monkeypatch)
        start, successors = sliding_puzzle(2, 3)
        lts.explore(start, successors, progress=True, compiled=True)
        text = stream.getvalue()
        assert "states" in text and "transitions=" in text and "level=" in text
        assert "/s" in text  # the rate

    def test_on_a_terminal_unless_turned_off(self, monkeypatch: pytest.MonkeyPatch) -> None:
        stream = self._capture(monkeypatch)
        monkeypatch.setattr(
            sys, "stderr", type("Tty", (io.StringIO,), {"isatty": lambda s: True})()
        )
        start, successors = sliding_puzzle(2, 3)
        lts.explore(start, successors, progress=False)
        assert stream.getvalue() == ""
        lts.explore(start, successors)
        assert "explore" in stream.getvalue()

    def test_progress_must_be_a_bool(self) -> None:
        with pytest.raises(lts.LtsTypeError):
            lts.explore(0, lambda x: [], progress="yes")


class TestInterrupts:
    def test_an_interrupt_raises_with_the_counts(self) -> None:
        def successors(x: int) -> list[tuple[str, int]]:
            if x == 20:
                raise KeyboardInterrupt
            return [("inc", x + 1), ("double", 2 * x)]

        for compiled in (False, True):
            with pytest.raises(lts.ExplorationInterrupted) as info:
                lts.explore(1, successors, compiled=compiled)
            err = info.value
            assert isinstance(err, KeyboardInterrupt)
            assert err.states > 20 and err.transitions > 0 and err.level >= 4
            assert str(err).startswith(f"exploration interrupted after {err.states} states")
            assert gc.isenabled()
