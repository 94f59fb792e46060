"""What reading ``.aut`` may cost: memory in proportion to the transitions.

A header is a promise the reader cannot check before it has read the file:
``des (0, 0, 2147483647)`` is 22 bytes declaring 2³¹−1 states. These tests
pin down that such a file is refused at once (by ``max_isolated``), that an
endless input or a huge header line is refused after one read, and measure
peak memory with :mod:`tracemalloc` (never time).
"""

from __future__ import annotations

import io
import os
import tracemalloc
from collections.abc import Callable
from typing import Any

import pytest

import lts
from lts.aut import DEFAULT_MAX_ISOLATED, HEADER_LIMIT
from lts.errors import LtsFormatError

MB = 1 << 20
#: Done-when 3 of issue 15: "under 1 s and 200 MB".
MEMORY_BOUND = 200 * MB


def peak_bytes(run: Callable[[], Any]) -> tuple[int, Any]:
    """The peak of memory allocated while ``run`` runs, and what it returned or raised."""
    tracemalloc.start()
    try:
        try:
            outcome: Any = run()
        except Exception as err:  # the outcome is checked by the caller
            outcome = err
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return peak, outcome


@pytest.mark.parametrize("compiled", [False, True])
class TestDeclaredStates:
    def test_two_to_the_31_minus_1_states_are_refused_cheaply(self, compiled):
        data = b"des (0, 0, 2147483647)\n"
        peak, outcome = peak_bytes(lambda: lts.read_aut(io.BytesIO(data), compiled=compiled))
        assert isinstance(outcome, LtsFormatError), outcome
        assert outcome.line == 1 and "max_isolated" in str(outcome)
        assert peak < MEMORY_BOUND
        assert peak < 8 * MB  # in fact nothing per state is built at all

    def test_the_same_with_transitions_touching_few_states(self, compiled):
        data = b"des (0, 2, 2147483647)\n(0, a, 1)\n(1, b, 2147483646)\n"
        peak, outcome = peak_bytes(lambda: lts.read_aut(io.BytesIO(data), compiled=compiled))
        assert isinstance(outcome, LtsFormatError) and outcome.line == 1
        assert peak < MB

    def test_isolated_states_up_to_the_bound_are_read(self, compiled):
        # Two transitions touch 0, 1 and 2; the other declared states are isolated.
        n = 3 + DEFAULT_MAX_ISOLATED
        ok = f"des (0, 2, {n})\n(0, a, 1)\n(1, a, 2)\n"
        W = lts.read_aut(io.StringIO(ok), compiled=compiled)
        assert (W.n_states if compiled else W.number_of_nodes()) == n
        with pytest.raises(LtsFormatError, match="isolated states") as err:
            lts.read_aut(io.StringIO(ok.replace(str(n), str(n + 1), 1)), compiled=compiled)
        assert err.value.line == 1

    def test_max_isolated_is_the_bound(self, compiled):
        text = "des (0, 1, 10)\n(0, a, 1)\n"  # 8 isolated states
        with pytest.raises(LtsFormatError, match="8 isolated states"):
            lts.read_aut(io.StringIO(text), compiled=compiled, max_isolated=7)
        W = lts.read_aut(io.StringIO(text), compiled=compiled, max_isolated=8)
        assert (W.n_states if compiled else W.number_of_nodes()) == 10

    def test_the_initial_state_counts_as_touched(self, compiled):
        text = "des (5, 0, 6)\n"  # states 0..4 isolated, 5 is the initial state
        W = lts.read_aut(io.StringIO(text), compiled=compiled, max_isolated=5)
        assert W.graph["initial"] == 5
        with pytest.raises(LtsFormatError):
            lts.read_aut(io.StringIO(text), compiled=compiled, max_isolated=4)

    def test_memory_grows_with_the_transitions_not_the_declared_count(self, compiled):
        # The same 2000 transitions, declaring just their states or 2**16 more:
        # the second may cost the isolated states, never more than the bound allows.
        rows = "".join(f"({k}, a, {k + 1})\n" for k in range(2000))
        small = f"des (0, 2000, 2001)\n{rows}"
        large = f"des (0, 2000, {2001 + DEFAULT_MAX_ISOLATED})\n{rows}"
        peak_small, W = peak_bytes(lambda: lts.read_aut(io.StringIO(small), compiled=compiled))
        assert not isinstance(W, Exception)
        peak_large, W = peak_bytes(lambda: lts.read_aut(io.StringIO(large), compiled=compiled))
        assert not isinstance(W, Exception)
        assert peak_large < MEMORY_BOUND and peak_small < peak_large


class _Endless:
    """A file object that never ends (as ``/dev/zero``), counting the bytes it gave."""

    def __init__(self, byte: bytes) -> None:
        self.byte = byte
        self.given = 0

    def read(self, size: int = -1) -> bytes:
        if size is None or size < 0:
            raise AssertionError("read() of everything on an endless input")
        self.given += size
        return self.byte * size


class TestEndlessAndHugeInput:
    def test_an_endless_input_is_refused_after_its_first_read(self):
        for byte in (b"\x00", b"9", b" "):
            source = _Endless(byte)
            with pytest.raises(LtsFormatError) as err:
                lts.read_aut(source)
            assert err.value.line == 1
            assert source.given <= HEADER_LIMIT

    def test_an_endless_header_that_starts_well(self):
        class Header(_Endless):
            def read(self, size: int = -1) -> bytes:
                head = b"des (0, 0, " if self.given == 0 else b""
                return head + super().read(size - len(head))

        with pytest.raises(LtsFormatError, match="longer than") as err:
            lts.read_aut(Header(b"9"))
        assert err.value.line == 1

    @pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero here")
    def test_dev_zero(self):
        peak, outcome = peak_bytes(lambda: lts.read_aut("/dev/zero", compiled=True))
        assert isinstance(outcome, LtsFormatError) and outcome.line == 1
        assert peak < MB

    def test_a_huge_header_line(self):
        data = b"des (0, 0, " + b"9" * 10**6 + b")\n"
        peak, outcome = peak_bytes(lambda: lts.read_aut(io.BytesIO(data)))
        assert isinstance(outcome, LtsFormatError) and outcome.line == 1
        assert peak < 10 * MB

    @pytest.mark.parametrize("field", [0, 1, 2])
    def test_header_numbers_of_thousands_of_digits(self, field):
        numbers = ["0", "0", "1"]
        numbers[field] = "7" * 3000  # within HEADER_LIMIT, beyond any count
        with pytest.raises(LtsFormatError, match="digits") as err:
            lts.read_aut(io.StringIO(f"des ({', '.join(numbers)})\n"))
        assert err.value.line == 1

    @pytest.mark.parametrize("row", ["(0, a, {})", "({}, a, 0)"])
    def test_state_numbers_of_thousands_of_digits(self, row):
        text = "des (0, 1, 2)\n" + row.format("8" * 6000) + "\n"
        with pytest.raises(LtsFormatError, match="out of range") as err:
            lts.read_aut(io.StringIO(text))
        assert err.value.line == 2

    def test_short_reads_still_find_the_header(self):
        class Trickle:
            """A stream whose reads give at most 3 bytes, as a pipe may."""

            def __init__(self, data: bytes) -> None:
                self.data = data

            def read(self, size: int = -1) -> bytes:
                n = len(self.data) if size < 0 else min(size, 3)
                piece, self.data = self.data[:n], self.data[n:]
                return piece

        G = lts.read_aut(Trickle(b"des (0, 1, 2)\n(0, a, 1)\n"))
        assert sorted(G.edges(keys=True)) == [(0, 1, "a")]
