"""``lts.explore_arrays``: int64 codes and vectorised successors, the same world as ``lts.explore``.

A drawn system on codes is explored twice: by ``explore_arrays`` with a
successor function on arrays, and by ``explore`` with the same system
written state by state; the worlds must be equal (states in order,
transitions, initial states, frontier), bounds included, with either code
table. Bad outputs of the successor function are refused with the
project's errors, naming the state.
"""

from __future__ import annotations

import pickle
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lts
from lts import _codes, _search
from tests.lts.explore_support import bounds, labelled

CODES = st.integers(-(2**63), 2**63 - 1)


@st.composite
def code_systems(draw: st.DrawFn) -> tuple[list[int], dict[int, list[tuple[int, int]]], list[int]]:
    """``(codes, table, initial)``: a successor table on a few arbitrary int64 codes.

    Shrinks towards few codes and few outcomes; the outcomes of a state are
    in the order the array function gives them.
    """
    codes = draw(st.lists(CODES, min_size=1, max_size=7, unique=True))
    table = {
        c: draw(st.lists(st.tuples(st.integers(0, 3), st.sampled_from(codes)), max_size=4))
        for c in codes
    }
    initial = draw(st.lists(st.sampled_from(codes), min_size=1, max_size=3))
    return codes, table, initial


def vectorised(table: dict[int, list[tuple[int, int]]], *, by_action: bool) -> Any:
    """The table as an array function; ``by_action`` lists the outcomes grouped by action."""

    def successors(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rows = [(i, a, t) for i, c in enumerate(codes.tolist()) for a, t in table[c]]
        if by_action:
            rows.sort(key=lambda r: r[1])  # stable: each state keeps its own order
        index = np.array([r[0] for r in rows], dtype=np.int64)
        action = np.array([r[1] for r in rows], dtype=np.int32)
        nxt = np.array([r[2] for r in rows], dtype=np.int64)
        return index, action, nxt

    return successors


def by_state(table: dict[int, list[tuple[int, int]]], *, by_action: bool) -> Any:
    def successors(c: int) -> list[tuple[int, int]]:
        out = table[c]
        return sorted(out, key=lambda r: r[0]) if by_action else out

    return successors


class TestEqualsExplore:
    @settings(max_examples=200)
    @given(code_systems(), bounds(), st.booleans(), st.sampled_from(["slots", "runs"]))
    def test_drawn_systems_with_bounds(
        self, system: Any, options: dict[str, int], by_action: bool, table_kind: str
    ) -> None:
        _, table, initial = system
        if options.get("max_states", 99) < len(set(initial)):
            options = {**options, "max_states": len(set(initial))}
        C = _codes.search_codes(
            _codes.initial_codes(initial),
            vectorised(table, by_action=by_action),
            max_states=options.get("max_states"),
            max_depth=options.get("max_depth"),
            actions=None,
            progress=_search.ProgressBar(False, None, after=0),
            table={"slots": _codes.SlotTable, "runs": _codes.RunsTable}[table_kind](),
        )
        D = lts.explore(
            list(initial), by_state(table, by_action=by_action), compiled=True, **options
        )
        assert list(C.states) == list(D.states)
        assert labelled(C) == labelled(D)
        assert C.graph == D.graph
        assert isinstance(C.states, lts.compiled.IntegerStates)
        assert C.states.array.dtype == np.int64

    def test_several_levels_in_one_batch_and_levels_over_several(self, monkeypatch: Any) -> None:
        n = 5000

        def moves(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            k = len(codes)
            index = np.concatenate([np.arange(k), np.arange(k)])
            action = np.repeat([0, 1], k)
            return index, action, np.concatenate([(codes + 1) % n, (codes * 3) % n])

        def one(x: int) -> list[tuple[int, int]]:
            return [(0, (x + 1) % n), (1, (x * 3) % n)]

        for batch in (7, 64, 1 << 16):
            monkeypatch.setattr(_codes, "BATCH", batch)
            for options in ({}, {"max_depth": 9}, {"max_states": 1234}):
                C = lts.explore_arrays(1, moves, **options)
                D = lts.explore(1, one, compiled=True, **options)
                assert list(C.states) == list(D.states)
                assert labelled(C) == labelled(D) and C.graph == D.graph

    def test_action_labels(self) -> None:
        def moves(codes: np.ndarray) -> Any:
            return np.zeros(len(codes), int), np.zeros(len(codes), int), (codes + 1) % 3

        C = lts.explore_arrays(0, moves, actions=["inc"])
        assert C.actions == ["inc"] and C.n_transitions == 3
        assert lts.explore_arrays(0, moves).actions == [0]

    def test_the_arrays_are_the_worlds_own(self) -> None:
        def moves(codes: np.ndarray) -> Any:
            k = len(codes)
            return np.arange(k), np.zeros(k, np.int8), (codes * 2) % 1000

        C = lts.explore_arrays(np.array([1, 3]), moves)
        assert C.src.dtype == C.act.dtype == C.dst.dtype == np.int32
        assert C.out_ptr.dtype == np.int64 and C.out_ptr[-1] == C.n_transitions
        assert np.array_equal(C.out_ptr, np.searchsorted(C.src, np.arange(C.n_states + 1)))
        assert C.graph["initial"] == {1, 3}


def _moves(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    k = len(codes)
    return np.arange(k), np.zeros(k, np.int64), codes + 1


class TestBadOutputs:
    @pytest.mark.parametrize(
        ("successors", "error", "match"),
        [
            (lambda c: (np.arange(len(c)), np.zeros(len(c))), lts.OutcomeError, "three arrays"),
            (lambda c: None, lts.OutcomeError, "three arrays"),
            (
                lambda c: (np.arange(len(c)) * 1.0, np.zeros(len(c)), c + 1),
                lts.OutcomeTypeError,
                "integer arrays",
            ),
            (
                lambda c: (np.arange(len(c)), np.zeros(len(c), bool), c + 1),
                lts.OutcomeTypeError,
                "integer arrays",
            ),
            (
                lambda c: (np.arange(len(c)), np.zeros(len(c), int), (c + 1).astype(float)),
                lts.OutcomeTypeError,
                "integer arrays",
            ),
            (
                lambda c: (np.arange(len(c))[:, None], np.zeros((len(c), 1)), c[:, None]),
                lts.OutcomeError,
                "one-dimensional",
            ),
            (
                lambda c: (np.arange(len(c)), np.zeros(len(c) + 1, int), c + 1),
                lts.OutcomeError,
                "aligned",
            ),
            (
                lambda c: (np.arange(len(c)) + 1, np.zeros(len(c), int), c + 1),
                lts.OutcomeError,
                "outside 0..0",
            ),
            (
                lambda c: (np.arange(len(c)), -np.ones(len(c), int), c + 1),
                lts.OutcomeError,
                "action id -1",
            ),
            (
                lambda c: (
                    np.arange(len(c)),
                    np.zeros(len(c), int),
                    np.full(len(c), 2**64 - 1, np.uint64),
                ),
                lts.OutcomeError,
                "beyond int64",
            ),
        ],
    )
    def test_refused_with_the_projects_errors(
        self, successors: Any, error: type, match: str
    ) -> None:
        with pytest.raises(error, match=match) as info:
            lts.explore_arrays(0, successors)
        assert info.value.state == 0 and info.value.trace == lts.Path()

    def test_an_action_id_beyond_the_labels(self) -> None:
        with pytest.raises(lts.OutcomeError, match=r"outside 0..0 \(the actions given\)") as info:
            lts.explore_arrays(
                0, lambda c: (np.arange(len(c)), (c >= 2).astype(int), c + 1), actions=["inc"]
            )
        assert info.value.state == 2 and info.value.trace == lts.Path(["inc", "inc"])

    def test_the_failing_state_is_found_in_its_batch(self) -> None:
        def fragile(codes: np.ndarray) -> Any:
            if (codes == 37).any():
                raise ValueError("no rule for 37")
            return _moves(codes)

        with pytest.raises(lts.ExplorationError, match="for the state 37") as info:
            lts.explore_arrays(np.arange(0, 100, 3), fragile)
        err = info.value
        assert err.state == 37 and isinstance(err.__cause__, ValueError)
        assert err.trace == lts.Path([0])  # 36 is initial, 37 one step on

    def test_an_interrupt_raises_with_the_counts(self) -> None:
        def moves(codes: np.ndarray) -> Any:
            if codes.max() > 50:
                raise KeyboardInterrupt
            return _moves(codes)

        with pytest.raises(lts.ExplorationInterrupted) as info:
            lts.explore_arrays(0, moves)
        assert info.value.states == 52 and info.value.transitions == 51


class TestInitialAndBounds:
    @pytest.mark.parametrize(
        ("initial", "error"),
        [
            (True, lts.LtsTypeError),
            ([0.5], lts.LtsTypeError),
            (["a"], lts.LtsTypeError),
            ([[1, 2]], lts.LtsTypeError),
            ([2**70], lts.LtsError),
            (np.array([2**64 - 1], np.uint64), lts.LtsError),
        ],
    )
    def test_bad_initial_codes(self, initial: Any, error: type) -> None:
        with pytest.raises(error):
            lts.explore_arrays(initial, _moves)

    def test_repeated_initial_codes_count_once(self) -> None:
        C = lts.explore_arrays([5, 5, 2], _moves, max_depth=0)
        assert list(C.states) == [5, 2] and C.graph["frontier"] == {5, 2}

    def test_fewer_max_states_than_initial_codes(self) -> None:
        with pytest.raises(lts.LtsError, match="fewer than the 2 initial codes"):
            lts.explore_arrays([1, 2], _moves, max_states=1)

    def test_an_empty_start(self) -> None:
        C = lts.explore_arrays(np.zeros(0, np.int64), _moves)
        assert C.n_states == 0 and C.graph == {"initial": frozenset(), "frontier": frozenset()}


class TestCodeSet:
    def test_it_is_the_frozenset_it_stands_for(self) -> None:
        S = lts.exploration.CodeSet(np.array([9, -4, 2**62]))
        assert S == frozenset({9, -4, 2**62}) == S
        assert {9} != S and len(S) == 3 and list(S) == [9, -4, 2**62]
        assert (9 in S, np.int64(-4) in S, True in S, "9" in S, 2**70 in S) == (
            True,
            True,
            False,
            False,
            False,
        )
        assert S & {9, 10} == {9}  # the set operations of collections.abc.Set
        assert pickle.loads(pickle.dumps(S)) == S

    def test_the_frontier_is_a_view_of_the_states(self) -> None:
        C = lts.explore_arrays(0, _moves, max_depth=3)
        frontier = C.graph["frontier"]
        assert frontier == {3} and np.shares_memory(frontier.array, C.states.array)
