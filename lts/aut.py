"""Reading and writing the Aldebaran ``.aut`` format (SPEC §4 and §7).

``.aut`` is the plain-text LTS format of CADP, mCRL2 and LTSmin, and of the
VLTS benchmark suite. A file is a header and one transition per line::

    des (0, 3, 2)
    (0, "send(d1, true)", 1)
    (1, i, 0)
    (1, "tau", 1)

The header gives the initial state, the number of transition lines and the
number of states; states are numbered ``0..n_states-1``.

The grammar this module accepts, and writes (the choices the format leaves
open are written down in ``docs/interchange.md``):

- blanks (spaces, tabs) anywhere between tokens; lines end in LF or CR LF;
  the last line needs no line break; trailing blank lines are ignored, a
  blank line anywhere else is an error;
- a label is quoted, ``"..."``, and then holds anything but a line break
  (commas, parentheses, blanks, and ``"`` too: as in CADP, the closing quote
  is the last ``"`` before the final ``, target)``); or it is bare, and then
  holds no ``"`` and no ``,``, and its surrounding blanks are not part of it;
  ``"a"`` and ``a`` are the same label;
- every state number, the initial state's included, lies in
  ``0..n_states-1``, and the header's transition count equals the number of
  transition lines; a transition repeated on several lines is kept once and
  the repeats are counted (``duplicates``);
- a header may declare states that no transition touches (isolated states),
  but at most ``max_isolated`` of them (default :data:`DEFAULT_MAX_ISOLATED`):
  reading costs memory in proportion to the transitions, not to the declared
  count, so a 22-byte ``des (0, 0, 2147483647)`` is an error, not 2³¹ states;
- the header line is at most :data:`HEADER_LIMIT` bytes, so an endless input
  such as ``/dev/zero`` is refused after one read.

Reading is a fast vectorised pass (numpy over the whole file, one chunk at a
time) that only *recognises* valid input; on any doubt it hands over to the
line-by-line reference parser, which finds the first bad line and says what it
expected there. Errors stay precise while valid files read at over a
million transitions per second of CPU time (``benchmarks/bench_aut.py``).
"""

from __future__ import annotations

import gc
import io
import os
import re
from collections.abc import Hashable, Iterable, Mapping
from typing import IO, Any, Literal, NamedTuple, overload

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts._validate import require_count, require_path
from lts.compiled import CompiledLTS
from lts.core import check_world
from lts.errors import LtsError, LtsFormatError, LtsTypeError

__all__ = ["DEFAULT_MAX_ISOLATED", "HEADER_LIMIT", "MAX_STATES", "read_aut", "write_aut"]

#: The largest state count the compiled form can index (its arrays are int32).
MAX_STATES = int(np.iinfo(np.int32).max)
#: The default of ``read_aut(max_isolated=...)``: how many declared states no
#: transition may touch. Each costs a node (about 400 bytes in a networkx
#: graph), so 2^16 of them stay within some 30 MB.
DEFAULT_MAX_ISOLATED = 1 << 16
#: The longest header line read, in bytes; the first read of an input is this
#: long, so an input without a line break is refused after one read.
HEADER_LIMIT = 1 << 12
#: The most digits a number of the file may have: more would exceed any count
#: the reader can hold (and ``int()`` refuses over 4300 digits).
_MAX_DIGITS = 18

_BOM = b"\xef\xbb\xbf"
_HEADER = re.compile(
    rb"[ \t]*des[ \t]*\([ \t]*(\d+)[ \t]*,[ \t]*(\d+)[ \t]*,[ \t]*(\d+)[ \t]*\)[ \t]*\r?"
)
# One transition line (without its LF). Group 2 is a quoted label's content,
# group 3 a bare label; the greedy quoted group makes the closing quote the
# last one before ", target)".
_TRANSITION = re.compile(
    rb"[ \t]*\([ \t]*(\d+)[ \t]*,[ \t]*"
    rb'(?:"([^\r\n]*)"|([^",\r\n \t](?:[^",\r\n]*[^",\r\n \t])?))'
    rb"[ \t]*,[ \t]*(\d+)[ \t]*\)[ \t]*\r?"
)
# A prefix of a header line, for refusing a too long one that starts well.
_HEADER_START = re.compile(rb"[ \t]*des[ \t]*\([ \t\d,]*")
# Labels written without quotes: identifiers, as VLTS writes "i" and "MIRQ2".
_BARE_LABEL = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

Source = str | os.PathLike[str] | IO[str] | IO[bytes]


class _Header(NamedTuple):
    initial: int
    n_transitions: int
    n_states: int
    body: int  # byte offset where the transition lines start


class _Parsed(NamedTuple):
    src: npt.NDArray[np.int32]
    act: npt.NDArray[np.int32]
    dst: npt.NDArray[np.int32]
    labels: list[str]  # by action index, in order of first appearance


# --------------------------------------------------------------------------
# input


def _read_bytes(source: Any) -> bytes:
    """All of ``source``, refusing at the first read an input whose header is not one."""
    if isinstance(source, str | os.PathLike):
        with open(require_path(source, "the .aut path"), "rb") as f:
            return _read_checked(f.read)
    read = getattr(source, "read", None)
    if not callable(read):
        raise LtsTypeError(
            f"expected a path or a file object to read .aut from, got {type(source).__name__}"
        )
    return _read_checked(read)


def _as_bytes(data: Any) -> bytes:
    if isinstance(data, str):
        # A lone surrogate (from surrogateescape) becomes bytes that are not
        # UTF-8, which the parsers then report at their line.
        return data.encode("utf-8", "surrogatepass")
    if isinstance(data, bytes | bytearray | memoryview):
        return bytes(data)
    raise LtsTypeError(f"reading the file object gave {type(data).__name__}, expected str or bytes")


def _read_checked(read: Any) -> bytes:
    # The header is read and checked first, so that an endless or huge input
    # with no header (/dev/zero, a binary file) costs one small read.
    head, ended = b"", False
    while b"\n" not in head and len(head) < HEADER_LIMIT:
        piece = _as_bytes(read(HEADER_LIMIT - len(head)))
        if not piece:
            ended = True
            break
        head += piece
    first = head[len(_BOM) :] if head.startswith(_BOM) else head
    newline = first.find(b"\n")
    line = first if newline < 0 else first[:newline]
    if newline < 0 and not ended:
        if _HEADER_START.fullmatch(line) is None:
            raise _Diagnosis(line, 1).header()
        raise LtsFormatError(
            f"the header line is longer than {HEADER_LIMIT} bytes; "
            "expected 'des (initial, n_transitions, n_states)'",
            line=1,
        )
    if _HEADER.fullmatch(line) is None:
        raise _Diagnosis(line, 1).header()
    return head if ended else head + _as_bytes(read())


def _show(text: bytes, limit: int = 40) -> str:
    """A short printable rendering of some input, for messages."""
    s = text.decode("utf-8", "replace")
    return repr(s if len(s) <= limit else s[:limit] + "...")


class _Diagnosis:
    """Walks a line that failed its regular expression and says what was expected.

    Only used for messages: the regular expressions decide what is valid.
    """

    def __init__(self, line: bytes, number: int) -> None:
        self.text = line[:-1] if line.endswith(b"\r") else line
        self.pos = 0
        self.number = number

    def fail(self, expected: str) -> LtsFormatError:
        rest = self.text[self.pos :]
        if not rest:
            got = "the end of the line"
        elif rest[:1] == b"\r":
            got = "a carriage return inside the line"
        else:
            got = _show(rest, 20)
        return LtsFormatError(f"expected {expected}, got {got}", line=self.number)

    def blanks(self) -> None:
        while self.text[self.pos : self.pos + 1] in (b" ", b"\t"):
            self.pos += 1

    def token(self, token: bytes, expected: str) -> None:
        self.blanks()
        if not self.text.startswith(token, self.pos):
            raise self.fail(expected)
        self.pos += len(token)

    def digits(self, expected: str) -> None:
        self.blanks()
        start = self.pos
        while self.text[self.pos : self.pos + 1].isdigit():
            self.pos += 1
        if self.pos == start:
            raise self.fail(expected)

    def label(self) -> None:
        self.blanks()
        if self.text.startswith(b'"', self.pos):
            close = self.text.rfind(b'"')
            if close == self.pos:
                raise self.fail("a closing '\"' for the quoted label")
            self.pos = close + 1
            return
        start = self.pos
        while self.pos < len(self.text) and self.text[self.pos] not in b',"':
            self.pos += 1
        if self.text[self.pos : self.pos + 1] == b'"':
            raise self.fail("',' after the bare label (a label holding '\"' must be quoted)")
        if not self.text[start : self.pos].strip(b" \t"):
            self.pos = start
            raise self.fail("a label, quoted or bare")

    def end(self) -> None:
        self.blanks()
        if self.pos != len(self.text):
            raise self.fail("the end of the line")

    def header(self) -> LtsFormatError:
        self.token(b"des", "the header 'des (initial, n_transitions, n_states)'")
        self.token(b"(", "'(' after 'des'")
        self.digits("the initial state number")
        self.token(b",", "',' after the initial state")
        self.digits("the number of transitions")
        self.token(b",", "',' after the number of transitions")
        self.digits("the number of states")
        self.token(b")", "')' to close the header")
        self.end()
        return self.fail("a header 'des (initial, n_transitions, n_states)'")

    def transition(self) -> LtsFormatError:
        if not self.text.strip(b" \t"):
            return LtsFormatError(
                "expected a transition '(from, label, to)', got a blank line "
                "(blank lines are accepted only at the end of the file)",
                line=self.number,
            )
        self.token(b"(", "'(' to open a transition '(from, label, to)'")
        self.digits("the source state number")
        self.token(b",", "',' after the source state")
        self.label()
        self.token(b",", "',' after the label")
        self.digits("the target state number")
        self.token(b")", "')' to close the transition")
        self.end()
        return self.fail("a transition '(from, label, to)'")


def _parse_header(data: bytes) -> _Header:
    start = len(_BOM) if data.startswith(_BOM) else 0
    newline = data.find(b"\n", start)
    end = len(data) if newline < 0 else newline
    line = data[start:end]
    match = _HEADER.fullmatch(line)
    if match is None:
        raise _Diagnosis(line, 1).header()
    for name, digits in zip(
        ("initial state", "number of transitions", "number of states"), match.groups(), strict=True
    ):
        if len(digits) > _MAX_DIGITS:
            raise LtsFormatError(
                f"the {name} {_show(digits)} has {len(digits)} digits, more than any count "
                f"this reader holds ({_MAX_DIGITS})",
                line=1,
            )
    initial, n_transitions, n_states = (int(g) for g in match.groups())
    if n_states > MAX_STATES:
        raise LtsFormatError(
            f"the header declares {n_states} states, more than the {MAX_STATES} "
            "the compiled form can index",
            line=1,
        )
    if initial >= n_states:
        raise LtsFormatError(
            f"the initial state {initial} is out of range: the header declares "
            f"{n_states} states, numbered 0..{n_states - 1}",
            line=1,
        )
    return _Header(initial, n_transitions, n_states, end + 1)


def _body(data: bytes, header: _Header) -> tuple[int, int]:
    """Where the transition lines start and end in ``data``.

    Trailing blank lines (and a final line break) are not transitions. The
    bounds are offsets rather than a copy, which for a large file would cost
    as much memory again.
    """
    end = len(data)
    start = min(header.body, end)
    while end > start:
        tail = data[max(start, end - 4096) : end]
        kept = len(tail.rstrip(b" \t\r\n"))
        end -= len(tail) - kept
        if kept:
            break
    return start, end


def _out_of_range(which: str, state: bytes, header: _Header, number: int) -> LtsFormatError:
    return LtsFormatError(
        f"the {which} state {state.decode('ascii') if len(state) <= 40 else _show(state)} "
        "is out of range: the header declares "
        f"{header.n_states} states, numbered 0..{header.n_states - 1}",
        line=number,
    )


def _too_few(header: _Header, count: int) -> LtsFormatError:
    return LtsFormatError(
        f"the header declares {header.n_transitions} transitions, but the file holds {count}",
        line=1,
    )


def _parse_slow(data: bytes, header: _Header) -> _Parsed:
    """The reference parser: line by line, raising at the first bad line."""
    start, end = _body(data, header)
    lines = data[start:end].split(b"\n") if end > start else []
    src = np.empty(len(lines), dtype=np.int32)
    dst = np.empty(len(lines), dtype=np.int32)
    act = np.empty(len(lines), dtype=np.int32)
    index: dict[bytes, int] = {}
    labels: list[str] = []
    for k, line in enumerate(lines):
        number = k + 2
        match = _TRANSITION.fullmatch(line)
        if match is None:
            raise _Diagnosis(line, number).transition()
        # A number of more digits is out of range whatever the header says
        # (and int() refuses over 4300 digits).
        s = int(match[1]) if len(match[1]) <= _MAX_DIGITS else header.n_states
        t = int(match[4]) if len(match[4]) <= _MAX_DIGITS else header.n_states
        if s >= header.n_states:
            raise _out_of_range("source", match[1], header, number)
        if t >= header.n_states:
            raise _out_of_range("target", match[4], header, number)
        if k >= header.n_transitions:
            raise LtsFormatError(
                f"a transition beyond the {header.n_transitions} the header declares",
                line=number,
            )
        raw = match[2] if match[2] is not None else match[3]
        j = index.get(raw)
        if j is None:
            try:
                labels.append(raw.decode("utf-8"))
            except UnicodeDecodeError as err:
                raise LtsFormatError(
                    f"expected a label in UTF-8, got {_show(raw)} ({err.reason})", line=number
                ) from err
            j = index[raw] = len(index)
        src[k], act[k], dst[k] = s, j, t
    if len(lines) < header.n_transitions:
        raise _too_few(header, len(lines))
    return _Parsed(src, act, dst, labels)


# --------------------------------------------------------------------------
# the fast path

# Byte classes for the automata that recognise the two number fields.
_BL, _DG, _OP, _CL, _CM, _NL, _CR, _OT = range(8)
_CLASS = np.full(256, _OT, dtype=np.intp)
_CLASS[[ord(" "), ord("\t")]] = _BL
_CLASS[ord("0") : ord("9") + 1] = _DG
_CLASS[ord("(")] = _OP
_CLASS[ord(")")] = _CL
_CLASS[ord(",")] = _CM
_CLASS[ord("\n")] = _NL
_CLASS[ord("\r")] = _CR

_ERR, _DONE, _START = 0, 1, 2


class _Automaton(NamedTuple):
    """A byte-level automaton with a number register, as lookup tables.

    All tables are indexed by ``256 * state + byte``. ``step`` holds the next
    state times 256, so that a step is one addition and one lookup; ``mul``
    is 10 and ``add`` the digit's value where the move reads a digit of the
    number, else 1 and 0. State 0 rejects, 1 accepts (both absorbing), 2 is
    the start.
    """

    step: npt.NDArray[np.intp]
    mul: npt.NDArray[np.int64]
    add: npt.NDArray[np.int64]


def _automaton(rows: dict[int, dict[int, int]], digits: int) -> _Automaton:
    n_states = max(rows) + 1
    by_class = np.full((n_states, 8), _ERR, dtype=np.intp)
    by_class[_DONE, :] = _DONE
    for state, moves in rows.items():
        for cls, nxt in moves.items():
            by_class[state, cls] = nxt
    step = by_class[:, _CLASS]  # (state, byte)
    reads_digit = (step == digits) & (_CLASS == _DG)
    value = np.arange(256, dtype=np.int64) - ord("0")
    mul = np.where(reads_digit, 10, 1).astype(np.int64).ravel()
    add = np.where(reads_digit, value, 0).astype(np.int64).ravel()
    return _Automaton((step * 256).ravel(), mul, add)


# Forward from a line's start, "[ \t]*\([ \t]*\d+[ \t]*," up to its first
# comma: 2 leading blanks, 3 after "(", 4 digits, 5 blanks after them.
_SOURCE = _automaton(
    {
        2: {_BL: 2, _OP: 3},
        3: {_BL: 3, _DG: 4},
        4: {_DG: 4, _BL: 5, _CM: _DONE},
        5: {_BL: 5, _CM: _DONE},
    },
    digits=4,
)
# Backward from a line's LF, ",[ \t]*\d+[ \t]*\)[ \t]*\r?\n" read right to
# left up to its last comma: 2 at the LF, 3 after it, 4 after "\r" or
# blanks, 5 after ")", 6 digits, 7 blanks before them.
_TARGET = _automaton(
    {
        2: {_NL: 3},
        3: {_CR: 4, _BL: 4, _CL: 5},
        4: {_BL: 4, _CL: 5},
        5: {_BL: 5, _DG: 6},
        6: {_DG: 6, _BL: 7, _CM: _DONE},
        7: {_BL: 7, _CM: _DONE},
    },
    digits=6,
)

#: Window width for the number fields and for the blanks around a label. A
#: line with wider ones (long runs of blanks, numbers of 12+ digits) is left
#: to the reference parser; tools do not write such lines.
_WIDTH = 16
#: Bytes per chunk of the fast path, so that its temporary arrays stay small.
_CHUNK = 1 << 20


def _run(
    windows: npt.NDArray[np.uint8], automaton: _Automaton, *, backward: bool
) -> npt.NDArray[np.int64] | None:
    """Run an automaton along the rows of ``windows``, all rows at once.

    Returns the number each row read, or ``None`` if some row rejects or has
    not accepted within its window. ``backward`` says the windows are
    reversed, so that digits come right to left.
    """
    m = len(windows)
    state = np.full(m, _START * 256, dtype=np.intp)
    value = np.zeros(m, dtype=np.int64)
    place = np.ones(m, dtype=np.int64)
    done = _DONE * 256
    columns = np.ascontiguousarray(windows.T)  # column by column is the access pattern
    for j in range(windows.shape[1]):
        index = state + columns[j]
        state = automaton.step[index]
        if backward:
            value += automaton.add[index] * place
            place *= automaton.mul[index]
        else:
            value = value * automaton.mul[index] + automaton.add[index]
        if j >= 3 and not np.any(state > done):
            break
    if not np.all(state == done):
        return None
    return value


def _chunks(data: bytes, start: int, stop: int) -> Iterable[tuple[int, int]]:
    """Split ``data[start:stop]`` into pieces of about ``_CHUNK`` bytes, at line ends."""
    while start < stop:
        end = data.find(b"\n", start + _CHUNK, stop)
        end = stop if end < 0 else end + 1
        yield start, end
        start = end


def _parse_chunk(
    data: bytes, start: int, end: int, index: dict[bytes, int]
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int32], npt.NDArray[np.int64]] | None:
    """Recognise the lines ``data[start:end]``; ``None`` if any is in doubt."""
    n = end - start
    # The chunk padded with line feeds, so that the last line ends in one and
    # every window stays inside the buffer.
    buf = np.full(n + 2 * _WIDTH, ord("\n"), dtype=np.uint8)
    buf[_WIDTH : _WIDTH + n] = np.frombuffer(data, dtype=np.uint8, count=n, offset=start)
    if data[end - 1 : end] != b"\n":
        n += 1  # the padding's first line feed ends the last line
    windows = np.lib.stride_tricks.sliding_window_view(buf, _WIDTH)
    feeds = np.flatnonzero(buf[_WIDTH : _WIDTH + n] == ord("\n")) + _WIDTH
    line_start = np.empty(len(feeds), dtype=np.int64)
    line_start[0] = _WIDTH
    line_start[1:] = feeds[:-1] + 1
    # A carriage return is only allowed right before a line feed.
    returns = np.flatnonzero(buf == ord("\r"))
    if len(returns) and not np.all(buf[returns + 1] == ord("\n")):
        return None
    head_windows = windows[line_start]
    src = _run(head_windows, _SOURCE, backward=False)
    if src is None:
        return None
    tail_windows = np.ascontiguousarray(windows[feeds - _WIDTH + 1][:, ::-1])
    dst = _run(tail_windows, _TARGET, backward=True)
    if dst is None:
        return None
    # Both automata accepted at the first comma they met: the line's first
    # and last comma, between which lies the label.
    c1 = line_start + np.argmax(head_windows == ord(","), axis=1)
    c2 = feeds - np.argmax(tail_windows == ord(","), axis=1)
    window = windows[c1 + 1]
    lo = c1 + 1 + np.argmin((window == ord(" ")) | (window == ord("\t")), axis=1)
    window = np.ascontiguousarray(windows[c2 - _WIDTH][:, ::-1])
    hi = c2 - np.argmin((window == ord(" ")) | (window == ord("\t")), axis=1)
    if not np.all(lo < c2):
        return None  # an empty label, or one comma only
    if np.any(_BLANKS[buf[lo]]) or np.any(_BLANKS[buf[hi - 1]]):
        return None  # 16 blanks in a row: leave it to the reference parser
    quoted = (buf[lo] == ord('"')) & (buf[hi - 1] == ord('"')) & (hi - lo >= 2)
    lo, hi = lo + quoted, hi - quoted
    length = hi - lo
    if int(length.max()) <= 2 * _WIDTH:
        # Such a label is its length, first 16 and last 16 bytes (overlapping).
        head = windows[lo] & _HEAD_MASK[length]
        tail = windows[hi - _WIDTH] & _TAIL_MASK[length]
        bare = np.flatnonzero(~quoted)
        if len(bare):
            # A bare label holds no comma and no quote. (Comparisons, because
            # a lookup table indexed by a uint8 array is slower.)
            h, t = head[bare], tail[bare]
            if np.any((h == ord(",")) | (h == ord('"')) | (t == ord(",")) | (t == ord('"'))):
                return None
        act = _intern(buf, lo, hi, index, length, head, tail)
    else:
        if not np.all(quoted):
            special = (buf == ord(",")) | (buf == ord('"'))
            before = np.cumsum(special, dtype=np.int32)
            if not np.all(quoted | (before[hi - 1] == before[lo - 1])):
                return None
        act = _intern(buf, lo, hi, index)
    return src, act, dst


# Odd 64-bit multipliers for mixing the words of a label into one hash.
_MIX = np.array(
    [0x9E3779B97F4A7C15, 0xBF58476D1CE4E5B9, 0x94D049BB133111EB, 0xD6E8FEB86659FD93],
    dtype=np.uint64,
)
# Row L keeps the first L bytes of a window (head) or its last L (tail).
_HEAD_MASK = np.where(np.arange(_WIDTH) < np.arange(2 * _WIDTH + 1)[:, None], 255, 0).astype(
    np.uint8
)
_TAIL_MASK = np.ascontiguousarray(_HEAD_MASK[:, ::-1])
_BLANKS = np.zeros(256, dtype=bool)
_BLANKS[[ord(" "), ord("\t")]] = True


def _intern(
    buf: npt.NDArray[np.uint8],
    lo: npt.NDArray[np.int64],
    hi: npt.NDArray[np.int64],
    index: dict[bytes, int],
    length: npt.NDArray[np.int64] | None = None,
    head: npt.NDArray[np.uint8] | None = None,
    tail: npt.NDArray[np.uint8] | None = None,
) -> npt.NDArray[np.int32]:
    """Number the labels ``buf[lo:hi]`` through ``index`` (first appearance first).

    A label of at most 32 bytes is determined by its ``length``, its first
    16 bytes (``head``, zero beyond the label) and its last 16 (``tail``).
    Given those, the labels are grouped by a hash of them and every group is
    checked exactly, so no Python object is made per line. Without them, or
    on a hash collision, labels go through the dictionary one by one.
    """
    if length is not None and head is not None and tail is not None and len(lo):
        words = (length.astype(np.uint64), *head.view(np.uint64).T, *tail.view(np.uint64).T)
        mixed = words[0].copy()
        for word, multiplier in zip(words[1:], _MIX, strict=True):
            mixed ^= word
            mixed *= multiplier
            mixed ^= mixed >> np.uint64(29)
        # (return_index would make np.unique sort stably, three times slower.)
        groups, inverse = np.unique(mixed, return_inverse=True)
        inverse = inverse.ravel()
        first = np.full(len(groups), len(inverse), dtype=np.intp)
        np.minimum.at(first, inverse, np.arange(len(inverse)))
        representative = first[inverse]
        if all(np.array_equal(word, word[representative]) for word in words):
            ids = np.empty(len(first), dtype=np.int32)
            for group in np.argsort(first, kind="stable").tolist():
                k = int(first[group])
                ids[group] = index.setdefault(buf[lo[k] : hi[k]].tobytes(), len(index))
            return ids[inverse]
    raw_labels = [buf[a:b].tobytes() for a, b in zip(lo.tolist(), hi.tolist(), strict=True)]
    for raw in dict.fromkeys(raw_labels):
        index.setdefault(raw, len(index))
    return np.fromiter(map(index.__getitem__, raw_labels), dtype=np.int32, count=len(raw_labels))


def _parse_fast(data: bytes, header: _Header) -> _Parsed | None:
    """Recognise a valid file quickly; ``None`` when anything is in doubt."""
    index: dict[bytes, int] = {}
    parts = []
    for start, end in _chunks(data, *_body(data, header)):
        part = _parse_chunk(data, start, end, index)
        if part is None:
            return None
        s, a, t = part
        if max(int(s.max()), int(t.max())) >= header.n_states:
            return None
        # In range, so they fit the compiled form's int32 (and take less memory).
        parts.append((s.astype(np.int32), a, t.astype(np.int32)))
    if parts:
        src = np.concatenate([p[0] for p in parts])
        act = np.concatenate([p[1] for p in parts])
        dst = np.concatenate([p[2] for p in parts])
    else:
        src = act = dst = np.empty(0, dtype=np.int32)
    if len(src) != header.n_transitions:
        return None
    try:
        labels = [raw.decode("utf-8") for raw in index]
    except UnicodeDecodeError:
        return None
    return _Parsed(src, act, dst, labels)


# --------------------------------------------------------------------------
# building the world


#: Below this, ``(source * n_labels + label) * n_states + target`` fits an int64.
_KEY_LIMIT = 2**62


def _compiled(parsed: _Parsed, header: _Header, tau: frozenset[str]) -> CompiledLTS:
    n, k = header.n_states, max(len(parsed.labels), 1)
    if n * n * k < _KEY_LIMIT:
        # One int64 key per transition, built in place: a stable sort of
        # input sorted by source (as tools write it) is nearly linear, and the
        # sorted keys give back the triples by division, without gathers.
        key = parsed.src.astype(np.int64)
        key *= k
        key += parsed.act
        key *= n
        key += parsed.dst
        key.sort(kind="stable")
        unique = np.ones(len(key), dtype=bool)
        unique[1:] = key[1:] != key[:-1]
        kept = key[unique]
        dst = (kept % n).astype(np.int32)
        kept //= n
        act = (kept % k).astype(np.int32)
        src = (kept // k).astype(np.int32)
    else:
        order = np.lexsort((parsed.dst, parsed.act, parsed.src))
        s, a, t = parsed.src[order], parsed.act[order], parsed.dst[order]
        unique = np.ones(len(order), dtype=bool)
        unique[1:] = (s[1:] != s[:-1]) | (a[1:] != a[:-1]) | (t[1:] != t[:-1])
        src, act, dst = s[unique], a[unique], t[unique]
    duplicates = int(len(unique) - len(src))
    internal = frozenset(label for label in parsed.labels if label in tau)
    graph = {"initial": header.initial, "internal": internal, "duplicates": duplicates}
    return CompiledLTS(
        range(n), parsed.labels, src, act, dst, graph=graph, duplicates=duplicates, presorted=True
    )


def _graph(C: CompiledLTS) -> nx.MultiDiGraph:
    G = nx.MultiDiGraph()
    G.graph.update(C.graph)
    G.add_nodes_from(range(C.n_states))
    names, add = C.actions, G.add_edge
    # A million edges make millions of dicts, each tracked by the cyclic
    # garbage collector, whose passes over them would double the time; none
    # of them can be freed while the graph is being built.
    collecting = gc.isenabled()
    gc.disable()
    try:
        for s, a, t in zip(C.src.tolist(), C.act.tolist(), C.dst.tolist(), strict=True):
            add(s, t, key=names[a])
    finally:
        if collecting:
            gc.enable()
    return G


def _check_tau(tau: Any) -> frozenset[str]:
    if isinstance(tau, str | bytes):
        raise LtsTypeError(
            f"tau must be a collection of labels such as ('i', 'tau'), got the string {tau!r}"
        )
    try:
        labels = frozenset(tau)
    except TypeError as err:
        raise LtsTypeError(f"tau must be a collection of labels, got {tau!r}") from err
    for label in labels:
        if not isinstance(label, str):
            raise LtsTypeError(f"tau must hold label strings, got {label!r}")
    return labels


def _check_isolated(parsed: _Parsed, header: _Header, max_isolated: int) -> None:
    """Refuse, before building anything per state, too many states no transition touches."""
    n, m = header.n_states, len(parsed.src)
    if n - 1 <= max_isolated:
        return  # even no transition at all would leave few enough
    if n - (2 * m + 1) > max_isolated:
        # Far more states than transitions: sorting the few is cheap.
        touched = np.union1d(parsed.src, parsed.dst)
        count = len(touched) + int(not np.isin(header.initial, touched))
    else:
        # n is O(m + max_isolated) here, so a mask of the states is too (and
        # costs less than sorting).
        mask = np.zeros(n, dtype=bool)
        mask[parsed.src] = True
        mask[parsed.dst] = True
        mask[header.initial] = True
        count = int(np.count_nonzero(mask))
    isolated = n - count
    if isolated > max_isolated:
        raise LtsFormatError(
            f"the header declares {header.n_states} states but the transitions touch only "
            f"{count} (the initial state included): {isolated} isolated states, more than "
            f"max_isolated={max_isolated}; reading them would cost memory for each, so pass "
            "a larger max_isolated= if the file really means them",
            line=1,
        )


@overload
def read_aut(
    source: Source,
    *,
    tau: Iterable[str] = ...,
    compiled: Literal[False] = ...,
    max_isolated: int = ...,
) -> nx.MultiDiGraph: ...
@overload
def read_aut(
    source: Source, *, tau: Iterable[str] = ..., compiled: Literal[True], max_isolated: int = ...
) -> CompiledLTS: ...
@overload
def read_aut(
    source: Source, *, tau: Iterable[str] = ..., compiled: bool = ..., max_isolated: int = ...
) -> nx.MultiDiGraph | CompiledLTS: ...


def read_aut(
    source: Source,
    *,
    tau: Iterable[str] = ("i", "tau"),
    compiled: bool = False,
    max_isolated: int = DEFAULT_MAX_ISOLATED,
) -> nx.MultiDiGraph | CompiledLTS:
    """Read a world from an Aldebaran ``.aut`` file.

    Parameters
    ----------
    source : str, os.PathLike or file object
        A path, or a file object open for reading (text or binary).
    tau : collection of str, default ``("i", "tau")``
        Labels that are internal actions (CADP writes ``i``, mCRL2 ``tau``).
        They are recorded in ``graph["internal"]``, never renamed.
    compiled : bool, default False
        Return a :class:`~lts.CompiledLTS` without building a networkx graph:
        the fast path for large files.
    max_isolated : int, default :data:`DEFAULT_MAX_ISOLATED`
        How many of the declared states may be touched by no transition
        (the initial state counts as touched). Reading costs memory per
        state, so this bound keeps the cost in proportion to the file's
        transitions: ``des (0, 0, 2147483647)`` is refused at once instead
        of building 2³¹ states.

    Returns
    -------
    networkx.MultiDiGraph or CompiledLTS
        The states are the integers ``0..n_states-1`` of the file, the edge
        keys the labels (strings). ``graph`` holds ``"initial"`` (the initial
        state), ``"internal"`` (a frozenset of the labels of ``tau`` that
        occur) and ``"duplicates"`` (how many transition lines repeated an
        earlier one and were kept once).

    Raises
    ------
    LtsFormatError
        On any malformed input, with ``line`` set to the 1-based line number
        and a message saying what was expected there; also for more than
        ``max_isolated`` isolated states or a header line longer than
        :data:`HEADER_LIMIT` bytes (such as ``/dev/zero``'s).
    LtsTypeError
        If ``source``, ``tau``, ``compiled`` or ``max_isolated`` is not of an
        accepted type (``None`` for the source, a string for ``tau``).
    LtsError
        If the path is empty or ``max_isolated`` negative.
    OSError
        If the file cannot be opened.

    Notes
    -----
    ``O(m)`` for ``m`` transition lines, in vectorised passes over the bytes
    (plus sorting, which is linear for files sorted by source); memory
    ``O(m + max_isolated)`` beyond the file's bytes. Any line the
    vectorised pass does not recognise sends the whole file to a line-by-line
    parser, which raises at the first bad line. The format's choices are in
    the module docstring and in ``docs/interchange.md``.

    References
    ----------
    The Aldebaran format of CADP, as written by mCRL2's ``ltsconvert`` and
    used by the VLTS benchmark suite.

    Examples
    --------
    >>> import io
    >>> text = 'des (0, 3, 2)\\n(0, "send(d1, true)", 1)\\n(1, i, 0)\\n(1, i, 0)\\n'
    >>> G = read_aut(io.StringIO(text))
    >>> sorted(G.edges(keys=True))
    [(0, 1, 'send(d1, true)'), (1, 0, 'i')]
    >>> G.graph["initial"], sorted(G.graph["internal"]), G.graph["duplicates"]
    (0, ['i'], 1)
    >>> read_aut(io.StringIO("des (0, 1, 2)\\n(0, a, 2)\\n"), compiled=True)
    Traceback (most recent call last):
    ...
    lts.errors.LtsFormatError: line 2: the target state 2 is out of range: ...
    """
    labels = _check_tau(tau)
    if not isinstance(compiled, bool):
        raise LtsTypeError(f"compiled must be True or False, got {compiled!r}")
    isolated = require_count(max_isolated, "max_isolated")
    data = _read_bytes(source)
    header = _parse_header(data)
    parsed = _parse_fast(data, header)
    if parsed is None:
        parsed = _parse_slow(data, header)
    _check_isolated(parsed, header, isolated)
    C = _compiled(parsed, header, labels)
    return C if compiled else _graph(C)


# --------------------------------------------------------------------------
# output


def _is_state_range(states: list[Hashable]) -> bool:
    # bool is an int subclass, but True is not a state number.
    return all(type(s) is int for s in states) and sorted(states) == list(range(len(states)))  # type: ignore[type-var]


def _quote(label: str) -> str:
    if "\n" in label or "\r" in label:
        raise LtsError(f"the label {label!r} holds a line break, which .aut cannot represent")
    return label if _BARE_LABEL.fullmatch(label) else f'"{label}"'


def write_aut(
    G: nx.MultiDiGraph | CompiledLTS, target: Any, *, initial: Hashable | None = None
) -> dict[Hashable, int]:
    """Write a world as an Aldebaran ``.aut`` file.

    Parameters
    ----------
    G : networkx.MultiDiGraph or CompiledLTS
        The world.
    target : str, os.PathLike or file object
        A path, or a file object open for writing (text or binary).
    initial : state, optional
        The initial state; by default ``G.graph["initial"]``.

    Returns
    -------
    dict
        The state numbering used: state -> number in the file.

    Raises
    ------
    LtsTypeError
        If ``G`` is not a world, ``target`` neither a path nor a file
        object with a ``write`` method (``None``), or ``initial`` unhashable.
    LtsError
        If there is no initial state, it is not a state of ``G``, a label
        holds a line break, or two labels print alike.
    OSError
        If the file cannot be opened for writing.

    Notes
    -----
    The initial state is numbered 0 and the others follow in the graph's node
    order; when the states already are the integers ``0..n-1`` with initial
    state 0 they keep their numbers. Transitions are written sorted by
    source number, label and target number, so the output depends only on
    the world and the numbering. Labels are written with ``str``, bare when
    they are identifiers (``i``, ``tau``, ``MIRQ2``), otherwise quoted,
    without escaping (see :func:`read_aut` for how a ``"`` inside is read).
    Reading the file back gives an isomorphic world, through the returned
    numbering. ``O(m log m)``.

    Examples
    --------
    >>> import io
    >>> import lts
    >>> G = lts.from_transitions([("off", "press", "on"), ("on", "press", "off"),
    ...                           ("on", "unplug(now)", "dead")])
    >>> out = io.StringIO()
    >>> write_aut(G, out, initial="off")
    {'off': 0, 'on': 1, 'dead': 2}
    >>> print(out.getvalue(), end="")
    des (0,3,3)
    (0,press,1)
    (1,press,0)
    (1,"unplug(now)",2)
    """
    if isinstance(target, str | os.PathLike):
        require_path(target, "the .aut path")
    elif not callable(getattr(target, "write", None)):
        raise LtsTypeError(
            f"expected a path or a file object to write .aut to, got {type(target).__name__}"
        )
    if isinstance(G, CompiledLTS):
        states: list[Hashable] = list(G.states)
        names = G.actions
        triples = zip(G.src.tolist(), G.act.tolist(), G.dst.tolist(), strict=True)
        edges = [(states[s], names[a], states[t]) for s, a, t in triples]
        graph: Mapping[str, Any] = G.graph
    else:
        check_world(G)
        states = list(G.nodes)
        edges = [(s, a, t) for s, t, a in G.edges(keys=True)]
        graph = G.graph
    if initial is None:
        initial = graph.get("initial")
        if initial is None:
            raise LtsError(
                "the world has no initial state: pass initial= or set G.graph['initial']"
            )
    try:
        hash(initial)
    except TypeError as err:
        raise LtsTypeError(
            f"the initial state {initial!r} is unhashable, so it is not a state of the world"
        ) from err
    if initial not in set(states):
        raise LtsError(f"the initial state {initial!r} is not a state of the world")
    numbering: dict[Hashable, int] = {}
    if _is_state_range(states) and type(initial) is int and initial == 0:
        numbering.update((s, int(s)) for s in states)  # type: ignore[call-overload]
    else:
        numbering[initial] = 0
        for s in states:
            numbering.setdefault(s, len(numbering))
    label_text: dict[Hashable, str] = {}
    printed: dict[str, Hashable] = {}
    for _, a, _ in edges:
        if a not in label_text:
            text = a if isinstance(a, str) else str(a)
            other = printed.setdefault(text, a)
            if other != a:
                raise LtsError(f"the labels {other!r} and {a!r} would both be written {text!r}")
            label_text[a] = text
    written = {a: _quote(text) for a, text in label_text.items()}
    rows = sorted((numbering[s], label_text[a], numbering[t], written[a]) for s, a, t in edges)
    lines = [f"des ({numbering[initial]},{len(rows)},{len(numbering)})\n"]
    lines.extend(f"({s},{label},{t})\n" for s, _, t, label in rows)
    text = "".join(lines)
    if isinstance(target, str | os.PathLike):
        with open(target, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    elif isinstance(target, io.RawIOBase | io.BufferedIOBase) or "b" in getattr(target, "mode", ""):
        target.write(text.encode("utf-8"))
    else:
        target.write(text)
    return numbering
