"""Tests for probabilistic reversibility (reversibility.probability, SPEC §10).

The references here are independent of the module: exact rational policy
iteration (``fractions``) for the probabilities and the expected times, plain
Python fixpoints for the qualitative sets, networkx for distances.
"""

from __future__ import annotations

import math
from collections import defaultdict
from fractions import Fraction

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.strategies import worlds
from reversibility.errors import ConvergenceError, OptionError, ProbabilityError
from reversibility.probability.hard_worlds import hard_world
from tests.support import require

# --------------------------------------------------------------------------- exact references


def exact_mdp(G, floats=False):
    """``{(s, a): [(t, Fraction)]}`` with the float probabilities read as small fractions.

    ``floats=True`` reads each float exactly instead (for worlds whose
    probabilities are dyadic, such as ``hard_world``'s).
    """
    pairs = defaultdict(list)
    for s, t, a, d in G.edges(keys=True, data=True):
        p = Fraction(d["prob"])
        pairs[s, a].append((t, p if floats else p.limit_denominator(10**6)))
    return dict(pairs)


def solve_exact(A, b):
    """Gaussian elimination over the rationals: ``A x = b`` (A as a dict of sparse rows)."""
    keys = list(b)
    rows = {i: (dict(A[i]), b[i]) for i in keys}
    done = {}
    for k in keys:
        pivot = next(i for i in rows if rows[i][0].get(k, 0) != 0)
        row, rhs = rows.pop(pivot)
        piv = row[k]
        row = {j: v / piv for j, v in row.items() if v}
        rhs = rhs / piv
        for i, (r, c) in rows.items():
            f = r.get(k, 0)
            if f:
                for j, v in row.items():
                    r[j] = r.get(j, 0) - f * v
                rows[i] = (r, c - f * rhs)
        done[k] = (row, rhs)
    x = {}
    for k in reversed(keys):
        row, rhs = done[k]
        x[k] = rhs - sum(v * x[j] for j, v in row.items() if j != k and v)
    return x


def exact_reach(G, targets, floats=False):
    """``max P[reach targets]`` by exact policy iteration with strict improvement."""
    mdp = exact_mdp(G, floats)
    actions = defaultdict(list)
    for s, a in mdp:
        actions[s].append(a)
    R = G.reverse(copy=False)
    dist = {}
    for t in targets:
        for x, d in nx.single_source_shortest_path_length(R, t).items():
            dist[x] = min(d, dist.get(x, d))
    maybe = [x for x in G if x in dist and x not in targets]

    def q(x, a, v):
        return sum(p * (1 if t in targets else v.get(t, 0)) for t, p in mdp[x, a])

    # An initial policy moving one step closer keeps every chain leaving `maybe`.
    policy = {
        x: next(a for a in actions[x] if any(dist.get(t, math.inf) < dist[x] for t, _ in mdp[x, a]))
        for x in maybe
    }
    while True:
        A = {x: {x: Fraction(1)} for x in maybe}
        b = {x: Fraction(0) for x in maybe}
        for x in maybe:
            for t, p in mdp[x, policy[x]]:
                if t in targets:
                    b[x] += p
                elif t in dist:
                    A[x][t] = A[x].get(t, 0) - p
        v = solve_exact(A, b) if maybe else {}
        changed = False
        for x in maybe:
            best = max(actions[x], key=lambda a, x=x: q(x, a, v))
            if q(x, best, v) > v[x]:
                policy[x], changed = best, True
        if not changed:
            out = {x: Fraction(0) for x in G}
            out.update(v)
            out.update({t: Fraction(1) for t in targets})
            return out


def probability_one_region(G, targets):
    """The strong-cyclic region by the textbook fixpoint over Python sets."""
    W = set(G)
    while True:
        S = set(targets)
        grew = True
        while grew:
            grew = False
            for x in G:
                if x in S:
                    continue
                for a in lts.enabled(G, x):
                    post = lts.post(G, x, a)
                    if post <= W and post & S:
                        S.add(x)
                        grew = True
                        break
        if S == W:
            return W
        W = S


def with_probabilities(G, data):
    """Give every pair of ``G`` random positive probabilities summing to 1."""
    for s in G:
        for a in lts.enabled(G, s):
            outs = sorted(lts.post(G, s, a), key=repr)
            w = data.draw(st.lists(st.integers(1, 4), min_size=len(outs), max_size=len(outs)))
            for t, wi in zip(outs, w, strict=True):
                G[s][t][a]["prob"] = wi / sum(w)
    return G


def C_matrix(C):
    """The ``pairs × states`` matrix of a compiled world's probabilities."""
    import scipy.sparse as sp

    ps, _, ptr = C.pairs()
    return sp.csr_matrix((C.prob, C.dst, ptr), shape=(len(ps), C.n_states))


def mdp_from(edges):
    G = lts.from_transitions([])
    for s, a, t, p in edges:
        G.add_edge(s, t, key=a, prob=p)
    return G


# --------------------------------------------------------------------------- gymnasium worlds


def gym():
    """Gymnasium (a test extra), or skip the test that needs it."""
    return require("gymnasium", reason="gymnasium is a test extra")


TOY_TEXT = [
    ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True}),
    ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}),
    ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}),
    ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}),
    ("CliffWalking-v1", {}),
]


def toy(env_id, **kwargs):
    return lts.from_gymnasium(gym().make(env_id, **kwargs))


def random_lake(size, seed, slippery=True):
    gymnasium = gym()
    from gymnasium.envs.toy_text.frozen_lake import generate_random_map

    desc = generate_random_map(size=size, p=0.8, seed=seed)
    return lts.from_gymnasium(gymnasium.make("FrozenLake-v1", desc=desc, is_slippery=slippery))


class TestReturnProbabilityExact:
    @pytest.mark.parametrize(("env_id", "kwargs"), TOY_TEXT)
    def test_toy_text_equals_the_exact_rational_answer(self, env_id, kwargs):
        G = toy(env_id, **kwargs)
        goals = {max(G.nodes)}  # FrozenLake's goal, CliffWalking's last cell
        for targets in ({0}, goals):
            r = rv.return_probability(G, targets)
            exact = exact_reach(G, targets)
            assert r.bound <= 1e-9
            for x in G:
                assert abs(r[x] - float(exact[x])) <= 1e-9, (x, r[x], exact[x])
                # 0 and 1 are exact, never rounded onto
                assert (r[x] == 1.0) == (exact[x] == 1)
                assert (r[x] == 0.0) == (exact[x] == 0)

    def test_taxi_is_qualitative_and_matches_reachability(self):
        G = toy("Taxi-v4")
        start = min(G.graph["initial_distribution"])
        r = rv.return_probability(G, {start})
        R = G.reverse(copy=False)
        back = nx.descendants(R, start) | {start}
        assert r.method == "fixpoint" and r.bound == 0.0
        assert {x for x in G if r[x] == 1.0} == back
        assert {x for x in G if r[x] == 0.0} == set(G) - back

    @pytest.mark.parametrize("seed", range(4))
    @pytest.mark.parametrize("size", [4, 6])
    def test_random_maps_equal_the_exact_rational_answer(self, size, seed):
        G = random_lake(size, seed)
        for targets in ({0}, {size * size - 1}):
            r = rv.return_probability(G, targets)
            exact = exact_reach(G, targets)
            assert max(abs(r[x] - float(exact[x])) for x in G) <= 1e-9

    def test_compiled_and_graph_agree(self):
        G = toy("FrozenLake-v1", map_name="4x4", is_slippery=True)
        C = lts.compile(G)
        a, b = rv.return_probability(G, {15}), rv.return_probability(C, {15})
        assert np.array_equal(a.array, b.array) and dict(a) == dict(b)


class TestPolicies:
    @given(worlds(max_transitions=12), st.data())
    def test_the_returned_policy_achieves_the_value(self, G, data):
        with_probabilities(G, data)
        if not len(G):
            return
        target = {min(G.nodes, key=repr)}
        r = rv.return_probability(G, target, policy=True)
        # The Markov chain of the policy: only its action at each state.
        H = lts.from_transitions([], states=G.nodes)
        for x, a in r.policy.items():
            for t in lts.post(G, x, a):
                H.add_edge(x, t, key=a, prob=G[x][t][a]["prob"])
        achieved = exact_reach(H, target)
        for x in G:
            assert float(achieved[x]) >= r[x] - 2 * r.bound
            assert (achieved[x] == 1) == (r[x] == 1.0)


class TestSlowWorldsStaySound:
    def chain(self, length, stay, fail):
        """Each step advances with probability (1 - stay)(1 - fail), falls with (1 - stay) fail."""
        edges = []
        for i in range(length):
            edges += [
                (i, "go", i, stay),
                (i, "go", i + 1, (1 - stay) * (1 - fail)),
                (i, "go", "trap", (1 - stay) * fail),
            ]
        return mdp_from(edges)

    def naive_value_iteration(self, G, target, tol=1e-6):
        """Value iteration stopped when successive iterates are within ``tol`` (unsound)."""
        states = sorted(G, key=repr)
        index = {x: i for i, x in enumerate(states)}
        rows, owner = [], []
        for x in states:
            for a in sorted(lts.enabled(G, x)):
                row = np.zeros(len(states))
                for t in lts.post(G, x, a):
                    row[index[t]] = G[x][t][a]["prob"]
                rows.append(row)
                owner.append(index[x])
        P, owner = np.array(rows), np.array(owner)
        v = np.zeros(len(states))
        v[index[target]] = 1.0
        while True:
            q = P @ v
            new = np.zeros(len(states))
            np.maximum.at(new, owner, q)
            new[index[target]] = 1.0
            if np.max(np.abs(new - v)) < tol:
                return {x: float(new[index[x]]) for x in states}
            v = new

    def test_value_iteration_with_a_1e_6_stopping_rule_is_off_and_we_are_not(self):
        length, stay, fail = 8, 0.9999, 0.1
        G = self.chain(length, stay, fail)
        truth = (1 - Fraction(fail).limit_denominator(100)) ** length
        vi = self.naive_value_iteration(G, length)
        assert abs(vi[0] - float(truth)) > 1e-3  # the stopping rule lies
        r = rv.return_probability(G, {length})
        assert abs(r[0] - float(truth)) <= r.bound <= 1e-9

    def test_end_components_are_collapsed_so_the_upper_bound_falls(self):
        # x and y swap forever (an end component); each may also try once.
        G = mdp_from(
            [
                ("x", "swap", "y", 1.0),
                ("y", "swap", "x", 1.0),
                ("x", "try", "goal", 0.3),
                ("x", "try", "hole", 0.7),
                ("y", "try", "goal", 0.6),
                ("y", "try", "hole", 0.4),
            ]
        )
        r = rv.return_probability(G, {"goal"}, policy=True)
        assert abs(r["x"] - 0.6) <= r.bound <= 1e-9 and abs(r["y"] - 0.6) <= 1e-9
        assert r.policy == {"x": "swap", "y": "try"}

    def test_slow_worlds_switch_to_certified_policy_iteration(self):
        # x and y pass the token back and forth; y leaves one time in a thousand.
        G = mdp_from(
            [
                ("x", "go", "y", 1.0),
                ("x", "wait", "x", 1.0),
                ("y", "go", "x", 0.999),
                ("y", "go", "goal", 0.0007),
                ("y", "go", "hole", 0.0003),
                ("y", "jump", "goal", 0.6),
                ("y", "jump", "hole", 0.4),
            ]
        )
        exact = exact_reach(G, {"goal"})
        auto = rv.return_probability(G, {"goal"}, policy=True)
        assert auto.method == "policy-iteration" and auto.bound <= 1e-9
        assert abs(auto["x"] - float(exact["x"])) <= auto.bound
        assert auto.policy == {"x": "go", "y": "go"}
        slow = rv.return_probability(G, {"goal"}, method="interval")
        assert slow.method == "interval-iteration" and slow.iterations > auto.iterations
        assert abs(slow["x"] - float(exact["x"])) <= slow.bound <= 1e-9

    @pytest.mark.parametrize("seed", range(3))
    def test_sticky_random_lakes_equal_the_exact_answer(self, seed):
        G = random_lake(7, seed)
        for x in list(G):  # every move sticks 98 % of the time (divided out, so still fast)
            for a in lts.enabled(G, x):
                for t in lts.post(G, x, a):
                    G[x][t][a]["prob"] *= 0.02
                if G.has_edge(x, x, a):
                    G[x][x][a]["prob"] += 0.98
                else:
                    G.add_edge(x, x, key=a, prob=0.98)
        r = rv.return_probability(G, {48})
        exact = exact_reach(G, {48})
        assert max(abs(r[x] - float(exact[x])) for x in G) <= r.bound <= 1e-9

    def test_a_tight_budget_refuses_rather_than_lies(self):
        G = mdp_from(
            [
                ("x", "go", "y", 1.0),
                ("y", "go", "x", 0.999),
                ("y", "go", "goal", 0.0005),
                ("y", "go", "hole", 0.0005),
            ]
        )
        with pytest.raises(ConvergenceError, match="bound"):
            rv.return_probability(G, {"goal"}, max_iterations=10)
        assert abs(rv.return_probability(G, {"goal"})["x"] - 0.5) <= 1e-9


def factorisations(monkeypatch):
    """The list that every factorisation certified policy iteration makes is appended to."""
    from reversibility.probability import _certificates

    made = []
    factor = _certificates.Quotient.factor

    def spy(self, rows):
        made.append(factor(self, rows))
        return made[-1]

    monkeypatch.setattr(_certificates.Quotient, "factor", spy)
    return made


def slippery_grid(side, *, seed=0, hole_rate=0.15, goals=4):
    """A FrozenLake-like grid: each move goes its way or to either side, 1/3 each."""
    rng = np.random.default_rng(seed)
    cells = rng.permutation(side * side)
    goal = {int(c) for c in cells[:goals]}
    hole = {int(c) for c in cells[goals : goals + int(hole_rate * side * side)]}
    moves = [(-1, 0), (0, 1), (1, 0), (0, -1)]
    weights = defaultdict(float)
    for c in range(side * side):
        if c in goal or c in hole:
            weights[c, 0, c] = 1.0
            continue
        r, k = divmod(c, side)
        for a in range(4):
            for d in (a, (a + 1) % 4, (a + 3) % 4):
                rr = min(max(r + moves[d][0], 0), side - 1)
                kk = min(max(k + moves[d][1], 0), side - 1)
                weights[c, a, rr * side + kk] += 1 / 3
    G = mdp_from([(x, a, y, p) for (x, a, y), p in weights.items()])
    return G, goal


class TestLargeWorlds:
    """Certified policy iteration on a grid of many rounds: the factorisations reuse an order."""

    def test_reusing_the_order_answers_as_reordering_every_round(self, monkeypatch):
        from reversibility.probability import _certificates

        G, goal = slippery_grid(30)
        made = factorisations(monkeypatch)
        reused = rv.return_probability(G, goal)
        assert reused.method == "policy-iteration" and reused.bound <= 1e-9
        assert len(made) > 2 and any(f.order is not None for f in made)
        monkeypatch.setattr(_certificates, "REORDER_FILL", 0.0)  # a fresh order every round
        made.clear()
        fresh = rv.return_probability(G, goal)
        assert all(f.order is None for f in made)
        assert fresh.bound <= 1e-9
        worst = max(abs(reused[x] - fresh[x]) for x in G)
        assert worst <= reused.bound + fresh.bound


class TestHardWorlds:
    """Item 17 and criterion 4: sticky, slow-loop and tie worlds answer at the default precision.

    Each used to raise ``ConvergenceError`` after 30-60 s (the tie through a
    NaN in the old certificate, the loops through a bound stuck above 1e-9);
    the reference is exact policy iteration over the rationals the floats are.
    """

    def tie(self, extra):
        eps = 2.0**-16
        edges = [
            ("u", "g", "v", 1 - eps),
            ("u", "g", "goal", eps / 2),
            ("u", "g", "hole", eps / 2),
            ("v", "r", "u", 1.0),
        ]
        if extra:
            edges += [("x", "a", "u", 1.0), ("x", "b", "y", 1.0), ("y", "c", "u", 1.0)]
        return mdp_from(edges)

    def test_a_tie_is_certified_like_the_world_without_it(self):
        for extra in (False, True):
            r = rv.return_probability(self.tie(extra), {"goal"}, policy=True)
            assert r.method == "policy-iteration" and r.bound <= 1e-9
            assert all(abs(r[x] - 0.5) <= r.bound for x in ("u", "v") + ("x", "y") * extra)
        assert r.policy["x"] in {"a", "b"} and r.policy["u"] == "g"

    @pytest.mark.parametrize(("exponent", "precision"), [(20, 1e-9), (30, 1e-9), (30, 1e-6)])
    def test_slow_loops_answer(self, exponent, precision):
        eps = 2.0**-exponent
        G = mdp_from(
            [
                ("x", "a", "y", 1 - eps),
                ("x", "a", "goal", eps / 2),
                ("x", "a", "hole", eps / 2),
                ("y", "b", "x", 1.0),
            ]
        )
        r = rv.return_probability(G, {"goal"}, precision=precision)
        assert abs(r["x"] - 0.5) <= r.bound <= precision and abs(r["y"] - 0.5) <= r.bound

    @pytest.mark.parametrize(
        ("family", "kwargs"),
        [
            ("sticky", {"seed": 0}),
            ("sticky", {"seed": 1}),
            ("sticky", {"seed": 2}),
            ("slow-loop", {"eps": 2.0**-20}),
            ("slow-loop", {"eps": 2.0**-30}),
            ("tie", {"eps": 2.0**-16}),
            ("tie", {"eps": 2.0**-30}),
        ],
    )
    def test_small_ones_are_within_their_bound_of_the_exact_answer(self, family, kwargs):
        G = hard_world(family, 26, **kwargs)
        r = rv.return_probability(G, {"goal"})
        exact = exact_reach(G, {"goal"}, floats=True)
        assert r.bound <= 1e-9
        for x in G:
            assert abs(Fraction(r[x]) - exact[x]) <= Fraction(r.bound), x
            assert (r[x] == 1.0) == (exact[x] == 1) and (r[x] == 0.0) == (exact[x] == 0)
        p = rv.reversibility_probability(G)
        assert p.bound <= 1e-9
        mdp = exact_mdp(G, floats=True)
        back = {}
        for (s, a), value in p.items():
            if s not in back:
                back[s] = exact_reach(G, {s}, floats=True)
            truth = sum(q * back[s][t] for t, q in mdp[s, a])
            assert abs(Fraction(value) - truth) <= Fraction(p.bound), (s, a)
            assert (value == 1.0) == (truth == 1) and (value == 0.0) == (truth == 0)

    @pytest.mark.parametrize(
        ("family", "kwargs"),
        [("slow-loop", {"eps": 2.0**-30}), ("tie", {"eps": 2.0**-30})],
    )
    def test_500_states_equal_the_closed_form(self, family, kwargs):
        # Each gadget is passed with probability exactly 1/2: from gadget i of m,
        # the goal is reached with probability 2**-(m - i).
        G = hard_world(family, 500, **kwargs)
        r = rv.return_probability(G, {"goal"})
        m = sum(1 for x in G if x.startswith("x"))
        assert r.bound <= 1e-9
        for i in range(m):
            assert abs(Fraction(r[f"x{i}"]) - Fraction(1, 2 ** (m - i))) <= Fraction(r.bound)

    @pytest.mark.parametrize("family", ["sticky", "slow-loop", "tie"])
    def test_500_states_answer_at_the_default_precision(self, family):
        G = hard_world(family, 500)
        r = rv.return_probability(G, {"goal"})
        assert r.bound <= 1e-9 and r.method == "policy-iteration"
        # The answer is the value of the returned policy, within twice the bound.
        pol = rv.return_probability(G, {"goal"}, policy=True).policy
        H = lts.from_transitions([], states=G.nodes)
        for x, a in pol.items():
            for t in lts.post(G, x, a):
                H.add_edge(x, t, key=a, prob=G[x][t][a]["prob"])
        chain = rv.return_probability(H, {"goal"})
        assert max(abs(r[x] - chain[x]) for x in G) <= 2 * r.bound + chain.bound

    def test_all_pairs_of_a_120_state_loop_answer(self):
        G = hard_world("slow-loop", 120, eps=2.0**-30)
        p = rv.reversibility_probability(G)
        m = 59
        assert p.bound <= 1e-9
        # After a: back at once from y (1 - eps); from the next gadget, all the way round.
        eps = Fraction(2) ** -30
        for i in range(m):
            around = Fraction(1, 2 ** (m - i - 1)) if i + 1 < m else Fraction(1)
            around *= Fraction(1, 2**i)  # from the goal through x0 ... back to x_i
            truth = (1 - eps) + eps / 2 * around
            assert abs(Fraction(p[f"x{i}", "a"]) - truth) <= Fraction(p.bound), i


class TestWithin:
    @given(worlds(max_transitions=10), st.data(), st.integers(0, 4))
    def test_bounded_horizon_equals_exact_backward_induction(self, G, data, k):
        with_probabilities(G, data)
        if not len(G):
            return
        target = {min(G.nodes, key=repr)}
        mdp = exact_mdp(G)
        v = {x: Fraction(int(x in target)) for x in G}
        for _ in range(k):
            v = {
                x: Fraction(1)
                if x in target
                else max(
                    (sum(p * v[t] for t, p in mdp[x, a]) for a in lts.enabled(G, x)),
                    default=Fraction(0),
                )
                for x in G
            }
        r = rv.return_probability(G, target, within=k)
        for x in G:
            assert abs(r[x] - float(v[x])) <= 1e-12
            assert (r[x] == 1.0) == (v[x] == 1) and (r[x] == 0.0) == (v[x] == 0)

    def test_policy_per_steps_left(self):
        G = mdp_from([(0, "a", 1, 1.0), (1, "b", 2, 1.0), (1, "c", 1, 1.0)])
        r = rv.return_probability(G, {2}, within=2, policy=True)
        # (steps left, state) -> action: with 1 step left {1: "b"}, with 2 {0: "a", 1: "b"}
        assert r[0] == 1.0 and dict(r.policy) == {(1, 1): "b", (2, 0): "a", (2, 1): "b"}


class TestStationaryHorizons:
    """Item 4: a bounded horizon stops as soon as the values stop changing."""

    def three_states(self):
        return mdp_from([("s", "a", "t", 0.5), ("s", "a", "s", 0.5), ("t", "b", "s", 1.0)])

    def test_a_huge_horizon_on_three_states_answers(self):
        # 10**6 steps used to cost 36 s; the values are stationary after a few dozen.
        G = mdp_from([("s", "a", "t", 0.5), ("s", "a", "u", 0.5), ("t", "b", "s", 1.0)])
        r = rv.return_probability(G, {"s"}, within=10**6)
        assert r.iterations < 1000
        assert dict(r) == {"s": 1.0, "t": 1.0, "u": 0.0}

    @pytest.mark.parametrize("k", [0, 1, 2, 7, 40, 200])
    def test_the_values_are_those_of_every_step(self, k):
        # Slow convergence to 1/2: iterating k times and stopping early agree bit for bit.
        G = mdp_from(
            [
                ("x", "a", "y", 0.75),
                ("x", "a", "goal", 0.125),
                ("x", "a", "hole", 0.125),
                ("y", "b", "x", 1.0),
                ("y", "c", "hole", 1.0),
            ]
        )
        C = lts.compile(G)
        P = C_matrix(C)
        ps, _, _ = C.pairs()
        goal = C.state_index("goal")
        V = np.zeros(C.n_states)
        V[goal] = 1.0
        for _ in range(k):
            q = P @ V
            new = np.zeros(C.n_states)
            np.maximum.at(new, ps, q)
            V = np.where(np.arange(C.n_states) == goal, 1.0, new)
        r = rv.return_probability(C, {"goal"}, within=k)
        assert r.array.tolist() == V.tolist()

    def test_a_trillion_steps_of_all_pairs_answer(self):
        G = mdp_from(
            [
                ("x", "a", "y", 0.75),
                ("x", "a", "x", 0.125),
                ("x", "a", "hole", 0.125),
                ("y", "b", "x", 1.0),
            ]
        )
        p = rv.reversibility_probability(G, within=10**12)
        q = rv.reversibility_probability(G)
        for pair, value in p.items():
            assert abs(value - q[pair]) <= 1e-12, pair

    def test_the_policy_of_a_huge_horizon_is_the_stationary_one(self):
        G = mdp_from([(0, "a", 1, 1.0), (1, "b", 2, 1.0), (1, "c", 1, 1.0)])
        r = rv.return_probability(G, {2}, within=10**9, policy=True)
        assert r.policy[10**9, 0] == "a" and r.policy[10**9, 1] == "b"
        assert r.policy[1, 1] == "b" and (1, 0) not in r.policy
        assert len(r.policy) == 2 * 10**9 - 1
        with pytest.raises(KeyError):
            r.policy[10**9 + 1, 0]


class TestPrecisionFloor:
    """Item 5: a precision at or below the rounding allowance can never be met."""

    @pytest.mark.parametrize("precision", [1e-15, 1e-14, 1e-300])
    def test_refused_at_once_naming_the_smallest_accepted(self, precision):
        G = mdp_from([("x", "go", "y", 1.0), ("y", "go", "x", 0.5), ("y", "go", "goal", 0.5)])
        for ask in (
            lambda: rv.return_probability(G, {"goal"}, precision=precision),
            lambda: rv.reversibility_probability(G, precision=precision),
            lambda: rv.probability.pair_return_probability(G, "x", "go", precision=precision),
        ):
            with pytest.raises(OptionError, match=r"greater than 1e-14"):
                ask()

    def test_just_above_the_floor_is_accepted(self):
        G = mdp_from([("x", "go", "goal", 0.5), ("x", "go", "hole", 0.5)])
        assert rv.return_probability(G, {"goal"}, precision=2e-14)["x"] == 0.5


class TestRoundingIsReported:
    """Item 19: answers found by floating-point arithmetic report its allowance."""

    def test_bounded_horizons_report_the_rounding_allowance(self):
        G = mdp_from([("x", "a", "goal", 0.1), ("x", "a", "x", 0.9)])
        r = rv.return_probability(G, {"goal"}, within=30)
        exact = 1 - Fraction(9, 10) ** 30
        assert r.bound > 0.0
        assert abs(Fraction(r["x"]) - exact) <= Fraction(r.bound)
        H = mdp_from(
            [
                ("x", "a", "y", 0.75),
                ("x", "a", "hole", 0.25),
                ("y", "b", "x", 0.5),
                ("y", "b", "y", 0.5),
            ]
        )
        p = rv.reversibility_probability(H, within=3)
        assert p["x", "a"] == 0.75 * 0.875 and p.bound > 0.0

    def test_expected_times_report_a_bound_that_holds(self):
        # Expected steps near 1e8: the float answer is off by far more than 1e-14.
        eps = Fraction(1, 2**27)
        G = mdp_from(
            [("x", "a", "goal", float(eps)), ("x", "a", "y", float(1 - eps)), ("y", "b", "x", 1.0)]
        )
        t = rv.expected_return_time(G, {"goal"})
        exact_x = (1 + (1 - eps)) / eps  # t_x = 1 + (1 - eps)(1 + t_x)
        assert t.bound > 0.0
        assert abs(Fraction(t["x"]) - exact_x) <= Fraction(t.bound)
        assert abs(Fraction(t["y"]) - (1 + exact_x)) <= Fraction(t.bound)

    def test_exact_answers_still_report_zero(self):
        G = mdp_from([("x", "a", "goal", 1.0)])
        assert rv.return_probability(G, {"goal"}).bound == 0.0
        assert rv.return_probability(G, {"goal"}, within=0).bound == 0.0


class TestReversibilityProbabilityLaw:
    @given(worlds(max_transitions=10), st.data())
    def test_one_iff_strong_cyclic_and_zero_iff_not_weakly_returnable(self, G, data):
        with_probabilities(G, data)
        p = rv.reversibility_probability(G)
        one = rv.classify(G, reverses="strategies", hold="strong-cyclic", pair="strong")
        some = rv.classify(G, reverses="strategies", hold="weak", pair="weak")
        assert set(p) == set(one)
        for pair, value in p.items():
            assert (value == 1.0) == one[pair], pair
            assert (value == 0.0) == (not some[pair]), pair

    @given(worlds(max_transitions=8), st.data())
    def test_values_equal_the_exact_sum_over_outcomes(self, G, data):
        with_probabilities(G, data)
        p = rv.reversibility_probability(G)
        mdp = exact_mdp(G)
        back = {}
        for (s, a), value in p.items():
            if s not in back:
                back[s] = exact_reach(G, {s})
            exact = sum(q * back[s][t] for t, q in mdp[s, a])
            assert abs(value - float(exact)) <= max(p.bound, 1e-12)

    @given(worlds(max_transitions=10), st.data(), st.integers(0, 3))
    def test_bounded_all_pairs_agree_with_one_target_at_a_time(self, G, data, k):
        with_probabilities(G, data)
        p = rv.reversibility_probability(G, within=k)
        for (s, a), value in p.items():
            back = rv.return_probability(G, {s}, within=k)
            outs = [(t, G[s][t][a]["prob"]) for t in lts.post(G, s, a)]
            expected = sum(q * (1.0 if t == s else back[t]) for t, q in outs)
            assert abs(value - expected) <= 1e-12
            assert (value == 1.0) == all(t == s or back[t] == 1.0 for t, _ in outs)
            assert (value == 0.0) == all(t != s and back[t] == 0.0 for t, _ in outs)

    def test_compiled_values_align_with_pairs(self):
        G = random_lake(4, 1)
        C = lts.compile(G)
        p = rv.reversibility_probability(C)
        ps, pa, _ = C.pairs()
        assert len(p.array) == len(ps)
        for k, (s, a) in enumerate(zip(ps.tolist(), pa.tolist(), strict=True)):
            assert p[C.states[s], C.actions[a]] == p.array[k]

    def test_within_zero_counts_only_staying(self):
        G = mdp_from([(0, "a", 0, 0.5), (0, "a", 1, 0.5), (1, "b", 0, 1.0)])
        assert dict(rv.reversibility_probability(G, within=0)) == {(0, "a"): 0.5, (1, "b"): 0.0}
        assert dict(rv.reversibility_probability(G, within=1)) == {(0, "a"): 1.0, (1, "b"): 0.5}
        assert dict(rv.reversibility_probability(G)) == {(0, "a"): 1.0, (1, "b"): 1.0}


class TestExpectedReturnTime:
    @given(worlds(deterministic=True, max_transitions=12))
    def test_deterministic_worlds_give_breadth_first_distances(self, G):
        for _, _, d in G.edges(data=True):
            d["prob"] = 1.0
        if not len(G):
            return
        target = min(G.nodes, key=repr)
        dist = nx.single_source_shortest_path_length(G.reverse(copy=False), target)
        t = rv.expected_return_time(G, {target})
        for x in G:
            if x in dist:
                assert t[x] == pytest.approx(dist[x], abs=1e-9)
            else:
                assert t[x] == math.inf

    def exact_min_time(self, G, target):
        """Exact rational policy iteration on the pairs staying in the probability-1 region."""
        region = probability_one_region(G, {target})
        mdp = exact_mdp(G)
        states = [x for x in region if x != target]
        allowed = {x: [a for a in lts.enabled(G, x) if lts.post(G, x, a) <= region] for x in states}
        # A proper initial policy: one staying in the region with an outcome closer in it.
        R = nx.MultiDiGraph()
        R.add_nodes_from(region)
        R.add_edges_from((t, x) for x in states for a in allowed[x] for t in lts.post(G, x, a))
        dist = nx.single_source_shortest_path_length(R, target)
        policy = {
            x: min(allowed[x], key=lambda a, x=x: min(dist[t] for t in lts.post(G, x, a)))
            for x in states
        }

        def q(x, a, v):
            return 1 + sum(p * v.get(t, 0) for t, p in mdp[x, a])

        while True:
            A = {x: {x: Fraction(1)} for x in states}
            b = {x: Fraction(1) for x in states}
            for x in states:
                for t, p in mdp[x, policy[x]]:
                    if t != target:
                        A[x][t] = A[x].get(t, 0) - p
            v = solve_exact(A, b) if states else {}
            changed = False
            for x in states:
                best = min(allowed[x], key=lambda a, x=x: q(x, a, v))
                if q(x, best, v) < v[x]:
                    policy[x], changed = best, True
            if not changed:
                return {x: v.get(x, Fraction(0)) if x in region else math.inf for x in G}

    @pytest.mark.parametrize(
        "make",
        [
            lambda: toy("FrozenLake-v1", map_name="4x4", is_slippery=True),
            lambda: random_lake(5, 3),
            lambda: mdp_from(
                [
                    (0, "slow", 1, 0.1),
                    (0, "slow", 0, 0.9),
                    (0, "risky", 1, 0.5),
                    (0, "risky", 2, 0.5),
                    (2, "back", 0, 1.0),
                    (1, "back", 0, 1.0),
                    (0, "lose", 3, 1.0),
                ]
            ),
        ],
    )
    def test_equals_an_exact_solve(self, make):
        G = make()
        target = 0 if 0 in G and G.in_degree(0) else min(G)
        for goal in (target, max(G.nodes)):
            t = rv.expected_return_time(G, {goal}, policy=True)
            exact = self.exact_min_time(G, goal)
            for x in G:
                if exact[x] == math.inf:
                    assert t[x] == math.inf
                else:
                    assert t[x] == pytest.approx(float(exact[x]), rel=1e-9, abs=1e-9)

    def test_infinite_where_return_is_not_sure(self):
        G = mdp_from([(0, "go", 1, 0.5), (0, "go", 2, 0.5), (1, "back", 0, 1.0)])
        t = rv.expected_return_time(G, {0})
        assert t[1] == 1.0 and t[0] == 0.0 and t[2] == math.inf


class TestErrors:
    def test_missing_probability_names_the_pair(self):
        G = lts.from_transitions([(0, "a", 1), (1, "b", 0)])
        G[0][1]["a"]["prob"] = 1.0
        with pytest.raises(ProbabilityError, match=r"\(1, 'b'\)"):
            rv.return_probability(G, {0})
        with pytest.raises(ProbabilityError, match=r"\(0, 'a'\)"):
            rv.reversibility_probability(lts.from_transitions([(0, "a", 1)]))

    def test_probabilities_not_summing_to_one_name_the_pair(self):
        G = mdp_from([(0, "a", 1, 0.5), (0, "a", 2, 0.4)])
        with pytest.raises(ProbabilityError, match=r"\(0, 'a'\) sum to 0\.9"):
            rv.expected_return_time(G, {1})
        ok = mdp_from([(0, "a", 1, 0.5), (0, "a", 2, 0.5 + 5e-10)])
        assert rv.return_probability(ok, {1})[0] == pytest.approx(0.5)

    def test_zero_or_negative_probability_is_refused(self):
        G = mdp_from([(0, "a", 1, 1.0), (0, "a", 2, 0.0)])
        with pytest.raises(ProbabilityError, match="not in"):
            rv.return_probability(G, {1})

    def test_error_is_a_value_error_and_a_reversibility_error(self):
        assert issubclass(ProbabilityError, ValueError)
        assert issubclass(ProbabilityError, rv.ReversibilityError)

    def test_options_are_checked(self):
        G = mdp_from([(0, "a", 1, 1.0)])
        with pytest.raises(OptionError):
            rv.return_probability(G, {1}, within=-1)
        with pytest.raises(OptionError):
            rv.return_probability(G, {1}, precision=0)
        with pytest.raises(lts.LtsError, match="is a state"):
            rv.return_probability(G, 1)
        with pytest.raises(lts.LtsError):
            rv.return_probability(G, {7})


class TestCompiledProbabilities:
    def test_compile_aligns_prob_with_the_sorted_transitions(self):
        G = lts.from_transitions([])
        G.add_edge(2, 0, key="b", prob=0.25)
        G.add_edge(0, 1, key="a", prob=1.0)
        G.add_edge(2, 1, key="b", prob=0.75)
        C = lts.compile(G)
        got = {
            (C.states[s], C.actions[a], C.states[t]): p
            for s, a, t, p in zip(C.src, C.act, C.dst, C.prob, strict=True)
        }
        assert got == {(2, "b", 0): 0.25, (0, "a", 1): 1.0, (2, "b", 1): 0.75}

    def test_no_prob_gives_none_and_a_missing_one_nan(self):
        assert lts.compile(lts.from_transitions([(0, "a", 1)])).prob is None
        G = lts.from_transitions([(0, "a", 1), (1, "a", 0)])
        G[0][1]["a"]["prob"] = 1.0
        assert np.isnan(lts.compile(G).prob).tolist() == [False, True]
