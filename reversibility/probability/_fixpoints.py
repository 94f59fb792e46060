"""The graph fixpoints of a return: weak, strong and strong-cyclic regions, end components.

For targets ``T`` and ``post(x, a)`` the outcomes of a pair (SPEC §2.7,
Cimatti, Pistore, Roveri, Traverso 2003):

* **weak** — ``μY. T ∪ {x | ∃a: post(x,a) ∩ Y ≠ ∅}`` (``EF T``): in an MDP,
  the states with a positive probability of reaching ``T`` (the complement
  of ``prob0``), :func:`reach_region`;
* **strong** — ``μY. T ∪ {x | ∃a: ∅ ≠ post(x,a) ⊆ Y}`` (``AF T``, the
  attractor), :func:`attractor`;
* **strong-cyclic** — ``νW. μS. T ∪ {x | ∃a: post(x,a) ∩ S ≠ ∅ ∧ ∅ ≠
  post(x,a) ⊆ W}``: in an MDP, probability 1 under some policy (``prob1E``,
  de Alfaro 1997), :func:`strong_cyclic`.

:func:`solve` answers any of the three with a least rank and a policy, for
:func:`~reversibility.return_strategy`, the strategies kind and plan
checking; the probability functions use the regions directly. Every search
is breadth-first over the backward index of an
``probability._arrays.Mdp``, in scipy's compiled code or
level by level on arrays, never one Python step per transition.
:func:`end_components` is the maximal end component decomposition the
numeric solvers collapse and the strategies kind classifies by.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components

from reversibility._kernels import ranges, segment_all

try:  # the compiled pass (setup.py); without it the numpy twin gives the same arrays
    from reversibility._ec import end_components as compiled_end_components
except ImportError:  # pragma: no cover - an install without a C compiler
    compiled_end_components = None  # type: ignore[assignment]
from reversibility.probability._arrays import Mdp

__all__ = [
    "attractor",
    "backward_search",
    "choice_towards",
    "depths",
    "end_components",
    "end_components_arrays",
    "reach_region",
    "reverse_search",
    "solve",
    "strong_cyclic",
]

BoolArray = npt.NDArray[np.bool_]
IndexArray = npt.NDArray[np.int64]


def backward_search(
    n: int, src: IndexArray, dst: IndexArray, seeds: BoolArray
) -> tuple[BoolArray, IndexArray]:
    """States with a path along ``src -> dst`` edges into ``seeds``, and a BFS predecessor.

    ``pred[x]`` is a successor of ``x`` one step closer to the seeds (``n``
    for a seed, negative where unreached). Breadth-first in scipy's C code:
    ``O(n + m)``.
    """
    seed_idx = np.flatnonzero(seeds)
    rows = np.concatenate([dst, np.full(len(seed_idx), n, dtype=np.int64)])
    cols = np.concatenate([src, seed_idx])
    # float64 data: scipy's graph routines would convert anything else to it.
    A = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n + 1, n + 1))
    return _search(A, n)


def _search(A: sp.csr_matrix, n: int) -> tuple[BoolArray, IndexArray]:
    order, pred = breadth_first_order(A, n, directed=True, return_predecessors=True)
    reached = np.zeros(n + 1, dtype=bool)
    reached[order] = True
    return reached[:n], pred[:n].astype(np.int64)


def reverse_search(
    mdp: Mdp, seeds: BoolArray, usable: BoolArray | None = None
) -> tuple[BoolArray, IndexArray]:
    """:func:`backward_search` over the transitions (of ``usable`` pairs), by the reverse index.

    Builds the reverse CSR by compressing the cached index instead of
    sorting, so a search costs a few passes over the transitions.
    """
    ptr, rsrc, rpair = mdp.reverse()
    n = mdp.n
    seed_idx = np.flatnonzero(seeds).astype(np.int32)
    buffer = mdp.buffer()
    if usable is None:
        nnz = len(rsrc)
        buffer[:nnz] = rsrc
        indptr = ptr
    else:
        kept = np.flatnonzero(usable[rpair])
        nnz = len(kept)
        np.take(rsrc, kept, out=buffer[:nnz])
        indptr = np.searchsorted(kept, ptr)
    buffer[nnz : nnz + len(seed_idx)] = seed_idx
    indices = buffer[: nnz + len(seed_idx)]
    indptr = np.append(indptr, nnz + len(seed_idx)).astype(np.int32)
    data = mdp.ones()[: len(indices)]
    return _search(sp.csr_matrix((data, indices, indptr), shape=(n + 1, n + 1)), n)


def reach_region(mdp: Mdp, target: BoolArray) -> BoolArray:
    """``EF target``: the states that can reach ``target`` (a positive probability of it)."""
    return reverse_search(mdp, target)[0]


def strong_cyclic(
    mdp: Mdp, target: BoolArray, positive: BoolArray
) -> tuple[BoolArray, BoolArray, IndexArray]:
    """The strong-cyclic region (probability 1 under some policy), its pairs and a BFS tree.

    ``νW. μS. T ∪ {x | ∃a: post ∩ S ≠ ∅ ∧ post ⊆ W}``, started from
    ``W = EF T = positive`` (the first iterate from the top). Each outer step
    is one breadth-first search over the pairs whose outcomes all stay in
    ``W``: ``O(k (n + m))`` for ``k`` outer steps; between them, states left
    without such a pair are peeled off at once (they cannot be in the next
    iterate), which keeps ``k`` small.

    Returns
    -------
    (region, usable, pred)
        The region; per pair, whether all its outcomes stay in it; and the
        breadth-first predecessors of the last search over the usable pairs
        (see :func:`backward_search`), from which :func:`choice_towards` and
        :func:`depths` read a policy and its ranks.
    """
    rptr, _, rpair = mdp.reverse()
    W = positive.copy()
    outside = ~target
    usable = mdp.all_outcomes(W[mdp.dst])
    count = np.bincount(mdp.ps[usable], minlength=mdp.n)
    removed = np.flatnonzero(W & (count == 0) & outside)
    stamp_pairs = np.empty(mdp.n_pairs, dtype=np.int64)
    stamp_states = np.empty(mdp.n, dtype=np.int64)
    while True:
        # Peel: a state left without a usable pair is not in the next iterate,
        # and its removal may leave others without one (a cheap cascade that
        # saves most of the outer searches).
        while len(removed):
            W[removed] = False
            into = rpair[ranges(rptr[removed], rptr[removed + 1])]
            bad = _distinct(into[usable[into]], stamp_pairs)
            usable[bad] = False
            src = mdp.ps[bad]
            np.subtract.at(count, src, 1)
            src = _distinct(src, stamp_states)
            removed = src[(count[src] == 0) & W[src] & outside[src]]
        S, pred = reverse_search(mdp, target, usable)
        if np.array_equal(S, W):
            return W, usable, pred
        removed = np.flatnonzero(W & ~S)


def attractor(mdp: Mdp, target: BoolArray) -> tuple[BoolArray, IndexArray, IndexArray]:
    """``AF target``: the states with a pair all of whose outcomes win, with least ranks.

    The classical attractor, level by level on arrays: a pair joins when
    its last outcome is settled, so a state's rank is the worst-case number
    of steps to a target under the returned choice (the least such bound).
    ``O(n + m)`` work in ``r`` vectorised levels, ``r`` the largest rank.

    Returns
    -------
    (region, rank, choice)
        The region; the rank of every state (``-1`` outside); the pair
        chosen at every non-target state of the region (``-1`` elsewhere).
    """
    rptr, _, rpair = mdp.reverse()
    count = mdp.n_out.copy()
    win = target.copy()
    rank = np.full(mdp.n, -1, dtype=np.int64)
    choice = np.full(mdp.n, -1, dtype=np.int64)
    frontier = np.flatnonzero(target)
    rank[frontier] = 0
    level = 0
    while len(frontier):
        level += 1
        into = np.sort(rpair[ranges(rptr[frontier], rptr[frontier + 1])])
        if not len(into):
            break
        first = np.flatnonzero(np.r_[True, into[1:] != into[:-1]])
        pairs = into[first]
        count[pairs] -= np.diff(np.r_[first, len(into)])
        done = pairs[count[pairs] == 0]
        x = mdp.ps[done]
        fresh = ~win[x]
        x, done = x[fresh], done[fresh]
        x, pick = np.unique(x, return_index=True)
        win[x] = True
        rank[x] = level
        choice[x] = done[pick]
        frontier = x
    return win, rank, choice


def choice_towards(mdp: Mdp, usable: BoolArray, pred: IndexArray, where: BoolArray) -> IndexArray:
    """Per state in ``where``: a usable pair with a transition to ``pred[x]`` (else ``-1``).

    The first such pair in pair order; only the transitions of the states
    in ``where`` are read.
    """
    choice = np.full(mdp.n, -1, dtype=np.int64)
    states = np.flatnonzero(where)
    if not len(states):
        return choice
    pairs = ranges(
        np.searchsorted(mdp.ps, states, "left"), np.searchsorted(mdp.ps, states, "right")
    )
    pairs = pairs[usable[pairs]]
    e = ranges(mdp.ptr[pairs], mdp.ptr[pairs + 1])
    src = mdp.src[e]
    hit = mdp.dst[e] == pred[src]
    e, src = e[hit], src[hit]
    first = np.r_[True, src[1:] != src[:-1]] if len(src) else np.zeros(0, dtype=bool)
    choice[src[first]] = mdp.pair_of_edge[e[first]]
    return choice


def depths(pred: IndexArray, reached: BoolArray) -> IndexArray:
    """The breadth-first depth of every state from the seeds of a search (``-1`` unreached).

    ``pred`` as :func:`backward_search` gives it (``n`` for a seed). The
    depths follow the predecessor chains by pointer doubling: ``O(n log d)``
    for the largest depth ``d``, in a few array passes.
    """
    n = len(pred)
    up = np.where(reached, pred, n)
    up = np.append(up, n)  # the virtual root points to itself
    dist = np.append((up[:n] != n).astype(np.int64), 0)
    while True:
        nxt = up[up]
        if np.array_equal(nxt, up):
            break
        dist += dist[up]
        up = nxt
    return np.where(reached, dist[:n], -1)


def solve(mdp: Mdp, target: BoolArray, hold: str) -> tuple[BoolArray, IndexArray, IndexArray]:
    """The return game of ``hold`` to ``target``: region, least rank and chosen pair per state.

    ``hold`` is ``"weak"``, ``"strong"`` or ``"strong-cyclic"``. Ranks are
    ``-1`` outside the region; the choice is ``-1`` outside it and on the
    targets. Weak: a shortest path's length, and a pair with an outcome one
    step closer; strong: :func:`attractor`; strong-cyclic: the breadth-first
    distance over the pairs that stay in the region, and such a pair with
    an outcome one step closer (so following it returns with probability 1
    under any fair resolution).
    """
    if hold == "strong":
        return attractor(mdp, target)
    if hold == "weak":
        win, pred = reverse_search(mdp, target)
        usable = np.ones(mdp.n_pairs, dtype=bool)
    else:
        win, usable, pred = strong_cyclic(mdp, target, reach_region(mdp, target))
    return win, depths(pred, win), choice_towards(mdp, usable, pred, win & ~target)


def _distinct(x: IndexArray, stamp: IndexArray) -> IndexArray:
    """The distinct values of ``x`` (last occurrences, in order), without sorting."""
    where = np.arange(len(x))
    stamp[x] = where
    return x[stamp[x] == where]


def end_components(mdp: Mdp, maybe: BoolArray) -> tuple[IndexArray, BoolArray]:
    """Maximal end components inside ``maybe``: a component label per state and the internal pairs.

    An end component is a set of states with pairs that never leave it and
    keep it strongly connected. Start from the pairs with every outcome in
    ``maybe``; repeatedly take strongly connected components of their
    transitions and drop the pairs with an outcome in another component,
    until nothing is dropped (de Alfaro 1997). Each round is ``O(n + m)``;
    between rounds, a state left without a pair is peeled off at once with
    the pairs leading into it (it cannot belong to an end component), which
    saves most rounds where failures spread step by step.

    The labels are those of the last round's components, numbered ``0, 1,
    ...`` in order of each component's smallest state, so the compiled pass
    (``reversibility._ec``, built by ``setup.py``) and its numpy twin
    (:func:`end_components_arrays`) give the same arrays.
    """
    cand = mdp.all_outcomes(maybe[mdp.dst]) & maybe[mdp.ps]
    if compiled_end_components is None:
        return end_components_arrays(mdp, cand)
    labels = np.empty(mdp.n, dtype=np.int64)
    compiled_end_components(
        mdp.n,
        np.ascontiguousarray(mdp.ps, dtype=np.int64),
        np.ascontiguousarray(mdp.ptr, dtype=np.int64),
        np.ascontiguousarray(mdp.dst, dtype=np.int32),
        cand.view(np.uint8),
        labels,
    )
    return labels, cand


def end_components_arrays(mdp: Mdp, cand: BoolArray) -> tuple[IndexArray, BoolArray]:
    """:func:`end_components` from the candidate pairs ``cand`` (narrowed in place), on numpy."""
    count = np.bincount(mdp.ps[cand], minlength=mdp.n)
    stamp = np.empty(mdp.n_pairs, dtype=np.int64)
    while True:
        if cand.all():  # every pair: the arrays as they are
            src, dst, starts = mdp.src, mdp.dst, mdp.starts
            idx = np.arange(mdp.n_pairs)
        else:
            idx = np.flatnonzero(cand)
            e = ranges(mdp.ptr[idx], mdp.ptr[idx + 1])
            src, dst = mdp.src[e], mdp.dst[e]
            sizes = mdp.n_out[idx]
            starts = np.cumsum(sizes) - sizes
        _, labels = connected_components(
            _sorted_csr(src, dst, mdp.n), directed=True, connection="strong"
        )
        drop = idx[~segment_all(labels[dst] == labels[src], starts)]
        if not len(drop):
            return _by_smallest_state(labels), cand
        _peel(mdp, cand, count, drop, stamp)


def _by_smallest_state(labels: IndexArray) -> IndexArray:
    """The same partition, its parts numbered in order of their smallest element."""
    n = len(labels)
    if not n:
        return np.zeros(0, dtype=np.int64)
    k = int(labels.max()) + 1
    smallest = np.full(k, n, dtype=np.int64)
    np.minimum.at(smallest, labels, np.arange(n, dtype=np.int64))
    rank = np.empty(k, dtype=np.int64)
    rank[np.argsort(smallest, kind="stable")] = np.arange(k, dtype=np.int64)
    return rank[labels]


def _sorted_csr(src: IndexArray, dst: IndexArray, n: int) -> sp.csr_matrix:
    """The adjacency of transitions sorted by source, as CSR without a sort (repeats kept)."""
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    return sp.csr_matrix((np.ones(len(dst), dtype=np.int8), dst, indptr), shape=(n, n))


def _peel(
    mdp: Mdp,
    cand: BoolArray,
    count: IndexArray,
    drop: IndexArray,
    stamp: IndexArray,
) -> None:
    """Drop the pairs ``drop`` from ``cand``, then every pair into a state left without one."""
    rptr, _, rpair = mdp.reverse()
    seen = np.empty(mdp.n, dtype=np.int64)
    while len(drop):
        cand[drop] = False
        src = mdp.ps[drop]
        count -= np.bincount(src, minlength=mdp.n)
        # A state whose last pairs go together appears once per pair, and a
        # pair with several outcomes in removed states once per outcome:
        # each is kept once, so no transition is gathered twice.
        removed = _distinct(src[count[src] == 0], seen)
        into = rpair[ranges(rptr[removed], rptr[removed + 1])]
        drop = _distinct(into[cand[into]], stamp)
