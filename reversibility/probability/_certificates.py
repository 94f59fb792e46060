"""Certified policy iteration: an answer with a bound proven despite floating-point rounding.

Interval iteration (``probability._solvers``) is slow where a policy may
linger: a loop left with probability ``ε`` per round needs about ``1/ε``
sweeps. Policy iteration with exact sparse LU solves finds the optimal
policy of such a world in a few rounds, and this module proves how close its
answer is, *including rounding*:

* **Error-free residuals.** The residual of a value vector ``v`` at a row
  (a pair of the collapsed MDP) is ``R_a(v) = Σ_e p_e (v(y_e) - v(x))`` over
  its outcomes leaving its node ``x`` (``v = 1`` on the probability-1
  states, ``0`` on the others). It is computed with error-free
  transformations (``TwoSum``, ``TwoProduct``; Ogita, Rump, Oishi 2005) and
  summed by the cascade ``Sum2``, so the result carries an explicit,
  rigorous bound of its own error, of the order of ``u² = 1.2e-32``
  relative, not ``u = 1.1e-16``.
* **Double-double values.** ``v = vh + vl`` (two float arrays): iterative
  refinement with those residuals and the float factors makes ``v`` the
  policy's value to about ``u²`` even where the system is ill-conditioned
  (expected stays of ``10⁹`` steps), which a float vector cannot be.
* **The certificate.** With ``z`` the expected stay under the policy ``σ``
  (``(I - P_σ) z = 1``), ``L = v - α z`` with ``R_σ(L) ≥ 0`` on ``σ``'s rows
  is below the value of ``σ`` (so below the optimum): the collapsed MDP has
  no end component, so iterating the Bellman operator from a post-fixpoint
  climbs to the unique fixpoint. ``U = v + β w`` with ``R_a(U) ≤ 0`` on
  *every* row is a pre-fixpoint, so above the optimum (Knaster–Tarski).
  Linearity gives ``R_a(v ± c w) = R_a(v) ± c R⁰_a(w)`` (``R⁰``: the
  residual with the constants taken as 0), so ``α`` and ``β`` follow from
  the residuals' enclosures. Rows tied with ``σ``'s (another optimal
  action, ``R_a(v) = 0`` exactly) need ``R⁰_a(w) < 0``: ``w`` starts as
  ``z`` and, where a row blocks, becomes the expected stay of the policy
  switched to the blocking rows (longer stays), a few rounds at most.

Every inequality is checked on enclosures that account for rounding, so the
reported bound holds for the probabilities as given (each pair's outcomes
in proportion to their floats), up to underflow below ``2⁻⁹⁰⁰``, which the
bound also covers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from reversibility._kernels import ranges

__all__ = ["UNIT_ROUNDOFF", "Quotient", "certified_policy_iteration"]

#: The unit roundoff of float64 (half the distance from 1 to the next float).
UNIT_ROUNDOFF = 2.0**-53
#: An absolute allowance per term for underflow (products below the normal range).
TINY = 2.0**-900
#: Rounds of policy iteration before it gives up (the caller then goes on otherwise).
#: Generous: the rounds grow with the world's diameter (about 20 on a grid of
#: 310 × 310 cells, 40 on 537 × 537), and each one strictly improves the policy.
POLICY_ITERATION_BUDGET = 1000
#: A policy's factorisation in the order of an earlier one is kept while its
#: fill is at most this times the fill of that earlier one in its own order.
REORDER_FILL = 1.5
#: Refinement steps of one policy's value (each gains about ``-log10(u · cond)`` digits).
REFINEMENT_STEPS = 4
#: Rounds of lengthening the stay vector ``w`` of the upper certificate.
STAY_ROUNDS = 10
#: The float rounds of policy iteration switch a row only when it gains more than
#: this (relative to the value): below it, float noise could make them cycle.
FLOAT_IMPROVEMENT = 1e-12
#: A row replaces a node's choice only when its residual surely exceeds this:
#: far below any precision asked, and above what the refined values resolve.
IMPROVEMENT_FLOOR = 1e-20

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.int64]


def two_sum(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``a + b = s + e`` exactly (Knuth's TwoSum), elementwise."""
    s = a + b
    bb = s - a
    e = (a - (s - bb)) + (b - bb)
    return s, e


def _split(a: FloatArray) -> tuple[FloatArray, FloatArray]:
    t = 134217729.0 * a  # 2**27 + 1 (Dekker)
    hi = t - (t - a)
    return hi, a - hi


def two_prod(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``a · b = p + e`` exactly (Dekker's TwoProduct, no FMA needed), barring underflow."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    e = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    return p, e


def cascade_sums(terms: FloatArray, ptr: IndexArray) -> tuple[FloatArray, FloatArray]:
    """Per segment ``ptr[i]:ptr[i+1]``: ``Sum2`` of ``terms`` and a rigorous bound of its error.

    ``s`` accumulates the terms with ``TwoSum``, whose exact errors are
    summed apart (Ogita, Rump, Oishi 2005, Algorithm 4.4): the segment's
    exact sum lies within ``bound`` of the answer. Vectorised over the
    segments, one step per position: ``O(len(terms))`` work in ``max``
    segment length steps.
    """
    n = len(ptr) - 1
    lens = np.diff(ptr)
    s = np.zeros(n)
    c = np.zeros(n)
    cabs = np.zeros(n)
    if n == 0:
        return s, c
    by_len = np.argsort(-lens, kind="stable")
    sorted_lens = lens[by_len]
    for j in range(int(sorted_lens[0])):
        rows = by_len[: int(np.searchsorted(-sorted_lens, -j, side="left"))]
        s[rows], e = two_sum(s[rows], terms[ptr[rows] + j])
        c[rows] += e
        cabs[rows] += np.abs(e)
    total = s + c
    k = lens.astype(np.float64) + 2.0
    bound = 2.0 * k * UNIT_ROUNDOFF * cabs + 2.0 * UNIT_ROUNDOFF * np.abs(total) + k * TINY
    return total, bound


class Factors:
    """LU factors of ``A`` or of ``A[p][:, p]`` (symmetrically permuted by ``p``): ``solve(b)``."""

    def __init__(self, lu: Any, order: IndexArray | None) -> None:
        self.lu = lu
        self.order = order

    def solve(self, b: FloatArray) -> FloatArray:
        """``A⁻¹ b`` for a vector ``b``."""
        if self.order is None:
            return np.asarray(self.lu.solve(b))
        x = np.empty_like(b)
        x[self.order] = self.lu.solve(b[self.order])
        return x


class Quotient:
    """The collapsed MDP: rows (pairs) grouped by node, ``q = M v + reward``, and its exact rows.

    ``M`` and ``reward`` are the rows divided by the mass leaving their node
    (rounded: what the sweeps and factorisations use); ``edge_*`` keep every
    row's outcomes leaving its node with their probabilities as given, in
    CSR form over the rows (``edge_ptr``), for the certificates:
    ``edge_node`` the node reached (``-1`` for a state of value 0 or 1,
    given by ``edge_value``).
    """

    def __init__(
        self,
        M: sp.csr_matrix,
        reward: FloatArray,
        group_starts: IndexArray,
        group_of_row: IndexArray,
        edge_ptr: IndexArray,
        edge_p: FloatArray,
        edge_node: IndexArray,
        edge_value: FloatArray,
    ) -> None:
        self.M = M
        self.reward = reward
        self.group_starts = group_starts
        self.group_of_row = group_of_row
        self.edge_ptr = edge_ptr
        self.edge_p = edge_p
        self.edge_node = edge_node
        self.edge_value = edge_value
        self.n_nodes = len(group_starts)
        self.n_rows = len(group_of_row)
        self.edge_row = np.repeat(np.arange(self.n_rows), np.diff(edge_ptr))
        leave = np.bincount(self.edge_row, weights=edge_p, minlength=self.n_rows)
        k = np.diff(edge_ptr).astype(np.float64) + 1.0
        # The mass leaving each row's node, enclosed: [leave_lo, leave_hi].
        self.leave_lo = leave * (1.0 - 2.0 * k * UNIT_ROUNDOFF)
        self.leave_hi = leave * (1.0 + 2.0 * k * UNIT_ROUNDOFF)
        self._order: IndexArray | None = None
        self._fill = 0

    def greedy(self, v: FloatArray) -> IndexArray:
        """Per node, the first row attaining ``max q`` for ``v``."""
        q = self.M @ v + self.reward
        best = np.maximum.reduceat(q, self.group_starts)
        is_best = np.flatnonzero(q >= best[self.group_of_row])
        _, first = np.unique(self.group_of_row[is_best], return_index=True)
        return is_best[first]

    def factor(self, rows: IndexArray) -> Factors:
        """The sparse LU factors of ``I - M[rows]``, to solve with ``.solve(rhs)``.

        The pivots are taken on the diagonal, without row interchanges:
        ``I - M[rows]`` is a nonsingular M-matrix (a policy of the collapsed
        MDP leaves every node with positive probability), so is every
        principal submatrix of it, and elimination in any symmetric order
        keeps positive pivots with bounded growth. The order is a
        fill-reducing one (COLAMD) computed for the first policy factored
        and reused for the next ones (their patterns differ in the rows
        switched), recomputed when the fill grows by half: the ordering is
        about a third of a factorisation's time on large worlds, and the
        diagonal pivots keep the order the one chosen (row interchanges
        would follow the values). Nothing sound rests on the factors (the
        certificates check the answer, not them).
        """
        A = sp.identity(len(rows), format="csc") - self.M[rows].tocsc()
        if self._order is not None:
            p = self._order
            lu = splu(A[p][:, p].tocsc(), permc_spec="NATURAL", diag_pivot_thresh=0.0)
            if lu.L.nnz + lu.U.nnz <= REORDER_FILL * self._fill:
                return Factors(lu, p)
        lu = splu(A, permc_spec="COLAMD", diag_pivot_thresh=0.0)
        self._order = np.argsort(lu.perm_c)
        self._fill = lu.L.nnz + lu.U.nnz
        return Factors(lu, None)

    def residuals(
        self, rows: IndexArray, vh: FloatArray, vl: FloatArray, *, constants: bool = True
    ) -> tuple[FloatArray, FloatArray]:
        """``R_a(vh + vl)`` for the given rows, and a rigorous bound of each one's error.

        ``constants=False`` gives ``R⁰``: the outcomes of value 0 or 1 count
        as 0 (the residual's linear part).
        """
        lens = self.edge_ptr[rows + 1] - self.edge_ptr[rows]
        e = ranges(self.edge_ptr[rows], self.edge_ptr[rows + 1])
        x = np.repeat(self.group_of_row[rows], lens)
        d = self.edge_node[e]
        inside = d >= 0
        dd = np.where(inside, d, 0)
        if constants:
            th = np.where(inside, vh[dd], self.edge_value[e])
        else:
            th = np.where(inside, vh[dd], 0.0)
        tl = np.where(inside, vl[dd], 0.0)
        s, err = two_sum(th, -vh[x])
        low_diff = tl - vl[x]
        low = err + low_diff
        p = self.edge_p[e]
        ph, pl = two_prod(p, s)
        pc = p * low
        terms = np.stack([ph, pl, pc], axis=1).ravel()
        ptr = np.zeros(len(rows) + 1, dtype=np.int64)
        np.cumsum(3 * lens, out=ptr[1:])
        total, bound = cascade_sums(terms, ptr)
        # The rounding of `low` and of `p * low`, which the cascade takes as exact.
        slack = p * (
            2.0 * UNIT_ROUNDOFF * (np.abs(err) + np.abs(low_diff) + np.abs(tl) + np.abs(vl[x]))
        ) + UNIT_ROUNDOFF * np.abs(pc)
        owner = np.repeat(np.arange(len(rows)), lens)
        bound += np.bincount(owner, weights=slack, minlength=len(rows)) * (1.0 + 1e-10)
        return total, bound

    def per_unit_leave(self, x: FloatArray, *, upper: bool) -> FloatArray:
        """Enclose ``x / leave`` per row (``upper``: from above, else from below)."""
        grow = 1.0 + 4 * UNIT_ROUNDOFF
        if upper:
            return np.where(x >= 0, x / self.leave_lo * grow, x / self.leave_hi / grow)
        return np.where(x >= 0, x / self.leave_hi / grow, x / self.leave_lo * grow)


def _refine(
    quo: Quotient, lu: Factors, rows: IndexArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The value of the policy ``rows`` as ``vh + vl``, refined with error-free residuals.

    Returns ``(vh, vl, R, err)`` with the residuals of *every* row at the
    final ``vh + vl`` and their error bounds (what the caller checks next).
    """
    all_rows = np.arange(quo.n_rows)
    vh = lu.solve(quo.reward[rows])
    vl = np.zeros_like(vh)
    last = math.inf
    for step in range(REFINEMENT_STEPS + 1):
        if not np.all(np.isfinite(vh)):
            break
        R, err = quo.residuals(all_rows, vh, vl)
        own = R[rows]
        size = float(np.abs(own).max(initial=0.0))
        if step == REFINEMENT_STEPS or size == 0.0 or size >= last:
            break
        last = size
        delta = lu.solve(own / quo.leave_hi[rows])
        vh, vl = two_sum(vh, vl + delta)
    return vh, vl, R, err


def _switch(
    quo: Quotient, rows: IndexArray, gain: FloatArray, floor: FloatArray | float
) -> IndexArray | None:
    """Per node, the row of largest ``gain`` where some row's gain exceeds ``floor``."""
    g = quo.group_of_row
    best = np.maximum.reduceat(gain, quo.group_starts)
    better = best > floor
    if not better.any():
        return None
    cand = np.flatnonzero((gain >= best[g]) & better[g])
    nodes, first = np.unique(g[cand], return_index=True)
    rows = rows.copy()
    rows[nodes] = cand[first]
    return rows


def certified_policy_iteration(
    quo: Quotient,
    lower: FloatArray,
    *,
    improve: Callable[[FloatArray], FloatArray] | None = None,
) -> tuple[FloatArray, float, IndexArray] | None:
    """Policy iteration from the policy greedy for ``lower``, then a certified bound.

    First in floats (one sparse LU factorisation and solve per round) until
    no row gains more than :data:`FLOAT_IMPROVEMENT` — cheap, but float noise
    could make it cycle on ill-conditioned worlds, so it stops there. While
    some row gains, ``improve`` (if given) maps the policy's value to a
    better guess of the optimum (sweeps of value iteration), and the next
    policy is the one greedy for that guess where it differs from the
    current one, which saves rounds (a policy's value propagates only as far
    as its own paths go; the sweeps carry the improvement further). Then
    with refined values and error-free residuals, switching only rows whose
    gain is certainly positive, until none is. Returns ``(v, bound, rows)``:
    float values with ``|v - v*| ≤ bound`` on every node, rounding included,
    and the rows of the final policy (whose value is at least ``v - bound``);
    ``None`` when a budget runs out.
    """
    rows = quo.greedy(lower)
    g = quo.group_of_row
    rounds = 0
    seen: set[int] = set()
    while rounds < POLICY_ITERATION_BUDGET:
        rounds += 1
        lu = quo.factor(rows)
        v = lu.solve(quo.reward[rows])
        if not np.all(np.isfinite(v)):
            return None
        gain = quo.M @ v + quo.reward - v[g]
        new = _switch(quo, rows, gain, FLOAT_IMPROVEMENT * (1.0 + np.abs(v)))
        if new is None:
            break
        if improve is not None:
            # Never a policy met before: the plain switch improves strictly, so no cycle.
            seen.add(hash(rows.tobytes()))
            greedy = quo.greedy(improve(v))
            if hash(greedy.tobytes()) not in seen:
                new = greedy
        rows = new
    while rounds < POLICY_ITERATION_BUDGET:
        vh, vl, R, err = _refine(quo, lu, rows)
        if not (np.all(np.isfinite(vh)) and np.all(np.isfinite(vl))):
            return None
        surely = quo.per_unit_leave(R - err, upper=False)  # a lower bound of the gain
        new = _switch(quo, rows, np.where(surely > IMPROVEMENT_FLOOR, R / quo.leave_hi, -1.0), 0.0)
        if new is None:
            return _certify(quo, lu, rows, vh, vl, R, err)
        rows = new
        rounds += 1
        lu = quo.factor(rows)
    return None


def _certify(
    quo: Quotient,
    lu: Factors,
    rows: IndexArray,
    vh: FloatArray,
    vl: FloatArray,
    R: FloatArray,
    err: FloatArray,
) -> tuple[FloatArray, float, IndexArray] | None:
    """The bound of ``vh + vl`` for the policy ``rows`` (see the module's docstring)."""
    all_rows = np.arange(quo.n_rows)
    zero = np.zeros(quo.n_nodes)
    R_hi, R_lo = R + err, R - err
    # Lower: L = v - α z, with z the expected stay under σ.
    z = lu.solve(np.ones(quo.n_nodes))
    if not np.all(np.isfinite(z)) or z.min() < 1.0 - 1e-6:
        return None
    Zr, Z_err = quo.residuals(all_rows, z, zero, constants=False)
    Z_hi = (Zr + Z_err)[rows]
    if np.any(Z_hi >= 0.0):
        return None
    deficit = np.maximum(-R_lo[rows], 0.0)
    alpha = float(np.max(deficit / -Z_hi, initial=0.0)) * (1.0 + 8 * UNIT_ROUNDOFF)
    # Upper: U = v + β w with R_a(v) + β R⁰_a(w) ≤ 0 on every row.
    w, wrows, W_hi = z, rows, Zr + Z_err
    for _ in range(STAY_ROUNDS):
        down = W_hi < 0.0
        need = np.where(down & (R_hi > 0.0), R_hi / np.where(down, -W_hi, 1.0), 0.0)
        beta = float(need.max(initial=0.0)) * (1.0 + 8 * UNIT_ROUNDOFF)
        # A row whose linear part does not fall must already be below 0 with room.
        blocking = ~down & (R_hi + beta * np.maximum(W_hi, 0.0) > 0.0)
        if not blocking.any():
            values = vh + vl
            spread = np.maximum(beta * w, alpha * z) * (1.0 + 8 * UNIT_ROUNDOFF)
            bound = float(np.max(spread + UNIT_ROUNDOFF * np.abs(values), initial=0.0))
            return values, bound + TINY, rows
        # Lengthen the stay where a row blocks: switch w's policy to it.
        gain = np.where(blocking, W_hi + 1.0, -1.0)
        new = _switch(quo, wrows, gain, 0.0)
        if new is None:  # pragma: no cover - a blocking row always switches
            return None
        wrows = new
        w = quo.factor(wrows).solve(np.ones(quo.n_nodes))
        if not np.all(np.isfinite(w)):
            return None
        Wr, W_err = quo.residuals(all_rows, w, zero, constants=False)
        W_hi = Wr + W_err
    return None
