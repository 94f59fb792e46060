"""Reading an ``.aut`` input as a stream, in bounded chunks (issue 24, issue 27 item 6).

The reader never holds the whole file: it reads the header (at most
:data:`~lts._autgrammar.HEADER_LIMIT` bytes), then chunks of
:data:`READ_SIZE` bytes, and parses the complete lines of each into three
``int32`` arrays grown in place. Its memory is those arrays plus one chunk
(plus the partial line carried to the next, at most
:data:`~lts._autgrammar.LINE_LIMIT` bytes), whatever the input: an endless
or malformed stream is refused within the chunk holding its first bad line.

Two line parsers share the driver :func:`stream`: the compiled one
(``lts._autparse``, built from ``lts/_autparse.c`` when a C compiler is
there) and its pure-Python twin (the vectorised recogniser of
:mod:`lts._autgrammar` per chunk, the regular expression per line where it
is in doubt). Either stops at a line it does not accept; the driver then
asks :func:`lts._autgrammar.check_line`, which says what is wrong with it,
so both give the same errors, at the same lines, as the whole-file
reference :func:`lts._autgrammar.parse_reference`.

A file's last lines may be blanks (`` \\t\\r\\n``): they are not lines of the
file, and the last line before them is read without its trailing blanks.
The driver learns that a bad line is such a last line by reading on (in
bounded memory) until it meets something that is not blank, or the end.
"""

from __future__ import annotations

import io
import os
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from lts._autgrammar import (
    BOM,
    HEADER,
    HEADER_LIMIT,
    HEADER_START,
    LINE_LIMIT,
    TRAILING,
    Diagnosis,
    Header,
    Parsed,
    check_line,
    new_label,
    parse_header,
    pieces,
    recognise_chunk,
    too_few,
)
from lts._validate import require_path
from lts.errors import LtsFormatError, LtsTypeError

try:  # the compiled line parser (setup.py); without it the Python twin reads alike
    from lts._autparse import Parser as NativeParser
except ImportError:  # pragma: no cover - an install without a C compiler
    NativeParser = None  # type: ignore[misc, assignment]

__all__ = ["NATIVE", "READ_SIZE", "Digest", "stream"]

#: Whether the compiled line parser is available.
NATIVE = NativeParser is not None
#: Bytes per read of the input: the chunk the parsers work on.
READ_SIZE = 1 << 22
#: The read buffer's first size; it doubles while reads fill it.
_FIRST_BUFFER = 1 << 16
#: The least capacity the transition arrays start with or grow by.
_MIN_CAPACITY = 1 << 16
#: Bytes per line the arrays are first sized for, when the file's size is known
#: (tools write 15 to 40); more lines grow them in place, without a copy.
_BYTES_PER_LINE = 16

_END = None  # what handling a bad line returns when it was the end of the file


class Digest(NamedTuple):
    """The size and CRC-32 of every byte read, to match a file with its sidecar."""

    size: int
    crc32: int


# --------------------------------------------------------------------------
# the input


class _Input:
    """Reads bytes into a buffer from a path or a file object, counting them."""

    def __init__(self, source: Any, checksum: bool) -> None:
        self.checksum = checksum
        self.size = 0
        self.crc = 0
        self.pending = b""  # bytes a read gave beyond what was asked
        self.readinto = None
        self.text = isinstance(source, io.TextIOBase)
        if not self.text and callable(getattr(source, "readinto", None)):
            self.readinto = source.readinto
        read = getattr(source, "read", None)
        if not callable(read):
            raise LtsTypeError(
                f"expected a path or a file object to read .aut from, got {type(source).__name__}"
            )
        self.read_method = read

    def _count(self, data: Any) -> None:
        self.size += len(data)
        if self.checksum:
            self.crc = zlib.crc32(data, self.crc)

    def read(self, size: int) -> bytes:
        """At most ``size`` bytes (fewer at the end, or as a pipe gives them)."""
        if self.pending:
            piece, self.pending = self.pending[:size], self.pending[size:]
            return piece
        want = max(1, size // 4) if self.text else size  # a character is at most 4 bytes
        piece = _as_bytes(self.read_method(want))
        if len(piece) > size:
            piece, self.pending = piece[:size], piece[size:]
        self._count(piece)
        return piece

    def fill(self, buf: bytearray, start: int) -> int:
        """Read into ``buf[start:]``; the number of bytes read, 0 at the end."""
        room = len(buf) - start
        if self.readinto is not None and not self.pending:
            view = memoryview(buf)[start:]
            try:
                n = self.readinto(view)
            finally:
                view.release()
            if n is None:  # a non-blocking stream with nothing yet
                n = 0
            if not isinstance(n, int) or not 0 <= n <= room:
                raise LtsTypeError(f"the file object's readinto() gave {n!r}, expected a count")
            if n:
                with memoryview(buf) as whole:
                    self._count(whole[start : start + n])
            return n
        piece = self.read(room)
        buf[start : start + len(piece)] = piece
        return len(piece)


def _as_bytes(data: Any) -> bytes:
    if isinstance(data, str):
        # A lone surrogate (from surrogateescape) becomes bytes that are not
        # UTF-8, which the parsers then report at their line.
        return data.encode("utf-8", "surrogatepass")
    if isinstance(data, bytes | bytearray | memoryview):
        return bytes(data)
    raise LtsTypeError(f"reading the file object gave {type(data).__name__}, expected str or bytes")


@contextmanager
def _opened(source: Any, checksum: bool) -> Iterator[tuple[_Input, int | None]]:
    """The input, and its size in bytes when it is a regular file."""
    if isinstance(source, str | os.PathLike):
        with open(require_path(source, "the .aut path"), "rb", buffering=0) as f:
            size = None
            try:
                st = os.fstat(f.fileno())
                if _is_regular(st.st_mode):
                    size = st.st_size
            except OSError:  # pragma: no cover - fstat of an open file
                pass
            yield _Input(f, checksum), size
        return
    yield _Input(source, checksum), None


def _is_regular(mode: int) -> bool:
    import stat

    return stat.S_ISREG(mode)


def _read_head(source: _Input) -> bytes:
    """The first bytes of the input up to the header's line feed, the header checked.

    Read and checked first, so that an endless or huge input with no header
    (``/dev/zero``, a binary file) costs one small read.
    """
    head, ended = b"", False
    while b"\n" not in head and len(head) < HEADER_LIMIT:
        piece = source.read(HEADER_LIMIT - len(head))
        if not piece:
            ended = True
            break
        head += piece
    first = head[len(BOM) :] if head.startswith(BOM) else head
    newline = first.find(b"\n")
    line = first if newline < 0 else first[:newline]
    if newline < 0 and not ended:
        if HEADER_START.fullmatch(line) is None:
            raise Diagnosis(line, 1).header()
        raise LtsFormatError(
            f"the header line is longer than {HEADER_LIMIT} bytes; "
            "expected 'des (initial, n_transitions, n_states)'",
            line=1,
        )
    if HEADER.fullmatch(line) is None:
        raise Diagnosis(line, 1).header()
    return head


# --------------------------------------------------------------------------
# where the transitions go


class _Arrays:
    """The transitions read so far: three int32 arrays, grown in place."""

    def __init__(self, capacity: int, limit: int) -> None:
        self.limit = limit  # never more than the header declares
        self.src = np.empty(capacity, dtype=np.int32)
        self.act = np.empty(capacity, dtype=np.int32)
        self.dst = np.empty(capacity, dtype=np.int32)
        self.count = 0

    @property
    def capacity(self) -> int:
        return len(self.src)

    def reserve(self, k: int) -> None:
        """Room for ``k`` more transitions (as far as the declared count allows)."""
        need = min(self.count + k, self.limit)
        if need <= self.capacity:
            return
        new = min(max(need, 2 * self.capacity, _MIN_CAPACITY), self.limit)
        # In place: a large block is remapped, not copied, so growing costs no
        # second copy of the arrays.
        for arr in (self.src, self.act, self.dst):
            arr.resize(new, refcheck=False)

    def append(self, s: int, a: int, t: int) -> None:
        self.reserve(1)
        k = self.count
        self.src[k], self.act[k], self.dst[k] = s, a, t
        self.count = k + 1

    def extend(
        self, s: npt.NDArray[np.int64], a: npt.NDArray[np.int32], t: npt.NDArray[np.int64]
    ) -> None:
        self.reserve(len(s))
        k = self.count
        self.src[k : k + len(s)] = s
        self.act[k : k + len(s)] = a
        self.dst[k : k + len(s)] = t
        self.count = k + len(s)

    def finish(self) -> tuple[npt.NDArray[np.int32], ...]:
        """The arrays cut to the transitions read (in place, without a copy)."""
        for arr in (self.src, self.act, self.dst):
            arr.resize(self.count, refcheck=False)
        return self.src, self.act, self.dst


# --------------------------------------------------------------------------
# the two line parsers


class _NativeLines:
    """The compiled parser of ``lts/_autparse.c``."""

    def __init__(self, header: Header) -> None:
        assert NativeParser is not None
        self.parser = NativeParser(header.n_states, header.n_transitions, LINE_LIMIT)

    def feed(
        self, buf: bytearray, start: int, end: int, arrays: _Arrays, line: int
    ) -> tuple[int, int, int]:
        while True:
            pos, arrays.count, line, status = self.parser.feed(
                buf, start, end, arrays.src, arrays.act, arrays.dst, arrays.count, line
            )
            if status != 2:
                return pos, line, status
            arrays.reserve(_MIN_CAPACITY)  # full: grow and go on
            start = pos

    def intern(self, raw: bytes) -> int:
        return int(self.parser.intern(raw))

    @property
    def labels(self) -> list[str]:
        return list(self.parser.labels)


class _PythonLines:
    """The pure-Python twin: the vectorised recogniser, and the regex where it doubts."""

    def __init__(self, header: Header) -> None:
        self.header = header
        self.index: dict[bytes, int] = {}
        self.labels: list[str] = []

    def intern(self, raw: bytes) -> int:
        j = self.index.get(raw)
        if j is None:
            self.labels.append(raw.decode("utf-8"))
            j = self.index[raw] = len(self.index)
        return j

    def feed(
        self, buf: bytearray, start: int, end: int, arrays: _Arrays, line: int
    ) -> tuple[int, int, int]:
        last = buf.rfind(b"\n", start, end)
        if last < 0:
            return start, line, 0
        stop = last + 1
        for a, b in pieces(buf, start, stop):
            k = self._vectorised(buf, a, b, arrays)
            if k is None:
                return self._by_line(buf, a, stop, arrays, line)
            line += k
        return stop, line, 0

    def _vectorised(self, buf: bytearray, start: int, end: int, arrays: _Arrays) -> int | None:
        """The lines ``buf[start:end]`` recognised at once; ``None`` if any is in doubt."""
        known = len(self.index)
        part = recognise_chunk(buf, start, end, self.index)
        ok = part is not None
        if part is not None:
            s, _, t = part
            n = self.header.n_states
            ok = int(s.max()) < n and int(t.max()) < n
            ok = ok and arrays.count + len(s) <= self.header.n_transitions
        if ok:
            try:
                new = [raw.decode("utf-8") for raw in list(self.index)[known:]]
            except UnicodeDecodeError:
                ok = False
        if not ok or part is None:
            for raw in list(self.index)[known:]:  # the line by line pass numbers them
                del self.index[raw]
            return None
        self.labels.extend(new)
        arrays.extend(*part)
        return len(part[0])

    def _by_line(
        self, buf: bytearray, start: int, stop: int, arrays: _Arrays, line: int
    ) -> tuple[int, int, int]:
        pos = start
        while pos < stop:
            e = buf.find(b"\n", pos, stop)
            raw_line = bytes(buf[pos:e])
            try:
                s, raw, t = check_line(raw_line, line, self.header, arrays.count)
                if raw not in self.index:
                    new_label(raw, line)
            except LtsFormatError:
                return pos, line, 1  # the driver says why, knowing what follows
            arrays.append(s, self.intern(raw), t)
            pos, line = e + 1, line + 1
        return stop, line, 0


# --------------------------------------------------------------------------
# the driver


class _Driver:
    def __init__(self, source: _Input, header: Header, lines: Any, arrays: _Arrays) -> None:
        self.source = source
        self.header = header
        self.lines = lines
        self.arrays = arrays
        self.ended = False  # the input gave its last byte

    def _rest_is_blank(self, buf: bytearray, start: int, fill: int) -> bool:
        """Whether everything after ``buf[start:fill]`` and the unread input is blank.

        Reads on in ``buf`` (whose content is not needed any more: the
        caller raises or ends either way), so memory stays bounded.
        """
        if bytes(buf[start:fill]).strip(TRAILING):
            return False
        while not self.ended:
            n = self.source.fill(buf, 0)
            if n == 0:
                self.ended = True
            elif bytes(buf[:n]).strip(TRAILING):
                return False
        return True

    def _add(self, s: int, raw: bytes, t: int, number: int) -> None:
        new_label(raw, number)  # raises if the label is new and not UTF-8
        self.arrays.append(s, self.lines.intern(raw), t)

    def bad_line(self, line: bytes, number: int, buf: bytearray, after: int, fill: int) -> bool:
        """Handle a line a parser stopped at; ``True`` when the file ends with it."""
        try:
            s, raw, t = check_line(line, number, self.header, self.arrays.count)
            self._add(s, raw, t, number)
            return False  # the parser was only cautious
        except LtsFormatError:
            if not self._rest_is_blank(buf, after, fill):
                raise
        last = line.rstrip(TRAILING)  # the file's last line, its trailing blanks dropped
        if last:
            s, raw, t = check_line(last, number, self.header, self.arrays.count)
            self._add(s, raw, t, number)
        return True

    def long_line(self, buf: bytearray, pos: int, fill: int, number: int) -> None:
        """Handle a partial line already longer than the limit (raises, or reads it to the end)."""
        content = bytes(buf[pos:fill]).rstrip(TRAILING)
        if len(content) > LINE_LIMIT or not self._rest_is_blank(buf, fill, fill):
            check_line(bytes(buf[pos:fill]), number, self.header, self.arrays.count)
            raise AssertionError("unreachable: the line is too long")  # pragma: no cover
        if content:  # the file's last line, followed by blanks only
            s, raw, t = check_line(content, number, self.header, self.arrays.count)
            self._add(s, raw, t, number)

    def run(self, leftover: bytes) -> None:
        # The buffer starts small and doubles while reads fill it, up to a
        # chunk and the longest line carried over from the one before.
        largest = READ_SIZE + LINE_LIMIT + 2
        buf = bytearray(max(_FIRST_BUFFER, 2 * len(leftover)))
        fill = len(leftover)
        buf[:fill] = leftover
        line = 2
        full = False
        while True:
            if not self.ended:
                if len(buf) < largest and (full or 2 * fill > len(buf)):
                    buf.extend(bytes(min(len(buf), largest - len(buf))))
                room = len(buf) - fill
                n = self.source.fill(buf, fill)
                full = n == room
                if n == 0:
                    self.ended = True
                fill += n
            if self.ended and fill and buf[fill - 1] != 0x0A:
                if fill == len(buf):
                    buf.append(0)
                buf[fill] = 0x0A  # the last line needs no line feed; give it one
                fill += 1
            pos = 0
            while True:
                pos, line, status = self.lines.feed(buf, pos, fill, self.arrays, line)
                if status == 0:
                    break
                e = buf.find(b"\n", pos, fill)
                if self.bad_line(bytes(buf[pos:e]), line, buf, e + 1, fill):
                    return
                pos, line = e + 1, line + 1
            if self.ended:
                return
            rest = fill - pos
            if rest > LINE_LIMIT:
                self.long_line(buf, pos, fill, line)
                return
            buf[:rest] = buf[pos:fill]
            fill = rest


def stream(
    source: Any, *, native: bool | None = None, checksum: bool = False
) -> tuple[Header, Parsed, Digest]:
    """Parse an ``.aut`` input in bounded chunks.

    ``source`` is a path or a file object (text or binary); ``native``
    chooses the compiled parser (``None``: it when available, else the
    Python twin). Returns the header, the transitions in file order with
    the labels, and the digest of the bytes read (its CRC only with
    ``checksum=True``). Raises :class:`~lts.LtsFormatError` at the first
    bad line.
    """
    use_native = NATIVE if native is None else bool(native)
    if use_native and not NATIVE:
        raise LtsTypeError("the compiled .aut parser is not built in this install")
    with _opened(source, checksum) as (reader, size):
        head = _read_head(reader)
        header = parse_header(head)
        leftover = head[header.body :]
        capacity = header.n_transitions
        if size is not None:
            capacity = min(capacity, max(_MIN_CAPACITY, size // _BYTES_PER_LINE))
        else:
            capacity = min(capacity, _MIN_CAPACITY)
        arrays = _Arrays(capacity, header.n_transitions)
        lines = _NativeLines(header) if use_native else _PythonLines(header)
        _Driver(reader, header, lines, arrays).run(leftover)
        if arrays.count < header.n_transitions:
            raise too_few(header, arrays.count)
        src, act, dst = arrays.finish()
        return header, Parsed(src, act, dst, lines.labels), Digest(reader.size, reader.crc)
