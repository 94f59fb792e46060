"""The numeric solvers of probabilistic reversibility: sound to a proven bound (SPEC §10).

What is left after the graph fixpoints (``probability._fixpoints``)
fixed the states of probability 0 and 1 is solved here:

* :func:`solve_reach` — maximal reachability by *interval iteration*
  (Haddad & Monmege 2014; Baier, Klein, Leuschner, Parker, Wunderlich 2017)
  after collapsing the end components of the remaining states, by sound
  Gauss–Seidel sweeps (``probability._sweeps``) where the compiled sweep is
  built and Jacobi sweeps otherwise, switching to *certified policy
  iteration* (exact sparse LU solves and an a-posteriori bound) on slow
  worlds, from the policy greedy for the Gauss–Seidel lower iterate;
* :func:`solve_reach_within` and :func:`batched_within` — bounded returns
  (``within=k``) by ``k`` steps of backward induction, one target or a block
  of targets at once;
* :func:`min_expected_time` — policy iteration for the least expected
  number of steps inside the probability-1 region.

The proofs are in the Notes of :func:`~reversibility.return_probability` and
in ``docs/probability.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from reversibility._kernels import ranges
from reversibility.errors import ConvergenceError
from reversibility.probability._arrays import Mdp
from reversibility.probability._certificates import (
    UNIT_ROUNDOFF,
    Quotient,
    certified_policy_iteration,
)
from reversibility.probability._fixpoints import (
    backward_search,
    choice_towards,
    end_components,
    reach_region,
    strong_cyclic,
)
from reversibility.probability._sweeps import Sweeper, compiled_gauss_seidel

__all__ = [
    "ABOVE_ZERO",
    "BELOW_ONE",
    "ROUNDING_ALLOWANCE",
    "Reach",
    "batched_within",
    "min_expected_time",
    "solve_reach",
    "solve_reach_within",
]

#: Added to the bound of every numeric answer for the rounding of the sweeps
#: (each sweep rounds a convex combination of values in [0, 1], ~1e-16 each).
ROUNDING_ALLOWANCE = 1e-14
#: Interval iteration tries certified policy iteration after this many sweeps.
SWEEPS_BEFORE_POLICY_ITERATION = 100
#: A collapsed MDP of at most this many nodes goes to certified policy iteration
#: after a few sweeps whatever their rate: its factorisations cost milliseconds.
DIRECT_SOLVE_NODES = 5000
#: The sweeps first tried on such a small collapsed MDP (enough for fast worlds).
SWEEPS_BEFORE_DIRECT_SOLVE = 20
#: Gauss–Seidel sweeps of the lower iterate alone before certified policy
#: iteration starts from the policy greedy for it: each sweep costs about a
#: hundredth of a factorisation at 10⁶ transitions, and 300 of them take the
#: rounds of the benchmark's grid from 48 factorisations to 20 there.
SEED_SWEEPS = 300
#: Gauss–Seidel sweeps of each policy's value before the next policy is taken
#: greedy for the result (fewer rounds; nothing sound rests on these sweeps).
SWEEPS_BETWEEN_ROUNDS = 30
#: Policy iteration for expected times switches an action only when it gains
#: more than this, relative to the value (rounding must not make it cycle).
IMPROVEMENT_TOLERANCE = 1e-12
#: The largest float below 1 and the smallest above 0: a numeric value is
#: clipped into ``[ABOVE_ZERO, BELOW_ONE]``, since exactly 0 and 1 are the fixpoints' to say.
BELOW_ONE = float(np.nextafter(1.0, 0.0))
ABOVE_ZERO = float(np.nextafter(0.0, 1.0))

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.int64]


@dataclass
class Reach:
    values: FloatArray
    bound: float
    iterations: int
    method: str
    policy_pair: Any


def solve_reach(
    mdp: Mdp,
    target: BoolArray,
    *,
    precision: float,
    max_iterations: int,
    want_policy: bool,
    policy_iteration: bool = True,
) -> Reach:
    """Maximal reachability probabilities: exact qualitative sets, interval iteration between."""
    positive = reach_region(mdp, target)
    one, usable, pred = strong_cyclic(mdp, target, positive)
    one_choice = choice_towards(mdp, usable, pred, one & ~target) if want_policy else None
    values = one.astype(np.float64)
    maybe = positive & ~one
    choice = one_choice
    if not maybe.any():
        return Reach(values, 0.0, 0, "fixpoint", choice if want_policy else None)
    labels, internal = end_components(mdp, maybe)
    # Collapse every end component to one node; its internal pairs go (they
    # only delay: staying forever reaches nothing), the others keep their
    # outcomes with self-loops removed (repeating a pair until it leaves
    # reaches what its outcomes outside reach, divided by the mass leaving).
    qstates = np.flatnonzero(maybe)
    _, node_of_q = np.unique(labels[qstates], return_inverse=True)
    node = np.full(mdp.n, -1, dtype=np.int64)
    node[qstates] = node_of_q
    n_nodes = int(node_of_q.max()) + 1
    kept = maybe[mdp.ps] & ~internal
    kp = np.flatnonzero(kept)
    ke = kept[mdp.pair_of_edge]
    e_pair = mdp.pair_of_edge[ke]
    e_dst = mdp.dst[ke]
    e_prob = mdp.probabilities[ke]
    local_pair = np.cumsum(kept) - 1  # pair index -> row among the kept pairs
    row = local_pair[e_pair]
    pnode = node[mdp.ps[kp]]
    dnode = node[e_dst]
    stay = dnode == pnode[row]
    leave = np.bincount(row, weights=np.where(stay, 0.0, e_prob), minlength=len(kp))
    to_one = np.bincount(row, weights=np.where(one[e_dst], e_prob, 0.0), minlength=len(kp))
    reward = to_one / leave
    inner = (dnode >= 0) & ~stay
    M = sp.csr_matrix(
        (e_prob[inner] / leave[row[inner]], (row[inner], dnode[inner])),
        shape=(len(kp), n_nodes),
    )
    order = np.argsort(pnode, kind="stable")
    M, reward, pnode_sorted = M[order], reward[order], pnode[order]
    group_starts = np.flatnonzero(np.r_[True, pnode_sorted[1:] != pnode_sorted[:-1]])
    group_of_row = np.cumsum(np.r_[True, pnode_sorted[1:] != pnode_sorted[:-1]]) - 1
    # The outcomes leaving each row's node, as given, for the certificates.
    sorted_row = np.empty(len(kp), dtype=np.int64)
    sorted_row[order] = np.arange(len(kp))
    out = np.flatnonzero(~stay)
    out = out[np.argsort(sorted_row[row[out]], kind="stable")]
    edge_ptr = np.zeros(len(kp) + 1, dtype=np.int64)
    np.cumsum(np.bincount(sorted_row[row[out]], minlength=len(kp)), out=edge_ptr[1:])
    quotient = Quotient(
        M,
        reward,
        group_starts,
        group_of_row,
        edge_ptr,
        e_prob[out],
        dnode[out],
        one[e_dst[out]].astype(np.float64),
    )
    # The iterates: Gauss-Seidel sweeps in place (compiled), else Jacobi sweeps of LU.
    sweeper = Sweeper(quotient) if compiled_gauss_seidel is not None else None
    L, U = np.zeros(n_nodes), np.ones(n_nodes)
    LU = np.stack([L, U], axis=1)
    gap = half_gap = 1.0
    iterations = 0
    method = "interval-iteration"
    node_values: FloatArray | None = None
    rows: IndexArray | None = None
    while gap / 2.0 + ROUNDING_ALLOWANCE > precision:
        if iterations >= max_iterations:
            raise ConvergenceError(
                f"interval iteration stopped after {iterations} sweeps with bound "
                f"{gap / 2:.3g} > precision {precision:.3g}; raise max_iterations"
            )
        if iterations == SWEEPS_BEFORE_POLICY_ITERATION // 2:
            half_gap = gap
        if policy_iteration and (
            (iterations == SWEEPS_BEFORE_DIRECT_SOLVE and n_nodes <= DIRECT_SOLVE_NODES)
            or (
                iterations == SWEEPS_BEFORE_POLICY_ITERATION
                and n_nodes > DIRECT_SOLVE_NODES
                and _slow(half_gap, gap, SWEEPS_BEFORE_POLICY_ITERATION // 2, precision)
            )
        ):
            improve = None
            if sweeper is None:
                lower = LU[:, 0]
            else:
                # More sweeps of L alone (still a sound lower bound) seed the policy.
                seed = (
                    min(SEED_SWEEPS, max_iterations - iterations)
                    if n_nodes > DIRECT_SOLVE_NODES
                    else 0
                )
                for i in range(seed):
                    sweeper.sweep(L, upper=False, backward=(iterations + i) % 2 == 1)
                iterations += seed
                lower = L
                improve = _improver(sweeper)
            certified = certified_policy_iteration(quotient, lower, improve=improve)
            # The allowance, as for interval iteration: the certificate holds for
            # the probabilities as floats, not for the decimals they round.
            if certified is not None and certified[1] + ROUNDING_ALLOWANCE <= precision:
                node_values, bound, rows = certified
                bound += ROUNDING_ALLOWANCE
                method = "policy-iteration"
                break
            if iterations >= max_iterations:
                continue
        if sweeper is None:
            q = M @ LU + reward[:, None]
            LU = np.maximum.reduceat(q, group_starts, axis=0)
            L, U = LU[:, 0], LU[:, 1]
        else:
            backward = iterations % 2 == 1
            sweeper.sweep(L, upper=False, backward=backward)
            sweeper.sweep(U, upper=True, backward=backward)
        iterations += 1
        # Rounded up: the float difference is within a unit roundoff of the exact one.
        gap = float(np.max(U - L)) * (1.0 + 4.0 * UNIT_ROUNDOFF)
    if node_values is None:
        node_values = (L + U) / 2.0
        bound = gap / 2.0 + ROUNDING_ALLOWANCE
        # Greedy for the lower iterate L: F_σ(L) = F(L) ≥ L, so σ achieves at least L.
        rows = quotient.greedy(L)
    values[qstates] = np.clip(node_values, ABOVE_ZERO, BELOW_ONE)[node_of_q]
    if want_policy:
        assert rows is not None and choice is not None
        exit_pair = kp[order][rows]
        exit_state = mdp.ps[exit_pair]
        choice[exit_state] = exit_pair
        # Inside an end component, walk (by its own pairs) to the member that exits.
        seeds = np.zeros(mdp.n, dtype=bool)
        seeds[exit_state] = True
        ie = internal[mdp.pair_of_edge]
        _, pred = backward_search(mdp.n, mdp.src[ie], mdp.dst[ie], seeds)
        walkers = maybe & ~seeds
        choice[walkers] = choice_towards(mdp, internal, pred, walkers)[walkers]
    return Reach(values, bound, iterations, method, choice if want_policy else None)


def _improver(sweeper: Sweeper) -> Callable[[FloatArray], FloatArray]:
    """Sweeps of a policy's value towards the optimum, to choose the next policy from."""

    def improve(v: FloatArray) -> FloatArray:
        w = np.clip(v, 0.0, 1.0)
        for i in range(SWEEPS_BETWEEN_ROUNDS):
            sweeper.sweep(w, upper=False, backward=i % 2 == 1)
        return w

    return improve


def _slow(before: float, now: float, sweeps: int, precision: float) -> bool:
    """Would interval iteration, shrinking the gap as in the last ``sweeps``, need many more?"""
    if now <= 0.0 or before <= now:
        return True
    rate = (now / before) ** (1.0 / sweeps)
    remaining = math.log(2.0 * precision / now) / math.log(rate)
    return remaining > 4 * SWEEPS_BEFORE_POLICY_ITERATION


def _unchanged(old: tuple[Any, ...], new: tuple[Any, ...]) -> bool:
    """Whether a bounded iteration is stationary: every new iterate equals the old one."""
    return all(np.array_equal(a, b) for a, b in zip(new, old, strict=True))


def solve_reach_within(mdp: Mdp, target: BoolArray, k: int, *, want_policy: bool) -> Reach:
    """``max P[reach target within k steps]`` by backward induction, stopped when stationary.

    The sets of probability 0 (no path of at most ``k`` steps) and 1 (the
    strong attractor reached in at most ``k`` steps) are kept exactly
    alongside, so rounding cannot move a value onto or off 0 or 1. A step
    that changes none of the values and neither set leaves the next step the
    same inputs, so every later step would repeat it bit for bit: the loop
    stops there, with exactly the values of ``k`` steps, after at most
    ``min(k, s)`` steps for ``s`` the step at which the floats settle.
    ``policy_pair`` then lists the choices of the steps done; the last
    one holds for every step beyond.
    """
    P = mdp.matrix()
    V = target.astype(np.float64)
    reach, sure = target.copy(), target.copy()
    policies: list[dict[int, int]] = []
    steps = 0
    while steps < k:
        q = P @ V
        V_new = mdp.best_per_state(q, 0.0)
        if want_policy:
            best = V_new[mdp.ps]
            pick = np.flatnonzero((q >= best) & (best > 0) & ~target[mdp.ps])
            states, first = np.unique(mdp.ps[pick], return_index=True)
            policies.append(dict(zip(states.tolist(), pick[first].tolist(), strict=True)))
        reach_new = reach.copy()
        reach_new[mdp.ps[mdp.any_outcome(reach[mdp.dst])]] = True
        sure_new = sure.copy()
        sure_new[mdp.ps[mdp.all_outcomes(sure[mdp.dst])]] = True
        V_new = np.where(target, 1.0, V_new)
        steps += 1
        stationary = _unchanged((V, reach, sure), (V_new, reach_new, sure_new))
        V, reach, sure = V_new, reach_new, sure_new
        if stationary:
            break
    V = np.where(sure, 1.0, np.where(reach, np.clip(V, ABOVE_ZERO, BELOW_ONE), 0.0))
    bound = ROUNDING_ALLOWANCE if np.any(reach & ~sure) else 0.0
    return Reach(V, bound, steps, "finite-horizon", policies if want_policy else None)


def min_expected_time(
    mdp: Mdp, one: BoolArray, target: BoolArray, choice: IndexArray
) -> tuple[FloatArray, IndexArray, int, float]:
    """Policy iteration for the stochastic shortest path inside the probability-1 region.

    Returns the expected times of the region's non-target states, the final
    policy, the rounds, and an a-posteriori bound of the final evaluation:
    for ``σ``'s exact times ``t_σ = (I - P_σ)^{-1} 1`` and the residual ``r =
    1 + P_σ t - t`` of the float answer ``t``, ``t - t_σ = -(I - P_σ)^{-1} r``,
    so ``|t - t_σ| ≤ ‖r‖ t_σ ≤ ‖r‖ t / (1 - ‖r‖)``. The residual is computed
    from differences ``t_y - t_x`` (small where the times are close), plus a
    rounding allowance for that computation.
    """
    region = one & ~target
    rs = np.flatnonzero(region)
    local = np.full(mdp.n, -1, dtype=np.int64)
    local[rs] = np.arange(len(rs))
    allowed = mdp.all_outcomes(one[mdp.dst]) & region[mdp.ps]
    row = np.where(allowed, local[mdp.ps], 0)  # the region state of each allowed pair
    P = mdp.matrix()[:, rs].tocsr()  # pairs × region states; the targets cost nothing more
    identity = sp.identity(len(rs), format="csr")
    choice = choice.copy()
    iterations = 0
    while True:
        iterations += 1
        pairs = choice[rs]
        t = np.atleast_1d(spsolve((identity - P[pairs]).tocsc(), np.ones(len(rs))))
        q = np.where(allowed, 1.0 + P @ t, math.inf)
        best = mdp.best_per_state(q, math.inf, lowest=True)[rs]
        current = q[pairs]
        better = best < current - IMPROVEMENT_TOLERANCE * np.maximum(1.0, current)
        if not better.any():
            return t, choice, iterations, _time_bound(mdp, pairs, rs, local, t)
        # Switch each improving state to its first pair attaining the minimum.
        cand = np.flatnonzero(allowed & (q <= best[row]) & better[row])
        states, first = np.unique(mdp.ps[cand], return_index=True)
        choice[states] = cand[first]


def _time_bound(
    mdp: Mdp, pairs: IndexArray, rs: IndexArray, local: IndexArray, t: FloatArray
) -> float:
    """The bound of :func:`min_expected_time`'s answer ``t`` for the policy ``pairs``."""
    e = ranges(mdp.ptr[pairs], mdp.ptr[pairs + 1])
    owner = np.repeat(np.arange(len(pairs)), mdp.n_out[pairs])
    dst = local[mdp.dst[e]]
    t_dst = np.where(dst >= 0, t[np.maximum(dst, 0)], 0.0)  # 0 at the targets
    p = mdp.probabilities[e]
    diff = p * (t_dst - t[owner])
    residual = 1.0 + np.bincount(owner, weights=diff, minlength=len(pairs))
    # The probabilities' own rounded sum, and the rounding of the differences,
    # products and sums above (a few units in the last place of each term).
    defect = 1.0 - np.bincount(owner, weights=p, minlength=len(pairs))
    size = np.bincount(owner, weights=np.abs(diff), minlength=len(pairs))
    k = mdp.n_out[pairs] + 3
    rho = np.abs(residual) + np.abs(defect) * t + 2 * UNIT_ROUNDOFF * k * (1.0 + size + t)
    worst = float(rho.max(initial=0.0))
    if worst >= 1.0:
        return math.inf
    return max(worst * float(t.max(initial=0.0)) / (1.0 - worst), ROUNDING_ALLOWANCE)


def batched_within(sub: Mdp, targets: IndexArray, k: int) -> FloatArray:
    """``max P[reach {t_j} within k]`` for every state and every target ``t_j`` at once.

    The backward induction of :func:`solve_reach_within` on a matrix of
    right-hand sides, one column per target, with the exact 0 and 1 sets
    carried alongside as matrices too, stopped as it is when a step changes
    nothing (the later steps would repeat it exactly).
    """
    P = sub.matrix()
    hits = P.copy()
    hits.data[:] = 1.0
    out_degree = np.diff(sub.ptr).astype(np.float64)[:, None]
    columns = np.arange(len(targets))
    is_target = np.zeros((sub.n, len(targets)), dtype=bool)
    is_target[targets, columns] = True
    V = is_target.astype(np.float64)
    reach, sure = is_target.copy(), is_target.copy()

    def best(q: Any, reduce: Any, fill: Any) -> Any:
        out = np.full((sub.n, len(targets)), fill)
        if sub.n_pairs:
            out[sub.group_state] = reduce.reduceat(q, sub.group_starts, axis=0)
        return out

    for _ in range(k):
        V_new = np.where(is_target, 1.0, best(P @ V, np.maximum, 0.0))
        reach_new = reach | best((hits @ reach.astype(np.float64)) > 0, np.logical_or, False)
        sure_new = sure | best((hits @ sure.astype(np.float64)) == out_degree, np.logical_or, False)
        stationary = _unchanged((V, reach, sure), (V_new, reach_new, sure_new))
        V, reach, sure = V_new, reach_new, sure_new
        if stationary:
            break
    clipped = np.clip(V, ABOVE_ZERO, BELOW_ONE)
    return np.where(sure, 1.0, np.where(reach, clipped, 0.0))
