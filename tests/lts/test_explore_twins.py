"""The compiled loops of ``lts/_explore.c`` against their pure-Python twins.

``lts.explore`` and ``lts.explore_arrays`` run their inner loops in C when the
extension is built (``setup.py``) and in Python otherwise; the two must give
the same statuses, records, numbering and hashes on every input, bad ones
included. Each test runs both on drawn inputs and compares everything they
leave behind.
"""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lts import _codes, _partition, _search

_explore = pytest.importorskip("lts._explore", reason="the compiled extension is not built")
CORES = [_search.python_core, _search.compiled_core]

#: Outcomes of every shape a successor function may give, good and bad.
OUTCOMES = st.one_of(
    st.tuples(st.sampled_from("abc"), st.integers(0, 6)),
    st.tuples(
        st.sampled_from("ab"),
        st.integers(0, 6),
        st.sampled_from([0.0, 0.25, 0.5, 1.0, 1, 0, np.float32(0.5), np.int64(1)]),
    ),
    st.sampled_from(
        [
            ("a",),
            ("a", 1, 0.5, 9),
            ["b", 2],
            ("a", [1]),
            ([1], 2),
            ("a", 1, "0.5"),
            ("a", 1, True),
            ("a", 1, 1.5),
            ("a", 1, math.nan),
            ("a", 1, -0.0),
            7,
        ]
    ),
)


@st.composite
def systems(draw: st.DrawFn) -> dict[int, Any]:
    """Successor tables on 0..6, each entry a list of outcomes, an error, or a non-iterable."""
    table: dict[int, Any] = {}
    for x in range(7):
        table[x] = draw(
            st.one_of(
                st.lists(OUTCOMES, max_size=6),
                st.sampled_from([ZeroDivisionError("boom"), 5]),
            )
        )
    return table


def _successors(table: dict[int, Any]) -> Callable[[int], Any]:
    def successors(x: int) -> Any:
        out = table[x]
        if isinstance(out, Exception):
            raise out
        return iter(out) if isinstance(out, list) else out

    return successors


def _run(core: _search.Core, table: dict[int, Any], key: Any, limit: int) -> tuple[Any, ...]:
    """The whole search on one core: every status, then what the tape and tables hold."""
    index: dict[Any, int] = {0: 0}
    labels: list[Any] = [0]
    reps = None if key is None else [0]
    acts: dict[Any, int] = {}
    actions: list[Any] = []
    tape = core.Tape()
    statuses = []
    lo = 0
    while lo < len(labels):
        hi = min(len(labels), lo + 2)
        status = core.expand(
            tape,
            _successors(table),
            key,
            index,
            labels,
            reps,
            acts,
            actions,
            lo,
            hi,
            limit,
            _search.real,
        )
        statuses.append(_comparable(status))
        if status[0] != _search.DONE:
            break
        lo = hi
    return (statuses, tape.arrays(), tape.m, tape.expanded, labels, reps, dict(index), actions)


def _comparable(status: tuple[Any, ...]) -> tuple[Any, ...]:
    return tuple((type(x).__name__, str(x)) if isinstance(x, BaseException) else x for x in status)


class TestExpand:
    @settings(max_examples=300)
    @given(systems(), st.sampled_from([-1, 1, 2, 4]), st.booleans())
    def test_the_compiled_loop_is_its_twin(
        self, table: dict[int, Any], limit: int, keyed: bool
    ) -> None:
        key = (lambda v: ("k", v)) if keyed else None
        want = _run(_search.python_core, table, key, limit)
        got = _run(_search.compiled_core, table, key, limit)
        assert _nan_safe(got) == _nan_safe(want)

    @pytest.mark.parametrize("core", CORES, ids=lambda c: c.name)
    def test_a_failing_key_is_named(self, core: _search.Core) -> None:
        def key(v: int) -> int:
            if v == 2:
                raise ValueError("no key")
            return v

        status = _run(core, {0: [("a", 1)], 1: [("b", 2)], 2: []}, key, -1)[0][-1]
        assert status[0] == _search.RAISED and status[2] == "key"
        assert status[4] == 2 and status[5] == "b"

    @pytest.mark.parametrize("core", CORES, ids=lambda c: c.name)
    def test_a_cut_forgets_what_the_state_found(self, core: _search.Core) -> None:
        statuses, _, m, expanded, labels, _, index, _ = _run(
            core, {0: [("a", 1), ("a", 2), ("a", 3)], 1: [], 2: [], 3: []}, None, 3
        )
        assert statuses[-1] == (_search.CUT, 0)
        assert (m, expanded, labels, index) == (0, 0, [0], {0: 0})

    @pytest.mark.parametrize("core", CORES, ids=lambda c: c.name)
    def test_an_interrupt_leaves_complete_states(self, core: _search.Core) -> None:
        def successors(x: int) -> Any:
            yield ("a", x + 1)
            if x == 1:
                raise KeyboardInterrupt

        tape = core.Tape()
        labels: list[Any] = [0]
        index = {0: 0}
        with pytest.raises(KeyboardInterrupt):
            for lo in range(3):
                core.expand(
                    tape,
                    successors,
                    None,
                    index,
                    labels,
                    None,
                    {},
                    [],
                    lo,
                    lo + 1,
                    -1,
                    _search.real,
                )
        assert (tape.m, tape.expanded) == (1, 1)


def _nan_safe(value: Any) -> str:
    """The records as text: NaN compares unequal to itself, its repr does not."""
    return repr(value)


class TestVerify:
    class Mutable:
        def __init__(self, n: int) -> None:
            self.n = n

        def __hash__(self) -> int:
            return hash(self.n)

        def __eq__(self, other: object) -> bool:
            return isinstance(other, type(self)) and other.n == self.n

    @pytest.mark.parametrize("core", CORES, ids=lambda c: c.name)
    def test_a_changed_label_is_found(self, core: _search.Core) -> None:
        states = [self.Mutable(i) for i in range(5)]
        tape = core.Tape()
        tape.hash_states(states)
        assert core.verify(tape, states) == -1
        states[3].n = 1  # now equal to states[1], and hashed like it
        assert core.verify(tape, states) == 3
        states[3].n = 40
        assert core.verify(tape, states) == 3
        states[3].n = 3
        assert core.verify(tape, states) == -1

    @pytest.mark.parametrize("core", CORES, ids=lambda c: c.name)
    def test_the_search_notes_each_state_once(self, core: _search.Core) -> None:
        table = {0: [("a", 1), ("a", 2)], 1: [("b", 2), ("c", 3)], 2: [], 3: [("d", 0)]}
        tape = core.Tape()
        labels: list[Any] = [0]
        tape.hash_states(labels)
        status = core.expand(
            tape, table.__getitem__, None, {0: 0}, labels, None, {}, [], 0, 1, -1, _search.real
        )
        status = core.expand(
            tape,
            table.__getitem__,
            None,
            {0: 0, 1: 1, 2: 2},
            labels,
            None,
            {},
            [],
            1,
            3,
            3,
            _search.real,
        )
        assert status == (_search.CUT, 1) and labels == [0, 1, 2]
        assert core.verify(tape, labels) == -1


class TestSortSegments:
    @given(
        st.lists(
            st.lists(
                st.tuples(st.integers(0, 3), st.integers(0, 5), st.sampled_from([0.5, 0.25, 1.0])),
                max_size=40,
            ),
            max_size=6,
        ),
        st.booleans(),
    )
    def test_the_compiled_sort_is_its_twin(
        self, segments: list[list[tuple[int, int, float]]], with_prob: bool
    ) -> None:
        results = []
        for core in CORES:
            cnt = np.array([len(s) for s in segments], dtype=np.int32)
            flat = [e for s in segments for e in s]
            act = np.array([a for a, _, _ in flat], dtype=np.int32)
            dst = np.array([d for _, d, _ in flat], dtype=np.int32)
            prob = np.array([p for _, _, p in flat], dtype=np.float64) if with_prob else None
            w = core.sort_segments(cnt, act, dst, prob)
            results.append(
                (
                    w,
                    cnt.tolist(),
                    act[:w].tolist(),
                    dst[:w].tolist(),
                    None if prob is None else prob[:w].tolist(),
                )
            )
        assert results[0] == results[1]
        w, cnt_, act_, dst_, _ = results[0]
        start = 0
        for s, c in zip(segments, cnt_, strict=True):
            pairs = list(zip(act_[start : start + c], dst_[start : start + c], strict=True))
            assert pairs == sorted({(a, d) for a, d, _ in s})
            start += c


class TestCodes:
    @settings(max_examples=200)
    @given(
        st.lists(st.integers(-(2**63), 2**63 - 1), min_size=1, max_size=5, unique=True),
        st.lists(st.tuples(st.integers(0, 3), st.integers(0, 2), st.integers(-5, 40)), max_size=60),
        st.sampled_from([-1, 3, 6, 20]),
    )
    def test_the_slot_table_is_the_runs_table(
        self, initial: list[int], outcomes: list[tuple[int, int, int]], limit: int
    ) -> None:
        results = []
        for table_class in (_codes.SlotTable, _codes.RunsTable):
            table = table_class()
            n = len(initial)
            b = 4
            index = np.array([i % b for i, _, _ in outcomes], dtype=np.int64)
            action = np.array([a for _, a, _ in outcomes], dtype=np.int64)
            nxt = np.array([c for _, _, c in outcomes], dtype=np.int64)
            k = len(outcomes)
            codes = np.zeros(n + k + 4, dtype=np.int64)
            codes[:n] = initial
            codes[n : n + 4] = [1000, 1001, 1002, 1003]  # so that four sources exist
            n += 4
            out = [np.zeros(k, dtype=np.int32) for _ in range(3)]
            ptr = np.zeros(b + 2, dtype=np.int64)
            need = n + k if limit < 0 else min(n + k, max(limit, n))
            table.reserve(codes, n, need)
            status = table.intern(
                codes,
                n,
                1,
                b,
                index,
                action,
                nxt,
                *out,
                ptr,
                0,
                limit if limit < 0 else max(limit, n),
                -1,
            )
            s, n2, m2, _ = status
            results.append(
                (
                    status,
                    codes[:n2].tolist(),
                    [o[:m2].tolist() for o in out],
                    ptr[1 : b + 2].tolist() if s == 0 else None,
                )
            )
        assert results[0] == results[1]

    @pytest.mark.parametrize("table_class", [_codes.SlotTable, _codes.RunsTable])
    def test_bad_indices_and_actions_are_found_at_their_position(
        self, table_class: type[_codes.Table]
    ) -> None:
        table = table_class()
        codes = np.zeros(8, dtype=np.int64)
        table.reserve(codes, 1, 4)
        out = [np.zeros(3, dtype=np.int32) for _ in range(3)]
        ptr = np.zeros(3, dtype=np.int64)
        args = (np.array([0, 0, 1]), np.array([0, 5, 0]), np.array([1, 2, 3]))
        status = table.intern(
            codes, 1, 0, 1, *(a.astype(np.int64) for a in args), *out, ptr, 0, -1, 3
        )
        assert status[0] == 3 and status[3] == 1  # action 5 at position 1 comes first
        status = table.intern(
            codes,
            1,
            0,
            1,
            np.array([0, 1, 0]),
            np.array([0, 0, 0]),
            np.array([1, 2, 3]),
            *out,
            ptr,
            0,
            -1,
            3,
        )
        assert status[0] == 2 and status[3] == 1


class TestBuffer:
    def test_grows_without_losing_what_it_holds(self) -> None:
        b = _explore.Buffer("q", 4)
        np.frombuffer(b, dtype=np.int64)[:] = [1, 2, 3, 4]
        for need in (100, 10**5, 4 * 10**6):  # through the mapped sizes
            b.reserve(need)
            assert len(b) >= need
            assert np.frombuffer(b, dtype=np.int64)[:4].tolist() == [1, 2, 3, 4]
        b.shrink(2)
        assert np.frombuffer(b, dtype=np.int64).tolist() == [1, 2]

    def test_it_does_not_move_while_an_array_views_it(self) -> None:
        b = _explore.Buffer("i", 4)
        view = np.frombuffer(b, dtype=np.int32)
        with pytest.raises(BufferError):
            b.reserve(10**7)
        del view
        b.reserve(10**7)

    def test_bad_formats(self) -> None:
        with pytest.raises(ValueError):
            _explore.Buffer("d")


#: Values of every kind a state may be, nested.
VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(),
        st.floats(allow_nan=False),
        st.complex_numbers(allow_nan=False),
        st.text(),
        st.binary(),
        st.just("\ud800"),  # a lone surrogate
    ),
    lambda inner: st.one_of(
        st.tuples(inner, inner), st.lists(inner, max_size=3).map(tuple), st.frozensets(inner)
    ),
    max_leaves=8,
)


class TestStableHash:
    @given(VALUES)
    def test_the_compiled_hash_is_its_twin(self, x: Any) -> None:
        try:
            hash(x)
        except TypeError:
            return
        assert _explore.stable_hash(x, _partition.fallback_hash) == _partition.python_stable_hash(x)

    @given(st.integers(-(2**63), 2**63 - 1), st.booleans())
    def test_equal_values_hash_alike(self, i: int, b: bool) -> None:
        h = _partition.stable_hash
        assert h(float(b)) == h(b) == h(int(b))
        assert h((i, "x")) == h((np.int64(i), "x")) == _partition.python_stable_hash((i, "x"))

    def test_it_is_the_same_in_another_process(self) -> None:
        values = ["state", ("a", 1, b"x"), frozenset({"p", "q", "r"}), (None, 2.5)]
        code = (
            "import sys, pickle; from lts._partition import stable_hash; "
            f"print([stable_hash(v) for v in {values!r}])"
        )
        outs = {
            subprocess.run(
                [sys.executable, "-c", code],
                capture_output=True,
                text=True,
                check=True,
                env={"PYTHONHASHSEED": seed, "PATH": ""},
            ).stdout
            for seed in ("1", "2", "random")
        }
        assert len(outs) == 1
        assert outs.pop().strip() == str([_partition.stable_hash(v) for v in values])


class TestPartitionLoops:
    @given(st.lists(st.lists(VALUES, max_size=6), max_size=4), st.integers(1, 5))
    def test_interning_and_owners_are_their_twins(
        self, batches: list[list[Any]], parts: int
    ) -> None:
        keys_of = [[k for k in batch if _hashable(k)] for batch in batches]
        got: list[Any] = []
        for intern in (_partition.python_intern_labels, _explore.intern_labels):
            index: dict[Any, int] = {}
            labels: list[Any] = []
            lids = [
                np.frombuffer(intern(index, labels, keys), dtype=np.int64).tolist()
                for keys in keys_of
            ]
            got.append((lids, labels, index))
        assert repr(got[0]) == repr(got[1])
        for keys in keys_of:
            assert _partition.python_owners(keys, parts) == _explore.owners(
                keys, parts, _partition.fallback_hash
            )


def _hashable(x: Any) -> bool:
    try:
        hash(x)
    except TypeError:
        return False
    return True
