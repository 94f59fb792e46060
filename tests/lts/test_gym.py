"""Tests for worlds from Gymnasium's toy-text environments (lts.gym)."""

from __future__ import annotations

import math
import subprocess
import sys
from collections import defaultdict

import pytest

import lts
from lts.errors import LtsError
from tests.support import require

gymnasium = require("gymnasium", reason="gymnasium is a test extra")


def make(env_id: str, **kwargs):
    env = gymnasium.make(env_id, **kwargs)
    return env, lts.from_gymnasium(env)


def outgoing_probability(G) -> dict[tuple[object, object], float]:
    total: dict[tuple[object, object], float] = defaultdict(float)
    for s, _, a, data in G.edges(keys=True, data=True):
        total[s, a] += data["prob"]
    return total


def expected_terminal(P) -> set[int]:
    return {
        int(t) for row in P.values() for out in row.values() for p, t, _, d in out if d and p > 0
    }


ENVIRONMENTS = [
    ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True}, 16, 4),
    ("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}, 16, 4),
    ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}, 64, 4),
    ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}, 64, 4),
    ("CliffWalking-v1", {}, 48, 4),
    ("Taxi-v4", {}, 500, 6),
]


@pytest.mark.parametrize(("env_id", "kwargs", "n_states", "n_actions"), ENVIRONMENTS)
class TestToyText:
    def test_states_actions_and_terminal_states(self, env_id, kwargs, n_states, n_actions):
        env, G = make(env_id, **kwargs)
        P = env.unwrapped.P
        assert G.number_of_nodes() == n_states == len(P)
        assert lts.actions(G) <= set(range(n_actions))
        assert G.graph["terminal"] == expected_terminal(P)
        for s in G.graph["terminal"]:
            assert G.out_degree(s) == 0
        for s in set(G.nodes) - G.graph["terminal"]:
            assert lts.enabled(G, s) == set(range(n_actions))

    def test_probabilities_sum_to_one_per_pair(self, env_id, kwargs, n_states, n_actions):
        _, G = make(env_id, **kwargs)
        for pair, total in outgoing_probability(G).items():
            assert math.isclose(total, 1.0, abs_tol=1e-9), pair
        for *_, data in G.edges(keys=True, data=True):
            assert 0.0 < data["prob"] <= 1.0
            assert isinstance(data["reward"], float)

    def test_edges_are_the_tables_outcomes(self, env_id, kwargs, n_states, n_actions):
        env, G = make(env_id, **kwargs)
        expected: dict[tuple[int, int, int], float] = defaultdict(float)
        for s, row in env.unwrapped.P.items():
            if s in G.graph["terminal"]:
                continue
            for a, out in row.items():
                for p, t, _, _ in out:
                    if p > 0:
                        expected[s, a, int(t)] += p
        got = {(s, a, t): d["prob"] for s, t, a, d in G.edges(keys=True, data=True)}
        assert got.keys() == expected.keys()
        for key, p in expected.items():
            assert math.isclose(got[key], p), key


class TestDetails:
    def test_frozen_lake_starts_at_s_and_ends_in_holes_and_the_goal(self):
        env, G = make("FrozenLake-v1", map_name="4x4", is_slippery=True)
        desc = env.unwrapped.desc.ravel()
        assert G.graph["initial"] == int(list(desc).index(b"S")) == 0
        assert G.graph["terminal"] == {i for i, c in enumerate(desc) if c in (b"H", b"G")}
        assert G.graph["initial_distribution"] == {0: 1.0}

    def test_slippery_repeats_are_summed(self):
        # From the top-left corner, LEFT slips to stay put from two of its three outcomes.
        _, G = make("FrozenLake-v1", map_name="4x4", is_slippery=True)
        assert math.isclose(G.edges[0, 0, 0]["prob"], 2 / 3)
        assert math.isclose(G.edges[0, 4, 0]["prob"], 1 / 3)

    def test_not_slippery_is_deterministic(self):
        _, G = make("FrozenLake-v1", map_name="8x8", is_slippery=False)
        assert lts.is_deterministic(G)

    def test_cliff_walking_starts_at_36_and_the_cliff_sends_back_with_a_penalty(self):
        _, G = make("CliffWalking-v1")
        assert G.graph["initial"] == 36
        assert G.graph["terminal"] == {47}
        # RIGHT from the start steps into the cliff and back to the start.
        assert G.edges[36, 36, 1]["reward"] == -100.0
        assert lts.post(G, 46, 1) == {47}

    def test_taxi_has_an_initial_distribution_but_no_single_initial_state(self):
        env, G = make("Taxi-v4")
        distribution = G.graph["initial_distribution"]
        assert len(distribution) == 300 and "initial" not in G.graph
        assert math.isclose(sum(distribution.values()), 1.0)
        for s in G.graph["terminal"]:  # the passenger delivered, taxi at the destination
            row, col, passenger, destination = env.unwrapped.decode(s)
            assert passenger == destination
            assert (row, col) == env.unwrapped.locs[destination]

    def test_an_environment_id_is_made_lazily(self):
        G = lts.from_gymnasium("FrozenLake-v1", env_kwargs={"is_slippery": False})
        assert G.number_of_nodes() == 16 and lts.is_deterministic(G)

    def test_an_unknown_environment_id(self):
        with pytest.raises(LtsError, match="cannot make 'NoSuchLake-v9'"):
            lts.from_gymnasium("NoSuchLake-v9")

    def test_an_environment_without_a_table(self):
        with pytest.raises(LtsError, match="transition table P"):
            lts.from_gymnasium(gymnasium.make("CartPole-v1"))


class TestTables:
    def test_a_bare_table_as_mapping_or_sequence(self):
        P = {
            0: {0: [(0.5, 1, 1.0, False), (0.5, 0, 0.0, False)]},
            1: {0: [(1.0, 2, 10.0, True)]},
            2: {0: [(1.0, 2, 0.0, True)]},
        }
        G = lts.from_gymnasium(P)
        assert sorted(lts.transitions(G)) == [(0, 0, 0), (0, 0, 1), (1, 0, 2)]
        assert G.graph["terminal"] == {2} and "initial" not in G.graph
        H = lts.from_gymnasium([P[0], P[1], P[2]], initial=0)
        assert sorted(lts.transitions(H)) == sorted(lts.transitions(G))
        assert H.graph["initial"] == 0

    def test_zero_probability_outcomes_are_dropped(self):
        G = lts.from_gymnasium({0: {0: [(1.0, 0, 0.0, False), (0.0, 1, 5.0, True)]}, 1: {}})
        assert sorted(lts.transitions(G)) == [(0, 0, 0)]
        assert G.graph["terminal"] == frozenset()

    def test_repeated_outcomes_sum_probabilities_and_weight_rewards(self):
        G = lts.from_gymnasium({0: {0: [(0.25, 0, 4.0, False), (0.75, 0, 0.0, False)]}})
        assert G.edges[0, 0, 0] == {"prob": 1.0, "reward": 1.0}

    @pytest.mark.parametrize(
        ("P", "message"),
        [
            ({0: {0: [(1.0, 0)]}}, "expected a tuple"),
            ({0: {0: [(1.5, 0, 0.0, False)]}}, "not in \\[0, 1\\]"),
            ({0: {0: [(1.0, 3, 0.0, False)]}}, "not a state of the table"),
            ({0: {0: [(0.5, 0, 0.0, False)]}}, "sum to 0.5"),
            ({0: {0: (1.0, 0, 0.0, False)}}, "expected a tuple"),
            ({0: {0: 7}}, "expected a list of outcomes"),
            (42, "transition table P"),
        ],
    )
    def test_malformed_tables_raise(self, P, message):
        with pytest.raises(LtsError, match=message):
            lts.from_gymnasium(P)

    def test_options(self):
        with pytest.raises(LtsError, match="not a state"):
            lts.from_gymnasium({0: {}}, initial=1)
        with pytest.raises(LtsError, match="env_kwargs"):
            lts.from_gymnasium({0: {}}, env_kwargs={"is_slippery": False})


def test_lts_does_not_import_gymnasium():
    code = "import sys, lts; lts.from_gymnasium({0: {}}); print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
