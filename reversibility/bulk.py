"""Bulk classification of every enabled pair on the compiled form (SPEC §2.4, §8).

This is the array counterpart of the per-pair reference
:func:`~reversibility.is_reversible`: the same four definitions (``pair`` ×
``hold``), computed for all transitions at once with sorted-key joins
(``np.searchsorted`` on combined ``int64`` keys), counts of sorted keys and
``reduceat`` over the CSR segments of :class:`lts.CompiledLTS`. The cost is
``O(m log m)`` for ``m`` transitions on the fast path; nothing enumerates
paths or cycles.

Everything is phrased per transition ``e = (s, a, t)`` of a pair ``P = (s, a)``:

* ``X_e = {x ∈ post(s, a) | d(x, t) ≤ ε'}``, the outcomes that count as ``t``;
* ``t`` is *undoable* when some candidate ``ā`` makes ``((s, a), (t, ā))``
  hold, weakly (``∃ x ∈ X_e, y ∈ post(x, ā): d(y, s) ≤ ε``) or strongly
  (``X_e ≠ ∅`` and ``∀ x ∈ X_e: ∅ ≠ post(x, ā) ⊆ B(s, ε)``);
* the pair is strongly reversible when all its transitions are undoable,
  weakly when one is.

Two paths compute this:

* a **fast path** for single-action reverses when the balls are trivial:
  the discrete metric (``B(s, ε)`` is ``{s}`` for finite ``ε``, everything
  for ``ε = inf``) and, for the Manhattan metrics on finite coordinates,
  ``ε = ε' = inf``. Weak holding is then "some transition ``t → s``
  exists" (a key join), strong holding "some ``ā`` has
  ``post(t, ā) = {s}``" (a join with the singleton pairs); with
  ``ε' = inf`` the outcomes of a pair are pooled and a common ``ā`` is
  found by counting ``(pair, ā)`` keys.
* a **general path** for metric balls (Manhattan and weighted Manhattan on
  tuple states, any finite tolerance) and for models: it materialises the
  rows ``(group, x, ā)`` with ``x ∈ X_e`` and the outcomes ``y ∈ post(x,
  ā)``, compares ``d(y, s)`` with ``metric.batch`` and counts.

Anything else — a metric the bulk path does not know, states the metric
cannot vectorise, a model whose reverses are :class:`lts.Path` sequences —
returns ``None`` from :func:`classify_compiled`, and
:func:`~reversibility.classify` falls back to the reference.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS
from lts.errors import LtsTypeError
from lts.labels import Path
from lts.metrics import Discrete, Manhattan, WeightedManhattan
from reversibility._kernels import segment_all, segment_any
from reversibility.definition import Definition
from reversibility.errors import OptionTypeError
from reversibility.model import ModelBase

__all__ = ["classify_compiled"]

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]


def _expand(lo: IntArray, cnt: IntArray) -> tuple[IntArray, IntArray]:
    """Flatten the ranges ``lo[i] : lo[i] + cnt[i]`` into (owner ``i``, position) rows."""
    cnt = np.asarray(cnt, dtype=np.int64)
    owner = np.repeat(np.arange(len(cnt), dtype=np.int64), cnt)
    total = len(owner)
    if total == 0:
        return owner, np.empty(0, dtype=np.int64)
    offsets = np.cumsum(cnt) - cnt
    pos = np.arange(total, dtype=np.int64) - np.repeat(offsets - lo, cnt)
    return owner, pos


def _member(queries: IntArray, keys: IntArray) -> BoolArray:
    """Whether each query occurs among ``keys`` (in any order).

    The keys are sorted; the queries are searched in their own order, which
    callers arrange to be nearly ascending (``src · n + dst`` with ``src``
    sorted): a binary search then walks the keys almost once, where random
    queries miss the cache on every probe (several times slower at 10⁶).
    """
    if len(keys) == 0 or len(queries) == 0:
        return np.zeros(len(queries), dtype=bool)
    return _member_sorted(queries, np.sort(keys))


def _member_sorted(queries: IntArray, keys: IntArray) -> BoolArray:
    """:func:`_member` with ``keys`` already sorted."""
    if len(keys) == 0 or len(queries) == 0:
        return np.zeros(len(queries), dtype=bool)
    i = np.searchsorted(keys, queries)
    i[i == len(keys)] = 0
    return np.asarray(keys[i] == queries)


def _unique_counts(keys: IntArray) -> tuple[IntArray, IntArray]:
    """``np.unique(keys, return_counts=True)`` by sorting.

    numpy 2.3+ answers unsorted ``np.unique`` with a hash table, which was
    50x slower than a sort on the integer keys used here.
    """
    keys = np.sort(keys)
    if len(keys) == 0:
        return keys, np.zeros(0, dtype=np.int64)
    start = np.flatnonzero(np.concatenate(([True], keys[1:] != keys[:-1])))
    counts = np.diff(np.append(start, len(keys)))
    return keys[start], counts


def _full_groups(group: IntArray, action: IntArray, size: IntArray, n_actions: int) -> BoolArray:
    """Groups ``g`` with an action ``ā`` that occurs in exactly ``size[g]`` rows ``(g, ā)``.

    Rows are unique per ``(g, member, ā)``, so a count equal to the group's
    size means ``ā`` works for every member: the "for every ``x ∈ X``" of
    strong holding.
    """
    result = np.zeros(len(size), dtype=bool)
    if len(group) == 0:
        return result
    keys, counts = _unique_counts(group * n_actions + action)
    g = keys // n_actions
    result[g[counts == size[g]]] = True
    return result


class _Distances:
    """``d(x, y) ≤ tol`` on arrays of state indices, as the reference computes it.

    ``discrete`` compares indices: two states of a world are equal only if
    they are one node. For the Manhattan metrics the states are stacked into
    an ``(n, k)`` float array and compared with the metric's own ``batch``.
    """

    def __init__(self, metric: Any, vectors: npt.NDArray[np.float64] | None) -> None:
        self.metric = metric
        self.vectors = vectors
        self.discrete = vectors is None
        self.finite = vectors is None or bool(np.isfinite(vectors).all())

    def trivial(self, tol: float) -> bool:
        """Whether ``B(x, tol)`` is ``{x}`` or everything, so no distance is needed."""
        return self.discrete or (tol == math.inf and self.finite)

    def close(self, i: IntArray, j: IntArray, tol: float) -> BoolArray:
        if self.discrete:
            return i == j if tol < math.inf else np.ones(len(i), dtype=bool)
        if tol == math.inf and self.finite:
            return np.ones(len(i), dtype=bool)
        assert self.vectors is not None
        return np.asarray(self.metric.batch(self.vectors[i], self.vectors[j]) <= tol)


def _distances(C: CompiledLTS, metric: Any) -> _Distances | None:
    """The distance oracle for ``metric`` on ``C``; ``None`` if it cannot be vectorised."""
    if metric is None or type(metric) is Discrete:
        return _Distances(metric, None)
    if type(metric) not in (Manhattan, WeightedManhattan):
        return None
    # The reference accepts flat tuples of real numbers only (not None, not
    # strings) and rejects anything else; stacking all states
    # the same way and requiring a 2-D result accepts exactly those worlds
    # (ragged, nested or non-numeric states fall back and raise there).
    if not all(isinstance(x, tuple) for x in C.states):
        return None
    try:
        V = np.asarray(C.states)  # no dtype=float, which takes None for NaN
    except (TypeError, ValueError):
        return None
    if V.dtype.kind not in "biuf":
        return None
    V = V.astype(float)
    if V.ndim != 2 or len(V) != C.n_states:
        return None
    if type(metric) is WeightedManhattan and V.shape[1] != len(metric.weights):
        return None
    return _Distances(metric, V)


class Layout:
    """Index arrays shared by both paths, each computed once and only when used.

    The ``int64`` copies of the transitions and pairs are made on first use:
    the fast path with exact returns reads the world's own ``int32`` arrays
    in chunks and never needs them (their 16 bytes per transition would be
    most of its peak).
    """

    def __init__(self, C: CompiledLTS) -> None:
        self.C = C
        self.n = C.n_states
        self.k = max(C.n_actions, 1)
        self.m = C.n_transitions
        ptr = C.pairs().ptr
        self.pair_start = ptr[:-1]
        self.pair_size = np.diff(ptr)

    @cached_property
    def src(self) -> IntArray:
        """The source of each transition, as ``int64``."""
        return self.C.src.astype(np.int64)

    @cached_property
    def dst(self) -> IntArray:
        """The target of each transition, as ``int64``."""
        return self.C.dst.astype(np.int64)

    @cached_property
    def pair_src(self) -> IntArray:
        """The source of each pair, as ``int64``."""
        return self.C.pairs().src.astype(np.int64)

    @cached_property
    def pair_act(self) -> IntArray:
        """The action of each pair, as ``int64``."""
        return self.C.pairs().act.astype(np.int64)

    @cached_property
    def pair_of(self) -> IntArray:
        """The pair of each transition."""
        return np.repeat(np.arange(len(self.pair_size), dtype=np.int64), self.pair_size)

    @cached_property
    def state_pair_ptr(self) -> IntArray:
        """CSR offsets of the pairs of each state (pairs are sorted by source)."""
        return np.searchsorted(self.C.pairs().src, np.arange(self.n + 1))

    @cached_property
    def pair_key(self) -> IntArray:
        """``source · k + action`` of each pair, ascending."""
        return self.pair_src * self.k + self.pair_act

    def edge_keys(self, first: npt.NDArray[np.int32], second: npt.NDArray[np.int32]) -> IntArray:
        """``first · n + second`` as ``int64``, built in place (one array, no temporary)."""
        key = first.astype(np.int64)
        key *= self.n
        key += second
        return key


#: Transitions per chunk where the fast path streams over them (bounds its temporaries).
CHUNK = 1 << 18


def _member_chunked(L: Layout, keys: IntArray) -> BoolArray:
    """Per transition ``(s, a, t)``: is ``s · n + t`` among the sorted ``keys``?

    The queries are made a chunk at a time from the world's own arrays, so
    the peak is the keys and one chunk, not a query array per transition.
    """
    C = L.C
    found = np.empty(L.m, dtype=bool)
    for lo in range(0, L.m, CHUNK):
        hi = min(lo + CHUNK, L.m)
        found[lo:hi] = _member_sorted(L.edge_keys(C.src[lo:hi], C.dst[lo:hi]), keys)
    return found


# --------------------------------------------------------------------------- fast


def fast_undoable(L: Layout, *, pooled: bool, exact: bool, hold: str) -> BoolArray:
    """Undoable transitions for single-action reverses with trivial balls.

    ``pooled`` means ``ε' = inf`` (``X_e`` is the pair's whole post),
    otherwise ``X_e = {t}``; ``exact`` means the return must be ``s``
    itself, otherwise any state will do.
    """
    if not exact:
        dst = L.dst
        # Any return lands in B(s, inf): an outcome is undoable iff it has
        # some enabled action (strongly: one action enabled at all of X).
        has_out = L.state_pair_ptr[1:] > L.state_pair_ptr[:-1]
        live = has_out[dst]
        if not pooled:
            return live
        if hold == "weak":
            return segment_any(live, L.pair_start)[L.pair_of]
        # A common action of every outcome of the pair.
        multi = L.pair_size[L.pair_of] > 1
        ok = segment_all(live, L.pair_start)  # correct for single-outcome pairs
        e = np.flatnonzero(multi)
        x = dst[e]
        lo = L.state_pair_ptr[x]
        row, pos = _expand(lo, L.state_pair_ptr[x + 1] - lo)
        common = _full_groups(L.pair_of[e][row], L.pair_act[pos], L.pair_size, L.k)
        multi_pair = L.pair_size > 1
        ok[multi_pair] = common[multi_pair]
        return ok[L.pair_of]
    # The transition e = (s, a, t) asks about returns t -> s; the keys are
    # written as the (s, t) they answer, so the queries s·n + t come in
    # nearly ascending order (see _member).
    C = L.C
    if hold == "weak":
        # Some transition t -> s, with any label: an edge x -> y answers (y, x).
        keys = L.edge_keys(C.dst, C.src)
        keys.sort()
        back = _member_chunked(L, keys)
        del keys
        return segment_any(back, L.pair_start)[L.pair_of] if pooled else back
    # Strong and exact: some ā with post(t, ā) = {s}. A singleton pair
    # (x, ā) with post {y} answers (y, x).
    single = np.flatnonzero(L.pair_size == 1)
    at = L.pair_start[single]
    s_key = L.edge_keys(C.dst[at], C.src[at])
    del at
    if not pooled:
        s_key.sort()
        return _member_chunked(L, s_key)
    query = L.edge_keys(C.src, C.dst)
    order = np.argsort(s_key)
    s_key, s_act = s_key[order], L.pair_act[single][order]
    ok = np.zeros(len(L.pair_size), dtype=bool)
    one = L.pair_size == 1
    ok[one] = _member(query[L.pair_start[one]], s_key)
    e = np.flatnonzero(L.pair_size[L.pair_of] > 1)
    lo = np.searchsorted(s_key, query[e], "left")
    hi = np.searchsorted(s_key, query[e], "right")
    row, pos = _expand(lo, hi - lo)
    common = _full_groups(L.pair_of[e][row], s_act[pos], L.pair_size, L.k)
    ok[~one] = common[~one]
    return ok[L.pair_of]


# ------------------------------------------------------------------------ general


def _membership(
    L: Layout, D: _Distances, eps_prime: float, *, per_transition: bool
) -> tuple[IntArray, IntArray, IntArray, int]:
    """The sets ``X_e`` as rows ``(group, member transition)``.

    Returns ``(group, member, group_of_transition, n_groups)``. When every
    ``X_e`` of a pair is the whole post (``ε' = inf``) and the candidates do
    not depend on ``t``, the pair itself is the group, avoiding ``c²`` rows.
    """
    m = L.m
    everything = np.arange(m, dtype=np.int64)
    if D.discrete and eps_prime < math.inf:
        return everything, everything, everything, m
    if D.trivial(eps_prime) and not per_transition:
        return L.pair_of, everything, L.pair_of, len(L.pair_size)
    # X_e within the pair of e: c² rows per pair of c outcomes, filtered by d(x, t) ≤ ε'.
    p = L.pair_of
    e, f = _expand(L.pair_start[p], L.pair_size[p])
    keep = D.close(L.dst[f], L.dst[e], eps_prime)
    return e[keep], f[keep], everything, m


def _ambiguous_paths(C: CompiledLTS) -> bool:
    """Whether some :class:`lts.Path` label could also be run as a sequence of the world's labels.

    The array code treats every label as one action. That is the reference's
    reading (:func:`reversibility.holding.post`) wherever the label is
    enabled; where it is not, the reference runs a path as a sequence, which
    finds nothing unless the path is empty or its actions are labels too.
    Path worlds built by :func:`lts.path_closure` are never ambiguous.
    """
    labels = set(C.actions)
    return any(
        isinstance(a, Path) and (len(a) == 0 or any(b in labels for b in a)) for a in C.actions
    )


def _model_candidates(
    C: CompiledLTS, L: Layout, model: ModelBase
) -> tuple[IntArray, IntArray] | None:
    """Rows ``(transition, reverse action)`` of the model; ``None`` if one is a sequence."""
    index = {a: j for j, a in enumerate(C.actions)}
    st, ac = C.states, C.actions
    rows_e: list[int] = []
    rows_b: list[int] = []
    for e, (s, a, t) in enumerate(zip(L.src.tolist(), C.act.tolist(), L.dst.tolist(), strict=True)):
        for b in model.reverses_for(st[s], ac[a], st[t]):
            j = index.get(b)
            if j is None and isinstance(b, Path):
                return None  # a sequence of the world's actions: the reference runs it
            # A reverse that is no action of the world is enabled nowhere:
            # it cannot hold, exactly as in the reference.
            if j is not None:
                rows_e.append(e)
                rows_b.append(j)
    return np.asarray(rows_e, dtype=np.int64), np.asarray(rows_b, dtype=np.int64)


def general_undoable(
    L: Layout,
    D: _Distances,
    *,
    hold: str,
    eps: float,
    eps_prime: float,
    candidates: tuple[IntArray, IntArray] | None,
) -> BoolArray:
    """Undoable transitions by materialised rows ``(group, x, ā)`` (see the module docstring)."""
    group, member, group_of, n_groups = _membership(
        L, D, eps_prime, per_transition=candidates is not None
    )
    size = np.bincount(group, minlength=n_groups)
    x = L.dst[member]
    if candidates is None:
        # Every action enabled at x: the rows are the pairs of x.
        lo = L.state_pair_ptr[x]
        row, pair = _expand(lo, L.state_pair_ptr[x + 1] - lo)
    else:
        # The model's reverses of the group's transition (groups are transitions here).
        cand_e, cand_b = candidates
        cand_ptr = np.searchsorted(cand_e, np.arange(L.m + 1))
        lo = cand_ptr[group]
        row, c = _expand(lo, cand_ptr[group + 1] - lo)
        key = x[row] * L.k + cand_b[c]
        pair = np.searchsorted(L.pair_key, key)
        pair[pair == len(L.pair_key)] = 0
        enabled = L.pair_key[pair] == key if len(L.pair_key) else np.zeros(len(key), bool)
        row, pair = row[enabled], pair[enabled]
    r_group = group[row]
    r_source = L.src[member[row]]
    r_action = L.pair_act[pair]
    if D.trivial(eps) and not (D.discrete and eps < math.inf):
        # Every return lands in B(s, ε): each enabled row returns, surely.
        surely = returns = np.ones(len(row), dtype=bool)
    else:
        # The outcomes y of each row; rows are non-empty (their pair is enabled).
        lo = L.pair_start[pair]
        r, y_at = _expand(lo, L.pair_size[pair])
        ok = D.close(L.dst[y_at], r_source[r], eps)
        starts = np.cumsum(L.pair_size[pair]) - L.pair_size[pair]
        surely = segment_all(ok, starts)
        returns = segment_any(ok, starts)
    if hold == "weak":
        held = np.bincount(r_group[returns], minlength=n_groups) > 0
    else:
        held = _full_groups(r_group[surely], r_action[surely], size, L.k)
    return held[group_of]


# -------------------------------------------------------------------------- entry


def classify_compiled(C: CompiledLTS, d: Definition) -> BoolArray | None:
    """Reversibility of every pair of ``C.pairs()``, on arrays; ``None`` if not supported.

    ``None`` means the bulk path does not apply and the caller should use
    the reference.

    Parameters
    ----------
    C : CompiledLTS
        The world in array form.
    d : Definition
        The question, of the single-action kind (``d.model`` a model or
        ``None`` for any single action). Its metric is answered here when it
        is ``None``, :data:`lts.metrics.discrete`, :data:`lts.metrics.manhattan`
        or a :func:`lts.metrics.weighted_manhattan`; others give ``None``.

    Returns
    -------
    numpy.ndarray of bool or None
        Aligned with ``C.pairs()``.

    Notes
    -----
    Fast path: ``O(m log m)`` (one sort of ``m`` keys and ``m`` binary
    searches), plus ``O(Σ_e |enabled(t)|)`` rows when ``ε' = inf`` and
    outcomes must share a reverse. General path: ``O(Σ_P c_P²)`` to find
    the sets ``X_e`` (``c_P`` outcomes of pair ``P``; skipped for the
    discrete metric and for ``ε' = inf``), then ``O(R log R)`` for
    ``R = Σ_e |X_e| · |candidates| · |post(x, ā)|`` rows. A pair with very
    many outcomes therefore costs quadratically there, as it does in the
    reference.

    Examples
    --------
    >>> import lts
    >>> from reversibility.kinds import define
    >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0), (0, "c", 2)]))
    >>> classify_compiled(C, define()[1]).tolist()
    [True, False, True]
    """
    if not isinstance(C, CompiledLTS):
        raise LtsTypeError(
            f"classify_compiled takes a CompiledLTS (lts.compile(G)), got {type(C).__name__}"
        )
    if not isinstance(d, Definition) or d.kind != "actions":
        raise OptionTypeError(
            f"classify_compiled takes a Definition of the single-action kind "
            f"(reversibility.kinds.define()), got {d!r}"
        )
    metric, eps, eps_prime, hold = d.metric, d.eps, d.eps_prime, d.hold
    if C.n_transitions == 0:
        return np.zeros(0, dtype=bool)
    if _ambiguous_paths(C):
        return None
    D = _distances(C, metric)
    if D is None:
        return None
    L = Layout(C)
    candidates = None
    if d.model is not None:
        candidates = _model_candidates(C, L, d.model)
        if candidates is None:
            return None
    pooled_ok = eps_prime == math.inf and D.trivial(eps_prime)
    if candidates is None and (D.discrete or pooled_ok) and D.trivial(eps):
        pooled = eps_prime == math.inf
        exact = D.discrete and eps < math.inf
        undoable = fast_undoable(L, pooled=pooled, exact=exact, hold=hold)
    else:
        undoable = general_undoable(
            L, D, hold=hold, eps=eps, eps_prime=eps_prime, candidates=candidates
        )
    if d.pair == "strong":
        return segment_all(undoable, L.pair_start)
    return segment_any(undoable, L.pair_start)
