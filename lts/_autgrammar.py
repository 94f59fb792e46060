"""The grammar of ``.aut`` lines, their diagnosis and the two Python parsers.

Shared by the reader (:mod:`lts.aut`, through :mod:`lts._autstream`) and
its tests. The module is private; its names carry no underscore because the
reader's modules import them.

- :data:`TRANSITION` and :data:`HEADER` decide what is valid; the
  compiled parser (``lts/_autparse.c``) and the vectorised recogniser below
  accept the same lines, faster, and hand anything in doubt back here.
- :class:`Diagnosis` walks a rejected line and says what was expected.
- :func:`check_line` is the reference for one line: syntax, then the source
  and target ranges, then the declared count, in that order;
  :func:`parse_reference` applies it to every line of a whole file.
- :func:`recognise_chunk` is the vectorised recogniser (numpy over whole
  chunks of lines); :func:`parse_vectorised` runs it over a whole file.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from lts.errors import LtsFormatError

__all__ = [
    "BOM",
    "HEADER",
    "HEADER_LIMIT",
    "HEADER_START",
    "LINE_LIMIT",
    "MAX_DIGITS",
    "MAX_STATES",
    "TRANSITION",
    "Diagnosis",
    "Header",
    "Parsed",
    "body_bounds",
    "check_line",
    "new_label",
    "parse_header",
    "parse_reference",
    "parse_vectorised",
    "pieces",
    "recognise_chunk",
    "show",
    "too_few",
]

#: The largest state count the compiled form can index (its arrays are int32).
MAX_STATES = int(np.iinfo(np.int32).max)
#: The longest header line read, in bytes; the first read of an input is this
#: long, so an input without a line break is refused after one read.
HEADER_LIMIT = 1 << 12
#: The longest transition line, in bytes (its line break excluded; the
#: blanks ending the file are not part of its last line). Tools write lines
#: of tens of bytes; the bound lets a reader refuse an endless line (a valid
#: header followed by ``/dev/zero``) after reading this much of it.
LINE_LIMIT = 1 << 20
#: The most digits a number of the file may have: more would exceed any count
#: the reader can hold (and ``int()`` refuses over 4300 digits).
MAX_DIGITS = 18

BOM = b"\xef\xbb\xbf"
HEADER = re.compile(
    rb"[ \t]*des[ \t]*\([ \t]*(\d+)[ \t]*,[ \t]*(\d+)[ \t]*,[ \t]*(\d+)[ \t]*\)[ \t]*\r?"
)
# One transition line (without its LF). Group 2 is a quoted label's content,
# group 3 a bare label; the greedy quoted group makes the closing quote the
# last one before ", target)".
TRANSITION = re.compile(
    rb"[ \t]*\([ \t]*(\d+)[ \t]*,[ \t]*"
    rb'(?:"([^\r\n]*)"|([^",\r\n \t](?:[^",\r\n]*[^",\r\n \t])?))'
    rb"[ \t]*,[ \t]*(\d+)[ \t]*\)[ \t]*\r?"
)
# A prefix of a header line, for refusing a too long one that starts well.
HEADER_START = re.compile(rb"[ \t]*des[ \t]*\([ \t\d,]*")
#: What ends a file without being part of its last line.
TRAILING = b" \t\r\n"


class Header(NamedTuple):
    """The header's three numbers, and where the transition lines start."""

    initial: int
    n_transitions: int
    n_states: int
    body: int  # byte offset where the transition lines start


class Parsed(NamedTuple):
    """The transitions as read, in file order, and the labels by number."""

    src: npt.NDArray[np.int32]
    act: npt.NDArray[np.int32]
    dst: npt.NDArray[np.int32]
    labels: list[str]  # by action index, in order of first appearance


def show(text: bytes, limit: int = 40) -> str:
    """A short printable rendering of some input, for messages."""
    s = text.decode("utf-8", "replace")
    return repr(s if len(s) <= limit else s[:limit] + "...")


class Diagnosis:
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
            got = show(rest, 20)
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


def parse_header(data: bytes) -> Header:
    """The header at the start of ``data`` (a byte order mark skipped), checked."""
    start = len(BOM) if data.startswith(BOM) else 0
    newline = data.find(b"\n", start)
    end = len(data) if newline < 0 else newline
    line = data[start:end]
    match = HEADER.fullmatch(line)
    if match is None:
        raise Diagnosis(line, 1).header()
    for name, digits in zip(
        ("initial state", "number of transitions", "number of states"), match.groups(), strict=True
    ):
        if len(digits) > MAX_DIGITS:
            raise LtsFormatError(
                f"the {name} {show(digits)} has {len(digits)} digits, more than any count "
                f"this reader holds ({MAX_DIGITS})",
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
    return Header(initial, n_transitions, n_states, end + 1)


def body_bounds(data: bytes, header: Header) -> tuple[int, int]:
    """Where the transition lines start and end in ``data``.

    Trailing blank lines (and a final line break) are not transitions. The
    bounds are offsets rather than a copy, which for a large file would cost
    as much memory again.
    """
    end = len(data)
    start = min(header.body, end)
    while end > start:
        tail = data[max(start, end - 4096) : end]
        kept = len(tail.rstrip(TRAILING))
        end -= len(tail) - kept
        if kept:
            break
    return start, end


def _out_of_range(which: str, state: bytes, header: Header, number: int) -> LtsFormatError:
    return LtsFormatError(
        f"the {which} state {state.decode('ascii') if len(state) <= 40 else show(state)} "
        "is out of range: the header declares "
        f"{header.n_states} states, numbered 0..{header.n_states - 1}",
        line=number,
    )


def too_few(header: Header, count: int) -> LtsFormatError:
    """The error for a file holding fewer transition lines than its header declares."""
    return LtsFormatError(
        f"the header declares {header.n_transitions} transitions, but the file holds {count}",
        line=1,
    )


def check_line(line: bytes, number: int, header: Header, count: int) -> tuple[int, bytes, int]:
    """``(source, raw label, target)`` of one transition line, or the error at it.

    ``line`` is without its line feed, ``number`` its line number and
    ``count`` how many transitions came before it. The checks come in the
    order every parser reports them: the line's length, its syntax, the
    source's range, the target's range, the declared count. (A new label's
    encoding is checked by :func:`new_label`, after these.)
    """
    if len(line) > LINE_LIMIT:
        raise LtsFormatError(
            f"the line is longer than {LINE_LIMIT} bytes; expected a transition "
            "'(from, label, to)' of a few dozen",
            line=number,
        )
    match = TRANSITION.fullmatch(line)
    if match is None:
        raise Diagnosis(line, number).transition()
    # A number of more digits is out of range whatever the header says
    # (and int() refuses over 4300 digits).
    s = int(match[1]) if len(match[1]) <= MAX_DIGITS else header.n_states
    t = int(match[4]) if len(match[4]) <= MAX_DIGITS else header.n_states
    if s >= header.n_states:
        raise _out_of_range("source", match[1], header, number)
    if t >= header.n_states:
        raise _out_of_range("target", match[4], header, number)
    if count >= header.n_transitions:
        raise LtsFormatError(
            f"a transition beyond the {header.n_transitions} the header declares",
            line=number,
        )
    raw = match[2] if match[2] is not None else match[3]
    return s, raw, t


def new_label(raw: bytes, number: int) -> str:
    """A label met for the first time, decoded, or the error at its line."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise LtsFormatError(
            f"expected a label in UTF-8, got {show(raw)} ({err.reason})", line=number
        ) from err


def parse_reference(data: bytes, header: Header) -> Parsed:
    """The reference parser: a whole file line by line, raising at the first bad line."""
    start, end = body_bounds(data, header)
    lines = data[start:end].split(b"\n") if end > start else []
    src = np.empty(len(lines), dtype=np.int32)
    dst = np.empty(len(lines), dtype=np.int32)
    act = np.empty(len(lines), dtype=np.int32)
    index: dict[bytes, int] = {}
    labels: list[str] = []
    for k, line in enumerate(lines):
        number = k + 2
        s, raw, t = check_line(line, number, header, k)
        j = index.get(raw)
        if j is None:
            labels.append(new_label(raw, number))
            j = index[raw] = len(index)
        src[k], act[k], dst[k] = s, j, t
    if len(lines) < header.n_transitions:
        raise too_few(header, len(lines))
    return Parsed(src, act, dst, labels)


# --------------------------------------------------------------------------
# the vectorised recogniser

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
CHUNK = 1 << 20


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


def pieces(data: bytes | bytearray, start: int, stop: int) -> Iterable[tuple[int, int]]:
    """Split ``data[start:stop]`` into pieces of about ``CHUNK`` bytes, at line ends."""
    while start < stop:
        end = data.find(b"\n", start + CHUNK, stop)
        end = stop if end < 0 else end + 1
        yield start, end
        start = end


def recognise_chunk(
    data: bytes | bytearray, start: int, end: int, index: dict[bytes, int]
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
    if int((feeds - line_start).max()) > LINE_LIMIT:
        return None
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
MIX = np.array(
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
        for word, multiplier in zip(words[1:], MIX, strict=True):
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


def parse_vectorised(data: bytes, header: Header) -> Parsed | None:
    """Recognise a valid file quickly; ``None`` when anything is in doubt."""
    index: dict[bytes, int] = {}
    parts = []
    for start, end in pieces(data, *body_bounds(data, header)):
        part = recognise_chunk(data, start, end, index)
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
    return Parsed(src, act, dst, labels)
