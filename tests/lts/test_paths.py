"""Tests of the bounded path world (lts.paths)."""

from __future__ import annotations

import itertools

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lts
from lts.strategies import worlds


def _completed_ends(G: nx.MultiDiGraph, s: object, b: tuple[object, ...]) -> set[object]:
    """Independent reference: enumerate executions one transition at a time."""
    ends = {s}
    for a in b:
        ends = {t for x in ends for _, t, k in G.out_edges(x, keys=True) if k == a}
    return ends


small_worlds = worlds(actions=st.sampled_from(["a", "b"]), max_transitions=8)


class TestPathClosure:
    @settings(max_examples=200)
    @given(small_worlds, st.integers(0, 3))
    def test_transitions_are_exactly_the_completed_executions(
        self, G: nx.MultiDiGraph, k: int
    ) -> None:
        P = lts.path_closure(G, k)
        got = {(s, tuple(b), t) for s, t, b in P.edges(keys=True)}
        assert all(isinstance(b, lts.Path) for _, _, b in P.edges(keys=True))
        expected = set()
        acts = sorted(lts.actions(G))
        for n in range(1, k + 1):
            for b in itertools.product(acts, repeat=n):
                for s in G:
                    for t in _completed_ends(G, s, b):
                        expected.add((s, b, t))
        assert got == expected
        assert set(P.nodes) == set(G.nodes)

    def test_bound_must_be_a_non_negative_integer(self) -> None:
        G = lts.from_transitions([(0, "a", 0)])
        for bad in (-1, 1.5, None, True):
            with pytest.raises(lts.LtsError, match="max_length"):
                lts.path_closure(G, bad)  # type: ignore[arg-type]


class TestLoops:
    @given(small_worlds, st.integers(0, 3))
    def test_loops_are_the_closure_self_loops(self, G: nx.MultiDiGraph, k: int) -> None:
        P = lts.path_closure(G, k)
        for s in G:
            expected = {b for _, t, b in P.out_edges(s, keys=True) if t == s}
            got = lts.loops(G, s, max_length=k)
            assert set(got) == expected
            assert [len(b) for b in got] == sorted(len(b) for b in got)

    def test_unknown_state(self) -> None:
        with pytest.raises(lts.LtsError, match="not a state"):
            lts.loops(lts.from_transitions([(0, "a", 0)]), 1, max_length=2)


class TestPostSequence:
    @given(small_worlds, st.lists(st.sampled_from(["a", "b"]), max_size=4))
    def test_equals_reference(self, G: nx.MultiDiGraph, b: list[str]) -> None:
        for s in G:
            assert lts.post_sequence(G, [s], lts.Path(b)) == _completed_ends(G, s, tuple(b))
            assert lts.post(G, s, lts.Path(b)) == _completed_ends(G, s, tuple(b))


class TestBudgets:
    """Enumerations grow exponentially with the bound; a budget stops them (issue 15, item 6)."""

    TWO_LOOPS = lts.from_transitions([(0, "a", 0), (0, "b", 0)])

    def test_path_closure_of_two_self_loops_to_a_billion(self):
        with pytest.raises(lts.BudgetExceeded, match="budget=1000000") as err:
            lts.path_closure(self.TWO_LOOPS, 10**9)
        assert err.value.budget == lts.DEFAULT_PATH_BUDGET
        assert isinstance(err.value, lts.ReversibilityError)

    def test_loops_to_a_million(self):
        with pytest.raises(lts.BudgetExceeded, match="lower max_length or raise budget"):
            lts.loops(self.TWO_LOOPS, 0, max_length=10**6)

    def test_one_self_loop_is_bounded_too(self):
        # Linear in the number of sequences, quadratic in their labels.
        G = lts.from_transitions([(0, "a", 0)])
        with pytest.raises(lts.BudgetExceeded):
            lts.loops(G, 0, max_length=10**6)
        assert len(lts.loops(G, 0, max_length=100)) == 100

    def test_the_budget_counts_labels_and_end_states(self):
        # Lengths 1..3 from the one state: 2 + 4 + 8 sequences, each with one end.
        cost = 2 * (1 + 1) + 4 * (2 + 1) + 8 * (3 + 1)
        assert len(lts.loops(self.TWO_LOOPS, 0, max_length=3, budget=cost)) == 14
        with pytest.raises(lts.BudgetExceeded) as err:
            lts.loops(self.TWO_LOOPS, 0, max_length=3, budget=cost - 1)
        assert err.value.budget == cost - 1
        P = lts.path_closure(self.TWO_LOOPS, 3, budget=cost)
        assert P.number_of_edges() == 14

    def test_a_blocked_world_ends_early_whatever_the_bound(self):
        G = lts.from_transitions([(0, "a", 1), (1, "b", 2)])
        P = lts.path_closure(G, 10**9)
        assert sorted(tuple(b) for _, _, b in P.edges(keys=True)) == [
            ("a",),
            ("a", "b"),
            ("b",),
        ]
        assert lts.loops(G, 0, max_length=10**9) == []

    def test_results_within_the_budget_are_unchanged(self):
        G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (0, "c", 0)])
        assert lts.loops(G, 0, max_length=2, budget=10**6) == lts.loops(G, 0, max_length=2)

    @pytest.mark.parametrize("budget", [0, -1, 1.5, True, "10"])
    def test_bad_budgets(self, budget):
        with pytest.raises(lts.LtsError):
            lts.path_closure(self.TWO_LOOPS, 1, budget=budget)
        with pytest.raises(lts.LtsError):
            lts.loops(self.TWO_LOOPS, 0, max_length=1, budget=budget)


class TestPostSequenceMisuse:
    def test_an_unknown_source_is_an_lts_error_not_a_key_error(self):
        G = lts.from_transitions([(0, "a", 1)])
        with pytest.raises(lts.LtsError, match="source 9 is not a state"):
            lts.post_sequence(G, [9], lts.Path("a"))
        with pytest.raises(lts.LtsTypeError):
            lts.post_sequence(G, [[0]], lts.Path("a"))
