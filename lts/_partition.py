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
import numbers
import pickle
import traceback
from collections.abc import Callable, Hashable, Sequence
from operator import itemgetter
from typing import Any

import numpy as np

from lts._search import CUT, DONE, compiled_core, python_core, real

__all__ = [
    "PARTIAL",
    "Partition",
    "fallback_hash",
    "hashed_by_pickle",
    "intern_labels",
    "owners",
    "pick",
    "portable",
    "python_intern_labels",
    "python_owners",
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


#: Whether this process has hashed a value by its pickle (see :func:`_leaf_hash`).
_pickled = False


def hashed_by_pickle() -> bool:
    """Whether this process has hashed some value by its pickle since it started.

    Only such hashes can differ for equal values (two equal objects may
    pickle differently); the values hashed by value cannot.
    """
    return _pickled


def _leaf_hash(x: Any) -> int:
    """Values of other types: numbers by value (numeric hashes are not salted), the rest by pickle.

    Equal values of such types should pickle alike; a parallel search in
    which some state was hashed so checks at the end that no two of its
    states are equal.
    """
    global _pickled
    if isinstance(x, numbers.Number):
        return _mix((hash(x) & _MASK) ^ _TAG_NUMBER)
    _pickled = True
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


def python_intern_labels(index: dict[Hashable, int], labels: list[Hashable], keys: Any) -> bytes:
    """The index of each key in ``index``, new ones stored at the end of ``labels`` (the twin)."""
    out = []
    for k in keys:
        j = index.setdefault(k, len(labels))
        if j == len(labels):
            labels.append(k)
        out.append(j)
    return np.array(out, dtype=np.int64).tobytes()


def python_owners(keys: Any, parts: int) -> bytes:
    """``stable_hash(key) % parts`` of each key (the twin)."""
    return np.array([python_stable_hash(k) % parts for k in keys], dtype=np.int64).tobytes()


try:  # the compiled loops (setup.py); without them the twins give the same values
    from lts._explore import intern_labels as compiled_intern_labels
    from lts._explore import owners as compiled_owners
    from lts._explore import stable_hash as compiled_stable_hash
except ImportError:  # pragma: no cover - an install without a C compiler

    def stable_hash(x: Any) -> int:
        """A 64-bit hash of ``x`` that every process agrees on."""
        return python_stable_hash(x)

    intern_labels = python_intern_labels
    owners = python_owners

else:

    def stable_hash(x: Any) -> int:
        """A 64-bit hash of ``x`` that every process agrees on."""
        return compiled_stable_hash(x, fallback_hash)

    intern_labels = compiled_intern_labels  # type: ignore[assignment]

    def owners(keys: Any, parts: int) -> bytes:
        """``stable_hash(key) % parts`` of each key, as int64 bytes."""
        return compiled_owners(keys, parts, fallback_hash)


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


#: The action number of an outcome routed only to count what its source found:
#: a source that failed (or was cut) after finding new states.
PARTIAL = -1


def pick(items: Sequence[Any], at: list[int]) -> list[Any]:
    """``[items[i] for i in at]``, in C (``operator.itemgetter``)."""
    if not at:
        return []
    if len(at) == 1:
        return [items[at[0]]]
    return list(itemgetter(*at)(items))


class Partition:
    """The states one worker owns, and the transitions into them.

    Each level, the partition expands the states of the level it owns with
    the serial search's own loop (``lts._explore.expand`` or its twin), on a
    dictionary of that level alone: its targets are numbered there, once
    each, and sent to their owners in one pickled message per owner.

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
        self.core = compiled_core or python_core
        self.index: dict[Hashable, int] = {}
        self.labels: list[Hashable] = []
        self.hashes = self.core.Tape()  # notes each label's hash when it is stored
        self.reps: list[Any] | None = None if key is None else []
        self.gid: list[int] = []  # -1: not numbered yet; -2: dropped by a cut
        self.disc_act: list[int] = []  # the action of the earliest transition into each state
        self.fresh_from = 0  # the states from here on were found last level
        self.level: list[int] = []  # the states to expand next, by global number
        self.actions: list[Hashable] = []
        self.act_index: dict[Hashable, int] = {}
        self.edges: list[tuple[Any, ...]] = []  # (src, pos, act, dst, prob) arrays, by level
        self.own: tuple[Any, ...] | None = None

    # ------------------------------------------------------------------ helpers

    def owner(self, k: Hashable) -> int:
        """The partition that owns the state labelled ``k``."""
        return stable_hash(k) % self.parts

    def _action(self, a: Hashable) -> int:
        j = self.act_index.setdefault(a, len(self.actions))
        if j == len(self.actions):
            self.actions.append(a)
        return j

    def _store(self, keys: list[Hashable], reps: list[Any] | None) -> Any:
        """The local number of each key, storing the new ones (not numbered globally yet)."""
        first = len(self.labels)
        lids = np.frombuffer(intern_labels(self.index, self.labels, keys), dtype=np.int64)
        n_new = len(self.labels) - first
        if n_new:
            self.hashes.hash_states(self.labels[first:])
            if self.reps is not None:
                fresh = np.flatnonzero(lids >= first).tolist()  # keys of a message are distinct
                self.reps.extend((keys if reps is None else reps)[j] for j in fresh)
            self.gid.extend([-1] * n_new)
            self.disc_act.extend([-1] * n_new)
        return lids

    # ------------------------------------------------------------------ steps

    def seed(self, items: list[tuple[int, Hashable, Any]]) -> None:
        """Take the initial states ``(global number, label, state)`` this partition owns."""
        lids = self._store([k for _, k, _ in items], [x for _, _, x in items])
        for (g, _, _), lid in zip(items, lids.tolist(), strict=True):
            self.gid[lid] = g
            self.level.append(lid)
        self.fresh_from = len(self.labels)

    def expand(self, numbering: Any) -> tuple[dict[str, Any], list[bytes | None]]:
        """Number the states found last level (``numbering[i]`` for the i-th), then expand.

        Returns a summary (``errors``: ``(global number, status)`` of the
        first state that failed, ``overflow``: states cut for sure,
        ``outcomes``: how many were sent) and the pickled outboxes, ``None``
        for this partition's own (kept here).
        """
        if numbering is not None:
            self._number(numbering)
        level, self.level = self.level, []
        labels = pick(self.labels, level)
        reps = None if self.reps is None else pick(self.reps, level)
        index = dict(zip(labels, range(len(labels)), strict=True))
        gids = np.array(pick(self.gid, level), dtype=np.int64)
        core = self.core
        tape = core.Tape()
        tape.hash_states(labels)
        act_index: dict[Hashable, int] = {}
        actions: list[Hashable] = []
        errors: list[tuple[int, Any]] = []
        overflow: list[int] = []
        partial: tuple[int, int] | None = None  # (source, its first find) of a failing source

        def run(lo: int, hi: int, limit: int) -> tuple[Any, ...]:
            return core.expand(
                tape,
                self.successors,
                self.key,
                index,
                labels,
                reps,
                act_index,
                actions,
                lo,
                hi,
                limit,
                real,
            )

        # With a bound, one state per call: a state with more than max_states new
        # targets is cut for sure, and what a failing state found can be counted.
        steps = (
            [(0, len(level))]
            if self.max_states is None
            else [(i, i + 1) for i in range(len(level))]
        )
        for lo, hi in steps:
            before = len(labels)
            status = run(lo, hi, -1 if self.max_states is None else before + self.max_states)
            if status[0] == DONE:
                continue
            u = status[1]
            if status[0] == CUT:
                overflow.append(int(gids[u]))
            else:
                errors.append((int(gids[u]), portable((status[0], int(gids[u]), *status[2:]))))
                if self.max_states is not None:
                    partial = (u, before)
            break
        raw_cnt, raw_dst, raw_act, raw_prob = tape.arrays()
        cnt = np.frombuffer(raw_cnt, dtype=np.int32)
        dst = np.frombuffer(raw_dst, dtype=np.int32)
        act = np.frombuffer(raw_act, dtype=np.int32)
        prob = None if raw_prob is None else np.frombuffer(raw_prob, dtype=np.float64)
        expanded = len(cnt)
        src = np.repeat(gids[:expanded], cnt)
        pos = np.arange(len(dst), dtype=np.int64) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        if partial is not None and partial[1] < len(labels):
            # The failing state's finds, sent so that their owners count them for the
            # bound (if the bound cuts that state, its failure is no error).
            u, lo = partial
            extra = np.arange(lo, len(labels), dtype=np.int32)
            src = np.concatenate([src, np.full(len(extra), gids[u])])
            pos = np.concatenate([pos, np.arange(len(extra), dtype=np.int64)])
            dst = np.concatenate([dst, extra])
            act = np.concatenate([act, np.full(len(extra), PARTIAL, dtype=np.int32)])
            if prob is not None:
                prob = np.concatenate([prob, np.full(len(extra), np.nan)])
        owned = np.full(len(labels), self.part, dtype=np.int64)
        n_level = len(level)
        if len(labels) > n_level:
            owned[n_level:] = np.frombuffer(owners(labels[n_level:], self.parts), dtype=np.int64)
        owner_of = owned[dst] if len(dst) else np.zeros(0, dtype=np.int64)
        blobs: list[bytes | None] = []
        for w in range(self.parts):
            sel = np.flatnonzero(owner_of == w)
            slots, slot_of = np.unique(dst[sel], return_inverse=True)
            at = slots.tolist()
            keys = pick(labels, at)
            message = (
                src[sel],
                pos[sel],
                act[sel],
                slot_of.astype(np.int32).reshape(-1),
                None if prob is None else prob[sel],
                keys,
                None if reps is None else pick(reps, at),
                actions,
            )
            if w == self.part:
                self.own = message
                blobs.append(None)
            else:
                blobs.append(pickle.dumps(message, protocol=5))
        summary = {"errors": errors, "overflow": overflow, "outcomes": int(tape.m)}
        return summary, blobs

    def absorb(self, blobs: list[bytes]) -> tuple[Any, Any]:
        """Receive the outcomes sent to this partition; the earliest transition into each new state.

        Returns ``(source, position)`` arrays, one entry per state found
        (in the order they were stored), which the coordinator merges to
        number them.
        """
        messages = [pickle.loads(b) for b in blobs if b is not None]
        if self.own is not None:
            messages.append(self.own)
            self.own = None
        self.fresh_from = first = len(self.labels)
        parts = []
        for src, pos, act, slot, prob, keys, reps, actions in messages:
            local = np.array([self._action(a) for a in actions] + [PARTIAL], dtype=np.int32)
            lids = self._store(keys, reps)
            lid = lids[slot] if len(slot) else np.zeros(0, np.int64)
            p = np.full(len(src), np.nan) if prob is None else prob
            parts.append((src, pos, local[act], lid, p, prob is not None))
        if parts:
            src = np.concatenate([x[0] for x in parts])
            pos = np.concatenate([x[1] for x in parts])
            act = np.concatenate([x[2] for x in parts])
            dst = np.concatenate([x[3] for x in parts])
            prob = np.concatenate([x[4] for x in parts]) if any(x[5] for x in parts) else None
        else:
            src = pos = dst = np.zeros(0, dtype=np.int64)
            act = np.zeros(0, dtype=np.int32)
            prob = None
        keep = act != PARTIAL
        self.edges.append(
            (src[keep], pos[keep], act[keep], dst[keep], None if prob is None else prob[keep])
        )
        # The earliest transition into each state new here: by (source, position).
        n_fresh = len(self.labels) - first
        disc_src = np.full(n_fresh, -1, dtype=np.int64)
        disc_pos = np.full(n_fresh, -1, dtype=np.int64)
        into = np.flatnonzero(dst >= first)
        if len(into):
            order = into[np.lexsort((pos[into], src[into], dst[into]))]
            d = dst[order]
            head = np.ones(len(order), dtype=bool)
            head[1:] = d[1:] != d[:-1]
            best = order[head]
            disc_src[dst[best] - first] = src[best]
            disc_pos[dst[best] - first] = pos[best]
            for lid, a in zip(dst[best].tolist(), act[best].tolist(), strict=True):
                self.disc_act[lid] = a
        return disc_src, disc_pos

    def _number(self, numbering: Any) -> None:
        """Give the states found last level their global numbers; they make the next level."""
        numbers = np.asarray(numbering, dtype=np.int64)
        first = self.fresh_from
        self.gid[first : first + len(numbers)] = numbers.tolist()
        kept = np.flatnonzero(numbers >= 0)
        self.level = (first + kept[np.argsort(numbers[kept])]).tolist()

    def cut(self, numbering: Any, cut: int | None) -> None:
        """End the search: number the last states found (``-2``: dropped); drop the cut edges.

        A transition from a source numbered ``cut`` or more is dropped: those
        sources were not expanded (they are in the frontier).
        """
        if numbering is not None:
            self._number(numbering)
        self.level = []
        if cut is None or not self.edges:
            return
        src, pos, act, dst, prob = self.edges[-1]
        keep = src < cut
        self.edges[-1] = (
            src[keep],
            pos[keep],
            act[keep],
            dst[keep],
            None if prob is None else prob[keep],
        )

    def verify(self) -> tuple[int, Hashable] | None:
        """The global number and label of the first state found changed since it was stored."""
        bad = self.core.verify(self.hashes, self.labels)
        if bad >= 0 and self.gid[bad] >= 0:
            return self.gid[bad], self.labels[bad]
        return None

    def collect(self) -> dict[str, Any]:
        """The states (global numbers and labels) and transitions (global numbers) held here."""
        g = np.array(self.gid, dtype=np.int64)
        keep = np.flatnonzero(g >= 0)
        edges = self.edges or [(np.zeros(0, np.int64),) * 3 + (np.zeros(0, np.int64), None)]
        src, pos, act, dst = (np.concatenate([e[i] for e in edges]) for i in range(4))
        probs = [e[4] for e in edges]
        prob = None
        if any(p is not None for p in probs):
            prob = np.concatenate(
                [
                    np.full(len(e[0]), np.nan) if p is None else p
                    for e, p in zip(edges, probs, strict=True)
                ]
            )
        return {
            "gid": g[keep],
            "labels": pick(self.labels, keep.tolist()),
            "src": src.astype(np.int64),
            "pos": pos.astype(np.int64),
            "act": act.astype(np.int32),
            "dst": g[dst.astype(np.int64)] if len(dst) else dst.astype(np.int64),
            "prob": prob,
            "actions": list(self.actions),
            "pickled": hashed_by_pickle(),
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
