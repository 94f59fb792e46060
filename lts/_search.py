"""The breadth-first search over object states, and what turns its records into a world.

:func:`lts.explore` keeps the states it has seen in a dictionary (label ->
index) and a list (index -> label), and records the transitions of each
expanded state, in the order the successor function gives them, on a
:class:`Tape`: per expanded state the number of its transitions, per
transition the target index, action number and probability. The expanded
states are always the first ones discovered, so the frontier is the rest.
:func:`expand` is the loop over states; ``lts/_explore.c`` holds the same
loop compiled, and this module's functions are its pure-Python twins (the
tests hold the two to each other). A :class:`Recording` is what a search
leaves; :func:`to_compiled` and :func:`to_graph` make the world from it, so
the serial and the parallel searches share them.
"""

from __future__ import annotations

import math
import sys
from array import array
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS
from lts.errors import (
    ExplorationError,
    ExplorationInterrupted,
    LtsError,
    OutcomeError,
    OutcomeTypeError,
)
from lts.labels import Path

__all__ = [
    "BAD_PROBABILITY",
    "CUT",
    "DONE",
    "MALFORMED",
    "MIXED",
    "MUTATED",
    "RAISED",
    "SUM",
    "SUM_TOLERANCE",
    "UNHASHABLE_ACTION",
    "UNHASHABLE_STATE",
    "Core",
    "ProgressBar",
    "Recording",
    "Tape",
    "action_order",
    "changed_state",
    "compiled_core",
    "discovery_trace",
    "error_for",
    "expand_states",
    "first_bad_pair",
    "first_changed",
    "initial",
    "outcome_error",
    "probability",
    "python_core",
    "real",
    "search_states",
    "sort_segments",
    "to_compiled",
    "to_graph",
    "trace_of",
    "verify",
    "where",
]

# The statuses expand() returns, as (code, i, details...); i is the state it stopped at.
DONE = 0  # (DONE, hi): every state lo..hi-1 expanded
CUT = 1  # (CUT, i): state i would make more than `limit` states; nothing of it is kept
RAISED = 2  # (RAISED, i, "successors", exc) or (RAISED, i, "key", exc, next_state, action)
MALFORMED = 3  # (MALFORMED, i, item): not an (action, next) pair or triple
UNHASHABLE_STATE = 4  # (UNHASHABLE_STATE, i, next_state, its key, exc, action)
UNHASHABLE_ACTION = 5  # (UNHASHABLE_ACTION, i, action, exc)
BAD_PROBABILITY = 6  # (BAD_PROBABILITY, i, action, next_state, p)
MIXED = 7  # (MIXED, i, action): pairs and triples for one state-action pair
SUM = 8  # (SUM, i, action, total)
MUTATED = 9  # (MUTATED, i, hash before, hash after): the state changed while expanded

#: How far the probabilities of a pair may sum from 1 (as reversibility.probability checks).
SUM_TOLERANCE = 1e-9

IntArray = npt.NDArray[np.int32]


def real(p: Any) -> float | None:
    """A probability of an uncommon type as a float, or ``None`` if it is not a real number.

    Real numbers are Python's and numpy's ints and floats; a bool, a string,
    a complex number or a container is not one (as ``CompiledLTS.prob``
    holds it).
    """
    if isinstance(p, bool | np.bool_) or not isinstance(p, int | float | np.integer | np.floating):
        return None
    try:
        return float(p)
    except (OverflowError, ValueError):
        return None


class Tape:
    """The transitions of a search in the order given (the twin of ``lts._explore.Tape``)."""

    def __init__(self) -> None:
        self.dst = array("i")
        self.act = array("i")
        self.prob: array[float] | None = None
        self.cnt = array("i")
        self.hashes = array("q")

    def hash_states(self, labels: Iterable[Hashable]) -> None:
        """Note the hashes of states stored before the search (the initial ones)."""
        self.hashes.extend(hash(x) for x in labels)

    @property
    def m(self) -> int:
        """Transitions recorded."""
        return len(self.dst)

    @property
    def expanded(self) -> int:
        """States expanded."""
        return len(self.cnt)

    @property
    def probabilistic(self) -> bool:
        """Whether a triple came."""
        return self.prob is not None

    def arrays(self) -> tuple[bytes, bytes, bytes, bytes | None]:
        """``(cnt, dst, act, prob)`` as bytes (``prob`` None without triples)."""
        prob = None if self.prob is None else self.prob.tobytes()
        return self.cnt.tobytes(), self.dst.tobytes(), self.act.tobytes(), prob

    def truncate(self, m: int) -> None:
        """Forget the transitions from ``m`` on."""
        del self.dst[m:]
        del self.act[m:]
        if self.prob is not None:
            del self.prob[m:]


def probability(p: Any, convert: Callable[[Any], float | None]) -> float | None:
    """``p`` as a float in ``[0, 1]``, or ``None`` if it is not a probability (the core's check)."""
    t = type(p)
    if t is float:
        v = p
    elif t is int:
        try:
            v = float(p)
        except OverflowError:
            return None
    else:
        try:
            v = convert(p)
        except Exception:
            return None
        if v is None:
            return None
    return v if 0.0 <= v <= 1.0 else None


def first_bad_pair(log: list[tuple[Any, bool, float]]) -> tuple[int, Any, float] | None:
    """``(code, action, total)`` of the first bad pair (by each action's first outcome).

    ``log`` holds ``(action, is a triple, probability)`` for each outcome of
    a state, in order; the actions may be numbers or labels.
    """
    groups: dict[Any, list[Any]] = {}
    for act, triple, p in log:
        g = groups.get(act)
        if g is None:
            groups[act] = g = [False, False, 0.0]
        if triple:
            g[1] = True
            g[2] += p
        else:
            g[0] = True
    for act, (pairs, triples, total) in groups.items():  # dicts keep first-outcome order
        if pairs and triples:
            return MIXED, act, total
        if triples and abs(total - 1.0) > SUM_TOLERANCE:
            return SUM, act, total
    return None


def expand_states(
    tape: Tape,
    successors: Callable[[Any], Any],
    key: Callable[[Any], Hashable] | None,
    index: dict[Hashable, int],
    labels: list[Hashable],
    reps: list[Any] | None,
    act_index: dict[Hashable, int],
    act_labels: list[Hashable],
    lo: int,
    hi: int,
    limit: int,
    convert: Callable[[Any], float | None],
) -> tuple[Any, ...]:
    """Expand the states ``lo..hi-1`` (the twin of ``lts._explore.expand``; see its comment)."""
    if lo < 0 or hi > len(labels) or lo > hi or tape.expanded != lo:
        raise ValueError("expand: lo..hi must continue the tape")
    for i in range(lo, hi):
        n0, m0 = len(labels), tape.m
        done = False
        try:
            status = _expand_one(
                tape, successors, key, index, labels, reps, act_index, act_labels, i, limit, convert
            )
            done = status is None
        finally:
            if not done:
                tape.truncate(m0)
        if status is not None:
            del tape.hashes[len(labels) :]  # a state stored by a failing outcome
            if status[0] == CUT:
                del tape.hashes[n0:]
                for x in labels[n0:]:
                    del index[x]
                del labels[n0:]
                if reps is not None:
                    del reps[n0:]
            return status
    return DONE, hi


def _expand_one(
    tape: Tape,
    successors: Callable[[Any], Any],
    key: Callable[[Any], Hashable] | None,
    index: dict[Hashable, int],
    labels: list[Hashable],
    reps: list[Any] | None,
    act_index: dict[Hashable, int],
    act_labels: list[Hashable],
    i: int,
    limit: int,
    convert: Callable[[Any], float | None],
) -> tuple[Any, ...] | None:
    """Expand state ``i``; ``None`` when done, else the status that stopped it."""
    m0 = tape.m
    label = labels[i]
    state = reps[i] if reps is not None else label
    try:
        h0 = hash(label)
    except Exception:
        return MUTATED, i, None, None
    try:
        it = iter(successors(state))
    except Exception as err:
        return RAISED, i, "successors", err
    log: list[tuple[int, bool, float]] | None = None
    while True:
        try:
            item = next(it)
        except StopIteration:
            break
        except Exception as err:
            return RAISED, i, "successors", err
        seq: Any
        if type(item) is tuple and len(item) in (2, 3):
            seq = item
        else:
            try:
                seq = item if type(item) in (list, tuple) else list(item)
            except Exception:
                return MALFORMED, i, item
            if len(seq) not in (2, 3):
                return MALFORMED, i, item
        a, v = seq[0], seq[1]
        try:
            hash(a)
        except Exception as err:
            return UNHASHABLE_ACTION, i, a, err
        pv = math.nan
        triple = len(seq) == 3
        if triple:
            p = seq[2]
            got = probability(p, convert)
            if got is None:
                return BAD_PROBABILITY, i, a, v, p
            pv = got
            if log is None:
                log = [(x, False, 0.0) for x in tape.act[m0:]]
            if pv == 0.0:  # not a transition, but part of its pair
                aid = act_index.setdefault(a, len(act_labels))
                if aid == len(act_labels):
                    act_labels.append(a)
                log.append((aid, True, 0.0))
                continue
        if key is not None:
            try:
                k = key(v)
            except Exception as err:
                return RAISED, i, "key", err, v, a
        else:
            k = v
        n = len(labels)
        try:
            j = index.setdefault(k, n)
        except Exception as err:
            return UNHASHABLE_STATE, i, v, k, err, a
        if j == n:
            try:
                tape.hashes.append(hash(k))
            except Exception as err:
                return UNHASHABLE_STATE, i, v, k, err, a
            labels.append(k)
            if reps is not None:
                reps.append(v)
            if n + 1 > 2**31 - 1:
                raise OverflowError("more than 2**31 - 1 states")
            if limit >= 0 and n + 1 > limit:
                return (CUT, i)
        aid = act_index.setdefault(a, len(act_labels))
        if aid == len(act_labels):
            act_labels.append(a)
        if triple and tape.prob is None:
            tape.prob = array("d", [math.nan]) * tape.m
        tape.dst.append(j)
        tape.act.append(aid)
        if tape.prob is not None:
            tape.prob.append(pv)
        if log is not None:
            log.append((aid, triple, pv))
    try:
        h1: int | None = hash(label)
    except Exception:
        h1 = None
    if h1 != h0:
        return MUTATED, i, h0, h1
    if log is not None:
        bad = first_bad_pair(log)
        if bad is not None:
            code, act, total = bad
            a = act_labels[act]
            return (MIXED, i, a) if code == MIXED else (SUM, i, a, total)
    tape.cnt.append(tape.m - m0)
    return None


def verify(tape: Tape, labels: list[Hashable]) -> int:
    """The first ``i`` whose label's hash is not the one noted when stored, or -1 (the twin)."""
    if len(labels) != len(tape.hashes):
        raise ValueError("verify: one hash per label")
    return first_changed(labels, tape.hashes)


def first_changed(labels: Sequence[Hashable], hashes: Sequence[int]) -> int:
    """The first ``i`` with ``hash(labels[i]) != hashes[i]`` (or no hash at all), or -1."""
    for i, (label, h) in enumerate(zip(labels, hashes, strict=True)):
        try:
            if hash(label) != h:
                return i
        except Exception:
            return i
    return -1


def sort_segments(cnt: IntArray, act: IntArray, dst: IntArray, prob: Any) -> int:
    """Sort each state's transitions by (action, target), merging repeats (the twin).

    Works in place on writable arrays and returns the new number of
    transitions; a repeat adds its probability to the first one's, in the
    order given.
    """
    ns, m = len(cnt), len(act)
    if m == 0:
        cnt[:] = 0
        return 0
    src = np.repeat(np.arange(ns, dtype=np.int64), cnt)
    order = np.lexsort((dst, act, src))  # stable: repeats stay in the order given
    s, a, d = src[order], act[order], dst[order]
    first = np.ones(m, dtype=bool)
    first[1:] = (s[1:] != s[:-1]) | (a[1:] != a[:-1]) | (d[1:] != d[:-1])
    if prob is not None:
        p = prob[order]
        keep = np.flatnonzero(first)
        merged = p[keep].copy()
        for r in np.flatnonzero(~first):  # repeats are rare: added one by one, in order
            k = np.searchsorted(keep, r, side="right") - 1
            merged[k] += p[r]
        prob[: len(keep)] = merged
    w = int(first.sum())
    act[:w] = a[first]
    dst[:w] = d[first]
    cnt[:] = np.bincount(s[first], minlength=ns)
    return w


@dataclass(frozen=True)
class Core:
    """One implementation of the search's inner loops (compiled, or the Python twins)."""

    name: str
    Tape: Callable[[], Any]
    expand: Callable[..., tuple[Any, ...]]
    verify: Callable[[Any, list[Hashable]], int]
    sort_segments: Callable[[Any, Any, Any, Any], int]


python_core = Core("python", Tape, expand_states, verify, sort_segments)

try:  # the compiled loops (setup.py); without them the same results come from Python
    from lts._explore import Tape as CompiledTape
    from lts._explore import expand as compiled_expand
    from lts._explore import sort_segments as compiled_sort_segments
    from lts._explore import verify as compiled_verify
except ImportError:  # pragma: no cover - an install without a C compiler
    compiled_core: Core | None = None
else:
    compiled_core = Core(
        "compiled", CompiledTape, compiled_expand, compiled_verify, compiled_sort_segments
    )


@dataclass
class Recording:
    """What a search leaves: the states, actions and transitions in search order.

    ``labels[:expanded]`` were expanded, in order; ``cnt[i]`` transitions of
    state ``i`` follow those of ``i - 1`` in ``dst``/``act``/``prob``, in
    the order the successor function gave them. The states from
    ``expanded`` on are the frontier; the first ``n_initial`` are the
    initial states.
    """

    labels: list[Hashable]
    actions: list[Hashable]
    n_initial: int
    cnt: IntArray
    dst: IntArray
    act: IntArray
    prob: npt.NDArray[np.float64] | None

    def __post_init__(self) -> None:
        # No probability at all (only pairs kept; triples only of cut states): no prob.
        if self.prob is not None and not bool((self.prob == self.prob).any()):
            self.prob = None

    @property
    def expanded(self) -> int:
        """The number of expanded states."""
        return len(self.cnt)

    @classmethod
    def from_tape(
        cls, tape: Any, labels: list[Hashable], actions: list[Hashable], n_initial: int
    ) -> Recording:
        """The recording of a finished search on ``tape``."""
        cnt, dst, act, prob = tape.arrays()
        return cls(
            labels,
            actions,
            n_initial,
            np.frombuffer(cnt, dtype=np.int32).copy(),
            np.frombuffer(dst, dtype=np.int32).copy(),
            np.frombuffer(act, dtype=np.int32).copy(),
            None if prob is None else np.frombuffer(prob, dtype=np.float64).copy(),
        )

    def graph_attributes(self) -> dict[str, Any]:
        """``initial`` and ``frontier``, frozensets of labels."""
        return {
            "initial": frozenset(self.labels[: self.n_initial]),
            "frontier": frozenset(self.labels[self.expanded :]),
        }


def discovery_trace(
    n_initial: int, cnt: Any, dst: Any, act: Any, actions: Sequence[Hashable], i: int
) -> Path:
    """A shortest action sequence from an initial state to state ``i``, from the records.

    The search is breadth-first and records transitions in expansion order,
    so the first transition into a state comes from the state that
    discovered it, one level closer to the initial states.
    """
    if i < n_initial:
        return Path()
    cnt = np.asarray(cnt, dtype=np.int64)
    dst = np.asarray(dst, dtype=np.int64)
    src = np.repeat(np.arange(len(cnt), dtype=np.int64), cnt)
    n = max(int(dst.max(initial=-1)), i) + 1
    first = np.full(n, -1, dtype=np.int64)
    first[dst[::-1]] = np.arange(len(dst) - 1, -1, -1, dtype=np.int64)
    steps = []
    while i >= n_initial:
        e = int(first[i])
        if e < 0:  # pragma: no cover - every discovered state has its first transition
            break
        steps.append(actions[int(act[e])])
        i = int(src[e])
    return Path(reversed(steps))


def action_order(cnt: IntArray, dst: IntArray, act: IntArray, n_actions: int) -> IntArray:
    """New action numbers (``-1`` for an action with no transition), as ``compile`` numbers them.

    :func:`lts.compile` numbers actions in order of first appearance over
    ``G.edges(keys=True)``: by state, then target (in order of its first
    transition), then key. An action first appears at the first state that
    has it; only actions that first appear at the same state need that
    state's edge order, computed here for those states alone.
    """
    m = len(act)
    new = np.full(n_actions, -1, dtype=np.int32)
    if m == 0:
        return new
    first = np.full(n_actions, m, dtype=np.int64)
    first[act[::-1]] = np.arange(m - 1, -1, -1, dtype=np.int64)
    used = np.flatnonzero(first < m)
    starts = np.zeros(len(cnt) + 1, dtype=np.int64)
    np.cumsum(cnt, out=starts[1:])
    state_of = np.searchsorted(starts, first[used], side="right") - 1
    rank: dict[int, int] = {}
    for s in np.unique(state_of).tolist():
        lo, hi = int(starts[s]), int(starts[s + 1])
        targets: dict[int, list[int]] = {}
        for t, a in zip(dst[lo:hi].tolist(), act[lo:hi].tolist(), strict=True):
            keys = targets.setdefault(t, [])
            if a not in keys:
                keys.append(a)
        for keys in targets.values():
            for a in keys:
                rank.setdefault(a, len(rank))
    ordered = sorted(used.tolist(), key=rank.__getitem__)
    new[ordered] = np.arange(len(ordered), dtype=np.int32)
    return new


def to_compiled(rec: Recording, core: Core) -> CompiledLTS:
    """The compiled world of a recording: states in discovery order, actions as ``compile``."""
    cnt, dst, act, prob = rec.cnt.copy(), rec.dst, rec.act, rec.prob
    new = action_order(cnt, dst, act, len(rec.actions))
    actions: list[Hashable] = [None] * int((new >= 0).sum())
    for old, j in enumerate(new.tolist()):
        if j >= 0:
            actions[j] = rec.actions[old]
    act = new[act] if len(act) else act.copy()
    dst = dst.copy()
    prob = None if prob is None else prob.copy()
    w = core.sort_segments(cnt, act, dst, prob)
    src = np.repeat(np.arange(len(cnt), dtype=np.int32), cnt)
    C = CompiledLTS(
        rec.labels,
        actions,
        src,
        act[:w],
        dst[:w],
        graph=rec.graph_attributes(),
        presorted=True,
    )
    C.prob = None if prob is None else prob[:w]
    return C


def to_graph(rec: Recording) -> nx.MultiDiGraph:
    """The networkx world of a recording, filled in networkx's own adjacency layout.

    Nodes in discovery order; each state's edges in the order its
    successors gave them (targets by first transition, then keys), as
    ``add_edge`` would make them, several times faster (the layout is
    that of :meth:`networkx.MultiDiGraph.add_edge`: ``succ[u][v]`` is the
    ``{key: attributes}`` dict that ``pred[v][u]`` shares). Repeated
    transitions are one edge, with their probabilities added.
    """
    G = nx.MultiDiGraph()
    G.graph.update(rec.graph_attributes())
    node: dict[Hashable, Any] = G._node
    succ: dict[Hashable, Any] = G._succ
    pred: dict[Hashable, Any] = G._pred
    labels, actions = rec.labels, rec.actions
    for x in labels:
        node[x] = {}
        succ[x] = {}
        pred[x] = {}
    dst, act = rec.dst.tolist(), rec.act.tolist()
    prob = None if rec.prob is None else rec.prob.tolist()
    start = 0
    for i, c in enumerate(rec.cnt.tolist()):
        u = labels[i]
        out = succ[u]
        for e in range(start, start + c):
            v = labels[dst[e]]
            a = actions[act[e]]
            p = None if prob is None else prob[e]
            keys = out.get(v)
            if keys is None:
                out[v] = pred[v][u] = {a: {} if p is None or p != p else {"prob": p}}
            elif a not in keys:
                keys[a] = {} if p is None or p != p else {"prob": p}
            elif p is not None and p == p:
                keys[a]["prob"] += p
        start += c
    return G


# --------------------------------------------------------------------------- progress


class ProgressBar:
    """A tqdm bar of an exploration: on a terminal only, and only once it is large.

    It shows the states seen, the transitions, the breadth-first level and
    the rate (states per second, as tqdm computes it).

    Parameters
    ----------
    enabled : bool or None
        ``None``: only when standard error is a terminal.
    total : int or None
        ``max_states``, when given (the bar's end).
    after : int
        The bar appears once more states than this are expanded.
    desc : str
        The bar's label.
    """

    def __init__(
        self, enabled: bool | None, total: int | None, *, after: int, desc: str = "explore"
    ) -> None:
        if enabled is None:
            isatty = getattr(sys.stderr, "isatty", None)
            enabled = bool(callable(isatty) and isatty())
        self.enabled = enabled
        self.total = total
        self.after = after
        self.desc = desc
        self.bar: Any = None

    def update(self, *, states: int, expanded: int, transitions: int, level: int) -> None:
        """Show the counts (once more than ``after`` states are expanded)."""
        if not self.enabled or expanded < self.after:
            return
        if self.bar is None:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=self.total, unit=" states", desc=self.desc, leave=False)
        self.bar.set_postfix(transitions=transitions, level=level, refresh=False)
        self.bar.update(states - self.bar.n)

    def close(self) -> None:
        """Remove the bar."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None


# --------------------------------------------------------------------------- errors


def where(trace: Path) -> str:
    """How the state of an error is reached, for its message."""
    if not trace:
        return "it is an initial state"
    return "the state is reached from an initial state by " + " ".join(repr(a) for a in trace)


def trace_of(rec: Recording, i: int) -> Path:
    """A shortest action sequence to state ``i`` of a (partial) recording."""
    return discovery_trace(rec.n_initial, rec.cnt, rec.dst, rec.act, rec.actions, i)


def changed_state(rec: Recording, i: int) -> ExplorationError:
    """The error for state ``i``, found changed (its hash, or equality) after it was stored."""
    trace = trace_of(rec, i)
    return ExplorationError(
        f"the state {rec.labels[i]!r} changed after it was stored: its hash or equality is not "
        "what it was when the search stored it (did successors modify a state instead of "
        f"returning a new one?); {where(trace)}",
        state=rec.labels[i],
        trace=trace,
    )


def outcome_error(
    status: tuple[Any, ...], rec: Recording, reps: list[Any] | None
) -> ExplorationError:
    """The error a status of the search's core stands for (state ``status[1]``, with its trace)."""
    i = status[1]
    shown = rec.labels[i] if reps is None else reps[i]
    return error_for(status, rec.labels[i], shown, trace_of(rec, i), keyed=reps is not None)


def error_for(
    status: tuple[Any, ...], u: Hashable, shown: Any, trace: Path, *, keyed: bool
) -> ExplorationError:
    """The error of a status about the state labelled ``u`` (``shown``: what successors got)."""
    code = status[0]
    place = where(trace)
    if code == RAISED:
        err = status[3]
        if status[2] == "key":
            v, a = status[4], status[5]
            longer = Path([*trace, a])
            return _chained(
                ExplorationError(
                    f"key({v!r}) failed with {type(err).__name__}: {err}; {where(longer)}",
                    state=v,
                    trace=longer,
                ),
                err,
            )
        return _chained(
            ExplorationError(
                f"successors({shown!r}) failed with {type(err).__name__}: {err}; {place}",
                state=u,
                trace=trace,
            ),
            err,
        )
    if code == MALFORMED:
        return ExplorationError(
            f"successors({shown!r}) gave {status[2]!r}, expected (action, next_state) or "
            f"(action, next_state, probability); {place}",
            state=u,
            trace=trace,
        )
    if code == UNHASHABLE_STATE:
        v, k, err, a = status[2:6]
        if not keyed:
            message = f"successors({shown!r}) gave the unhashable state {v!r} (by {a!r})"
        else:
            message = f"key({v!r}) gave the unhashable {k!r} (a successor of {u!r} by {a!r})"
        return _chained(
            ExplorationError(
                f"{message}: {err}; states (or their key=) must be hashable; {place}",
                state=u,
                trace=trace,
            ),
            err,
        )
    if code == UNHASHABLE_ACTION:
        return _chained(
            ExplorationError(
                f"successors({shown!r}) gave the unhashable action {status[2]!r}; "
                f"actions must be hashable; {place}",
                state=u,
                trace=trace,
            ),
            status[3],
        )
    if code == BAD_PROBABILITY:
        a, v, p = status[2:5]
        cls = OutcomeError if real(p) is not None else OutcomeTypeError
        return cls(
            f"successors({shown!r}) gave {p!r} ({type(p).__name__}) as the probability of "
            f"{v!r} by {a!r}; a probability must be a real number in [0, 1]; {place}",
            state=u,
            trace=trace,
        )
    if code == MIXED:
        return OutcomeError(
            f"successors({shown!r}) gave the pair {(u, status[2])!r} outcomes both with and "
            "without a probability; give every outcome of a pair as (action, next_state, "
            f"probability), or none; {place}",
            state=u,
            trace=trace,
        )
    if code == SUM:
        return OutcomeError(
            f"the probabilities of pair {(u, status[2])!r} sum to {status[3]!r}, not 1 "
            f"(within {SUM_TOLERANCE}); {place}",
            state=u,
            trace=trace,
        )
    if code == MUTATED:
        return ExplorationError(
            f"successors({shown!r}) changed the state it was given: its hash is not what it "
            f"was before the call ({status[2]!r}, now {status[3]!r}); return new states "
            f"instead of modifying the one given; {place}",
            state=u,
            trace=trace,
        )
    raise AssertionError(f"unknown status {status!r}")  # pragma: no cover


def _chained(error: ExplorationError, cause: BaseException) -> ExplorationError:
    error.__cause__ = cause
    return error


def initial(
    starts: list[Any], key: Callable[[Any], Hashable] | None
) -> tuple[dict[Hashable, int], list[Hashable], list[Any] | None]:
    """The index, labels and (with ``key``) representatives of the initial states, repeats dropped.

    Raises
    ------
    ExplorationError
        If ``key`` fails on an initial state or gives an unhashable value.
    """
    index: dict[Hashable, int] = {}
    labels: list[Hashable] = []
    reps: list[Any] | None = None if key is None else []
    for x in starts:
        if key is None:
            k = x
        else:
            try:
                k = key(x)
            except Exception as err:
                raise ExplorationError(
                    f"key({x!r}) failed with {type(err).__name__}: {err}; it is an initial state",
                    state=x,
                    trace=Path(),
                ) from err
            try:
                hash(k)
            except TypeError as err:
                raise ExplorationError(
                    f"initial state {x!r} has the unhashable key {k!r}; "
                    "states (or their key=) must be hashable",
                    state=x,
                    trace=Path(),
                ) from err
        if index.setdefault(k, len(labels)) == len(labels):
            labels.append(k)
            if reps is not None:
                reps.append(x)
    return index, labels, reps


# --------------------------------------------------------------------------- the search


def search_states(
    starts: list[Any],
    successors: Callable[[Any], Any],
    key: Callable[[Any], Hashable] | None,
    *,
    max_states: int | None,
    max_depth: int | None,
    progress: ProgressBar,
    core: Core | None = None,
    chunk: int = 1024,
) -> Recording:
    """The search in this process: level by level, ``chunk`` states per call of the core."""
    core = core or compiled_core or python_core
    bar = progress
    index, labels, reps = initial(starts, key)
    n_initial = len(labels)
    if max_states is not None and n_initial > max_states:
        raise LtsError(f"max_states={max_states} is fewer than the {n_initial} initial states")
    tape = core.Tape()
    tape.hash_states(labels)
    act_index: dict[Hashable, int] = {}
    actions: list[Hashable] = []
    limit = -1 if max_states is None else max_states
    lo, depth = 0, 0
    try:
        while lo < len(labels):
            if max_depth is not None and depth >= max_depth:
                break
            end = len(labels)  # this level is lo..end-1
            while lo < end:
                hi = min(lo + chunk, end)
                status = core.expand(
                    tape,
                    successors,
                    key,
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
                if status[0] == DONE:
                    lo = hi
                    bar.update(states=len(labels), expanded=lo, transitions=tape.m, level=depth)
                    continue
                if status[0] == CUT:
                    break
                rec = Recording.from_tape(tape, labels, actions, n_initial)
                raise outcome_error(status, rec, reps)
            else:
                depth += 1
                continue
            break
        bad = core.verify(tape, labels)
    except KeyboardInterrupt as err:
        raise ExplorationInterrupted(
            f"exploration interrupted after {len(labels)} states ({tape.expanded} expanded) and "
            f"{tape.m} transitions, at level {depth}",
            states=len(labels),
            transitions=tape.m,
            level=depth,
        ) from err
    rec = Recording.from_tape(tape, labels, actions, n_initial)
    if bad >= 0:
        raise changed_state(rec, bad)
    return rec
