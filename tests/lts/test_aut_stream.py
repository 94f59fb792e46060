"""The streaming ``.aut`` reader (issue 24; issue 27 item 6).

Its two line parsers -- the compiled one (``lts/_autparse.c``) and the
pure-Python twin -- are held to each other and to the whole-file reference
parser on drawn, mutated and truncated inputs, in reads of a few bytes, and
on every shared file; its memory is bounded whatever the input: an endless
stream (a file object or a FIFO) is refused within its first malformed
chunk. Memory is measured with :mod:`tracemalloc`, never time.
"""

from __future__ import annotations

import io
import os
import threading
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lts
from lts import _autgrammar, _autstream, aut
from lts.errors import LtsFormatError
from tests.lts.test_aut import aut_texts, mutate

PARSERS = [False, True] if _autstream.NATIVE else [False]
MB = 1 << 20


class Trickle:
    """A stream whose reads give at most ``step`` bytes, as a pipe may."""

    def __init__(self, data: bytes, step: int = 5) -> None:
        self.data = data
        self.step = step

    def read(self, size: int = -1) -> bytes:
        n = len(self.data) if size < 0 else min(size, self.step)
        piece, self.data = self.data[:n], self.data[n:]
        return piece


def outcome(read: Callable[[], Any]) -> tuple[Any, ...]:
    """What a parse gives: the transitions and labels, or the error's line and message."""
    try:
        result = read()
    except LtsFormatError as err:
        return ("error", err.line, str(err))
    parsed = result if isinstance(result, _autgrammar.Parsed) else result[1]
    return ("ok", parsed.src.tolist(), parsed.act.tolist(), parsed.dst.tolist(), parsed.labels)


def reference(data: bytes) -> tuple[Any, ...]:
    def read() -> Any:
        return _autgrammar.parse_reference(data, _autgrammar.parse_header(data))

    return outcome(read)


def assert_all_agree(data: bytes) -> None:
    """Both parsers, from whole and trickling inputs, agree with the reference."""
    expected = reference(data)
    for native in PARSERS:
        for source in (io.BytesIO(data), Trickle(data)):
            got = outcome(
                lambda source=source, native=native: _autstream.stream(source, native=native)
            )
            assert got == expected, (native, type(source).__name__, data)


@pytest.fixture
def small_reads(monkeypatch: pytest.MonkeyPatch) -> None:
    """Reads of 16 bytes and lines of at most 40, so every boundary is met often."""
    monkeypatch.setattr(_autstream, "READ_SIZE", 16)
    monkeypatch.setattr(_autstream, "_FIRST_BUFFER", 8)
    monkeypatch.setattr(_autstream, "LINE_LIMIT", 40)
    monkeypatch.setattr(_autgrammar, "LINE_LIMIT", 40)


# --------------------------------------------------------------------------
# the twins


class TestTheParsersAgree:
    def test_on_every_shared_file(self, shared_data: Path) -> None:
        files = sorted((shared_data / "aut").glob("*.aut"))
        assert files
        for path in files:
            data = path.read_bytes()
            expected = reference(data)
            assert expected[0] == "ok", path.name
            for native in PARSERS:
                got = outcome(lambda p=path, n=native: _autstream.stream(p, native=n))
                assert got == expected
                C = lts.read_aut(path, compiled=True)
                assert C.n_transitions + C.duplicates == len(expected[1])

    def test_on_every_shared_file_in_small_reads(self, shared_data: Path, monkeypatch) -> None:
        monkeypatch.setattr(_autstream, "READ_SIZE", 100)
        monkeypatch.setattr(_autstream, "_FIRST_BUFFER", 64)
        for path in sorted((shared_data / "aut").glob("*.aut"))[:4]:
            data = path.read_bytes()
            for native in PARSERS:
                got = outcome(lambda d=data, n=native: _autstream.stream(io.BytesIO(d), native=n))
                assert got == reference(data), path.name

    @given(aut_texts())
    def test_on_valid_texts(self, case) -> None:
        assert_all_agree(case[0].encode())

    @given(aut_texts(min_rows=2), st.data())
    def test_on_mutated_texts(self, case, data) -> None:
        assert_all_agree(mutate(case[0], data).encode("utf-8", "surrogatepass"))

    @given(aut_texts(min_rows=2), st.data())
    def test_on_mutated_bytes(self, case, data) -> None:
        raw = bytearray(case[0].encode())
        for _ in range(data.draw(st.integers(1, 3))):
            i = data.draw(st.integers(0, len(raw)))
            raw[i:i] = bytes([data.draw(st.integers(0, 255))])
        assert_all_agree(bytes(raw))

    @given(aut_texts(min_rows=2), st.integers(0, 200))
    def test_on_truncated_texts(self, case, cut) -> None:
        assert_all_agree(case[0].encode()[:cut])

    # The fixture only sets module constants, the same for every example.
    @settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(aut_texts(min_rows=1), st.data())
    def test_across_read_boundaries_and_long_lines(self, small_reads, case, data) -> None:
        text = case[0]
        # Blanks that make lines long, at the end of a line or of the file.
        where = data.draw(st.integers(0, len(text)))
        text = text[:where] + " " * data.draw(st.integers(0, 60)) + text[where:]
        assert_all_agree(text.encode())

    @pytest.mark.parametrize(
        "text",
        [
            "des (0,1,2)\n(0,a,1)\r \r",  # the last line loses its trailing blanks
            "des (0,1,2)\n(0,a,1)\r \r\n \n\t\n",
            "des (0,2,2)\n(0,a,1)\r \r\n(1,a,0)\n",  # ... a line in the middle does not
            "des (0,2,2)\n(0,a,1)\n\n(1,a,0)\n",  # a blank line in the middle
            "des (0,1,2)\n\n\n(0,a,1)",
            "des (0,0,1)\n \n\n",
            "des (0,1,2)\n(0,a,1)" + " " * 3000,
            "des (0,1,2)\n(0,a,1)" + " " * 3000 + "\n(1,a,0)\n",
            "des (0,1,2)\n(0," + "x" * 3000 + ",1)\n",
            'des (0,1,2)\n(0,"\xff",1)\n',
        ],
    )
    def test_on_the_edge_cases_of_the_grammar(self, text, monkeypatch) -> None:
        monkeypatch.setattr(_autstream, "LINE_LIMIT", 1000)
        monkeypatch.setattr(_autgrammar, "LINE_LIMIT", 1000)
        data = text.encode("latin-1") if "\xff" in text else text.encode()
        assert_all_agree(data)
        monkeypatch.setattr(_autstream, "READ_SIZE", 7)
        monkeypatch.setattr(_autstream, "_FIRST_BUFFER", 4)
        assert_all_agree(data)

    def test_many_lines_grow_the_arrays_in_place(self) -> None:
        rng = np.random.default_rng(3)
        rows = [(int(s), f"a{int(a)}", int(t)) for s, a, t in rng.integers(0, 500, (200_000, 3))]
        text = f"des (0,{len(rows)},500)\n" + "".join(f"({s},{a},{t})\n" for s, a, t in rows)
        data = text.encode()
        expected = reference(data)
        for native in PARSERS:
            got = outcome(lambda n=native: _autstream.stream(io.BytesIO(data), native=n))
            assert got == expected

    def test_the_python_twin_reads_the_shared_files_into_the_same_world(
        self, shared_data: Path, monkeypatch
    ) -> None:
        path = shared_data / "aut" / "vasy_5_9.aut"
        native = lts.read_aut(path, compiled=True)
        monkeypatch.setattr(_autstream, "NATIVE", False)
        monkeypatch.setattr(aut, "sort_by_source", None)
        monkeypatch.setattr(aut, "count_touched", None)
        twin = lts.read_aut(path, compiled=True)
        for name in ("src", "act", "dst", "out_ptr"):
            assert np.array_equal(getattr(native, name), getattr(twin, name))
        assert native.actions == twin.actions and native.duplicates == twin.duplicates


class TestSortBySource:
    @pytest.mark.skipif(aut.sort_by_source is None, reason="the compiled module is not built")
    @given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 3), st.integers(0, 5)), max_size=9))
    def test_in_place_sorting_equals_numpy(self, rows) -> None:
        rows.sort(key=lambda r: r[0])  # in source order, as tools write files
        arrays = [np.array([r[i] for r in rows], dtype=np.int32) for i in range(3)]
        fast = aut._sorted_unique([a.copy() for a in arrays], 6, 4, None)
        saved = aut.sort_by_source
        try:
            aut.sort_by_source = None
            slow = aut._sorted_unique([a.copy() for a in arrays], 6, 4, None)
        finally:
            aut.sort_by_source = saved
        for x, y in zip(fast[:3], slow[:3], strict=True):
            assert x.tolist() == y.tolist()
        assert fast[4] == slow[4] == len(rows) - len(set(rows))

    @pytest.mark.skipif(aut.sort_by_source is None, reason="the compiled module is not built")
    def test_input_out_of_source_order_is_left_alone(self) -> None:
        src = np.array([2, 1], dtype=np.int32)
        act = np.zeros(2, dtype=np.int32)
        assert aut.sort_by_source(src, act, act.copy()) == -1
        assert src.tolist() == [2, 1]


# --------------------------------------------------------------------------
# bounds: issue 27 item 6


class EndlessJunk:
    """A valid header, then junk for ever: a generator as a file object.

    It fails the test if the whole input is asked for (``read()``, what the
    reader did before streaming) or if more than ``limit`` bytes are read.
    """

    def __init__(self, junk: bytes, limit: int = 64 * MB) -> None:
        self.junk = junk
        self.given = 0
        self.limit = limit

    def read(self, size: int = -1) -> bytes:
        if size is None or size < 0:
            raise AssertionError("read() of an endless input: it would never return")
        if self.given > self.limit:
            raise AssertionError(f"{self.given} bytes read from an endless input")
        head = b"des (0, 100, 10)\n" if self.given == 0 else b""
        self.given += size
        body = self.junk * (size // len(self.junk) + 1)
        return (head + body)[:size]


def peak(run: Callable[[], Any]) -> tuple[int, Any]:
    tracemalloc.start()
    try:
        try:
            result: Any = run()
        except Exception as err:
            result = err
        return tracemalloc.get_traced_memory()[1], result
    finally:
        tracemalloc.stop()


JUNK = [b"\x00", b"(0, a, 1)\n(\x07)junk\n", b"9", b"((((,,,,", b"\xff\xfe\n"]


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("native", PARSERS)
class TestEndlessInput:
    @pytest.mark.parametrize("junk", JUNK)
    def test_an_endless_malformed_stream_is_refused_within_its_first_chunk(
        self, compiled, native, junk, monkeypatch
    ) -> None:
        monkeypatch.setattr(_autstream, "NATIVE", native)
        source = EndlessJunk(junk)
        used, outcome = peak(lambda: lts.read_aut(source, compiled=compiled))
        assert isinstance(outcome, LtsFormatError), outcome
        assert outcome.line == 2 or (outcome.line == 3 and junk.startswith(b"(0, a, 1)"))
        assert source.given <= 2 * _autstream.READ_SIZE + _autgrammar.LINE_LIMIT
        assert used < 32 * MB

    def test_endless_valid_lines_are_refused_past_the_declared_count(
        self, compiled, native, monkeypatch
    ) -> None:
        monkeypatch.setattr(_autstream, "NATIVE", native)
        source = EndlessJunk(b"(3, a, 4)\n")
        _, outcome = peak(lambda: lts.read_aut(source, compiled=compiled))
        assert isinstance(outcome, LtsFormatError) and outcome.line == 102
        assert "beyond the 100" in str(outcome)

    @pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
    def test_a_fifo_fed_junk_for_ever_is_refused(self, compiled, native, tmp_path, monkeypatch):
        monkeypatch.setattr(_autstream, "NATIVE", native)
        fifo = tmp_path / "endless.aut"
        os.mkfifo(fifo)
        written = [0]

        def feed() -> None:
            try:
                with open(fifo, "wb") as f:
                    f.write(b"des (0, 10, 5)\n")
                    while written[0] < 1 << 28:  # stops when the reader closes its end
                        f.write(b"(0, a, 1)\n\x00\x00 junk ) ( \n" * 4096)
                        written[0] += 4096 * 25
            except (BrokenPipeError, OSError):
                pass

        writer = threading.Thread(target=feed, daemon=True)
        writer.start()
        used, outcome = peak(lambda: lts.read_aut(fifo, compiled=compiled))
        writer.join(timeout=60)
        assert isinstance(outcome, LtsFormatError) and outcome.line == 3, outcome
        assert not writer.is_alive()
        assert written[0] < 64 * MB
        assert used < 32 * MB


def test_reading_holds_the_arrays_not_the_file(tmp_path: Path, monkeypatch) -> None:
    """Peak memory of a read: the transition arrays and a chunk, never the file's bytes."""
    monkeypatch.setattr(_autstream, "READ_SIZE", 1 << 16)
    path = tmp_path / "big.aut"
    rng = np.random.default_rng(0)
    m = 300_000
    src = np.sort(rng.integers(0, 50_000, m))
    with open(path, "w") as f:
        f.write(f"des (0, {m}, 50000)\n")
        for lo in range(0, m, 1 << 15):
            rows = zip(src[lo : lo + (1 << 15)], rng.integers(0, 9, 1 << 15), strict=False)
            f.write("".join(f'({s}, "label {a}", {(s * 7 + a) % 50000})\n' for s, a in rows))
    size = path.stat().st_size
    used, C = peak(lambda: lts.read_aut(path, compiled=True))
    assert isinstance(C, lts.CompiledLTS) and C.n_transitions + C.duplicates == m
    arrays = 12 * m + 8 * (50_000 + 1)
    assert used < 1.5 * arrays + 2 * MB
    assert used < size  # the file is ~26 bytes a line, the arrays 12
