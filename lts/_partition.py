"""One worker's share of a parallel exploration: the states it owns, by a hash all processes share.

:func:`lts.explore` with ``workers=N`` gives each state to the partition
``stable_hash(state) % N``. Level by level, each partition expands the
states of the level it owns, sends every outcome to the owner of its target
(an *outbox* per partition, pickled once), and each owner keeps what is new
to it, with the earliest transition that reached it (the source's global
number and the outcome's position): the coordinator (``lts._parallel``)
merges those and numbers the new states exactly as the serial search would
have. The partition records every transition it receives; the world is
assembled from the records at the end.

:func:`stable_hash` is the same in every process (Python's ``hash`` of
``str`` and ``bytes`` is salted per process): ``lts._explore.stable_hash``
compiled, and :func:`python_stable_hash`, its twin, value for value.
"""

from __future__ import annotations

import hashlib
import math
import numbers
import pickle
import traceback
from array import array
from collections.abc import Callable, Hashable
from typing import Any

import numpy as np

from lts import _search

__all__ = [
    "Partition",
    "fallback_hash",
    "portable",
    "python_stable_hash",
    "stable_hash",
]

_MASK = (1 << 64) - 1
_MOD61 = (1 << 61) - 1
_TAG_NONE = 0x6A09E667F3BCC908
_TAG_NUMBER = 0xBB67AE8584CAA73B
_TAG_STR = 0x3C6EF372FE94F82B
_TAG_BYTES = 0xA54FF53A5F1D36F1
_TAG_TUPLE = 0x510E527FADE682D1
_TAG_FROZENSET = 0x9B05688C2B3E6C1F
_STEP = 0x9E3779B97F4A7C15


def _mix(x: int) -> int:
    """splitmix64's finaliser (as ``mix64`` in ``lts/_explore.c``)."""
    x ^= x >> 30
    x = (x * 0xBF58476D1CE4E5B9) & _MASK
    x ^= x >> 27
    x = (x * 0x94D049BB133111EB) & _MASK
    x ^= x >> 31
    return x


def _bytes_hash(data: bytes, tag: int) -> int:
    return _mix((int.from_bytes(data + b"\x01", "little") % _MOD61) ^ tag ^ len(data))


def _leaf_hash(x: Any) -> int:
    """Values of other types: numbers by value (numeric hashes are not salted), the rest by pickle.

    Equal values of such types should pickle alike; a parallel search
    checks at the end that no two of its states are equal.
    """
    if isinstance(x, numbers.Number):
        return _mix((hash(x) & _MASK) ^ _TAG_NUMBER)
    digest = hashlib.blake2b(pickle.dumps(x, protocol=4), digest_size=8).digest()
    return int.from_bytes(digest, "little")


def python_stable_hash(x: Any) -> int:
    """A 64-bit hash of ``x`` that every process agrees on (the pure-Python twin).

    ``None``, numbers, strings, bytes, tuples and frozensets are hashed by
    value, as ``lts/_explore.c`` does; anything else by :func:`_leaf_hash`.
    """
    t = type(x)
    if x is None:
        return _mix(_TAG_NONE)
    if t in (int, bool, float, complex):
        return _mix((hash(x) & _MASK) ^ _TAG_NUMBER)
    if t is str:
        return _bytes_hash(x.encode("utf-8", "surrogatepass"), _TAG_STR)
    if t is bytes:
        return _bytes_hash(x, _TAG_BYTES)
    if isinstance(x, tuple):
        h = _TAG_TUPLE
        for e in x:
            h = _mix((h * _STEP + python_stable_hash(e)) & _MASK)
        return _mix(h ^ len(x))
    if t is frozenset:
        total = 0
        for e in x:
            total = (total + _mix(python_stable_hash(e))) & _MASK
        return _mix(total ^ _TAG_FROZENSET ^ len(x))
    return _leaf_hash(x)


#: What the compiled hash calls for a value holding a type it does not know: the whole twin.
fallback_hash = python_stable_hash


try:  # the compiled hash (setup.py); without it the twin gives the same values
    from lts import _explore
except ImportError:  # pragma: no cover - an install without a C compiler

    def stable_hash(x: Any) -> int:
        """A 64-bit hash of ``x`` that every process agrees on."""
        return python_stable_hash(x)

else:

    def stable_hash(x: Any) -> int:
        """A 64-bit hash of ``x`` that every process agrees on."""
        return _explore.stable_hash(x, fallback_hash)


def portable(value: Any) -> Any:
    """``value`` if it pickles, else the same tuple with what does not pickle replaced by its repr.

    Statuses and exceptions travel from worker processes to the coordinator;
    an exception keeps its traceback as a note.
    """
    if isinstance(value, BaseException):
        value = _with_traceback(value)
    try:
        pickle.dumps(value)
        return value
    except Exception:
        if isinstance(value, tuple):
            return tuple(portable(v) for v in value)
        if isinstance(value, BaseException):
            return RuntimeError(f"{type(value).__name__}: {value}")
        return repr(value)


def _with_traceback(err: BaseException) -> BaseException:
    if err.__traceback__ is not None and not getattr(err, "_lts_noted", False):
        text = "".join(traceback.format_exception(type(err), err, err.__traceback__))
        err.add_note(f"(in a worker process)\n{text}")
        err._lts_noted = True  # type: ignore[attr-defined]
    return err


class _Outbox:
    """The outcomes bound for one partition, by column (labels and actions listed once each)."""

    __slots__ = ("act", "actions", "gid", "keyed", "keys", "pos", "prob", "reps", "slot", "state")

    def __init__(self, keyed: bool) -> None:
        self.gid = array("q")
        self.pos = array("i")
        self.act = array("i")
        self.state = array("i")
        self.prob: array[float] | None = None
        self.actions: dict[Hashable, int] = {}
        self.slot: dict[Hashable, int] = {}
        self.keys: list[Hashable] = []
        self.reps: list[Any] | None = [] if keyed else None
        self.keyed = keyed

    def add(self, gid: int, pos: int, a: Hashable, k: Hashable, v: Any, p: float) -> None:
        j = self.slot.setdefault(k, len(self.keys))
        if j == len(self.keys):
            self.keys.append(k)
            if self.reps is not None:
                self.reps.append(v)
        self.gid.append(gid)
        self.pos.append(pos)
        self.act.append(self.actions.setdefault(a, len(self.actions)))
        self.state.append(j)
        if p == p and self.prob is None:  # the first probability
            self.prob = array("d", [math.nan]) * (len(self.gid) - 1)
        if self.prob is not None:
            self.prob.append(p)

    def message(self) -> tuple[Any, ...]:
        return (
            self.gid,
            self.pos,
            self.act,
            list(self.actions),
            self.state,
            self.keys,
            self.reps,
            self.prob,
        )


class Partition:
    """The states one worker owns, and the transitions into them.

    Parameters
    ----------
    part, parts : int
        This partition's number and how many there are.
    successors, key : callable
        As for :func:`lts.explore`.
    max_states : int or None
        A state with more distinct successors than this is cut for sure;
        its outcomes are not consumed further.
    """

    def __init__(
        self,
        part: int,
        parts: int,
        successors: Callable[[Any], Any],
        key: Callable[[Any], Hashable] | None,
        max_states: int | None,
    ) -> None:
        self.part, self.parts = part, parts
        self.successors, self.key = successors, key
        self.max_states = max_states
        self.index: dict[Hashable, int] = {}
        self.labels: list[Hashable] = []
        self.hashes: list[int] = []  # of each label, when it was stored
        self.reps: list[Any] | None = None if key is None else []
        self.gid: list[int] = []  # -1: not numbered yet; -2: dropped by a cut
        self.disc_gid: list[int] = []  # the earliest transition into each state: source,
        self.disc_pos: list[int] = []  # its position among the source's outcomes,
        self.disc_act: list[int] = []  # and its action (a local number)
        self.fresh: list[int] = []  # states found since the last numbering
        self.level: list[int] = []  # the states to expand next, by global number
        self.actions: list[Hashable] = []
        self.act_index: dict[Hashable, int] = {}
        self.e_src = array("q")
        self.e_pos = array("i")
        self.e_act = array("i")
        self.e_dst = array("i")
        self.e_prob: array[float] | None = None
        self.level_edges = 0  # where the edges of the last level received begin
        self.own: _Outbox | None = None
        self.hashed_by_value = True

    # ------------------------------------------------------------------ helpers

    def owner(self, k: Hashable) -> int:
        """The partition that owns the state labelled ``k``."""
        return stable_hash(k) % self.parts

    def _action(self, a: Hashable) -> int:
        j = self.act_index.setdefault(a, len(self.actions))
        if j == len(self.actions):
            self.actions.append(a)
        return j

    # ------------------------------------------------------------------ steps

    def seed(self, items: list[tuple[int, Hashable, Any]]) -> None:
        """Take the initial states ``(global number, label, state)`` this partition owns."""
        for g, k, x in items:
            self.index[k] = len(self.labels)
            self.labels.append(k)
            self.hashes.append(hash(k))
            if self.reps is not None:
                self.reps.append(x)
            self.gid.append(g)
            self.disc_gid.append(-1)
            self.disc_pos.append(-1)
            self.disc_act.append(-1)
            self.level.append(len(self.labels) - 1)

    def expand(self, numbering: Any) -> tuple[dict[str, Any], list[bytes | None]]:
        """Number the states found last level (``numbering[i]`` for ``fresh[i]``), then expand.

        Returns a summary (``errors``: ``(global number, status)`` of the
        first state that failed, ``overflow``: states cut for sure,
        ``outcomes``: how many were sent) and the pickled outboxes, ``None``
        for this partition's own (kept here).
        """
        if numbering is not None:
            self._number(numbering)
        keyed = self.key is not None
        boxes = [_Outbox(keyed) for _ in range(self.parts)]
        errors: list[tuple[int, Any]] = []
        overflow: list[int] = []
        sent = 0
        for lid in self.level:
            g = self.gid[lid]
            status, count, cut = self._expand_one(lid, g, boxes)
            sent += count
            if cut:
                overflow.append(g)
            if status is not None:
                errors.append((g, portable(status)))
                break  # later states of this partition do not matter: this one fails first
        self.level = []
        self.own = boxes[self.part]
        blobs: list[bytes | None] = [
            None if w == self.part else pickle.dumps(box.message(), protocol=5)
            for w, box in enumerate(boxes)
        ]
        return {"errors": errors, "overflow": overflow, "outcomes": sent}, blobs

    def _expand_one(
        self, lid: int, g: int, boxes: list[_Outbox]
    ) -> tuple[tuple[Any, ...] | None, int, bool]:
        """Expand one state: ``(error status or None, outcomes sent, cut for sure)``."""
        label = self.labels[lid]
        state = label if self.reps is None else self.reps[lid]
        try:
            h0 = hash(label)
        except Exception:
            return (_search.MUTATED, g, None, None), 0, False
        try:
            it = iter(self.successors(state))
        except Exception as err:
            return (_search.RAISED, g, "successors", err), 0, False
        log: list[tuple[Hashable, bool, float]] = []
        any_triple = False
        distinct: set[Hashable] | None = None if self.max_states is None else set()
        pos = 0
        sent = 0
        while True:
            try:
                item = next(it)
            except StopIteration:
                break
            except Exception as err:
                return (_search.RAISED, g, "successors", err), sent, False
            seq: Any
            if type(item) is tuple and len(item) in (2, 3):
                seq = item
            else:
                try:
                    seq = item if type(item) in (list, tuple) else list(item)
                except Exception:
                    return (_search.MALFORMED, g, item), sent, False
                if len(seq) not in (2, 3):
                    return (_search.MALFORMED, g, item), sent, False
            a, v = seq[0], seq[1]
            try:
                hash(a)
            except Exception as err:
                return (_search.UNHASHABLE_ACTION, g, a, err), sent, False
            p = math.nan
            if len(seq) == 3:
                got = _search.probability(seq[2], _search.real)
                if got is None:
                    return (_search.BAD_PROBABILITY, g, a, v, seq[2]), sent, False
                p = got
                any_triple = True
                log.append((a, True, p))
                if p == 0.0:
                    pos += 1
                    continue
            else:
                log.append((a, False, 0.0))
            if self.key is not None:
                try:
                    k = self.key(v)
                except Exception as err:
                    return (_search.RAISED, g, "key", err, v, a), sent, False
            else:
                k = v
            try:
                hash(k)
                w = self.owner(k)
            except Exception as err:
                return (_search.UNHASHABLE_STATE, g, v, k, err, a), sent, False
            if distinct is not None and self.max_states is not None:
                distinct.add(k)
                if len(distinct) > self.max_states:
                    return None, sent, True  # more new states than allowed, whatever they are
            boxes[w].add(g, pos, a, k, v, p)
            pos += 1
            sent += 1
        try:
            h1: int | None = hash(label)
        except Exception:
            h1 = None
        if h1 != h0:
            return (_search.MUTATED, g, h0, h1), sent, False
        if any_triple:
            bad = _search.first_bad_pair(log)
            if bad is not None:
                code, a, total = bad
                return ((code, g, a) if code == _search.MIXED else (code, g, a, total)), sent, False
        return None, sent, False

    def absorb(self, blobs: list[bytes]) -> tuple[Any, Any]:
        """Receive the outcomes sent to this partition; the earliest transition into each new state.

        Returns ``(source, position)`` arrays aligned with the states found
        (``fresh``), which the coordinator merges to number them.
        """
        messages = [pickle.loads(b) for b in blobs if b is not None]
        if self.own is not None:
            messages.append(self.own.message())
            self.own = None
        self.level_edges = len(self.e_src)
        index, labels, reps = self.index, self.labels, self.reps
        gids = self.gid
        for gid, pos, act, actions, state, keys, mreps, prob in messages:
            local = [self._action(a) for a in actions]
            lid_of = []
            for j, k in enumerate(keys):
                lid = index.setdefault(k, len(labels))
                if lid == len(labels):
                    labels.append(k)
                    self.hashes.append(hash(k))
                    if reps is not None:
                        reps.append(mreps[j])
                    gids.append(-1)
                    self.disc_gid.append(-1)
                    self.disc_pos.append(-1)
                    self.disc_act.append(-1)
                    self.fresh.append(lid)
                lid_of.append(lid)
            if prob is not None and self.e_prob is None:
                self.e_prob = array("d", [math.nan]) * len(self.e_src)
            for e in range(len(gid)):
                lid = lid_of[state[e]]
                g, ps, a = gid[e], pos[e], local[act[e]]
                self.e_src.append(g)
                self.e_pos.append(ps)
                self.e_act.append(a)
                self.e_dst.append(lid)
                if self.e_prob is not None:
                    self.e_prob.append(math.nan if prob is None else prob[e])
                if gids[lid] == -1:
                    dg = self.disc_gid[lid]
                    if dg < 0 or (g, ps) < (dg, self.disc_pos[lid]):
                        self.disc_gid[lid] = g
                        self.disc_pos[lid] = ps
                        self.disc_act[lid] = a
        fresh = self.fresh
        return (
            np.array([self.disc_gid[x] for x in fresh], dtype=np.int64),
            np.array([self.disc_pos[x] for x in fresh], dtype=np.int64),
        )

    def _number(self, numbering: Any) -> None:
        """Give the states found last level their global numbers, and make them the next level."""
        fresh = self.fresh
        order = []
        for lid, g in zip(fresh, np.asarray(numbering).tolist(), strict=True):
            self.gid[lid] = g
            if g >= 0:
                order.append((g, lid))
        order.sort()
        self.level = [lid for _, lid in order]
        self.fresh = []

    def cut(self, numbering: Any, cut: int | None) -> None:
        """End the search: number the last states found (``-2``: dropped); drop the cut edges.

        A transition from a source numbered ``cut`` or more is dropped: those
        sources were not expanded (they are in the frontier).
        """
        if numbering is not None:
            self._number(numbering)
        self.level = []
        if cut is None:
            return
        lo = self.level_edges
        keep = [e for e in range(lo, len(self.e_src)) if self.e_src[e] < cut]
        for name in ("e_src", "e_pos", "e_act", "e_dst", "e_prob"):
            arr = getattr(self, name)
            if arr is not None:
                kept = type(arr)(arr.typecode, (arr[e] for e in keep))
                del arr[lo:]
                arr.extend(kept)

    def verify(self) -> tuple[int, Hashable] | None:
        """The global number and label of the first state found changed since it was stored."""
        bad = _search.first_changed(self.labels, self.hashes)
        if bad >= 0 and self.gid[bad] >= 0:
            return self.gid[bad], self.labels[bad]
        return None

    def collect(self) -> dict[str, Any]:
        """The states (global numbers and labels) and transitions (global numbers) held here."""
        g = np.array(self.gid, dtype=np.int64)
        keep = np.flatnonzero(g >= 0)
        dst_lid = np.frombuffer(self.e_dst, dtype=np.int32).astype(np.int64)
        dst = g[dst_lid] if len(dst_lid) else dst_lid
        return {
            "gid": g[keep],
            "labels": [self.labels[i] for i in keep.tolist()],
            "src": np.frombuffer(self.e_src, dtype=np.int64).copy(),
            "pos": np.frombuffer(self.e_pos, dtype=np.int32).astype(np.int64),
            "act": np.frombuffer(self.e_act, dtype=np.int32).copy(),
            "dst": dst,
            "prob": None if self.e_prob is None else np.frombuffer(self.e_prob).copy(),
            "actions": list(self.actions),
        }

    def label_of(self, g: int | None) -> tuple[Hashable, Any] | None:
        """The label of state ``g`` and what ``successors`` gets for it, if held here."""
        if g is None:
            return None
        lid = self.gid.index(g)
        return self.labels[lid], self.labels[lid] if self.reps is None else self.reps[lid]

    def discovered_by(self, gids: list[int]) -> list[Hashable]:
        """The action of the earliest transition into each of ``gids`` (states held here)."""
        where = {g: lid for lid, g in enumerate(self.gid) if g >= 0}
        return [self.actions[self.disc_act[where[g]]] for g in gids]
