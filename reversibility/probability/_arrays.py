"""The one array form of a world's choices: pairs, their outcomes, their probabilities.

A world is a Markov decision process when its transitions carry ``prob``,
and a game against the world's non-determinism when they do not; both are
read the same way: the enabled pairs ``(s, a)`` sorted by source, each with
the CSR range of its outcomes. :class:`Mdp` holds those arrays once per
world, with the backward index the graph fixpoints
(``probability._fixpoints``) search, and the per-pair and
per-state reductions the numeric solvers
(``probability._solvers``) sweep. The return strategies
(:func:`~reversibility.return_strategy`), the strategies kind and plan
checking play their games on it too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from lts.compiled import CompiledLTS
from reversibility._kernels import segment_all, segment_any
from reversibility.errors import ProbabilityError

__all__ = ["SUM_TOLERANCE", "Mdp", "checked_mdp", "world_arrays"]

#: How far a pair's probabilities may sum from 1 (SPEC §10).
SUM_TOLERANCE = 1e-9

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.int64]


# Arrays compare and print badly: identity equality, the default repr.
@dataclass(eq=False, repr=False)
class Mdp:
    """A world's pairs as CSR arrays (pairs sorted by source), probabilities optional.

    Pair ``k`` is enabled at ``ps[k]``; its transitions are ``ptr[k]:ptr[k+1]``
    of ``dst`` (and of ``prob``, ``None`` for a world without probabilities).

    Parameters
    ----------
    n : int
        The number of states.
    ps : numpy.ndarray of int64
        The source of each pair, ascending.
    ptr : numpy.ndarray of int64
        CSR offsets of the pairs' transitions.
    dst : numpy.ndarray of int
        The target of each transition.
    prob : numpy.ndarray of float64 or None
        The probability of each transition.
    src : numpy.ndarray of int, optional
        The source of each transition (derived from ``ps`` when not given).
    pa : numpy.ndarray of int, optional
        The action index of each pair, where the arrays come from a world.
    """

    n: int
    ps: IndexArray
    ptr: IndexArray
    dst: Any
    prob: FloatArray | None
    src: Any = None
    pa: Any = None

    def __post_init__(self) -> None:
        ps = self.ps
        self.n_pairs = len(ps)
        self.starts = self.ptr[:-1]
        self.n_out = np.diff(self.ptr)
        self.pair_of_edge = np.repeat(np.arange(self.n_pairs, dtype=np.int64), self.n_out)
        if self.src is None:
            self.src = ps[self.pair_of_edge]
        # Pairs are sorted by source: the groups of one source are contiguous.
        first = np.ones(self.n_pairs, dtype=bool)
        if self.n_pairs:
            first[1:] = ps[1:] != ps[:-1]
        self.group_starts = np.flatnonzero(first)
        self.group_state = ps[self.group_starts]
        self._reverse: tuple[Any, Any, Any] | None = None
        self._buffer: npt.NDArray[np.int32] | None = None
        self._ones: FloatArray | None = None

    @property
    def probabilities(self) -> FloatArray:
        """The transition probabilities of a checked MDP (:func:`checked_mdp`)."""
        if self.prob is None:
            raise ProbabilityError("a world without probabilities is not a Markov decision process")
        return self.prob

    def buffer(self) -> npt.NDArray[np.int32]:
        """Scratch room for the indices of one search (transitions and seeds)."""
        if self._buffer is None:
            self._buffer = np.empty(len(self.dst) + self.n, dtype=np.int32)
        return self._buffer

    def ones(self) -> FloatArray:
        """Unit edge weights for the searches (scipy's graph routines want float64)."""
        if self._ones is None:
            self._ones = np.ones(len(self.dst) + self.n)
        return self._ones

    def reverse(self) -> tuple[IndexArray, npt.NDArray[np.int32], IndexArray]:
        """The transitions sorted by target: ``(ptr, source, pair)``; row ``y`` is
        ``ptr[y]:ptr[y+1]``."""
        if self._reverse is None:
            order = np.argsort(self.dst, kind="stable")
            ptr = np.zeros(self.n + 1, dtype=np.int64)
            np.cumsum(np.bincount(self.dst, minlength=self.n), out=ptr[1:])
            self._reverse = (ptr, self.src[order].astype(np.int32), self.pair_of_edge[order])
        return self._reverse

    def all_outcomes(self, flags: BoolArray) -> BoolArray:
        """Per pair: do all its transitions have ``flags`` (one entry per transition)?"""
        return segment_all(flags, self.starts)

    def any_outcome(self, flags: BoolArray) -> BoolArray:
        """Per pair: does some transition have ``flags``?"""
        return segment_any(flags, self.starts)

    def per_pair_sum(self, x: FloatArray) -> FloatArray:
        """Per pair: the sum of ``x`` over its transitions."""
        if self.n_pairs == 0:
            return np.zeros(0)
        return np.add.reduceat(x, self.starts)

    def best_per_state(self, q: FloatArray, fill: float, *, lowest: bool = False) -> FloatArray:
        """Per state: the largest (``lowest``: smallest) ``q`` of its pairs; ``fill`` if none."""
        out = np.full(self.n, fill)
        if self.n_pairs:
            reduce = np.minimum if lowest else np.maximum
            out[self.group_state] = reduce.reduceat(q, self.group_starts)
        return out

    def matrix(self) -> sp.csr_matrix:
        """The ``pairs × states`` matrix of the transition probabilities."""
        return sp.csr_matrix((self.prob, self.dst, self.ptr), shape=(self.n_pairs, self.n))


def world_arrays(C: CompiledLTS) -> Mdp:
    """The :class:`Mdp` of a compiled world, kept with it (probabilities as they are, unchecked)."""
    mdp: Mdp = C.derived("reversibility.probability._arrays", _build)
    return mdp


def checked_mdp(C: CompiledLTS) -> Mdp:
    """The :class:`Mdp` of a compiled world after checking its probabilities (once per world).

    Raises
    ------
    ProbabilityError
        A transition without ``prob``, a probability outside ``(0, 1]``, or a
        pair whose probabilities do not sum to 1; the message names the pair.
    """
    mdp: Mdp = C.derived("reversibility.probability.checked", _check)
    return mdp


def _build(C: CompiledLTS) -> Mdp:
    ps, pa, ptr = C.pairs()
    prob = None if C.prob is None else np.asarray(C.prob, dtype=np.float64)
    mdp = Mdp(C.n_states, ps.astype(np.int64), ptr, C.dst, prob, src=C.src, pa=pa)
    mdp._reverse = (C.in_ptr, C.in_src, _pair_of_backward(C, ps, pa))
    return mdp


def _check(C: CompiledLTS) -> Mdp:
    mdp = world_arrays(C)
    ps = mdp.ps
    prob = mdp.prob
    if prob is None:
        if len(ps):
            raise ProbabilityError(
                f"pair {_pair_label(C, 0)} has no 'prob' on its transitions: "
                "a world without probabilities is not a Markov decision process"
            )
        mdp.prob = prob = np.zeros(0)
    if prob.shape != C.src.shape:
        raise ProbabilityError(
            f"prob has shape {prob.shape}, expected one entry per transition {C.src.shape}"
        )
    fine = prob > 0.0
    fine &= prob <= 1.0  # both false for nan
    if not fine.all():
        e = int(np.argmin(fine))
        k = int(mdp.pair_of_edge[e])
        if np.isnan(prob[e]):
            raise ProbabilityError(f"pair {_pair_label(C, k)} has a transition without 'prob'")
        raise ProbabilityError(
            f"pair {_pair_label(C, k)} gives its transition to {C.states[C.dst[e]]!r} "
            f"probability {float(prob[e])!r}, not in (0, 1] (an outcome of probability 0 is not a "
            "transition)"
        )
    total = mdp.per_pair_sum(prob)
    off = np.abs(total - 1.0) > SUM_TOLERANCE
    if off.any():
        k = int(np.argmax(off))
        raise ProbabilityError(
            f"the probabilities of pair {_pair_label(C, k)} sum to {float(total[k])!r}, "
            f"not 1 (within {SUM_TOLERANCE})"
        )
    return mdp


def _pair_of_backward(C: CompiledLTS, ps: Any, pa: Any) -> IndexArray:
    """The pair of each entry of ``C``'s backward index (``in_src``, ``in_act``)."""
    n, k = C.n_states, max(C.n_actions, 1)
    query = C.in_src.astype(np.int64) * k + C.in_act
    keys = ps.astype(np.int64) * k + pa
    if n * k <= 4 * max(C.n_transitions, 1):
        # A dense (state, action) -> pair table: one lookup per entry, no search.
        table = np.full(n * k, -1, dtype=np.int64)
        table[keys] = np.arange(len(ps))
        return table[query]
    return np.searchsorted(keys, query)


def _pair_label(C: CompiledLTS, k: int) -> str:
    ps, pa, _ = C.pairs()
    return f"({C.states[int(ps[k])]!r}, {C.actions[int(pa[k])]!r})"
