"""The questions of probabilistic reversibility: the chance of getting back, and when (SPEC §10).

The public functions of :mod:`reversibility.probability`:

* :func:`probability_regions` — where the best chance is exactly 0 or 1;
* :func:`return_probability` — ``max`` over policies of ``P[reach targets]``
  (within ``k`` steps when ``within=k``);
* :func:`expected_return_time` — ``min`` over policies of the expected number
  of steps to the targets (``math.inf`` where the probability is below 1);
* :func:`reversibility_probability` — per enabled pair ``(s, a)``, the
  probability of getting back to ``s`` after ``a``;
* :func:`pair_return_probability` — one pair of it, over the part of the
  world the pair reaches.

Each checks the world's probabilities once (``probability._arrays.checked_mdp``),
fixes the exact regions by graph fixpoints (``probability._fixpoints``)
and leaves the rest to the sound solvers (``probability._solvers``).
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Iterator, Mapping
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

import lts
from lts._validate import require_hashable, require_state
from lts.compiled import CompiledLTS
from reversibility._kernels import check_targets, compiled, ranges, scc_labels, state_mask
from reversibility.definition import check_budget, check_length, check_precision
from reversibility.errors import OptionError, check_option
from reversibility.probability._arrays import Mdp, checked_mdp
from reversibility.probability._fixpoints import (
    choice_towards,
    reach_region,
    strong_cyclic,
)
from reversibility.probability._solvers import (
    ABOVE_ZERO,
    BELOW_ONE,
    ROUNDING_ALLOWANCE,
    batched_within,
    min_expected_time,
    solve_reach,
    solve_reach_within,
)
from reversibility.probability.results import PairProbabilities, Regions, StateValues
from reversibility.views import StateMapping

__all__ = [
    "DEFAULT_MAX_ITERATIONS",
    "DEFAULT_PRECISION",
    "METHODS",
    "expected_return_time",
    "pair_return_probability",
    "probability_regions",
    "return_probability",
    "reversibility_probability",
]

FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.int64]

#: The numeric methods of :func:`return_probability`.
METHODS = ("auto", "interval")
#: Targets solved together (one column each) by the bounded all-pairs question.
BATCH_COLUMNS = 256
#: The default absolute precision of the numeric answers (half the final gap
#: between the lower and the upper iterate).
DEFAULT_PRECISION = 1e-9
#: The iteration budget of interval iteration before it gives up (and says so).
DEFAULT_MAX_ITERATIONS = 1_000_000


def _check_precision(precision: Any) -> float:
    """``check_precision``, and refuse a precision the rounding allowance alone exceeds."""
    eps = check_precision(precision)
    if eps <= ROUNDING_ALLOWANCE:
        raise OptionError(
            f"precision={precision!r} can never be met: every numeric bound carries a rounding "
            f"allowance of {ROUNDING_ALLOWANCE:g}, so the precision must be greater than "
            f"{ROUNDING_ALLOWANCE:g}"
        )
    return eps


class _HorizonPolicy(Mapping[tuple[int, Hashable], Hashable]):
    """``(steps_left, state) -> action`` for a bounded horizon, read-only.

    ``steps[i]`` is the choice with ``i + 1`` steps to go; backward induction
    stopped at a stationary step, so the last entry holds for every number of
    steps up to ``k`` beyond it (nothing is stored per step).
    """

    def __init__(self, steps: list[dict[Hashable, Hashable]], k: int) -> None:
        self._steps = steps
        self._k = k

    def _step(self, left: Any) -> dict[Hashable, Hashable]:
        if (
            isinstance(left, bool)
            or not isinstance(left, int | np.integer)
            or not 1 <= left <= self._k
        ):
            raise KeyError(left)
        return self._steps[min(int(left), len(self._steps)) - 1]

    def __getitem__(self, key: tuple[int, Hashable]) -> Hashable:
        if not isinstance(key, tuple) or len(key) != 2:
            raise KeyError(key)
        return self._step(key[0])[key[1]]

    def __iter__(self) -> Iterator[tuple[int, Hashable]]:
        for left in range(1, self._k + 1):
            for x in self._steps[min(left, len(self._steps)) - 1]:
                yield left, x

    def __len__(self) -> int:
        if not self._steps:
            return 0
        done = sum(len(step) for step in self._steps)
        return done + (self._k - len(self._steps)) * len(self._steps[-1])

    def __repr__(self) -> str:
        return f"<policy over {self._k} steps: {len(self)} choices>"


def _policy_labels(C: CompiledLTS, choice: Any) -> StateMapping:
    """``state -> action`` where ``choice`` names a pair (a read-only mapping)."""
    pa = C.pairs()[1]
    idx = np.flatnonzero(choice >= 0)
    return StateMapping(C.states, pa[choice[idx]], where=idx, labels=C.actions)


def probability_regions(G: nx.MultiDiGraph | CompiledLTS, targets: Iterable[Hashable]) -> Regions:
    """The qualitative part of :func:`return_probability`: probability 0 and 1, exactly.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        An MDP (see :func:`return_probability`; the probabilities are
        checked, though only the graph matters here).
    targets : collection of states
        Where to go.

    Returns
    -------
    Regions
        ``zero``: no policy reaches the targets (the complement of ``EF``);
        ``one``: some policy reaches them with probability 1 (the
        strong-cyclic region, ``prob1E``).

    Notes
    -----
    Graph fixpoints only: one backward breadth-first search for ``zero``,
    ``k`` of them for ``one`` (the outer iterations of the greatest
    fixpoint), each ``O(n + m)`` in scipy's compiled search.

    Examples
    --------
    >>> import lts
    >>> G = lts.from_transitions([])
    >>> _ = G.add_edge(0, 1, key="a", prob=0.5)
    >>> _ = G.add_edge(0, 2, key="a", prob=0.5)
    >>> _ = G.add_edge(1, 1, key="b", prob=1.0)
    >>> r = probability_regions(G, {1})
    >>> r.zero.tolist(), r.one.tolist()
    ([False, False, True], [False, True, False])
    """
    C = compiled(G)
    mdp = checked_mdp(C)
    target = state_mask(C, check_targets(C, targets))
    positive = reach_region(mdp, target)
    return Regions(zero=~positive, one=strong_cyclic(mdp, target, positive)[0])


def return_probability(
    G: nx.MultiDiGraph | CompiledLTS,
    targets: Iterable[Hashable],
    *,
    within: int | None = None,
    precision: float = DEFAULT_PRECISION,
    policy: bool = False,
    method: str = "auto",
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
) -> StateValues:
    """The best probability of reaching ``targets``, from every state.

    ``max`` over policies of ``P[reach targets]`` (a target counts as
    reached at once), or of ``P[reach targets within k steps]`` with
    ``within=k``.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        An MDP: every transition carries ``prob``, and every pair's
        probabilities sum to 1 (within ``1e-9``).
    targets : collection of states
        Where to go (``{s}`` for one state ``s``).
    within : int, optional
        A bound on the number of steps; answered exactly by ``within``
        steps of backward induction.
    precision : float
        The absolute precision asked of the numeric states (default
        ``1e-9``); the achieved bound is ``result.bound ≤ precision``.
    policy : bool
        Also return a policy (``result.policy``): from a state of
        probability 1, the strong-cyclic choice (it returns with probability
        1); elsewhere a choice whose value is at least the lower iterate, so
        it achieves the reported value within ``2 · bound``.
    method : {"auto", "interval"}
        ``"auto"``: interval iteration, switching to certified policy
        iteration when the gap shrinks too slowly (see Notes);
        ``"interval"``: interval iteration only.
    max_iterations : int
        The sweep budget of interval iteration; past it a
        :class:`~reversibility.errors.ConvergenceError` says which bound was
        reached, rather than an unsound answer.

    Returns
    -------
    StateValues
        A mapping ``state -> probability`` with ``array`` (by state
        index), ``bound``, ``method``, ``iterations`` and ``policy``.

    Raises
    ------
    ProbabilityError
        A transition without ``prob``, a probability outside ``(0, 1]``, or
        a pair whose probabilities do not sum to 1; the message names the pair.
    LtsError
        A target that is not a state, or a single state as ``targets``.
    ConvergenceError
        The precision was not reached within ``max_iterations`` sweeps.

    See Also
    --------
    expected_return_time : how long the return takes.
    reversibility_probability : the probability of undoing each pair.
    return_strategy : the qualitative question (weak, strong, strong-cyclic).

    Notes
    -----
    *Qualitative sets, exact.* ``P = 0`` off ``EF targets`` (one backward
    breadth-first search); ``P = 1`` exactly on the strong-cyclic region
    (``prob1E``: a greatest fixpoint of backward searches,
    ``O(k (n + m))``). No number is compared with a threshold.

    *The rest, with a proven bound: interval iteration.* On the remaining
    states ``Q`` the answer is the least fixpoint ``v*`` of the Bellman
    operator ``F(v)(x) = max_a Σ_y P(y | x, a) v(y)`` (with ``v = 1`` on the
    probability-1 states, ``0`` on the probability-0 ones). Its maximal end
    components inside ``Q`` are collapsed and their internal pairs removed
    (staying in one forever reaches nothing, so an optimal policy need not
    use them; ``v*`` is constant on each), and self-loops are divided out.
    The collapsed MDP has no end component inside ``Q``, so every policy
    leaves ``Q`` with probability 1 and ``F`` has a *unique* fixpoint (Baier
    et al. 2017, Lemma 3). Iterate ``L_{i+1} = F(L_i)`` from ``L_0 = 0`` and
    ``U_{i+1} = F(U_i)`` from ``U_0 = 1``. ``F`` is monotone, ``L_0 ≤ v* ≤
    U_0`` and ``F(v*) = v*``, so by induction ``L_i ≤ v* ≤ U_i`` for every
    ``i``; both converge to the unique fixpoint. Stopping when
    ``max(U - L) ≤ 2 · precision`` and answering ``(L + U) / 2`` is
    therefore within ``max(U - L) / 2 = result.bound ≤ precision`` of the
    truth in exact arithmetic. The sweeps are Gauss–Seidel sweeps where the
    compiled pass is built (each state updated from the values already
    updated in the same sweep, alternately forwards and backwards): raising
    a post-fixpoint ``L ≤ F(L)`` at one state to at most ``F(L)`` there
    keeps it a post-fixpoint, so ``L ≤ v*`` still (and dually for ``U``);
    each update is rounded with a margin that keeps these inequalities
    exact for the probabilities as given. Numpy's Jacobi sweeps, without
    the compiled pass, round convex combinations of values in ``[0, 1]``
    (about ``1e-16`` each); the reported bound adds an allowance of
    ``1e-14`` in both cases, far below the default precision.

    A sweep costs ``O(m)``. The number of sweeps grows with how long a
    policy may stay inside ``Q`` (not with self-loops, which are divided
    out); value iteration stopped when successive iterates are close is
    unsound exactly on such worlds, while here a slow world costs time,
    never accuracy.

    *Certified policy iteration, for slow worlds* (``method="auto"``).
    If after 100 sweeps the gap's rate predicts more than 400 further
    sweeps, policy iteration runs on the collapsed MDP from the policy
    greedy for ``L`` (after 300 more Gauss–Seidel sweeps of ``L`` on
    collapsed MDPs of more than 5 000 nodes, and with 30 sweeps of each
    policy's value choosing the next policy), each policy ``σ`` evaluated
    by an exact sparse LU solve (:func:`scipy.sparse.linalg.splu`), until
    no row gains more than ``1e-12``. Its answer ``v`` is then bounded a posteriori. Let
    ``res_a = r_a + P_a v - v`` (the residual of row ``a``), ``ρ = max(res,
    0)`` (plus ``1e-15`` for its rounding), and ``W ≥ 1`` the expected stay
    in ``Q`` under a policy (first ``σ``'s own, from the same factors), with
    ``slack_a = 1 + P_a W - W``. For ``λ ≥ 1`` with ``res_a ≤ ρ λ (1 -
    slack_a)`` on every row (rows with ``slack_a ≥ 1`` need ``res_a < 0``;
    when no ``λ`` fits, ``W`` is improved towards longer stays and tried
    again), ``U = v + ρ λ W`` has ``F(U) ≤ U`` row by row, so ``U ≥ v*``:
    the least fixpoint lies below every pre-fixpoint (Knaster–Tarski). And
    ``(I - P_σ)(v - v_σ) = -res_σ`` with ``(I - P_σ) W ≥ (1 - s) 1`` for
    ``s`` the largest slack on ``σ``'s rows gives ``v_σ ≥ v - max|res_σ| W /
    (1 - s)``, while ``v_σ ≤ v*``. The reported bound is the larger of the
    two terms' maxima; if it exceeds the precision, interval iteration goes
    on instead. Each round is one sparse factorisation: cheap on worlds of
    local structure (grids, maps), where slow mixing happens; interval
    iteration rarely needs it on expanders, where factors would fill in.
    ``within=k`` costs ``O(k · m)``.

    References
    ----------
    C. Baier, J. Klein, L. Leuschner, D. Parker, S. Wunderlich, "Ensuring
    the reliability of your model checker: interval iteration for Markov
    decision processes", CAV 2017. S. Haddad, B. Monmege, "Reachability in
    MDPs: refining convergence of value iteration", RP 2014. L. de Alfaro,
    "Formal verification of probabilistic systems", PhD thesis, Stanford 1997.

    Examples
    --------
    A slippery step: ``"try"`` reaches the goal with probability 1/2 and
    falls otherwise; ``"wait"`` stays. The best chance is 1/2, found exactly
    to the bound:

    >>> import lts, reversibility as rv
    >>> G = lts.from_transitions([])
    >>> G.add_edge("start", "goal", key="try", prob=0.5)
    'try'
    >>> G.add_edge("start", "hole", key="try", prob=0.5)
    'try'
    >>> G.add_edge("start", "start", key="wait", prob=1.0)
    'wait'
    >>> r = rv.return_probability(G, {"goal"}, policy=True)
    >>> round(r["start"], 12), r["goal"], r["hole"], r.bound <= 1e-9, r.policy
    (0.5, 1.0, 0.0, True, {'start': 'try'})
    >>> rv.return_probability(G, {"goal"}, within=0)["start"]
    0.0
    """
    C = compiled(G)
    mdp = checked_mdp(C)
    target = state_mask(C, check_targets(C, targets))
    k = check_length("within", within, required=False)
    eps = _check_precision(precision)
    budget = check_budget(max_iterations, name="max_iterations")
    use_pi = check_option("method", method, METHODS) == "auto"
    if k is not None:
        res = solve_reach_within(mdp, target, k, want_policy=policy)
        pol: Any = None
        if policy:
            pa = C.pairs()[1]
            steps = [
                {C.states[x]: C.actions[int(pa[p])] for x, p in step.items()}
                for step in res.policy_pair
            ]
            pol = _HorizonPolicy(steps, k)
        return StateValues(res.values, C.states, res.bound, res.method, res.iterations, pol)
    res = solve_reach(
        mdp,
        target,
        precision=eps,
        max_iterations=budget,
        want_policy=policy,
        policy_iteration=use_pi,
    )
    pol = _policy_labels(C, res.policy_pair) if policy and res.policy_pair is not None else None
    return StateValues(res.values, C.states, res.bound, res.method, res.iterations, pol)


def expected_return_time(
    G: nx.MultiDiGraph | CompiledLTS,
    targets: Iterable[Hashable],
    *,
    policy: bool = False,
) -> StateValues:
    """The least expected number of steps to ``targets``, from every state.

    ``min`` over the policies that reach ``targets`` with probability 1 of
    ``E[steps]``; ``0`` on the targets, ``math.inf`` where
    :func:`return_probability` is below 1.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        An MDP (see :func:`return_probability`).
    targets : collection of states
        Where to go.
    policy : bool
        Also return an optimal policy (``result.policy``).

    Returns
    -------
    StateValues
        A mapping ``state -> expected steps`` (see :class:`StateValues`).

    Raises
    ------
    ProbabilityError, LtsError
        As for :func:`return_probability`.

    See Also
    --------
    return_probability : the probability of getting there.
    shortest_reversal : the best case, a shortest sequence back.

    Notes
    -----
    The region is the strong-cyclic one (probability 1, exact by the
    fixpoint), and only pairs whose outcomes all stay in it are allowed:
    any other pair risks never arriving, an infinite expectation. There,
    with a proper policy to start from (the strong-cyclic one), *policy
    iteration* with an exact sparse LU solve
    (:func:`scipy.sparse.linalg.spsolve`) of ``(I - P_σ) t = 1`` per policy
    stays proper and strictly improves until no pair gains more than
    ``1e-12`` relative to the value (Bertsekas & Tsitsiklis, stochastic
    shortest paths). The answer is then optimal up to that tolerance times
    the expected time and to the rounding of the solve. Each round is one
    sparse factorisation: cheap on worlds of local structure (grids, maps),
    costly on large random expanders where the factors fill in. On a
    deterministic world the answer is the breadth-first distance.

    Examples
    --------
    The slippery corridor: ``"go"`` advances with probability 1/2 and stays
    otherwise, so each step takes two tries on average:

    >>> import lts, reversibility as rv
    >>> G = lts.from_transitions([])
    >>> for x in range(2):
    ...     _ = G.add_edge(x, x + 1, key="go", prob=0.5)
    ...     _ = G.add_edge(x, x, key="go", prob=0.5)
    >>> t = rv.expected_return_time(G, {2})
    >>> [round(t[x], 9) for x in range(3)]
    [4.0, 2.0, 0.0]
    >>> rv.expected_return_time(G, {0})[2]
    inf
    """
    C = compiled(G)
    mdp = checked_mdp(C)
    target = state_mask(C, check_targets(C, targets))
    positive = reach_region(mdp, target)
    one, usable, pred = strong_cyclic(mdp, target, positive)
    choice = choice_towards(mdp, usable, pred, one & ~target)
    values = np.where(target, 0.0, np.where(one, 0.0, math.inf))
    region = np.flatnonzero(one & ~target)
    iterations, bound = 0, 0.0
    if len(region):
        values[region], choice, iterations, bound = min_expected_time(mdp, one, target, choice)
    pol = _policy_labels(C, np.where(one & ~target, choice, -1)) if policy else None
    method = "policy-iteration" if len(region) else "fixpoint"
    return StateValues(values, C.states, bound, method, iterations, pol)


def reversibility_probability(
    G: nx.MultiDiGraph | CompiledLTS,
    *,
    within: int | None = None,
    precision: float = DEFAULT_PRECISION,
    method: str = "auto",
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
) -> PairProbabilities:
    """The probability of getting back after each enabled pair.

    For ``(s, a)``: ``Σ_t P(t | s, a) · P_t[reach s]`` with the best return
    policy (``t = s`` counts as returned at once); with ``within=k``, a
    return of at most ``k`` steps.

    Parameters
    ----------
    G : networkx.MultiDiGraph or lts.CompiledLTS
        An MDP (see :func:`return_probability`).
    within : int, optional
        A bound on the length of the return.
    precision, method, max_iterations
        As for :func:`return_probability`.

    Returns
    -------
    PairProbabilities
        A mapping ``(s, a) -> probability``, with ``array`` aligned with
        ``lts.compile(G).pairs()`` (or ``G.pairs()`` for a compiled world)
        and the achieved ``bound``.

    Raises
    ------
    ProbabilityError
        As for :func:`return_probability`.

    See Also
    --------
    return_probability : one set of targets, every state.
    classify : ``reverses="strategies", hold="strong-cyclic"`` is the
        probability-1 question.

    Notes
    -----
    The value is exactly ``1.0`` iff every outcome is in the strong-cyclic
    region of ``{s}`` — iff ``classify(G, reverses="strategies",
    hold="strong-cyclic", pair="strong")[s, a]`` (SPEC §10) — and exactly
    ``0.0`` iff no outcome can reach ``s`` (not weakly returnable); every
    other value lies strictly between.

    A return to ``s`` never leaves ``s``'s strongly connected component
    ``K`` (it ends in ``s``, which reaches every state on the way), so each
    source is solved on ``K``'s sub-MDP alone, the transitions leaving
    ``K`` counting as failures. Sources whose pairs stay at ``s`` or leave
    ``K`` need no solve. The cost is ``Σ_K |K_s| · c(K)``, where ``|K_s|``
    counts the sources of ``K`` with an outcome elsewhere in ``K`` and
    ``c(K)`` is one :func:`return_probability` on ``K``: linear for worlds
    of small components, quadratic in the size of one big component. (The
    unbounded questions differ per source in their qualitative sets and end
    components, so each is its own solve.) With ``within=k`` the sources
    of a component are solved together, one right-hand side per source in
    blocks of 256: ``k`` sparse-times-dense products, ``O(k · m_K · |K_s|)``
    arithmetic in few vectorised steps.

    Examples
    --------
    Stepping to the edge slips into the hole with probability 1/4; walking
    back is undone only by stepping again, with the same risk:

    >>> import lts, reversibility as rv
    >>> G = lts.from_transitions([])
    >>> _ = G.add_edge("safe", "edge", key="step", prob=0.75)
    >>> _ = G.add_edge("safe", "hole", key="step", prob=0.25)
    >>> _ = G.add_edge("edge", "safe", key="back", prob=1.0)
    >>> p = rv.reversibility_probability(G)
    >>> p["safe", "step"], p["edge", "back"]
    (0.75, 0.75)
    """
    C = compiled(G)
    mdp = checked_mdp(C)
    k = check_length("within", within, required=False)
    eps = _check_precision(precision)
    budget = check_budget(max_iterations, name="max_iterations")
    use_pi = check_option("method", method, METHODS) == "auto"
    values = np.zeros(mdp.n_pairs)
    if mdp.n_pairs == 0:
        return PairProbabilities(C, values)
    comp = scc_labels(C).astype(np.int64)
    home = mdp.dst == mdp.src
    inside = (comp[mdp.dst] == comp[mdp.src]) & ~home
    # Pairs with no outcome elsewhere in the component: returned at once or never.
    some_home = mdp.any_outcome(home)
    values[some_home] = np.clip(
        mdp.per_pair_sum(np.where(home, mdp.probabilities, 0.0))[some_home], ABOVE_ZERO, BELOW_ONE
    )
    values[mdp.all_outcomes(home)] = 1.0
    bound = 0.0
    needs = mdp.any_outcome(inside)
    sources = np.unique(mdp.ps[needs])
    by_comp = np.argsort(comp, kind="stable")
    comp_sorted = comp[by_comp]
    method = "fixpoint" if k is None else "finite-horizon"
    for c in np.unique(comp[sources]).tolist():
        lo, hi = np.searchsorted(comp_sorted, [c, c + 1])
        members = by_comp[lo:hi]
        sub, local = _sub_mdp(mdp, comp, c, members)
        here = sources[comp[sources] == c]
        if k is not None:
            # Bounded returns: every source of the component at once, one
            # column per target (in blocks, to bound the memory).
            for lo_b in range(0, len(here), BATCH_COLUMNS):
                block = here[lo_b : lo_b + BATCH_COLUMNS]
                back = batched_within(sub, local[block], k)
                if np.any((back > 0.0) & (back < 1.0)):
                    bound = ROUNDING_ALLOWANCE
                for j, s in enumerate(block.tolist()):
                    _pairs_of_source(mdp, values, s, comp, local, back[:, j])
            continue
        for s in here.tolist():
            target = np.zeros(sub.n, dtype=bool)
            target[local[s]] = True
            res = solve_reach(
                sub,
                target,
                precision=eps,
                max_iterations=budget,
                want_policy=False,
                policy_iteration=use_pi,
            )
            if res.method != "fixpoint":
                method = res.method
            bound = max(bound, res.bound)
            _pairs_of_source(mdp, values, s, comp, local, res.values)
    return PairProbabilities(C, values, bound, method)


def pair_return_probability(
    G: nx.MultiDiGraph | CompiledLTS,
    s: Hashable,
    a: Hashable,
    *,
    precision: float = DEFAULT_PRECISION,
) -> float:
    """The probability of getting back to ``s`` after ``a`` there: one pair of
    :func:`reversibility_probability`, computed locally.

    Parameters
    ----------
    G : networkx.MultiDiGraph or CompiledLTS
        The world; its edges carry ``prob``.
    s, a : hashable
        The pair. An action not enabled at ``s`` gives ``0.0`` (nothing to
        undo, as :func:`~reversibility.is_reversible` says ``False``).
    precision : float
        The absolute error allowed, as for :func:`return_probability`.

    Returns
    -------
    float
        ``Σ_t P(t | s, a) · P_t[reach s]`` with the best return policy;
        exactly ``1.0`` when every outcome returns almost surely and exactly
        ``0.0`` when none can return (both decided by graph fixpoints).

    Raises
    ------
    LtsError
        If ``s`` is not a state of ``G``.
    ProbabilityError
        On a missing ``prob`` or probabilities that do not sum to 1.

    See Also
    --------
    reversibility_probability : Every pair at once.
    return_probability : From every state to a set of targets.

    Notes
    -----
    For a graph only the part reachable from ``s`` is compiled, ``O(n_s +
    m_s)`` plus one :func:`return_probability` solve on it.

    Examples
    --------
    >>> import lts
    >>> G = lts.from_transitions([(0, "go", 1), (1, "back", 0), (0, "jump", 2), (0, "jump", 0)])
    >>> for u, v, k, d in G.edges(keys=True, data=True):
    ...     d["prob"] = 0.5 if k == "jump" else 1.0
    >>> pair_return_probability(G, 0, "go"), pair_return_probability(G, 0, "jump")
    (1.0, 0.5)
    """
    require_hashable(s, "state")
    require_hashable(a, "action")
    if isinstance(G, CompiledLTS):
        C = G
    else:
        require_state(lts.check_world(G), s)
        reach = nx.descendants(G, s) | {s}
        C = lts.compile(G if len(reach) == G.number_of_nodes() else G.subgraph(reach).copy())
    i = C.state_index(s)
    try:
        j = C.action_index(a)
    except lts.LtsError:
        return 0.0
    lo, hi = int(C.out_ptr[i]), int(C.out_ptr[i + 1])
    here = np.flatnonzero(C.act[lo:hi] == j) + lo
    if len(here) == 0:
        return 0.0
    eps = _check_precision(precision)
    back = return_probability(C, {s}, precision=eps).array
    ts = C.dst[here]
    r = back[ts]
    r[ts == i] = 1.0
    if np.all(r == 1.0):
        return 1.0
    if not np.any(r > 0.0):
        return 0.0
    prob = np.asarray(C.prob, dtype=np.float64)  # return_probability checked it
    return min(max(float(np.dot(prob[here], r)), ABOVE_ZERO), BELOW_ONE)


def _sub_mdp(mdp: Mdp, comp: IndexArray, c: int, members: IndexArray) -> tuple[Mdp, IndexArray]:
    """The MDP of one component; transitions leaving it go to a sink of value 0."""
    local = np.full(mdp.n, len(members), dtype=np.int64)  # the sink is the last local state
    local[members] = np.arange(len(members))
    pairs = np.flatnonzero(comp[mdp.ps] == c)
    lens = mdp.ptr[pairs + 1] - mdp.ptr[pairs]
    edges = ranges(mdp.ptr[pairs], mdp.ptr[pairs + 1])
    ptr = np.zeros(len(pairs) + 1, dtype=np.int64)
    np.cumsum(lens, out=ptr[1:])
    sub = Mdp(
        len(members) + 1, local[mdp.ps[pairs]], ptr, local[mdp.dst[edges]], mdp.probabilities[edges]
    )
    return sub, local


def _pairs_of_source(
    mdp: Mdp,
    values: FloatArray,
    s: int,
    comp: IndexArray,
    local: IndexArray,
    back: FloatArray,
) -> None:
    """Fill in the pairs of ``s`` from ``back[local t] = P_t[reach s]``."""
    lo_p, hi_p = np.searchsorted(mdp.ps, [s, s + 1])
    for p in range(int(lo_p), int(hi_p)):
        lo, hi = int(mdp.ptr[p]), int(mdp.ptr[p + 1])
        ts = mdp.dst[lo:hi]
        r = np.where(comp[ts] == comp[s], back[local[ts]], 0.0)
        r[ts == s] = 1.0
        if np.all(r == 1.0):
            values[p] = 1.0
        elif not np.any(r > 0.0):
            values[p] = 0.0
        else:
            values[p] = min(max(float(np.dot(mdp.probabilities[lo:hi], r)), ABOVE_ZERO), BELOW_ONE)
