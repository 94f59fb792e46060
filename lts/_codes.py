"""The search of :func:`lts.explore_arrays`: states as int64 codes, and no object per state.

The queue is the codes array itself (states are numbered in discovery
order, and expanded in that order); a batch is up to :data:`BATCH`
consecutive queue states, handed to the user's vectorised successor
function at once. A table maps each code seen to its index: in
``lts._explore`` an open-addressing table of ``uint32`` slots keyed by the
codes array (:class:`SlotTable`), and in its pure-numpy twin a few sorted
runs merged as they grow (:class:`RunsTable`). Both give the same numbering,
transitions and cuts; the tests hold them to each other.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator, Set
from typing import Any

import numpy as np
import numpy.typing as npt

from lts._search import ProgressBar, where
from lts.compiled import CompiledLTS, IntegerStates
from lts.errors import (
    ExplorationError,
    ExplorationInterrupted,
    LtsError,
    LtsTypeError,
    OutcomeError,
    OutcomeTypeError,
)
from lts.labels import Path

__all__ = [
    "BATCH",
    "CodeSet",
    "RunsTable",
    "SlotTable",
    "Table",
    "initial_codes",
    "search_codes",
    "table_class",
]

#: The most queue states handed to ``successors`` at once.
BATCH = 1 << 16
#: The largest state index an int32 array holds (the world's arrays are int32).
MAX_STATES = 2**31 - 1

Codes = npt.NDArray[np.int64]
Ints = npt.NDArray[np.int32]

try:  # the compiled table (setup.py); without it the numpy twin
    from lts._explore import Buffer, intern_codes, rehash
except ImportError:  # pragma: no cover - an install without a C compiler
    Buffer = intern_codes = rehash = None  # type: ignore[assignment,misc]


def initial_codes(initial: Any) -> Codes:
    """The initial codes as an int64 array, repeats dropped (first occurrences kept)."""
    if isinstance(initial, bool | np.bool_):
        raise LtsTypeError(f"initial={initial!r} must be an int64 code or an array of them")
    arr = np.asarray(initial)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise LtsTypeError(f"initial codes must be one-dimensional, got shape {arr.shape}")
    if arr.dtype == object and all(
        isinstance(x, int | np.integer) and not isinstance(x, bool) for x in arr.tolist()
    ):
        raise LtsError("initial codes must fit in int64")
    if arr.size and (arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer)):
        raise LtsTypeError(f"initial codes must be integers, got an array of {arr.dtype}")
    if arr.dtype == np.uint64 and arr.size and int(arr.max()) > np.iinfo(np.int64).max:
        raise LtsError("initial codes must fit in int64")
    arr = arr.astype(np.int64)
    _, first = np.unique(arr, return_index=True)
    return arr[np.sort(first)]


class CodeSet(Set[int]):
    """A read-only set of int64 codes, held as one array (the frontier of a large search).

    A frozenset of ints would cost about 70 bytes a code; this set is a
    view of the world's own states array where it can be, and behaves as
    the frozenset of Python ints it stands for: ``in``, iteration, ``len``,
    and equality with any set (``C.graph["frontier"] == {3, 5}``).

    Parameters
    ----------
    codes : array_like of int
        Distinct int64 codes (used as given: a view stays a view).

    Raises
    ------
    LtsTypeError
        If ``codes`` is not a one-dimensional integer array.

    Examples
    --------
    >>> import numpy as np
    >>> S = CodeSet(np.array([7, 3, 5]))
    >>> 3 in S, 4 in S, len(S), S == {3, 5, 7}, sorted(S)
    (True, False, 3, True, [3, 5, 7])
    """

    __slots__ = ("_sorted", "array")

    array: npt.NDArray[np.int64]

    def __init__(self, codes: npt.ArrayLike) -> None:
        arr = np.asarray(codes)
        if arr.ndim != 1 or not (np.issubdtype(arr.dtype, np.integer) or arr.size == 0):
            raise LtsTypeError(f"a CodeSet holds a 1-D integer array, got {arr.dtype} {arr.shape}")
        arr = arr.astype(np.int64, copy=False).view()
        arr.setflags(write=False)
        self.array = arr
        self._sorted: npt.NDArray[np.int64] | None = None

    def __len__(self) -> int:
        return len(self.array)

    def __iter__(self) -> Iterator[int]:
        for lo in range(0, len(self.array), 1 << 16):
            yield from self.array[lo : lo + (1 << 16)].tolist()

    def __contains__(self, x: object) -> bool:
        if isinstance(x, bool | np.bool_) or not isinstance(x, int | np.integer):
            return False
        v = int(x)
        if not np.iinfo(np.int64).min <= v <= np.iinfo(np.int64).max or not len(self.array):
            return False
        if self._sorted is None:
            self._sorted = np.sort(self.array)  # made on the first question
        k = int(np.searchsorted(self._sorted, v))
        return k < len(self._sorted) and int(self._sorted[k]) == v

    def __repr__(self) -> str:
        shown = ", ".join(str(x) for x in self.array[:6].tolist())
        more = ", ..." if len(self.array) > 6 else ""
        return f"CodeSet({{{shown}{more}}}, n={len(self.array)})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (CodeSet, (np.array(self.array),))

    @classmethod
    def _from_iterable(cls, it: Any) -> frozenset[Any]:
        # What collections.abc.Set's operations (&, |, -) build: an ordinary frozenset.
        return frozenset(it)


class Table:
    """The codes seen so far, each with its index: the interface of both implementations."""

    def reserve(self, codes: Codes, n: int, need: int) -> None:
        """Make room for ``need`` states in all (``codes[:n]`` are the ones held)."""
        raise NotImplementedError

    def intern(self, *args: Any) -> tuple[int, int, int, int]:
        """One batch (the arguments and result of ``lts._explore.intern_codes``)."""
        raise NotImplementedError


class SlotTable(Table):
    """Open addressing in ``lts._explore``: ``uint32`` slots, at most three quarters full.

    Each slot carries hash bits beside the index (a tag), so probing passes
    other codes' slots without reading their codes; the table can then be
    fuller, and a larger part of it stays in cache.
    """

    #: The most slots in use, as a fraction (4 * used <= 3 * slots).
    LOAD = (3, 4)

    def __init__(self) -> None:
        self.slots = np.zeros(0, dtype=np.uint32)  # made, with the codes held, on first use

    def reserve(self, codes: Codes, n: int, need: int) -> None:
        used, of = self.LOAD
        if len(self.slots) and of * need <= used * len(self.slots):
            return
        least = -(-of * need // used)  # slots for `need` codes at the load bound
        cap = max(2 * len(self.slots), 1 << max(int(least - 1).bit_length(), 1))
        self.slots = np.zeros(0, dtype=np.uint32)  # the old one goes before the new one comes
        self.slots = np.zeros(cap, dtype=np.uint32)
        rehash(self.slots, codes, n)

    def intern(self, *args: Any) -> tuple[int, int, int, int]:
        return intern_codes(self.slots, *args)


class RunsTable(Table):
    """The pure-numpy twin: sorted runs of ``(code, index)``, merged when one grows past another.

    A lookup is a binary search in each run (``O(log n)`` runs); a batch's
    new codes form a run, and runs of similar size merge, so each code is
    merged ``O(log n)`` times.
    """

    def __init__(self) -> None:
        self.runs: list[tuple[Codes, npt.NDArray[np.int64]]] = []

    def reserve(self, codes: Codes, n: int, need: int) -> None:
        if not self.runs and n:
            self._add(codes[:n].copy(), np.arange(n, dtype=np.int64))

    def _add(self, new_codes: Codes, new_idx: npt.NDArray[np.int64]) -> None:
        order = np.argsort(new_codes, kind="stable")
        self.runs.append((new_codes[order], new_idx[order]))
        while len(self.runs) > 1 and len(self.runs[-2][0]) <= 2 * len(self.runs[-1][0]):
            (c1, i1), (c2, i2) = self.runs[-2], self.runs[-1]
            c, i = np.concatenate([c1, c2]), np.concatenate([i1, i2])
            order = np.argsort(c, kind="stable")
            self.runs[-2:] = [(c[order], i[order])]

    def lookup(self, q: Codes) -> npt.NDArray[np.int64]:
        """The index of each code of ``q``, or -1."""
        found = np.full(len(q), -1, dtype=np.int64)
        for c, i in self.runs:
            if not len(c):
                continue
            pos = np.minimum(np.searchsorted(c, q), len(c) - 1)
            hit = c[pos] == q
            found[hit] = i[pos[hit]]
        return found

    def intern(self, *args: Any) -> tuple[int, int, int, int]:
        codes, n, s0, b, index, action, nxt, src, act, dst, out_ptr, m, limit, n_actions = args
        codes, out_ptr = _as_array(codes, np.int64), _as_array(out_ptr, np.int64)
        src, act, dst = (_as_array(x, np.int32) for x in (src, act, dst))
        k = len(index)
        amax = n_actions if n_actions >= 0 else MAX_STATES
        bad = (index < 0) | (index >= b) | (action < 0) | (action >= amax)
        if bad.any():
            p = int(np.argmax(bad))
            return (2 if not 0 <= index[p] < b else 3), n, m, p
        if k == 0:
            out_ptr[s0 + 1 : s0 + b + 1] = m
            return 0, n, m, -1
        order = np.argsort(index, kind="stable")
        s, a, c = index[order], action[order], nxt[order]
        found = self.lookup(c)
        fresh = np.flatnonzero(found < 0)
        uniq, first, inverse = np.unique(c[fresh], return_index=True, return_inverse=True)
        rank = np.argsort(first, kind="stable")  # the new codes in discovery order
        number = np.empty(len(uniq), dtype=np.int64)
        number[rank] = n + np.arange(len(uniq), dtype=np.int64)
        new_codes = uniq[rank]
        status, detail, stop = 0, -1, b
        if limit >= 0 and n + len(uniq) > limit:
            source_of_new = s[fresh[first[rank]]]  # nondecreasing: discovery follows the sources
            stop = int(source_of_new[limit - n])
            status, detail = 1, stop
            kept = int(np.searchsorted(source_of_new, stop))
            new_codes = new_codes[:kept]
        target = found.copy()
        target[fresh] = number[inverse.reshape(-1)]
        within = s < stop
        s, a, t = s[within], a[within], target[within]
        keep_order = np.lexsort((t, a, s))
        s, a, t = s[keep_order], a[keep_order], t[keep_order]
        first_of = np.ones(len(s), dtype=bool)
        first_of[1:] = (s[1:] != s[:-1]) | (a[1:] != a[:-1]) | (t[1:] != t[:-1])
        w = int(first_of.sum())
        out_ptr[s0 + 1 : s0 + stop + 1] = m + np.cumsum(np.bincount(s[first_of], minlength=stop))
        src[m : m + w] = s0 + s[first_of]
        act[m : m + w] = a[first_of]
        dst[m : m + w] = t[first_of]
        added = len(new_codes)
        codes[n : n + added] = new_codes
        if status == 0 and added:
            self._add(new_codes.copy(), np.arange(n, n + added, dtype=np.int64))
        return status, n + added, m + w, detail


def _as_array(data: Any, dtype: Any) -> Any:
    return data if isinstance(data, np.ndarray) else np.frombuffer(data, dtype=dtype)


def table_class() -> type[Table]:
    """The table this install uses: the compiled one when ``lts._explore`` is built."""
    return SlotTable if intern_codes is not None else RunsTable


class Growable:
    """An array that grows without copying or filling (``lts._explore.Buffer``), or a numpy twin.

    ``data`` is what the core writes to (the whole capacity); :meth:`view`
    is a numpy view of it, to be dropped before the next :meth:`reserve`.
    """

    def __init__(self, dtype: Any, capacity: int = 1024) -> None:
        self.dtype = np.dtype(dtype)
        if Buffer is not None:
            fmt = {np.dtype(np.int64): "q", np.dtype(np.int32): "i", np.dtype(np.uint32): "I"}
            self.data: Any = Buffer(fmt[self.dtype], capacity)
        else:
            self.data = np.empty(capacity, dtype=self.dtype)

    def reserve(self, need: int) -> None:
        """Room for at least ``need`` items (grown by half at least)."""
        if need <= len(self.data):
            return
        if Buffer is not None:
            self.data.reserve(need)
        else:
            grown = np.empty(max(need, len(self.data) * 3 // 2), dtype=self.dtype)
            grown[: len(self.data)] = self.data
            self.data = grown

    def view(self) -> Any:
        """The whole capacity as a numpy array (it pins the buffer: drop it before growing)."""
        if isinstance(self.data, np.ndarray):
            return self.data
        return np.frombuffer(self.data, dtype=self.dtype)

    def finish(self, size: int) -> Any:
        """The first ``size`` items as an array that owns (or keeps) exactly that memory."""
        if isinstance(self.data, np.ndarray):
            return self.data[:size].copy()
        self.data.shrink(size)
        arr = np.frombuffer(self.data, dtype=self.dtype)
        self.data = None
        return arr


def _integers(value: Any, what: str, state: int, trace_of: Callable[[], Path]) -> Codes:
    arr = np.asarray(value)
    trace = trace_of() if arr.ndim != 1 or not np.issubdtype(arr.dtype, np.integer) else Path()
    if arr.ndim != 1:
        raise OutcomeError(
            f"successors(codes) must return one-dimensional arrays; {what} has shape "
            f"{arr.shape} (a batch from state {state}); {where(trace)}",
            state=state,
            trace=trace,
        )
    if arr.size and (arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer)):
        raise OutcomeTypeError(
            f"successors(codes) must return integer arrays; {what} is an array of {arr.dtype} "
            f"(a batch from state {state}); {where(trace)}",
            state=state,
            trace=trace,
        )
    if arr.dtype == np.uint64 and arr.size and int(arr.max()) > np.iinfo(np.int64).max:
        trace = trace_of()
        raise OutcomeError(
            f"successors(codes) gave {what} beyond int64 (a batch from state {state}); "
            f"{where(trace)}",
            state=state,
            trace=trace,
        )
    return np.ascontiguousarray(arr, dtype=np.int64)


class _Search:
    """The state of one search (arrays that grow, the table, the level bounds)."""

    def __init__(self, starts: Codes, table: Table) -> None:
        n = len(starts)
        self.codes = Growable(np.int64, max(2 * n, 1024))
        self.codes.view()[:n] = starts
        self.n = n
        self.n_initial = n
        self.src = Growable(np.int32)
        self.act = Growable(np.int32)
        self.dst = Growable(np.int32)
        self.out_ptr = Growable(np.int64, max(2 * n, 1024) + 1)
        self.out_ptr.view()[0] = 0
        self.m = 0
        self.table = table
        table.reserve(self.codes.view(), n, n)
        # bounds[d] is the index of the first state at depth d (known up to the deepest level seen).
        self.bounds = [0, n]
        self.head = 0

    def level(self) -> int:
        """The depth of the next state to expand."""
        d = len(self.bounds) - 1
        while d > 0 and self.bounds[d] > self.head:
            d -= 1
        return d

    def trace(self, i: int, labels: list[Hashable] | None) -> Path:
        """A shortest action sequence to state ``i`` (the first transition into each state
        comes from the state that discovered it: the sources are in order)."""
        if i < self.n_initial:
            return Path()
        m = self.m
        dst, src, act = self.dst.view()[:m], self.src.view()[:m], self.act.view()[:m]
        first = np.full(max(self.n, i + 1), -1, dtype=np.int64)
        first[dst[::-1]] = np.arange(m - 1, -1, -1, dtype=np.int64)
        steps = []
        while i >= self.n_initial and first[i] >= 0:
            e = int(first[i])
            a = int(act[e])
            steps.append(a if labels is None else labels[a])
            i = int(src[e])
        return Path(reversed(steps))


def search_codes(
    starts: Codes,
    successors: Callable[[Codes], Any],
    *,
    max_states: int | None,
    max_depth: int | None,
    actions: list[Hashable] | None,
    progress: ProgressBar,
    table: Table | None = None,
) -> CompiledLTS:
    """Explore from ``starts``; see :func:`lts.explore_arrays`."""
    if max_states is not None and len(starts) > max_states:
        raise LtsError(f"max_states={max_states} is fewer than the {len(starts)} initial codes")
    S = _Search(starts, table or table_class()())
    limit = -1 if max_states is None else max_states
    n_actions = -1 if actions is None else len(actions)
    seen_actions = 0
    try:
        while S.head < S.n:
            end = min(S.head + BATCH, S.n)
            if max_depth is not None:
                if len(S.bounds) > max_depth and S.head >= S.bounds[max_depth]:
                    break
                if len(S.bounds) > max_depth:
                    end = min(end, S.bounds[max_depth])
            status = _batch(S, successors, S.head, end, limit, n_actions, actions)
            seen_actions = max(seen_actions, status[1])
            progress.update(states=S.n, expanded=S.head, transitions=S.m, level=S.level())
            if status[0]:
                break
    except KeyboardInterrupt as err:
        raise ExplorationInterrupted(
            f"exploration interrupted after {S.n} states ({S.head} expanded) and {S.m} "
            f"transitions, at level {S.level()}",
            states=S.n,
            transitions=S.m,
            level=S.level(),
        ) from err
    n, m, head = S.n, S.m, S.head
    del S.table  # the table goes before the world's own arrays are made
    codes = S.codes.finish(n)
    S.out_ptr.reserve(n + 1)
    S.out_ptr.view()[head + 1 : n + 1] = m  # the frontier has no transitions
    out_ptr = S.out_ptr.finish(n + 1)
    src, act, dst = S.src.finish(m), S.act.finish(m), S.dst.finish(m)
    labels = actions if actions is not None else list(range(seen_actions))
    # Views of the states array: a frontier as large as the world costs nothing more.
    graph = {"initial": CodeSet(codes[: S.n_initial]), "frontier": CodeSet(codes[head:n])}
    del S
    return CompiledLTS(
        IntegerStates(codes), labels, src, act, dst, graph=graph, presorted=True, out_ptr=out_ptr
    )


def _batch(
    S: _Search,
    successors: Callable[[Codes], Any],
    lo: int,
    hi: int,
    limit: int,
    n_actions: int,
    actions: list[Hashable] | None,
) -> tuple[int, int]:
    """Expand the queue states ``lo..hi-1``; ``(1 if the search stops here, actions seen)``."""
    batch = S.codes.view()[lo:hi].copy()  # the user's own: the codes array moves as it grows
    first = int(batch[0])
    try:
        out = successors(batch)
    except Exception as err:
        raise _isolate(S, successors, batch, lo, err, actions) from err
    if not isinstance(out, tuple | list) or len(out) != 3:
        first_trace = S.trace(lo, actions)
        raise OutcomeError(
            f"successors(codes) must return three arrays (index, action, next_codes), got "
            f"{type(out).__name__} (a batch from state {first}); {where(first_trace)}",
            state=first,
            trace=first_trace,
        )
    index, action, nxt = (
        _integers(x, what, first, lambda: S.trace(lo, actions))
        for x, what in zip(out, ("index", "action", "next_codes"), strict=True)
    )
    k = len(index)
    if not (len(action) == k == len(nxt)):
        first_trace = S.trace(lo, actions)
        raise OutcomeError(
            f"successors(codes) returned arrays of lengths {k}, {len(action)} and {len(nxt)}; "
            f"they must be aligned (a batch from state {first}); {where(first_trace)}",
            state=first,
            trace=first_trace,
        )
    need = S.n + k if limit < 0 else min(S.n + k, max(limit, S.n))
    if need > MAX_STATES:
        raise LtsError(f"more than {MAX_STATES} states: the world's int32 arrays cannot index them")
    S.codes.reserve(need)
    S.out_ptr.reserve(hi + 1)
    S.table.reserve(S.codes.view(), S.n, need)
    for g in (S.src, S.act, S.dst):
        g.reserve(S.m + k)
    n0, m0 = S.n, S.m
    status, n, m, detail = S.table.intern(
        S.codes.data,
        S.n,
        lo,
        hi - lo,
        index,
        action,
        nxt,
        S.src.data,
        S.act.data,
        S.dst.data,
        S.out_ptr.data,
        S.m,
        limit,
        n_actions,
    )
    if status in (2, 3):
        p = int(detail)
        first_trace = S.trace(lo, actions)
        if status == 2:
            raise OutcomeError(
                f"successors(codes) gave index {int(index[p])} at position {p}, outside "
                f"0..{hi - lo - 1} (a batch from state {first}); {where(first_trace)}",
                state=first,
                trace=first_trace,
            )
        state = int(batch[int(index[p])])
        trace = S.trace(lo + int(index[p]), actions)
        bound = f"0..{n_actions - 1}" if n_actions >= 0 else f"0..{MAX_STATES - 1}"
        raise OutcomeError(
            f"successors(codes) gave action id {int(action[p])} at position {p} for state "
            f"{state}, outside {bound}{' (the actions given)' if n_actions >= 0 else ''}; "
            f"{where(trace)}",
            state=state,
            trace=trace,
        )
    seen = int(action.max()) + 1 if k else 0
    stop = hi if status == 0 else lo + int(detail)
    # Where the sources cross into the next level, the states found so far are the next level.
    while True:
        x = S.bounds[-1]  # the first state of the deepest level known
        if not lo < x <= stop:
            break
        m_x = m0 + int(np.searchsorted(S.src.view()[m0:m], x))
        n_x = max(n0, int(S.dst.view()[m0:m_x].max()) + 1) if m_x > m0 else n0
        if n_x == x:  # the level below is empty: the search ends
            break
        S.bounds.append(n_x)
    S.n, S.m, S.head = n, m, stop
    return (1 if status == 1 else 0), seen


def _isolate(
    S: _Search,
    successors: Callable[[Codes], Any],
    batch: Codes,
    lo: int,
    err: Exception,
    actions: list[Hashable] | None,
) -> ExplorationError:
    """The error of a batch that raised, on the one state it fails for when that can be found."""
    a, b = 0, len(batch)
    cause: BaseException = err
    while b - a > 1:
        mid = (a + b) // 2
        for x, y in ((a, mid), (mid, b)):
            try:
                successors(batch[x:y].copy())
            except Exception as again:
                a, b, cause = x, y, again
                break
        else:
            break  # neither half fails alone: the batch is reported
    if b - a == 1:
        state = int(batch[a])
        trace = S.trace(lo + a, actions)
        error = ExplorationError(
            f"successors(codes) failed with {type(cause).__name__}: {cause} for the state "
            f"{state}; {where(trace)}",
            state=state,
            trace=trace,
        )
    else:
        state = int(batch[0])
        trace = S.trace(lo, actions)
        error = ExplorationError(
            f"successors(codes) failed with {type(err).__name__}: {err} on a batch of "
            f"{len(batch)} states from {state} (no smaller part fails alone); {where(trace)}",
            state=state,
            trace=trace,
        )
    error.__cause__ = cause
    return error
