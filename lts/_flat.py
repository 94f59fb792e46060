"""A world of either form as arrays, for the writers of files (``.aut``, DRN, PRISM, saved).

The module is private; its names carry no underscore because the writers
import them. :func:`flatten` gives a networkx world's or a compiled world's
labels, sorted transition arrays and probabilities alike, and
:func:`initial_indices` reads ``graph["initial"]`` by the convention
:func:`reversibility.check` uses: one state, or a collection of states.
"""

from __future__ import annotations

import io
import os
import zlib
from collections.abc import Hashable, Iterable, Sequence
from typing import Any, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS, IntegerStates, compile
from lts.core import check_world
from lts.errors import LtsError, LtsTypeError

__all__ = [
    "Flat",
    "TextOut",
    "distributions",
    "flatten",
    "initial_indices",
    "is_range",
    "label_texts",
    "numbering",
    "pair_starts",
]


class Flat(NamedTuple):
    """A world as labels and arrays: transitions sorted by ``(src, act, dst)``."""

    states: Sequence[Hashable]
    actions: list[Hashable]
    src: npt.NDArray[np.int32]
    act: npt.NDArray[np.int32]
    dst: npt.NDArray[np.int32]
    prob: npt.NDArray[np.float64] | None
    graph: dict[str, Any]
    index: Any  # state label -> index (a CompiledLTS's lookup)

    @property
    def n_states(self) -> int:
        return len(self.states)


class TextOut:
    """Writes text to a path (through a temporary file, renamed when done) or a file object.

    Counts the UTF-8 bytes written and their CRC-32 (the ``.aut`` names
    sidecar records them). ``close(ok)`` renames the temporary file into
    place, or removes it when the writing failed.
    """

    def __init__(self, target: Any) -> None:
        self.size = 0
        self.crc = 0
        self.path = None
        if isinstance(target, str | os.PathLike):
            self.path = os.fspath(target)
            # Closed by close(): the file outlives this constructor.
            self.f: Any = open(self.path + ".tmp", "w", encoding="utf-8", newline="\n")  # noqa: SIM115
            self.binary = False
        else:
            self.f = target
            self.binary = isinstance(target, io.RawIOBase | io.BufferedIOBase) or "b" in getattr(
                target, "mode", ""
            )

    def write(self, text: str) -> None:
        data = text.encode("utf-8")
        self.size += len(data)
        self.crc = zlib.crc32(data, self.crc)
        self.f.write(data if self.binary else text)

    def close(self, ok: bool) -> None:
        if self.path is None:
            return
        self.f.close()
        if ok:
            os.replace(self.path + ".tmp", self.path)
        else:
            os.unlink(self.path + ".tmp")


def flatten(G: Any) -> Flat:
    """``G`` (a networkx world or a :class:`~lts.CompiledLTS`) as a :class:`Flat`."""
    C = G if isinstance(G, CompiledLTS) else compile(check_world(G))
    return Flat(C.states, list(C.actions), C.src, C.act, C.dst, C.prob, dict(C.graph), C)


def _index_of(flat: Flat, state: Any) -> int | None:
    try:
        hash(state)
    except TypeError:
        return None
    try:
        return int(flat.index.state_index(state))
    except LtsError:
        return None


def initial_indices(flat: Flat, initial: Any = None) -> list[int]:
    """The indices of the initial states: of ``initial`` if given, else of ``graph["initial"]``.

    ``initial`` may be one state or a set or frozenset of states;
    ``graph["initial"]`` also a list of states (as
    :func:`reversibility.check` reads it). A collection whose elements are
    all states is a collection, anything else one state. The indices come
    in state order.

    Raises
    ------
    LtsTypeError
        If ``initial`` is unhashable and no collection of states.
    LtsError
        If there is no initial state, or a named one is not a state.
    """
    given = initial is not None
    value = initial if given else flat.graph.get("initial")
    if value is None:
        raise LtsError("the world has no initial state: pass initial= or set G.graph['initial']")
    kinds: tuple[type, ...] = (set, frozenset) if given else (set, frozenset, list)
    if isinstance(value, kinds) and value:
        found = [_index_of(flat, x) for x in cast("Iterable[Any]", value)]
        if all(i is not None for i in found):
            return sorted({i for i in found if i is not None})
    try:
        hash(value)
    except TypeError as err:
        raise LtsTypeError(
            f"the initial state {value!r} is unhashable, so it is not a state of the world"
        ) from err
    i = _index_of(flat, value)
    if i is None:
        raise LtsError(f"the initial state {value!r} is not a state of the world")
    return [i]


def label_texts(actions: Sequence[Hashable]) -> list[str]:
    """Each action's label as text (``str`` of it), refusing two that print alike."""
    texts: list[str] = []
    printed: dict[str, Hashable] = {}
    for a in actions:
        text = a if isinstance(a, str) else str(a)
        other = printed.setdefault(text, a)
        if other is not a and other != a:
            raise LtsError(f"the labels {other!r} and {a!r} would both be written {text!r}")
        texts.append(text)
    return texts


def is_range(states: Sequence[Hashable]) -> bool:
    """Whether the labels are exactly the ints ``0..n-1`` in index order."""
    if isinstance(states, IntegerStates):
        if states.range is not None:
            return states.range.start == 0
        arr = states.array
        n = len(arr)
        if n == 0:
            return True
        return int(arr[0]) == 0 and int(arr[-1]) == n - 1 and bool((np.diff(arr) == 1).all())
    return all(type(s) is int and s == i for i, s in enumerate(states))


def pair_starts(flat: Flat) -> npt.NDArray[np.int64]:
    """The first transition of each state-action pair, and ``m`` at the end."""
    m = len(flat.src)
    start = np.ones(m, dtype=bool)
    if m:
        start[1:] = (flat.src[1:] != flat.src[:-1]) | (flat.act[1:] != flat.act[:-1])
    return np.append(np.flatnonzero(start), m).astype(np.int64)


def distributions(flat: Flat, *, uniform: bool, fmt: str) -> npt.NDArray[np.float64]:
    """One probability per transition, for formats that need them (``fmt`` names the format).

    The world's ``prob``; without one, 1 for a pair's only outcome and, with
    ``uniform=True``, ``1/k`` for each of a pair's ``k`` outcomes.

    Raises
    ------
    LtsError
        If a transition has no probability (``nan``), or a pair has several
        outcomes, no probabilities and ``uniform`` is false.
    """
    if flat.prob is not None:
        missing = np.flatnonzero(np.isnan(flat.prob))
        if len(missing):
            k = int(missing[0])
            edge = (flat.states[int(flat.src[k])], flat.actions[int(flat.act[k])])
            raise LtsError(
                f"the transition {edge[0]!r} --{edge[1]!r}--> {flat.states[int(flat.dst[k])]!r} "
                f"has no prob, and {fmt} needs one for every transition"
            )
        return np.asarray(flat.prob, dtype=np.float64)
    starts = pair_starts(flat)
    sizes = np.diff(starts)
    if not uniform and len(sizes) and int(sizes.max()) > 1:
        k = int(np.flatnonzero(sizes > 1)[0])
        i = int(starts[k])
        pair = (flat.states[int(flat.src[i])], flat.actions[int(flat.act[i])])
        raise LtsError(
            f"the world has no prob and the pair {pair!r} has {int(sizes[k])} outcomes: "
            f"{fmt} needs their probabilities (pass uniform=True to write 1/{int(sizes[k])} each)"
        )
    return np.repeat(1.0 / np.maximum(sizes, 1), sizes)


def numbering(states: Sequence[Hashable], numbers: Any = None) -> dict[Hashable, int]:
    """``{states[i]: numbers[i]}`` (``numbers`` default ``0..n-1``), built at C level."""
    keys: Iterable[Hashable]
    if isinstance(states, IntegerStates):
        keys = states.range if states.range is not None else states.array.tolist()
    else:
        keys = states
    values = range(len(states)) if numbers is None else np.asarray(numbers).tolist()
    return dict(zip(keys, values, strict=True))
