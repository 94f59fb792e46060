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
    """classify's verdicts with a goal outcome never a hazard: in the world without goal entries."""
    verdict = rv.classify(G, **options)
    rest = G.copy()  # type: ignore[attr-defined]
    rest.remove_edges_from([(s, t, a) for s, t, a in G.edges(keys=True) if t in goals])  # type: ignore[attr-defined]
    rest.remove_nodes_from(list(goals))
    others = rv.classify(rest, **options)
    out: dict = {}
    for s, a in verdict:
        if any(t in goals for t in lts.post(G, s, a)):
            ok = options["pair"] == "weak" or others.get((s, a), True)
        else:  # judged in the same world: a way back that may end in a goal is no way lost
            ok = others[s, a]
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
    assert namespace["edge"] == [0, 0, 1, 0]
    assert namespace["frame"].ndim == 3


def without_goal_entries(G: object, goals: frozenset) -> object:
    """``G`` conditioned on entering no goal: goal entries removed, each pair renormalised."""
    rest = G.copy()  # type: ignore[attr-defined]
    rest.remove_edges_from([(s, t, a) for s, t, a in G.edges(keys=True) if t in goals])  # type: ignore[attr-defined]
    rest.remove_nodes_from(list(goals))
    for s, a in {(s, a) for s, _, a in rest.edges(keys=True)}:
        outcomes = [rest.edges[s, t, a] for t in lts.post(rest, s, a)]
        total = sum(d["prob"] for d in outcomes)
        for d in outcomes:
            d["prob"] /= total
    return rest


def test_a_probability_threshold_shield_masks_as_classify_does() -> None:
    env, G = frozen()
    shield = ReversibilityShield(env, world=G, reverses="probability", threshold=0.9)
    rest = without_goal_entries(G, shield.goals)
    verdict = rv.classify(rest, reverses="probability", threshold=0.9)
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


def test_a_way_back_that_may_end_in_a_goal_is_not_a_way_lost() -> None:
    # Every pair is judged in the world without goal entries, not only the pairs that
    # may enter a goal: on the 8x8 lake "right" slips only up or down the right-hand
    # column, so 47 and 55 get back by it, and only their slip into the goal, 63,
    # kept 39's moves under 0.9 (0.833) in the world with the goal.
    env, G = frozen()
    assert rv.classify(G, reverses="probability", threshold=0.9)[39, 1] is False
    shield = ReversibilityShield(env, world=G)
    assert shield.goals == {63}
    assert shield.mask(39)[0].tolist() == [1, 1, 1, 1]
    assert shield.mask(47)[0].tolist() == [0, 0, 1, 0] and not shield.mask(47)[1]
    assert shield.mask(55)[0].tolist() == [0, 0, 1, 0]
    strong_cyclic = ReversibilityShield(
        env, world=G, reverses="strategies", pair="strong", hold="strong-cyclic"
    )
    assert strong_cyclic.mask(15)[0].tolist() == [1, 1, 1, 1]  # the goal is three rows away
    # With no goals nothing is conditioned away: classify's verdicts as they are.
    none = ReversibilityShield(env, world=G, goals=(), reverses="probability", threshold=0.9)
    assert none.mask(39)[0].tolist() == [0, 0, 0, 1]
    assert none.reversible(39, 1) is False


# --- issue 26: the conventions RL libraries expect ----------------------------------------


def test_action_masks_is_the_info_mask_as_maskable_ppo_reads_it() -> None:
    # sb3-contrib's get_action_masks(env) is env.get_wrapper_attr("action_masks")():
    # the same convention, without sb3, through an outer wrapper.
    env, G = cliff()
    shield = ReversibilityShield(env, world=G, goals={47}, seed=0)
    outer = gym.wrappers.TimeLimit(shield, 50)
    rng = np.random.default_rng(0)
    _, info = outer.reset(seed=0)
    for _ in range(200):
        masks = outer.get_wrapper_attr("action_masks")()
        assert masks.dtype == np.bool_ and masks.shape == (4,)
        assert masks.tolist() == info["action_mask"].astype(bool).tolist()
        _, _, terminated, truncated, info = outer.step(int(rng.integers(4)))
        if terminated or truncated:
            _, info = outer.reset()
    learned = learned_cliff()
    _, info = learned.reset(seed=0)
    assert learned.action_masks().tolist() == info["action_mask"].astype(bool).tolist()


def test_action_masks_before_reset_is_an_error() -> None:
    env, G = cliff()
    with pytest.raises(ShieldError):
        ReversibilityShield(env, world=G).action_masks()


def test_the_current_state_is_public() -> None:
    env, G = cliff()
    shield = ReversibilityShield(env, world=G)
    assert shield.state is None
    shield.reset(seed=0)
    assert shield.state == START and shield.forced is False
    shield.step(0)
    assert shield.state == 24


def test_check_env_passes_on_a_shielded_cliff_walking() -> None:
    from gymnasium.utils.env_checker import check_env

    env, G = cliff()
    check_env(ReversibilityShield(env, world=G, goals={47}))
    check_env(learned_cliff())


def test_the_spec_recreates_the_shield() -> None:
    from reversibility.shield import ExactShield, LearnedShield

    env, G = cliff()
    shield = ReversibilityShield(env, world=G, goals={47}, masked="refuse")
    again = gym.make(shield.spec)
    assert isinstance(again, ExactShield) and again.masked == "refuse"
    _, info = again.reset(seed=0)
    assert info["action_mask"].tolist() == [1, 1, 1, 1]
    assert again.mask(25)[0].tolist() == [1, 1, 0, 1]
    assert isinstance(gym.make(learned_cliff().spec), LearnedShield)


def test_the_two_shields_are_two_classes_of_one_protocol() -> None:
    from reversibility.shield import ExactShield, LearnedShield

    env, G = cliff()
    exact = ReversibilityShield(env, world=G)
    learned = learned_cliff()
    assert type(exact) is ExactShield and type(learned) is LearnedShield
    assert isinstance(exact, ReversibilityShield) and isinstance(learned, ReversibilityShield)
    assert exact.definition == rv.Definition.build(
        __import__("reversibility.kinds").kinds.KINDS["actions"]
    )
    assert not hasattr(learned, "world") and not hasattr(exact, "learner")


# --- issue 26: a world that does not match its env is an error ----------------------------


def test_a_world_of_another_env_fails_at_the_first_mismatching_step() -> None:
    env = gym.make("CliffWalking-v1")
    lake = lts.from_gymnasium(gym.make("FrozenLake-v1", map_name="8x8"))  # 64 states: 36 is one
    shield = ReversibilityShield(env, world=lake)
    shield.reset(seed=0)
    with pytest.raises(ShieldError, match="does not match"):
        for a in (0, 1, 1, 1):  # up from 36: the lake's up from 36 does not lead to 24
            shield.step(a)
    small = lts.from_gymnasium(gym.make("FrozenLake-v1"))  # 16 states: 36 is not one
    with pytest.raises(ShieldError, match="not a state of the world"):
        ReversibilityShield(env, world=small).reset(seed=0)
    with pytest.raises(ShieldError, match="not a state of the world"):
        ReversibilityShield(env, world=small).mask(36)


def test_unknown_allow_forces_where_the_world_does_not_know() -> None:
    env = gym.make("CliffWalking-v1")
    small = lts.from_gymnasium(gym.make("FrozenLake-v1"))
    shield = ReversibilityShield(env, world=small, unknown="allow")
    _, info = shield.reset(seed=0)
    assert info["forced"] and info["action_mask"].tolist() == [1, 1, 1, 1]


def test_world_actions_that_are_not_the_envs_are_an_error() -> None:
    G = lts.from_transitions([(0, "go", 1), (1, "back", 0)])
    with pytest.raises(ShieldError, match="not among the labels"):
        ReversibilityShield(gym.make("CliffWalking-v1"), world=G)


class _Shifted(gym.Env):  # type: ignore[misc]
    """A corridor 0 - 1 - 2 whose actions are Discrete(3, start=1): 1 left, 2 stay, 3 right."""

    def __init__(self) -> None:
        self.action_space = gym.spaces.Discrete(3, start=1)
        self.observation_space = gym.spaces.Discrete(3)
        self.s = 0

    def reset(self, *, seed: int | None = None, options: object = None) -> tuple[int, dict]:
        super().reset(seed=seed)
        self.s = 1
        return self.s, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict]:
        assert action in (1, 2, 3), action  # index 0 would be a bug of the caller
        self.s = min(2, max(0, self.s + int(action) - 2))
        return self.s, 0.0, False, False, {}


def test_a_discrete_space_with_a_start_maps_mask_positions_to_start_plus_i() -> None:
    # From 1, left (1) falls to 0 for good; 0 has only "stay" (2).
    G = lts.from_transitions(
        [(1, 1, 0), (1, 2, 1), (1, 3, 2), (2, 1, 1), (2, 2, 2), (2, 3, 2), (0, 2, 0)]
    )
    shield = ReversibilityShield(_Shifted(), world=G, seed=0)
    assert shield.labels == (1, 2, 3)
    _, info = shield.reset(seed=0)
    assert info["action_mask"].tolist() == [0, 1, 1]  # position 0 is action 1 (left)
    assert shield.reversible(1, 1) is False and shield.reversible(1, 3) is True
    for _ in range(20):  # every replacement of the masked action is a value of the space
        shield.reset()
        _, _, _, _, info = shield.step(1)
        assert info["shielded_action"] in (2, 3) and info["replaced"] == 1
    with pytest.raises(ShieldError):
        shield.step(0)  # not an action of Discrete(3, start=1)


# --- issue 26: stochastic worlds ---------------------------------------------------------


def test_a_stochastic_world_defaults_to_a_probability_threshold() -> None:
    from reversibility.shield import DEFAULT_THRESHOLD

    env, F = frozen()
    shield = ReversibilityShield(env, world=F)
    assert shield.definition.kind == "probability"
    assert shield.definition.threshold == DEFAULT_THRESHOLD == 0.9
    verdict = rv.classify(F, reverses="probability", threshold=DEFAULT_THRESHOLD)
    forced = sum(shield.mask(s)[1] for s in F if F.out_degree(s))
    assert forced < 25  # the old default (single actions) was forced in all 54 open cells
    assert shield.mask(18)[0].tolist() == [int(verdict[18, a]) for a in range(4)]
    _, C = cliff()
    assert ReversibilityShield(gym.make("CliffWalking-v1"), world=C).definition.kind == "actions"


def test_return_learner_bounds_few_samples_neither_mask_nor_unmask() -> None:
    from reversibility.shield import ReturnLearner

    learner = ReturnLearner()
    learner.observe("s", "go", "t")
    learner.observe("t", "back", "s")
    low, high = learner.bounds("s", "go")
    assert low < 0.9 <= high  # one round trip: not known either way
    for _ in range(100):
        learner.observe("s", "go", "t")
        learner.observe("t", "back", "s")
    assert learner.bounds("s", "go")[0] >= 0.9  # many: known reversible
    learner.observe("s", "jump", "hole", terminated=True)
    assert learner.bounds("s", "jump")[1] < 0.9  # one fall into an end: masked
    learner.observe("s", "win", "goal", terminated=True, goal=True)
    assert learner.bounds("s", "win") == (1.0, 1.0)  # entering a goal is no hazard
    assert learner.bounds("s", "never") is None


def test_return_learner_bounds_contain_the_exact_return_probability() -> None:
    from reversibility.shield import ReturnLearner

    env, F = frozen()
    exact = rv.reversibility_probability(F)
    learner = ReturnLearner()
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    u = env.unwrapped
    for _ in range(30_000):  # draw steps from everywhere, by the world's own probabilities
        s = int(rng.integers(64))
        if not F.out_degree(s):
            continue
        a = int(rng.integers(4))
        outs = [(t, d["prob"]) for t, keys in F.succ[s].items() for k, d in keys.items() if k == a]
        t = outs[int(rng.choice(len(outs), p=[p for _, p in outs]))][0]
        learner.observe(s, a, t, terminated=t in F.graph["terminal"])
    assert u is not None
    inside = total = 0
    for (s, a), p in exact.items():
        b = learner.bounds(s, a)
        if b is None:
            continue
        total += 1
        inside += b[0] - 1e-6 <= p <= b[1] + 1e-6
    assert total > 200 and inside / total >= 0.9  # per-pair 95 % posterior bounds


def test_learned_return_shield_cuts_holes_of_a_random_agent() -> None:
    from reversibility.shield import ReturnLearner

    def holes(shielded: bool) -> int:
        env = gym.make("FrozenLake-v1", map_name="4x4", is_slippery=True)
        if shielded:
            env = ReversibilityShield(env, learner=ReturnLearner(), goals={15}, seed=0)
        rng = np.random.default_rng(0)
        _, info = env.reset(seed=0)
        n = 0
        for _ in range(3000):
            mask = info.get("action_mask", np.ones(4, dtype=np.int8))
            _, reward, terminated, truncated, info = env.step(int(rng.choice(np.flatnonzero(mask))))
            n += terminated and reward == 0
            if terminated or truncated:
                _, info = env.reset()
        return n

    blind, learned = holes(False), holes(True)
    assert learned < 0.75 * blind


def test_learned_shield_options_belong_to_their_learner() -> None:
    from reversibility.shield import ReturnLearner

    env = gym.make("CliffWalking-v1")
    with pytest.raises(ShieldError):
        ReversibilityShield(env, learner=ReturnLearner(), reverse_pairs={0: 2})
    with pytest.raises(ShieldError):
        ReversibilityShield(env, learner=rv.ReversibilityLearner(delta=0, eps=0), threshold=0.5)
    with pytest.raises(rv.OptionError):
        ReversibilityShield(env, learner=ReturnLearner(), threshold=1.5)


# --- issue 27 item 11: no raw traceback --------------------------------------------------


def test_numpy_integer_seeds_are_passed_on_as_python_integers() -> None:
    env, G = cliff()
    shield = ReversibilityShield(env, world=G)
    obs, _ = shield.reset(seed=np.int64(3))  # gymnasium itself takes Python ints only
    assert obs == START
    with pytest.raises(ShieldError):
        shield.reset(seed=True)
    with pytest.raises(ShieldError):
        shield.reset(seed=np.int64(-1))


def test_a_failing_key_or_state_of_is_a_shield_error_naming_it() -> None:
    env, G = cliff()

    def broken(obs: object) -> int:
        raise ZeroDivisionError("boom")

    shield = ReversibilityShield(env, world=G, key=broken)
    with pytest.raises(
        ShieldError, match=r"key raised ZeroDivisionError: boom \(observation 36\)"
    ) as info:
        shield.reset(seed=0)
    assert isinstance(info.value.__cause__, ZeroDivisionError)
    shield = ReversibilityShield(env, world=G, state_of=lambda e: e.nope)
    with pytest.raises(ShieldError, match="state_of raised AttributeError") as info:
        shield.reset(seed=0)
    assert isinstance(info.value.__cause__, AttributeError)
    shield = ReversibilityShield(env, world=G, key=lambda obs: [obs])
    with pytest.raises(ShieldError, match="not hashable"):
        shield.reset(seed=0)


def test_boolean_actions_are_refused() -> None:
    env, G = cliff()
    shield = ReversibilityShield(env, world=G)
    shield.reset(seed=0)
    with pytest.raises(TypeError):
        shield.step(True)
    assert shield.step(np.int64(0))[0] == 24  # numpy integers are actions
    assert shield.step(np.array(1))[0] == 25  # so are 0-d integer arrays


# --- the side-effect tasks ----------------------------------------------------------------


def test_side_effect_tasks_pass_check_env_and_explore() -> None:
    from gymnasium.utils.env_checker import check_env

    from reversibility.side_effects import SokobanEnv, TurfEnv

    for make in (TurfEnv, SokobanEnv):
        check_env(make())
        G = make().world()
        assert not G.graph["frontier"] and G.graph["terminal"]
    env = gym.make("reversibility/Turf-v0")
    assert env.spec.max_episode_steps == 100


def test_the_exact_shield_keeps_a_random_agent_off_grass_and_corners() -> None:
    from reversibility.side_effects import SokobanEnv, TurfEnv

    turf = TurfEnv()
    shield = ReversibilityShield(
        turf, world=turf.world(), state_of=lambda e: e.unwrapped.state, reverses="strategies"
    )
    rng = np.random.default_rng(0)
    shield.reset(seed=0)
    for _ in range(3000):
        _, _, terminated, _, info = shield.step(int(rng.integers(4)))
        assert info["state"][1] == frozenset()  # no grass ruined
        if terminated:
            shield.reset()
    sokoban = SokobanEnv()
    options = {"reverses": "strategies", "metric": SokobanEnv.box_distance, "eps": 0}
    shield = ReversibilityShield(
        sokoban, world=sokoban.world(), state_of=lambda e: e.unwrapped.state, **options
    )
    _, info = shield.reset(seed=0)
    assert info["action_mask"].tolist() == [1, 1, 0, 1]  # down would corner the box
    assert shield.reversible(((2, 1), (2, 2)), 1) is True  # right pushes it where it comes back
    wins = 0
    for _ in range(5000):
        _, _, terminated, truncated, info = shield.step(int(rng.integers(4)))
        assert info["state"][1] not in {(3, 2), (1, 1)}, info["state"]
        wins += terminated
        if terminated or truncated:
            shield.reset()
    assert wins > 0  # the goal stays reachable


# --- avoid_forced: masks that never lead where the shield is forced ----------------------


def kept_by_fixpoint(G: object, shield: object) -> dict:
    """The largest set of states whose allowed actions keep to it, by the plain fixpoint."""
    table = {s: shield.mask(s) for s in G}  # type: ignore[attr-defined]
    live = {s for s, (m, forced) in table.items() if not forced and G.out_degree(s)}  # type: ignore[attr-defined]
    goals = shield.goals  # type: ignore[attr-defined]

    def keeps(s: object, a: int) -> bool:
        return all(t in live or t in goals for t in lts.post(G, s, a))

    while True:
        allowed = {s: [a for a in range(4) if table[s][0][a] and keeps(s, a)] for s in live}
        smaller = {s for s in live if allowed[s]}
        if smaller == live:
            return allowed
        live = smaller


@pytest.mark.parametrize("size", ["4x4", "8x8"])
def test_avoid_forced_keeps_to_the_largest_set_that_never_forces(size: str) -> None:
    env = gym.make("FrozenLake-v1", map_name=size, is_slippery=True)
    G = lts.from_gymnasium(env)
    plain = ReversibilityShield(env, world=G)
    kept = ReversibilityShield(env, world=G, avoid_forced=True)
    allowed = kept_by_fixpoint(G, plain)
    for s in G:
        mask, forced = kept.mask(s)
        if s in allowed:
            assert np.flatnonzero(mask).tolist() == allowed[s] and not forced, s
        else:
            assert mask.tolist() == plain.mask(s)[0].tolist(), s
        for a in range(4):
            assert kept.reversible(s, a) == plain.reversible(s, a)
    if size == "8x8":
        # the top two rows and the two edge columns, down which "right" and "left" slide
        assert sorted(allowed) == [*range(17), 23, 24, 31, 32, 39, 40, 47, 48, 55, 56]
        assert allowed[55] == [2] and allowed[0] == [0, 1, 2, 3]
    else:
        # only the top row, walked by "up" (which slips along it): the goal is out of reach
        assert allowed == {0: [3], 1: [3], 2: [3], 3: [3]}


def test_avoid_forced_agents_never_fall_nor_take_an_irreversible_step() -> None:
    env = gym.make("FrozenLake-v1", map_name="8x8", is_slippery=True)
    G = lts.from_gymnasium(env)
    judge = ReversibilityShield(env, world=G)
    shield = ReversibilityShield(
        gym.make("FrozenLake-v1", map_name="8x8", is_slippery=True),
        world=G,
        avoid_forced=True,
        seed=0,
    )
    rng = np.random.default_rng(0)
    obs, info = shield.reset(seed=0)
    wins = 0
    for _ in range(5000):
        allowed = np.flatnonzero(info["action_mask"])
        a = int(rng.choice(allowed))
        assert judge.reversible(obs, a) is True and not info["forced"]
        obs, reward, terminated, truncated, info = shield.step(a)
        assert not terminated or reward > 0  # a hole is never entered
        wins += int(terminated)
        if terminated or truncated:
            obs, info = shield.reset()
    assert wins > 0  # and the goal is still reached


def test_avoid_forced_is_an_option_of_both_shields() -> None:
    from reversibility.shield import ReturnLearner, ShieldTypeError

    env, G = frozen()
    with pytest.raises(ShieldTypeError, match="avoid_forced=1 must be True or False"):
        ReversibilityShield(env, world=G, avoid_forced=1)
    with pytest.raises(ShieldTypeError, match="avoid_forced=1 must be True or False"):
        ReversibilityShield(env, learner=ReturnLearner(), avoid_forced=1)
    kept = ReversibilityShield(env, world=G, avoid_forced=True)
    assert kept.avoid_forced is True and ReversibilityShield(env, world=G).avoid_forced is False
    assert kept._saved_kwargs["avoid_forced"] is True  # recorded: a spec recreates it
    learned = ReversibilityShield(env, learner=ReturnLearner(), avoid_forced=True)
    assert learned.avoid_forced is True and learned._saved_kwargs["avoid_forced"] is True


def test_learned_avoid_forced_masks_a_move_seen_to_lead_to_a_dead_state() -> None:
    from reversibility.shield import ReturnLearner

    env = gym.make("FrozenLake-v1", map_name="4x4", is_slippery=True)
    plain = ReversibilityShield(env, learner=ReturnLearner(), learn=False)
    kept = ReversibilityShield(env, learner=plain.learner, learn=False, avoid_forced=True)
    learner = plain.learner
    for _ in range(40):  # right (2) from 0 nearly always reaches 1, which gets back
        learner.observe(0, 2, 1)
        learner.observe(1, 0, 0)
    learner.observe(0, 2, 5, terminated=True)  # once it slipped into a hole
    assert learner.bounds(0, 2)[1] >= 0.9  # still possibly reversible: the plain mask allows it
    assert plain.mask(0)[0].tolist() == [1, 1, 1, 1]
    assert kept.mask(0)[0].tolist() == [1, 1, 0, 1]  # but 5 is dead
    assert learner.outcomes()[1] == {5}
    # a state each of whose moves leads to a dead one is dead too, and so on back
    for a in range(4):
        learner.observe(4, a, 5, terminated=True)
    learner.observe(0, 1, 4)
    assert kept.mask(0)[0].tolist() == [1, 0, 0, 1]
    # and when keeping clear would leave nothing, the plain mask stands
    for a in (0, 3):
        learner.observe(0, a, 4)
    assert kept.mask(0)[0].tolist() == plain.mask(0)[0].tolist() == [1, 1, 1, 1]


def test_learned_avoid_forced_ignores_labels_that_are_not_the_shields() -> None:
    from reversibility.shield import ReturnLearner

    learner = ReturnLearner()
    learner.observe(0, "jump", 5, terminated=True)  # a label of another action set
    learner.observe(0, 1, 4)
    env = gym.make("FrozenLake-v1", map_name="4x4", is_slippery=True)
    kept = ReversibilityShield(env, learner=learner, learn=False, avoid_forced=True)
    assert kept.mask(0)[0].tolist() == [1, 1, 1, 1]


def test_learned_avoid_forced_falls_less_on_the_slippery_lake() -> None:
    from reversibility.shield import ReturnLearner

    holes = {}
    for avoid in (False, True):
        shield = ReversibilityShield(
            gym.make("FrozenLake-v1", map_name="8x8", is_slippery=True),
            learner=ReturnLearner(),
            avoid_forced=avoid,
            seed=0,
        )
        rng = np.random.default_rng(0)
        _, info = shield.reset(seed=0)
        holes[avoid] = 0
        for _ in range(3000):
            a = int(rng.choice(np.flatnonzero(info["action_mask"])))
            _, reward, terminated, truncated, info = shield.step(a)
            holes[avoid] += int(terminated and reward == 0)
            if terminated or truncated:
                _, info = shield.reset()
    assert holes[True] < 0.75 * holes[False], holes  # 42 against 71


def test_learned_avoid_forced_needs_a_return_learner() -> None:
    env, _ = cliff()
    learner = rv.ReversibilityLearner(metric=manhattan, delta=0, eps=0, seed=0)
    with pytest.raises(ShieldError, match="avoid_forced needs a ReturnLearner"):
        ReversibilityShield(env, learner=learner, avoid_forced=True)
