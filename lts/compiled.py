"""The compiled form of a world: numbered states and actions, CSR arrays.

Bulk algorithms (classification, ``.aut`` reading, reversals) work on this
form rather than on the networkx graph. States and actions are numbered
``0..n-1`` and ``0..k-1``; the transitions are three ``int32`` arrays sorted
by ``(source, action, target)`` with CSR offsets by source, plus a backward
index sorted by ``(target, action, source)``. That is 20 bytes per transition
plus ``8 (n + 1)`` bytes of offsets, within the ~32 bytes/transition target.
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping, Sequence
from itertools import chain, islice
from typing import Any, NamedTuple

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts._validate import require_count, require_hashable, require_index, require_index_array
from lts.core import check_world
from lts.errors import LtsError, LtsTypeError

try:  # the compiled walk (setup.py); without it the same results come from Python
    from lts._adjacency import label_pairs, walk
except ImportError:  # pragma: no cover - an install without a C compiler
    label_pairs = walk = None  # type: ignore[assignment]

__all__ = ["CompiledLTS", "IntegerStates", "Pairs", "compile"]

IntArray = npt.NDArray[np.int32]
FloatArray = npt.NDArray[np.float64]

#: The largest index the ``int32`` arrays hold.
_MAX_INDEX = int(np.iinfo(np.int32).max)


class Pairs(NamedTuple):
    """The enabled state-action pairs of a :class:`CompiledLTS`, in transition order.

    Pair ``k`` is ``(src[k], act[k])``; its transitions (and outcomes
    ``CompiledLTS.dst[ptr[k]:ptr[k + 1]]``) are ``ptr[k]:ptr[k + 1]``. The
    arrays are read-only: one value is computed per world and shared.

    Examples
    --------
    >>> import lts
    >>> P = lts.compile(lts.from_transitions([(0, "a", 1), (0, "a", 0), (1, "b", 0)])).pairs()
    >>> P.src.tolist(), P.act.tolist(), P.ptr.tolist(), P.size.tolist()
    ([0, 1], [0, 1], [0, 2, 3], [2, 1])
    """

    src: IntArray
    act: IntArray
    ptr: npt.NDArray[np.int64]

    @property
    def size(self) -> npt.NDArray[np.int64]:
        """The number of outcomes of each pair."""
        return np.diff(self.ptr)


def _dedup_sorted(
    src: IntArray, act: IntArray, dst: IntArray
) -> tuple[IntArray, IntArray, IntArray, int]:
    n = int(max(src.max(initial=0), dst.max(initial=0))) + 1
    k = int(act.max(initial=0)) + 1
    if n * n * k < 2**62:
        # One combined int64 key sorts several times faster than a three-key lexsort.
        key = (src.astype(np.int64) * k + act) * n + dst
        order = np.argsort(key)  # equal keys are equal triples: stability is moot
    else:  # pragma: no cover - needs more than 2**31 states and actions combined
        order = np.lexsort((dst, act, src))
    src, act, dst = src[order], act[order], dst[order]
    if len(src) > 1:
        keep = np.ones(len(src), dtype=bool)
        keep[1:] = (src[1:] != src[:-1]) | (act[1:] != act[:-1]) | (dst[1:] != dst[:-1])
        dropped = int(len(src) - keep.sum())
        if dropped:
            src, act, dst = src[keep], act[keep], dst[keep]
        return src, act, dst, dropped
    return src, act, dst, 0


class IntegerStates(Sequence[int]):
    """Integer state labels held as one array: ``0..n-1``, or any distinct int64 codes.

    The states of a world read from a file (``.aut`` numbers its states),
    loaded from disk or explored on arrays are integers; a Python ``int``
    per state would cost 36 bytes each (a list of 34 million is 1.2 GB).
    This sequence holds them as a ``range`` or a read-only ``int64`` array
    and behaves as the list of Python ints it stands for: indexing gives an
    ``int``, it iterates ints, and it equals a list or tuple with the same
    elements. :meth:`index` finds a label by arithmetic (a range) or by a
    binary search over a sorted copy built on first use, never by a
    dictionary of every state.

    Parameters
    ----------
    codes : range or array_like of int
        The labels, by state index. Codes must be distinct (checked when the
        first label is looked up). An ``int64`` array is used as it is, not
        copied: a memory-mapped one stays on disk until read.

    Raises
    ------
    LtsTypeError
        If ``codes`` is not a range or a one-dimensional integer array.

    Examples
    --------
    >>> S = IntegerStates(range(3))
    >>> S == [0, 1, 2], S[2], S.index(1), 5 in S
    (True, 2, 1, False)
    >>> T = IntegerStates(np.array([40, 10, 30]))
    >>> list(T), T.index(30), T.array.dtype.name
    ([40, 10, 30], 2, 'int64')
    """

    __slots__ = ("_array", "_order", "_range", "_sorted")

    def __init__(self, codes: range | npt.ArrayLike) -> None:
        self._range: range | None = None
        self._array: npt.NDArray[np.int64] | None = None
        self._order: npt.NDArray[np.intp] | None = None
        self._sorted: npt.NDArray[np.int64] | None = None
        if isinstance(codes, IntegerStates):
            self._range, self._array = codes._range, codes._array
            return
        if isinstance(codes, range):
            if codes.step != 1:
                raise LtsError(f"a range of states must have step 1, got {codes!r}")
            self._range = codes  # its array is built on first use: 8 bytes per state
            return
        arr = np.asarray(codes)
        if arr.ndim != 1 or not (np.issubdtype(arr.dtype, np.integer) or arr.size == 0):
            raise LtsTypeError(
                f"integer states must be a range or a 1-D integer array, got "
                f"{'an array of ' + str(arr.dtype) if arr.ndim == 1 else f'shape {arr.shape}'}"
            )
        if arr.dtype == np.uint64 and arr.size and int(arr.max()) > np.iinfo(np.int64).max:
            raise LtsError("integer state codes must fit in int64")
        # Used as given, not copied (a memory-mapped file stays mapped); the
        # view this sequence keeps is read-only.
        arr = arr.astype(np.int64, copy=False).view()
        arr.setflags(write=False)
        self._array = arr

    @property
    def range(self) -> range | None:
        """The ``range`` these labels are, or ``None`` for labels held as an array."""
        return self._range

    @property
    def array(self) -> npt.NDArray[np.int64]:
        """The labels as a read-only ``int64`` array (for a range, built on first use)."""
        if self._array is None:
            assert self._range is not None
            arr = np.arange(self._range.start, self._range.stop, dtype=np.int64)
            arr.setflags(write=False)
            self._array = arr
        return self._array

    def __len__(self) -> int:
        if self._range is not None:
            return len(self._range)
        return len(self.array)

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return IntegerStates(self.array[i])
        if self._range is not None and isinstance(i, int | np.integer):
            return self._range[i]
        return int(self.array[i])

    def __iter__(self) -> Iterator[int]:
        if self._range is not None:
            return iter(self._range)
        return _chunked_ints(self.array)

    def __contains__(self, x: object) -> bool:
        try:
            self.index(x)
        except (LtsError, TypeError):
            return False
        return True

    def __eq__(self, other: object) -> bool:
        if isinstance(other, IntegerStates):
            return np.array_equal(self.array, other.array)
        if isinstance(other, list | tuple | range):
            return len(other) == len(self) and all(
                type(x) is int and x == y for x, y in zip(other, self, strict=True)
            )
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]  # equal to lists, which are unhashable

    def __repr__(self) -> str:
        if self._range is not None:
            return f"IntegerStates({self._range!r})"
        n = len(self)
        shown = ", ".join(str(x) for x in self.array[:6].tolist())
        return f"IntegerStates([{shown}{', ...' if n > 6 else ''}], n={n})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (IntegerStates, (self._range if self._range is not None else self.array,))

    def index(self, x: Any, start: int = 0, stop: int | None = None) -> int:
        """The index of the label ``x``.

        Parameters
        ----------
        x : int
            A label (an ``int`` or numpy integer; ``bool`` is not one).
        start, stop : int, optional
            Accepted for the :class:`~collections.abc.Sequence` protocol; the
            labels are distinct, so the search is over all of them and the
            index found must lie in ``start..stop``.

        Returns
        -------
        int
            ``i`` with ``self[i] == x``.

        Raises
        ------
        LtsError
            If ``x`` is not a label, or the codes are not distinct.

        Examples
        --------
        >>> IntegerStates(range(5, 9)).index(7)
        2
        """
        if isinstance(x, bool | np.bool_) or not isinstance(x, int | np.integer):
            raise LtsError(f"state {x!r} is not a state of the world")
        v = int(x)
        if self._range is not None:
            if v not in self._range:
                raise LtsError(f"state {x!r} is not a state of the world")
            i = v - self._range.start
        else:
            if self._sorted is None:
                order = np.argsort(self.array, kind="stable")
                srt = self.array[order]
                if len(srt) > 1 and bool((srt[1:] == srt[:-1]).any()):
                    k = int(np.flatnonzero(srt[1:] == srt[:-1])[0])
                    raise LtsError(f"state {int(srt[k])} is listed twice among integer states")
                self._order, self._sorted = order, srt
            assert self._order is not None
            if not np.iinfo(np.int64).min <= v <= np.iinfo(np.int64).max:
                raise LtsError(f"state {x!r} is not a state of the world")
            k = int(np.searchsorted(self._sorted, v))
            if k == len(self._sorted) or int(self._sorted[k]) != v:
                raise LtsError(f"state {x!r} is not a state of the world")
            i = int(self._order[k])
        if i < start or (stop is not None and i >= stop):
            raise LtsError(f"state {x!r} is not between indices {start} and {stop}")
        return i

    def count(self, x: Any) -> int:
        """How often ``x`` is a label: 0 or 1 (the labels are distinct).

        Parameters
        ----------
        x : object
            Any value.

        Returns
        -------
        int
            ``1`` if ``x`` is a label, else ``0``.
        """
        return int(x in self)


def _offsets(idx: IntArray, n: int) -> npt.NDArray[np.int64]:
    """CSR offsets over ``0..n-1``: ``out[i + 1] - out[i]`` is how often ``idx`` holds ``i``.

    Counted a slice at a time: ``np.bincount`` first converts its input to
    ``intp``, which for the whole array would be a copy of 8 bytes per entry.
    """
    out = np.zeros(n + 1, dtype=np.int64)
    step = max(1 << 22, n)
    for lo in range(0, len(idx), step):
        out[1:] += np.bincount(idx[lo : lo + step], minlength=n)
    np.cumsum(out, out=out)
    return out


def _chunked_ints(arr: npt.NDArray[np.int64], chunk: int = 1 << 16) -> Iterator[int]:
    """The elements of ``arr`` as Python ints, converted a chunk at a time."""
    for lo in range(0, len(arr), chunk):
        yield from arr[lo : lo + chunk].tolist()


class CompiledLTS:
    """A world in array form (see the module docstring).

    Build one with :func:`compile` or :meth:`from_arrays`. Queries take and
    return **indices**; ``states[i]`` and ``actions[j]`` give the labels and
    :meth:`state_index` / :meth:`action_index` the reverse.

    Attributes
    ----------
    states, actions : sequence
        The labels, by index. ``actions`` is a list; ``states`` is a list
        or, for integer labels held as an array (``.aut`` files, saved
        worlds, explored codes), an :class:`IntegerStates`, which behaves as
        the list of ints.
    src, act, dst : numpy.ndarray of int32
        The transitions, sorted by ``(src, act, dst)``, without repeats.
    out_ptr : numpy.ndarray of int64
        CSR offsets: the transitions from state ``i`` are ``out_ptr[i]:out_ptr[i+1]``.
    in_ptr, in_src, in_act : numpy.ndarray
        The backward index: transitions into state ``i`` are
        ``in_ptr[i]:in_ptr[i+1]`` of ``in_src``/``in_act``, sorted by action.
        Computed on first use (bulk classification never reads it).
    graph : dict
        Graph attributes carried over (``initial``, ``internal``, ...).
    duplicates : int
        How many repeated triples were dropped while building.
    """

    __slots__ = (
        "_action_index",
        "_backward",
        "_derived",
        "_pairs",
        "_prob",
        "_state_index",
        "act",
        "actions",
        "dst",
        "duplicates",
        "graph",
        "out_ptr",
        "src",
        "states",
    )

    def __init__(
        self,
        states: Sequence[Hashable],
        actions: Sequence[Hashable],
        src: IntArray,
        act: IntArray,
        dst: IntArray,
        *,
        graph: dict[str, Any] | None = None,
        duplicates: int = 0,
        presorted: bool = False,
        out_ptr: npt.NDArray[np.int64] | None = None,
    ) -> None:
        n = len(states)
        # Arrays of another dtype are checked before the cast, which would wrap
        # or truncate them (int32 arrays, as compile() builds, need no check).
        src, act, dst = (
            np.ascontiguousarray(arr)
            if isinstance(arr, np.ndarray) and arr.dtype == np.int32
            else require_index_array(arr, bound, what)
            for arr, bound, what in (
                (src, n, "source"),
                (act, len(actions), "action"),
                (dst, n, "target"),
            )
        )
        if not (len(src) == len(act) == len(dst)):
            raise LtsError("src, act and dst must have equal lengths")
        if len(src):
            for name, arr, bound in (
                ("source", src, n),
                ("target", dst, n),
                ("action", act, len(actions)),
            ):
                lo, hi = int(arr.min()), int(arr.max())
                if lo < 0 or hi >= bound:
                    raise LtsError(
                        f"{name} index out of range 0..{bound - 1}: {lo if lo < 0 else hi}"
                    )
        if not presorted:
            src, act, dst, dropped = _dedup_sorted(src, act, dst)
            duplicates += dropped
        self.states: Sequence[Hashable] = _labels(states)
        self.actions = list(actions)
        self.src, self.act, self.dst = src, act, dst
        self.duplicates = duplicates
        self.graph = dict(graph or {})
        if presorted and out_ptr is not None:
            # Offsets the caller built with the sorted arrays (lts.explore_arrays):
            # counting them again would make temporaries.
            self.out_ptr = _checked_offsets(out_ptr, n, len(src))
        else:
            self.out_ptr = _offsets(src, n)
        # The backward index is built on first use: classification does not need it.
        self._backward: tuple[IntArray, IntArray, npt.NDArray[np.int64]] | None = None
        self._state_index: dict[Hashable, int] | None = None
        self._action_index: dict[Hashable, int] | None = None
        self._prob: FloatArray | None = None
        self._pairs: Pairs | None = None
        self._derived: dict[str, tuple[Any, Any]] = {}

    @property
    def prob(self) -> FloatArray | None:
        """The transition probabilities aligned with ``src``/``act``/``dst``, or ``None``.

        An MDP's probabilities: :func:`compile` fills them from the edge
        attribute ``prob`` when some edge has one (``nan`` where an edge
        lacks it).

        Setting it checks the value: ``None``, or one real number per
        transition (``nan`` where a transition has none), stored as a
        read-only ``float64`` array. Whether each pair's probabilities sum
        to one is checked where they are used (:mod:`reversibility.probability`).

        Raises
        ------
        LtsTypeError
            If the value is not ``None`` or an array of real numbers.
        LtsError
            If it does not hold one value per transition.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (0, "a", 0)]))
        >>> C.prob = [0.5, 0.5]
        >>> C.prob.tolist()
        [0.5, 0.5]
        >>> C.prob = ["0.5", "0.5"]
        Traceback (most recent call last):
        ...
        lts.errors.LtsTypeError: prob must hold real numbers, got an array of <U3
        """
        return self._prob

    @prob.setter
    def prob(self, value: Any) -> None:
        self._prob = _checked_prob(value, self.n_transitions)

    def _backward_index(self) -> tuple[IntArray, IntArray, npt.NDArray[np.int64]]:
        """``(in_src, in_act, in_ptr)``, computed once."""
        if self._backward is None:
            src, act, dst = self.src, self.act, self.dst
            n, k = self.n_states, max(self.n_actions, 1)
            if n * n * k < 2**62:
                # Triples are unique, so the combined key is too and any sort is exact.
                border = np.argsort((dst.astype(np.int64) * k + act) * max(n, 1) + src)
            else:  # pragma: no cover - needs more than 2**31 states and actions combined
                border = np.lexsort((src, act, dst))
            in_ptr = _offsets(dst, n)
            self._backward = (src[border], act[border], in_ptr)
        return self._backward

    @property
    def in_src(self) -> IntArray:
        """Sources of the backward index (see the class docstring)."""
        return self._backward_index()[0]

    @property
    def in_act(self) -> IntArray:
        """Actions of the backward index (see the class docstring)."""
        return self._backward_index()[1]

    @property
    def in_ptr(self) -> npt.NDArray[np.int64]:
        """CSR offsets of the backward index by target (see the class docstring)."""
        return self._backward_index()[2]

    @classmethod
    def from_arrays(
        cls,
        n_states: int,
        src: Any,
        act: Any,
        dst: Any,
        *,
        states: Sequence[Hashable] | None = None,
        actions: Sequence[Hashable] | None = None,
        graph: dict[str, Any] | None = None,
    ) -> CompiledLTS:
        """Build from index arrays; states default to ``0..n_states-1``.

        Parameters
        ----------
        n_states : int
            The number of states, at most ``2**31 - 1`` (the arrays are ``int32``).
        src, act, dst : sequence or array of int
            The transitions ``(src[e], act[e], dst[e])``, equally long. Each
            index is checked against its range *before* the conversion to
            ``int32``; floats (even ``1.0``), booleans and other non-integer
            values are refused, never truncated or wrapped.
        states, actions : sequence, optional
            The labels; by default ``0..n_states-1`` and ``0..max(act)``.
        graph : dict, optional
            Graph attributes (``initial``, ...).

        Raises
        ------
        LtsTypeError
            If an argument has the wrong type (a float index, ``None``).
        LtsError
            If an index is out of range, the arrays differ in length, or
            the labels do not match the counts.

        Examples
        --------
        >>> C = CompiledLTS.from_arrays(3, [0, 1, 0], [0, 0, 0], [1, 2, 1], actions=["a"])
        >>> C.n_transitions, C.duplicates
        (2, 1)
        >>> CompiledLTS.from_arrays(2, [2**32], [0], [1])
        Traceback (most recent call last):
        ...
        lts.errors.LtsError: source index out of range 0..1: 4294967296
        """
        n = require_count(n_states, "n_states")
        if n > _MAX_INDEX:
            raise LtsError(f"n_states={n} is more than the {_MAX_INDEX} states int32 arrays index")
        for name, labels in (("states", states), ("actions", actions)):
            if labels is not None and (
                isinstance(labels, str | bytes) or not isinstance(labels, Sequence)
            ):
                raise LtsTypeError(
                    f"{name} must be a sequence of labels, got {type(labels).__name__}"
                )
        if graph is not None and not isinstance(graph, dict):
            raise LtsTypeError(f"graph must be a dict, got {type(graph).__name__}")
        st: Sequence[Hashable] = range(n) if states is None else states
        if len(st) != n:
            raise LtsError(f"{len(st)} state labels for {n} states")
        s_idx = require_index_array(src, n, "source")
        t_idx = require_index_array(dst, n, "target")
        a_idx = require_index_array(
            act, _MAX_INDEX + 1 if actions is None else len(actions), "action"
        )
        if not (len(s_idx) == len(a_idx) == len(t_idx)):
            raise LtsError(
                f"src, act and dst must have equal lengths, got {len(s_idx)}, "
                f"{len(a_idx)} and {len(t_idx)}"
            )
        acts = actions
        if acts is None:
            acts = range(int(a_idx.max()) + 1 if len(a_idx) else 0)
        for given, what in ((states, "state"), (actions, "action")):
            for label in given or ():
                require_hashable(label, what)
        labels = IntegerStates(st) if isinstance(st, range) else list(st)
        return cls(labels, list(acts), s_idx, a_idx, t_idx, graph=graph)

    @property
    def n_states(self) -> int:
        """The number of states."""
        return len(self.states)

    @property
    def n_actions(self) -> int:
        """The number of action labels."""
        return len(self.actions)

    @property
    def n_transitions(self) -> int:
        """The number of transitions."""
        return len(self.src)

    @property
    def nbytes(self) -> int:
        """Bytes held by the arrays (labels not counted)."""
        return sum(
            a.nbytes
            for a in (
                self.src,
                self.act,
                self.dst,
                self.out_ptr,
                self.in_ptr,
                self.in_src,
                self.in_act,
            )
        )

    def state_index(self, s: Hashable) -> int:
        """The index of state ``s``.

        Parameters
        ----------
        s : hashable
            A state label.

        Returns
        -------
        int
            ``i`` with ``states[i] == s``.

        Raises
        ------
        LtsTypeError
            If ``s`` is unhashable (no state can be).
        LtsError
            If ``s`` is not a state of the world.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([("x", "a", "y")]))
        >>> C.state_index("y")
        1
        """
        require_hashable(s, "state")
        if isinstance(self.states, IntegerStates):
            return self.states.index(s)
        if self._state_index is None:
            self._state_index = {x: i for i, x in enumerate(self.states)}
        try:
            return self._state_index[s]
        except KeyError:
            raise LtsError(f"state {s!r} is not a state of the world") from None

    def action_index(self, a: Hashable) -> int:
        """The index of action ``a``.

        Parameters
        ----------
        a : hashable
            An action label.

        Returns
        -------
        int
            ``j`` with ``actions[j] == a``.

        Raises
        ------
        LtsTypeError
            If ``a`` is unhashable.
        LtsError
            If ``a`` is not an action of the world.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([("x", "a", "y"), ("y", "b", "x")]))
        >>> C.action_index("b")
        1
        """
        require_hashable(a, "action")
        if self._action_index is None:
            self._action_index = {x: i for i, x in enumerate(self.actions)}
        try:
            return self._action_index[a]
        except KeyError:
            raise LtsError(f"action {a!r} is not an action of the world") from None

    def post(self, i: int, j: int) -> IntArray:
        """Target indices of the transitions ``(i, j, ·)``, sorted.

        Parameters
        ----------
        i : int
            A state index.
        j : int
            An action index.

        Returns
        -------
        numpy.ndarray of int32
            The indices of ``post(states[i], actions[j])``, a view of :attr:`dst`.

        Raises
        ------
        LtsTypeError
            If ``i`` or ``j`` is not an integer (``0.5``, ``True``).
        LtsError
            If ``i`` or ``j`` is out of range.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([("x", "a", "y"), ("x", "a", "x")]))
        >>> [C.states[t] for t in C.post(C.state_index("x"), C.action_index("a"))]
        ['x', 'y']
        """
        i = require_index(i, self.n_states, "state")
        j = require_index(j, self.n_actions, "action")
        lo, hi = int(self.out_ptr[i]), int(self.out_ptr[i + 1])
        acts = self.act[lo:hi]
        a, b = np.searchsorted(acts, j, "left"), np.searchsorted(acts, j, "right")
        return self.dst[lo + a : lo + b]

    def pre(self, i: int, j: int) -> IntArray:
        """Source indices of the transitions ``(·, j, i)``, sorted.

        Parameters
        ----------
        i : int
            A state index.
        j : int
            An action index.

        Returns
        -------
        numpy.ndarray of int32
            The indices of ``pre(states[i], actions[j])``, a view of the backward index.

        Raises
        ------
        LtsTypeError, LtsError
            As for :meth:`post`.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([(0, "a", 2), (1, "a", 2)]))
        >>> [C.states[u] for u in C.pre(C.state_index(2), C.action_index("a"))]
        [0, 1]
        """
        i = require_index(i, self.n_states, "state")
        j = require_index(j, self.n_actions, "action")
        lo, hi = int(self.in_ptr[i]), int(self.in_ptr[i + 1])
        acts = self.in_act[lo:hi]
        a, b = np.searchsorted(acts, j, "left"), np.searchsorted(acts, j, "right")
        return self.in_src[lo + a : lo + b]

    def derived(self, name: str, build: Callable[[CompiledLTS], Any]) -> Any:
        """A value computed once from this world and kept with it.

        For the algorithms' own indices over the arrays (an MDP's checked
        probabilities, say), so that repeated questions about one world do
        not rebuild them. The value is rebuilt when :attr:`prob` is
        replaced, since it may depend on it (replace ``prob`` rather than
        editing it in place).

        Parameters
        ----------
        name : str
            What the value is; one name per kind of value (a module's
            qualified name and a word is a good choice).
        build : callable
            ``build(C)`` computes the value the first time.

        Returns
        -------
        object
            The value ``build`` gave for this world (and this ``prob``).

        Raises
        ------
        LtsTypeError
            If ``name`` is not a string or ``build`` is not callable.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([(0, "a", 1)]))
        >>> calls = []
        >>> def degree(C):
        ...     calls.append(1)
        ...     return C.n_transitions
        >>> C.derived("demo.degree", degree), C.derived("demo.degree", degree), len(calls)
        (1, 1, 1)
        """
        if not isinstance(name, str):
            raise LtsTypeError(f"name={name!r} must be a string naming the derived value")
        if not callable(build):
            raise LtsTypeError(f"build={build!r} must be a callable: CompiledLTS -> value")
        cached = self._derived.get(name)
        if cached is not None and cached[0] is self.prob:
            return cached[1]
        value = build(self)
        self._derived[name] = (self.prob, value)
        return value

    def pairs(self) -> Pairs:
        """The enabled state-action pairs, in transition order, computed once.

        Returns
        -------
        Pairs
            ``(src, act, ptr)``: pair ``k`` is ``(src[k], act[k])``; its
            transitions are ``ptr[k]:ptr[k+1]``. The same read-only value is
            returned on every call.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (0, "a", 0), (1, "b", 0)]))
        >>> ps, pa, ptr = C.pairs()
        >>> [(C.states[s], C.actions[a]) for s, a in zip(ps, pa)], ptr.tolist()
        ([(0, 'a'), (1, 'b')], [0, 2, 3])
        >>> C.pairs() is C.pairs()
        True
        """
        if self._pairs is None:
            m = self.n_transitions
            start = np.ones(m, dtype=bool)
            if m:
                start[1:] = (self.src[1:] != self.src[:-1]) | (self.act[1:] != self.act[:-1])
            idx = np.flatnonzero(start)
            ptr = np.empty(len(idx) + 1, dtype=np.int64)
            ptr[:-1] = idx
            ptr[-1] = m
            ps, pa = self.src[idx], self.act[idx]
            for arr in (ps, pa, ptr):
                arr.setflags(write=False)
            self._pairs = Pairs(ps, pa, ptr)
        return self._pairs

    def pair_dict(self, values: npt.ArrayLike) -> dict[tuple[Hashable, Hashable], bool]:
        """``{(state, action): value}`` over :meth:`pairs`, keyed by labels.

        The form :func:`reversibility.classify` answers a networkx world in:
        a bool per enabled pair, in pair order.

        Parameters
        ----------
        values : array_like of bool
            One truth value per pair of :meth:`pairs`, in that order.

        Returns
        -------
        dict
            ``(states[src[k]], actions[act[k]]) -> bool(values[k])``, in pair
            order.

        Raises
        ------
        LtsTypeError
            If ``values`` are not bools (numbers are refused rather than
            read as truth values), or are a mapping.
        LtsError
            If ``values`` is not one-dimensional with one value per pair.

        Examples
        --------
        >>> import lts
        >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (0, "a", 0), (1, "b", 0)]))
        >>> C.pair_dict([True, False])
        {(0, 'a'): True, (1, 'b'): False}
        """
        if isinstance(values, Mapping):
            raise LtsTypeError(
                f"pair_dict needs one bool per pair in pair order, got a {type(values).__name__}: "
                "a mapping of pairs (such as classify's verdicts) is already that dict "
                "(dict(verdicts))"
            )
        ps, pa, _ = self.pairs()
        truth = np.asarray(values)
        if truth.dtype != np.bool_ and not (truth.size == 0 and truth.dtype == np.float64):
            raise LtsTypeError(f"pair_dict needs bool values, got an array of {truth.dtype}")
        if truth.ndim != 1 or len(truth) != len(ps):
            raise LtsError(
                f"pair_dict needs one value per pair: shape ({len(ps)},), got {truth.shape}"
            )
        truth = np.ascontiguousarray(truth, dtype=bool)  # a strided view is copied
        # Millions of key tuples: the cyclic collector would rescan the
        # growing dictionary every few thousand of them.
        collecting = gc.isenabled()
        gc.disable()
        try:
            if label_pairs is not None:
                return label_pairs(
                    _label_tuple(self.states),
                    tuple(self.actions),
                    np.ascontiguousarray(ps, dtype=np.intp),
                    np.ascontiguousarray(pa, dtype=np.intp),
                    truth.view(np.uint8),
                )
            # Labels gathered by fancy indexing on object arrays (the label
            # objects themselves), the dictionary filled by C-level iteration.
            st = np.fromiter(_label_tuple(self.states), dtype=object, count=self.n_states)
            ac = np.fromiter(self.actions, dtype=object, count=self.n_actions)
            keys = zip(st[ps].tolist(), ac[pa].tolist(), strict=True)
            return dict(zip(keys, truth.tolist(), strict=True))
        finally:
            if collecting:
                gc.enable()

    def to_graph(self) -> nx.MultiDiGraph:
        """Convert back to a world on :class:`networkx.MultiDiGraph`.

        Returns
        -------
        networkx.MultiDiGraph
            The same states (in index order), transitions and graph attributes.

        Examples
        --------
        >>> import lts
        >>> G = lts.from_transitions([(0, "a", 1)], states=[5])
        >>> H = lts.compile(G).to_graph()
        >>> sorted(H.nodes), sorted(H.edges(keys=True))
        ([0, 1, 5], [(0, 1, 'a')])
        """
        G = nx.MultiDiGraph()
        G.graph.update(self.graph)
        st, ac = _label_tuple(self.states), self.actions
        G.add_nodes_from(st)
        # Four-tuples: networkx reads the third item of a triple as edge data
        # whenever dict() accepts it ("" or a pair of strings would be lost).
        G.add_edges_from(
            (st[s], st[t], ac[a], {})
            for s, a, t in zip(self.src.tolist(), self.act.tolist(), self.dst.tolist(), strict=True)
        )
        return G

    def __repr__(self) -> str:
        return (
            f"<CompiledLTS: {self.n_states} states, {self.n_actions} actions, "
            f"{self.n_transitions} transitions>"
        )


def _checked_offsets(out_ptr: Any, n: int, m: int) -> npt.NDArray[np.int64]:
    """CSR offsets given with presorted transitions: ``n + 1`` int64, ``0..m``, in order."""
    shape = (n + 1,)
    if not isinstance(out_ptr, np.ndarray) or out_ptr.dtype != np.int64 or out_ptr.shape != shape:
        raise LtsTypeError(f"out_ptr must be an int64 array of shape ({n + 1},)")
    if int(out_ptr[0]) != 0 or int(out_ptr[-1]) != m:
        raise LtsError(f"out_ptr must run from 0 to the {m} transitions")
    step = 1 << 20  # checked a chunk at a time, without a temporary of the array's size
    for lo in range(0, n, step):
        chunk = out_ptr[lo : lo + step + 1]
        if bool((chunk[1:] < chunk[:-1]).any()):
            raise LtsError("out_ptr must be nondecreasing")
    return out_ptr


def _labels(states: Any) -> list[Hashable] | IntegerStates:
    """The state labels as stored: a range or an integer array stays an array."""
    if isinstance(states, IntegerStates | range):
        return IntegerStates(states)
    if (
        isinstance(states, np.ndarray)
        and states.ndim == 1
        and np.issubdtype(states.dtype, np.integer)
    ):
        return IntegerStates(states)
    return list(states)


def _label_tuple(states: Sequence[Hashable]) -> tuple[Hashable, ...]:
    """The labels as a tuple of Python objects (ints for :class:`IntegerStates`)."""
    if isinstance(states, IntegerStates):
        return tuple(states.array.tolist())
    return tuple(states)


def _checked_prob(value: Any, m: int) -> FloatArray | None:
    """``value`` as a read-only float64 array of ``m`` probabilities, or ``None``."""
    if value is None:
        return None
    if isinstance(value, str | bytes) or not isinstance(value, np.ndarray | Sequence):
        raise LtsTypeError(
            f"prob must be None or one real number per transition, got {type(value).__name__}"
        )
    arr = np.asarray(value)
    if arr.dtype == object:
        arr = _probabilities(list(arr.reshape(-1))) if arr.ndim == 1 else arr
    if arr.dtype.kind not in "fiu" or arr.dtype == np.bool_:
        raise LtsTypeError(f"prob must hold real numbers, got an array of {arr.dtype}")
    if arr.shape != (m,):
        raise LtsError(f"prob must hold one value per transition: shape ({m},), got {arr.shape}")
    out = np.array(arr, dtype=np.float64)  # a copy: the world's own
    out.setflags(write=False)
    return out


def _all_ints(states: list[Hashable]) -> bool:
    return set(map(type, states)) == {int}  # exactly int: not bool, not a subclass


def _integer_targets(
    states: list[Hashable], targets: Callable[[], Iterable[Hashable]], count: int
) -> IntArray | None:
    """The target indices when every state is a plain ``int``, on arrays; else ``None``.

    Integer states (``.aut`` files, Gymnasium tables, generated worlds) are
    the common case; there a sort replaces one hash lookup per transition,
    whose random memory access dominates the cost of a large world.
    ``targets()`` iterates over the target labels.
    """
    if not states or not _all_ints(states):
        return None
    try:
        labels = np.fromiter(states, dtype=np.int64, count=len(states))
    except OverflowError:
        return None
    # Every target is a state: if the states fit in int32, so do the targets.
    small = int(labels.min()) >= -_MAX_INDEX - 1 and int(labels.max()) <= _MAX_INDEX
    found = np.fromiter(targets(), dtype=np.int32 if small else np.int64, count=count)
    n = len(states)
    if labels[0] == 0 and labels[-1] == n - 1 and bool((np.diff(labels) == 1).all()):
        return found.astype(np.int32, copy=False)  # the states are 0..n-1 in order
    order = np.argsort(labels, kind="stable")
    return order[np.searchsorted(labels[order], found)].astype(np.int32)


class _Numbering(dict[Hashable, int]):
    """Numbers keys ``0, 1, ...`` in order of first lookup (``numbering[key]``)."""

    def __missing__(self, key: Hashable) -> int:
        self[key] = j = len(self)
        return j


def _transition_order(src: IntArray, act: IntArray, dst: IntArray, n: int, k: int) -> Any:
    """The permutation sorting the edges of a graph by ``(src, act, dst)``.

    ``src`` is already nondecreasing (networkx's node order), so a stable
    sort of the combined key only reorders short runs; a graph holds each
    ``(source, target, key)`` once, so nothing repeats.
    """
    if n * n * k < 2**62:
        key = (src.astype(np.int64) * k + act) * n + dst
        if len(key) < 2 or bool((key[1:] > key[:-1]).all()):
            return None  # already in order
        return np.argsort(key, kind="stable")
    return np.lexsort((dst, act, src))  # pragma: no cover - more than 2**31 states and actions


def compile(G: nx.MultiDiGraph, *, probabilities: bool = True) -> CompiledLTS:
    """Number the states and actions of a world and store it as arrays.

    States are numbered in the graph's node order, actions in order of first
    appearance over the edges, so compiling is deterministic.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    probabilities : bool, default True
        Whether to read the edge attribute ``prob`` into
        :attr:`CompiledLTS.prob`. ``False`` skips that pass over the edge
        data (``prob`` is then ``None``), for callers that never read it.

    Returns
    -------
    CompiledLTS

    Raises
    ------
    LtsTypeError
        If ``G`` is not a :class:`networkx.MultiDiGraph`, or ``probabilities``
        is not a bool.

    Examples
    --------
    >>> import lts
    >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0)]))
    >>> C
    <CompiledLTS: 2 states, 2 actions, 2 transitions>
    >>> C.src.tolist(), C.act.tolist(), C.dst.tolist()
    ([0, 1], [0, 1], [1, 0])
    """
    check_world(G)
    if not isinstance(probabilities, bool):
        raise LtsTypeError(f"probabilities must be a bool, got {type(probabilities).__name__}")
    # Millions of references move into new lists here; the cyclic collector
    # would rescan the graph's dictionaries as they grow (lts.exploration).
    collecting = gc.isenabled()
    gc.disable()
    try:
        return _compile(G, probabilities)
    finally:
        if collecting:
            gc.enable()


def _compile(G: nx.MultiDiGraph, probabilities: bool) -> CompiledLTS:
    """The compiled world, with the ``prob`` of its edges if asked for and present."""
    states = list(G._succ)
    flat = _walk_compiled(G, states, probabilities) if walk is not None else None
    if flat is None:
        src, act, dst, actions = _walk_python(G, states)
        given = _edge_probabilities(G) if probabilities else None
    else:
        src, act, dst, actions, given = flat
    n = len(states)
    order = _transition_order(src, act, dst, max(n, 1), max(len(actions), 1))
    if order is not None:
        src, act, dst = src[order], act[order], dst[order]
        if given is not None:
            given = given[order]
    C = CompiledLTS(states, actions, src, act, dst, graph=dict(G.graph), presorted=True)
    C.prob = given
    return C


def _walk_compiled(
    G: nx.MultiDiGraph, states: list[Hashable], probabilities: bool
) -> tuple[IntArray, IntArray, IntArray, list[Hashable], FloatArray | None] | None:
    """``(src, act, dst, actions, prob)`` of ``G``'s edges in edge order, by the C walk.

    ``prob`` is ``None`` unless asked for and some edge has one. ``None`` if
    some mapping of the adjacency is not exactly a dict.
    """
    n = len(states)
    if n > _MAX_INDEX:  # pragma: no cover - more than 2**31 states
        return None
    # A target is its own index when the states are the ints 0..n-1 in order.
    identity = bool(states) and _all_ints(states) and states == list(range(n))
    index = None if identity else dict(zip(states, range(n), strict=True))
    numbering: dict[Hashable, int] = {}
    flat = walk(G._succ, index, numbering, "prob" if probabilities else None)
    if flat is None:
        return None
    src, act, dst = (np.frombuffer(b, dtype=np.int32) for b in flat[:3])
    given = None
    if probabilities and flat[3] is not None:
        given = _probabilities(flat[3], lambda k: _nth_edge(G, k))
    return src, act, dst, list(numbering), given


def _walk_python(
    G: nx.MultiDiGraph, states: list[Hashable]
) -> tuple[IntArray, IntArray, IntArray, list[Hashable]]:
    """``(src, act, dst, actions)`` of ``G``'s edges in edge order, by C-level iteration.

    The same result as :func:`_walk_compiled`, for an install without the
    compiled module and for adjacencies of other mapping types.
    """
    # networkx's adjacency dict-of-dicts-of-dicts (G.succ without its view
    # wrappers), flattened by C-level iteration in the order
    # G.edges(keys=True) yields: by node, then neighbour, then key.
    neighbours = list(G._succ.values())
    n = len(states)
    fanout = np.fromiter(map(len, neighbours), dtype=np.int64, count=n)
    values = _values_of(G)
    keydicts = list(chain.from_iterable(map(values, neighbours)))
    pairs_st = len(keydicts)
    # One pass numbers the actions in order of first appearance and maps
    # them; lists of labels and targets are never built (nor freed).
    aidx = _Numbering()
    act = np.fromiter(map(aidx.__getitem__, chain.from_iterable(keydicts)), dtype=np.int32)
    m = len(act)
    src = np.repeat(np.arange(n, dtype=np.int32), fanout)
    dst = _integer_targets(states, lambda: chain.from_iterable(neighbours), pairs_st)
    if dst is None:
        sidx = dict(zip(states, range(n), strict=True))
        dst = np.fromiter(
            map(sidx.__getitem__, chain.from_iterable(neighbours)), dtype=np.int32, count=pairs_st
        )
    if m != pairs_st:  # parallel edges: one (source, target) entry per key
        keys_per = np.fromiter(map(len, keydicts), dtype=np.int64, count=pairs_st)
        src, dst = np.repeat(src, keys_per), np.repeat(dst, keys_per)
    return src, act, dst, list(aidx)


def _values_of(G: nx.MultiDiGraph) -> Callable[[Any], Iterable[Any]]:
    """``values(mapping)`` for the mappings of ``G``: ``dict.values`` (C-level) if plain dicts.

    A graph class with other factories may iterate in another order than
    the dict underneath, so its mappings are asked themselves.
    """
    factories = (
        "adjlist_outer_dict_factory",
        "adjlist_inner_dict_factory",
        "edge_key_dict_factory",
        "edge_attr_dict_factory",
    )
    if all(getattr(G, f, dict) is dict for f in factories):
        return dict.values
    return _mapping_values


def _mapping_values(mapping: Any) -> Iterable[Any]:
    return mapping.values()


def _edge_probabilities(G: nx.MultiDiGraph) -> FloatArray | None:
    """The ``prob`` attribute of the edges in edge order; ``None`` if no edge has one."""
    values = _values_of(G)
    datas = chain.from_iterable(map(values, chain.from_iterable(map(values, G._succ.values()))))
    if not any(map(len, datas)):  # no edge has any attribute
        return None
    probs = [d.get("prob") for _, _, d in G.edges(data=True)]
    if all(p is None for p in probs):
        return None
    return _probabilities(probs, lambda k: _nth_edge(G, k))


def _nth_edge(G: nx.MultiDiGraph, k: int) -> tuple[Any, Any, Any]:
    """The ``k``-th edge ``(u, v, key)`` of ``G`` in edge order (for messages)."""
    return next(islice(G.edges(keys=True), k, None))


_REAL = (int, float, np.integer, np.floating)
#: Types of ``prob`` values converted without a per-value check.
_PLAIN_NUMBERS = frozenset({float, int, np.float64, type(None)})


def _probabilities(probs: list[Any], edge: Callable[[int], Any] | None = None) -> FloatArray:
    """The ``prob`` values of the edges as floats, ``nan`` where an edge has none.

    Each value must be a real number (an ``int`` or ``float``, numpy's
    included; not a bool, a string, a complex number or a list);
    ``edge(k)`` names the ``k``-th edge in the message.
    """
    kinds = set(map(type, probs))
    if kinds <= _PLAIN_NUMBERS:  # the common case, checked and converted at C level
        if type(None) not in kinds:
            return np.array(probs, dtype=np.float64)
        return np.array([np.nan if p is None else p for p in probs], dtype=np.float64)
    out = np.empty(len(probs), dtype=np.float64)
    for k, p in enumerate(probs):
        if p is None:
            out[k] = np.nan
        elif isinstance(p, bool | np.bool_) or not isinstance(
            p, int | float | np.integer | np.floating
        ):
            where = f"edge {edge(k)!r}" if edge is not None else f"transition {k}"
            raise LtsTypeError(
                f"the prob of {where} is {p!r} ({type(p).__name__}); "
                "a probability must be a real number"
            )
        else:
            out[k] = p
    return out
