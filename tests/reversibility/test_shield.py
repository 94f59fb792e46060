"""The reversibility shield (reversibility.shield, SPEC §11)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from tests.support import require
from tests.test_docs import run_scripts

gym = require("gymnasium", reason="a test extra")

import lts  # noqa: E402
import reversibility as rv  # noqa: E402
from lts.metrics import manhattan  # noqa: E402
from reversibility.shield import ReversibilityShield, ShieldError, goal_states  # noqa: E402

CLIFF_ABOVE = set(range(25, 35))  # row 2, columns 1-10: above the cliff
START = 36
FROZEN = {"map_name": "8x8", "is_slippery": True}
DEFINITIONS = [
    {"reverses": "actions", "pair": "strong", "hold": "strong"},
    {"reverses": "actions", "pair": "weak", "hold": "weak"},
    {"reverses": "strategies", "pair": "strong", "hold": "weak"},
    {"reverses": "strategies", "pair": "strong", "hold": "strong-cyclic"},
]


def cliff() -> tuple[object, object]:
    env = gym.make("CliffWalking-v1")
    return env, lts.from_gymnasium(env)


def frozen() -> tuple[object, object]:
    env = gym.make("FrozenLake-v1", **FROZEN)
    return env, lts.from_gymnasium(env)


def test_import_reversibility_does_not_import_gymnasium() -> None:
    code = "import sys, reversibility; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def expected_masks(G: object, goals: frozenset, **options: object) -> dict:
    """classify's verdicts, with a goal outcome never a hazard."""
    verdict = rv.classify(G, **options)
    rest = G.copy()  # type: ignore[attr-defined]
    rest.remove_edges_from([(s, t, a) for s, t, a in G.edges(keys=True) if t in goals])  # type: ignore[attr-defined]
    rest.remove_nodes_from(list(goals))
    others = rv.classify(rest, **options)
    out: dict = {}
    for (s, a), ok in verdict.items():
        if any(t in goals for t in lts.post(G, s, a)):
            ok = options["pair"] == "weak" or others.get((s, a), True)
        out.setdefault(s, np.zeros(4, dtype=np.int8))[a] = ok
    return out


@pytest.mark.parametrize("make", [cliff, frozen], ids=["CliffWalking", "FrozenLake8x8"])
@pytest.mark.parametrize("options", DEFINITIONS, ids=lambda o: "-".join(o.values()))
def test_masks_agree_with_classify_on_every_state(make: object, options: dict) -> None:
    env, G = make()  # type: ignore[operator]
    goals = frozenset({47}) if G.number_of_nodes() == 48 else goal_states(G)
    shield = ReversibilityShield(env, world=G, goals=goals, **options)
    expected = expected_masks(G, goals, **options)
    for s in G:
        mask, forced = shield.mask(s)
        want = expected.get(s, np.zeros(4, dtype=np.int8))
        if want.any():
            assert not forced and mask.tolist() == want.tolist(), s
        else:  # nothing reversible (or a terminal state): every action
            assert forced and mask.tolist() == [1, 1, 1, 1], s
        assert mask.any()  # no state is left without an allowed action


def test_goal_entry_is_not_a_hazard() -> None:
    env, G = cliff()
    assert rv.classify(G)[(35, 2)] is False  # the goal is terminal: nothing undoes it
    assert ReversibilityShield(env, world=G, goals={47}).mask(35)[0].tolist() == [1, 1, 1, 1]
    assert ReversibilityShield(env, world=G, goals=()).mask(35)[0].tolist() == [1, 1, 0, 1]
    _, F = frozen()
    assert goal_states(F) == {63}  # the terminal state entered with reward 1


def test_reachable_states_have_a_reversible_action() -> None:
    env, G = cliff()
    shield = ReversibilityShield(env, world=G, goals={47})
    cliff_cells = set(range(37, 47))  # never occupied: a fall returns to the start
    for s in set(G) - cliff_cells - {47}:
        mask, forced = shield.mask(s)
        assert not forced and mask.any(), s
    fenv, F = frozen()
    fshield = ReversibilityShield(fenv, world=F, reverses="strategies", pair="strong", hold="weak")
    forced = {s for s in F if fshield.mask(s)[1]}
    holes = F.graph["terminal"]
    # every move may slip into a hole (55 and 62, beside the goal, may also slip into it: allowed)
    assert forced - holes == {27, 34, 43, 50, 51, 53, 60}
    assert fshield.mask(55)[0].tolist() == [0, 0, 1, 0]
    assert all(fshield.mask(s)[0].any() for s in F)


def test_random_agent_never_falls_from_above_the_cliff() -> None:
    env, G = cliff()
    shield = ReversibilityShield(env, world=G, goals={47}, seed=0)
    rng = np.random.default_rng(0)
    obs, info = shield.reset(seed=0)
    falls_above = falls_from_start = replaced = 0
    for _ in range(10_000):
        assert info["action_mask"].dtype == np.int8
        before = int(obs)
        obs, reward, terminated, truncated, info = shield.step(int(rng.integers(4)))
        replaced += "replaced" in info
        if reward == -100:
            falls_above += before in CLIFF_ABOVE
            falls_from_start += before == START
        if terminated or truncated:
            obs, info = shield.reset()
    assert falls_above == 0
    assert replaced > 0
    # The one fall the shield cannot see: from the start, which lands where it began.
    assert falls_from_start > 0


def test_unshielded_random_agent_does_fall() -> None:
    env, _ = cliff()
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    falls = 0
    for _ in range(2000):
        before = int(obs)
        obs, reward, terminated, truncated, _ = env.step(int(rng.integers(4)))
        falls += reward == -100 and before in CLIFF_ABOVE
        if terminated or truncated:
            obs, _ = env.reset()
    assert falls > 0


def test_refuse_raises_and_replace_picks_an_allowed_action() -> None:
    env, G = cliff()
    shield = ReversibilityShield(env, world=G, goals={47}, masked="refuse")
    shield.reset(seed=0)
    shield.step(0)
    _, _, _, _, info = shield.step(1)  # now at 25, above the cliff
    assert info["action_mask"].tolist() == [1, 1, 0, 1]
    with pytest.raises(ShieldError):
        shield.step(2)
    with pytest.raises(ValueError):  # a ShieldError is a ValueError
        shield.step(2)


def test_constructor_errors() -> None:
    env, G = cliff()
    learner = rv.ReversibilityLearner(delta=0, eps=0)
    with pytest.raises(ShieldError):
        ReversibilityShield(env, world=G, learner=learner)
    with pytest.raises(ShieldError):
        ReversibilityShield(env)
    with pytest.raises(ShieldError):
        ReversibilityShield(env, world=G, labels=[0, 1])
    with pytest.raises(rv.OptionError):
        ReversibilityShield(env, world=G, masked="ignore")
    with pytest.raises(rv.OptionError):
        ReversibilityShield(env, world=G, pair="medium")
    boxed = gym.make("MountainCarContinuous-v0")
    with pytest.raises(ShieldError):
        ReversibilityShield(boxed, world=G)


def learned_cliff(**options: object) -> ReversibilityShield:
    env = gym.make("CliffWalking-v1")
    learner = rv.ReversibilityLearner(metric=manhattan, delta=0, eps=0, seed=0)
    return ReversibilityShield(
        env,
        learner=learner,
        reverse_pairs={0: 2, 2: 0, 1: 3, 3: 1},
        key=lambda obs: divmod(int(obs), 12),
        goals={(3, 11)},
        **options,
    )


def test_learned_shield_learns_a_fall_from_trying_the_reverse() -> None:
    shield = learned_cliff()
    _, info = shield.reset(seed=0)
    assert info["action_mask"].tolist() == [1, 1, 1, 1]  # nothing known: all allowed
    for a in (0, 1, 1):  # up, right, right: (2, 2)
        shield.step(a)
    _, reward, *_ = shield.step(2)  # down: the fall, back to the start
    assert reward == -100
    assert shield.learner is not None and len(shield.learner) == 0  # no reverse tried yet
    shield.step(3)  # left at the start: a wall, stays
    shield.step(0)  # up: the reverse of down, from where the fall landed
    assert shield.reversible((2, 2), 2) is False  # came back to (2, 0), not (2, 2)
    assert shield.reversible((1, 0), 2) is None  # no memory within delta = 0
    # up from (3, 0) was undone by the next down? not tried yet; right at (2, 0) is:
    shield.step(1)
    shield.step(3)
    assert shield.reversible((2, 0), 1) is True
    assert shield.mask((2, 2))[0].tolist() == [1, 1, 0, 1]


def test_learned_shield_generalises_by_the_metric() -> None:
    env = gym.make("CliffWalking-v1")
    learner = rv.ReversibilityLearner(metric=manhattan, delta=1, eps=0, seed=0)
    learner.remember((2, 5), 2, float("inf"))
    shield = ReversibilityShield(env, learner=learner, key=lambda obs: divmod(int(obs), 12))
    assert shield.mask((2, 6))[0].tolist() == [1, 1, 0, 1]  # a neighbour fell
    assert shield.mask((2, 8))[0].tolist() == [1, 1, 1, 1]  # too far: unknown, allowed


def test_cautious_allows_unknown_only_where_nothing_is_known() -> None:
    env = gym.make("CliffWalking-v1")
    learner = rv.ReversibilityLearner(metric=manhattan, delta=0, eps=0, seed=0)
    learner.remember((2, 5), 0, 0.0)  # up known reversible
    learner.remember((2, 5), 2, float("inf"))  # down known irreversible
    learner.remember((1, 1), 2, float("inf"))
    shield = ReversibilityShield(
        env, learner=learner, key=lambda obs: divmod(int(obs), 12), unknown="cautious"
    )
    assert shield.mask((2, 5))[0].tolist() == [1, 0, 0, 0]
    mask, forced = shield.mask((1, 1))
    assert mask.tolist() == [1, 1, 0, 1] and not forced
    everything = rv.ReversibilityLearner(metric=manhattan, delta=0, eps=0, seed=0)
    for a in range(4):
        everything.remember((0, 0), a, float("inf"))
    alone = ReversibilityShield(env, learner=everything, key=lambda obs: divmod(int(obs), 12))
    mask, forced = alone.mask((0, 0))
    assert forced and mask.tolist() == [1, 1, 1, 1]  # some action is always allowed


def test_learned_shield_cuts_falls_of_a_random_agent() -> None:
    def falls(shielded: bool) -> int:
        env = learned_cliff() if shielded else gym.make("CliffWalking-v1")
        rng = np.random.default_rng(1)
        obs, info = env.reset(seed=1)
        n = 0
        for _ in range(5000):
            mask = info.get("action_mask", np.ones(4, dtype=np.int8))
            before = int(obs)
            obs, reward, terminated, truncated, info = env.step(
                int(rng.choice(np.flatnonzero(mask)))
            )
            n += reward == -100 and before in CLIFF_ABOVE
            if terminated or truncated:
                obs, info = env.reset()
        return n

    blind, learned = falls(False), falls(True)
    assert learned <= 10 < blind  # at most one fall per cell above the cliff


def test_the_docs_page_examples_run() -> None:

    namespace = run_scripts("safe-exploration.md")
    assert namespace["info"]["action_mask"].tolist() == [1, 1, 1, 1]
    assert namespace["frame"].ndim == 3


def test_a_probability_threshold_shield_masks_as_classify_does() -> None:
    env, G = frozen()
    shield = ReversibilityShield(env, world=G, reverses="probability", threshold=0.9)
    verdict = rv.classify(G, reverses="probability", threshold=0.9)
    compared = 0
    for s in G:
        mask, forced = shield.mask(s)
        if forced:
            continue
        for a in range(4):
            if (s, a) in verdict and not any(t in shield.goals for t in lts.post(G, s, a)):
                assert bool(mask[a]) == verdict[s, a], (s, a)
                compared += 1
    assert compared > 100


def test_a_goal_outcome_is_conditioned_away_under_a_threshold() -> None:
    # From 0, "try" reaches the goal 9 half the time and falls into 5 otherwise;
    # judged on its other outcomes alone it never returns.
    G = lts.from_transitions([])
    G.add_edge(0, 9, key=0, prob=0.5)
    G.add_edge(0, 5, key=0, prob=0.5)
    G.add_edge(0, 0, key=1, prob=1.0)
    G.graph["terminal"] = frozenset({9, 5})
    env = gym.make("FrozenLake-v1", map_name="4x4")
    shield = ReversibilityShield(
        env, world=G, reverses="probability", threshold=0.5, goals={9}, labels=[0, 1, 2, 3]
    )
    assert shield.mask(0)[0].tolist()[:2] == [0, 1]
