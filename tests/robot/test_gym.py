"""The simulated Khepera II as a Gymnasium environment (robot.gym, SPEC §11)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from tests.support import require

gym = require("gymnasium", reason="a test extra")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import robot.gym  # noqa: E402  (registers the id)
from reversibility.shield import ReversibilityShield  # noqa: E402
from robot.errors import ArenaError, RobotError  # noqa: E402
from robot.experiment import run_experiment  # noqa: E402


@pytest.mark.parametrize(("arena", "actions"), [("I", "1d"), ("II", "2d"), ("box", "2d")])
def test_check_env_passes(arena: str, actions: str) -> None:
    env = gym.make(robot.gym.ENV_ID, arena=arena, actions=actions, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


def test_check_env_passes_with_absolute_counters() -> None:
    check_env(robot.gym.KheperaEnv(arena="I", actions="1d", counters="absolute"))


def test_import_robot_does_not_import_gymnasium() -> None:
    code = "import sys, robot, robot.experiment; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_spaces_and_actions_follow_the_paper() -> None:
    env = gym.make(robot.gym.ENV_ID, arena="I", actions="2d")
    assert env.action_space.n == 6
    assert env.unwrapped.commands[0] == (100, 100)
    assert env.unwrapped.commands[4] == (100, -100)
    obs, info = env.reset(seed=3)
    assert obs.shape == (10,) and obs.dtype == np.int64
    assert tuple(obs[:2]) == (0, 0)
    assert env.observation_space.contains(obs)
    assert info == {}


def test_relative_counters_zero_before_each_action_and_report_the_move() -> None:
    env = robot.gym.KheperaEnv(arena="I", actions="1d")
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(0)  # a1: 100 pulses forward
    assert tuple(obs[:2]) == (0, 0)
    assert tuple(info["after"][:2]) == (100, 100)
    assert reward == 2.0 and not terminated and not truncated
    absolute = robot.gym.KheperaEnv(arena="I", actions="1d", counters="absolute")
    absolute.reset(seed=0)
    absolute.step(0)
    obs, *_ = absolute.step(0)
    assert tuple(obs[:2]) == (200, 200)


def test_stalls_are_reported_with_the_paper_reward() -> None:
    env = robot.gym.KheperaEnv(arena="II", actions="1d")
    env.reset(seed=0)
    stalls = []
    for _ in range(4):  # a2 straight ahead, into the triangle's wall
        _, reward, _, _, info = env.step(1)
        stalls.append(info["stalled"])
        assert (reward == -5.0) == info["stalled"]
    assert any(stalls) and not stalls[0]


def test_seeding_reproduces_episodes() -> None:
    def rollout(seed: int) -> list[tuple[int, ...]]:
        env = gym.make(robot.gym.ENV_ID, arena="I", actions="2d")
        obs, _ = env.reset(seed=seed)
        out = [tuple(obs)]
        for a in (0, 4, 1, 5, 3):
            obs, *_ = env.step(a)
            out.append(tuple(obs))
        return out

    assert rollout(7) == rollout(7)
    assert rollout(7) != rollout(8)  # the sensor noise differs


def test_render_draws_the_robot() -> None:
    env = gym.make(robot.gym.ENV_ID, arena="I", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    blue = np.all(frame == (30, 90, 200), axis=2)
    assert blue.sum() > 1000  # the body, about pi * 35^2 pixels
    before = blue
    env.step(1)
    assert not np.array_equal(before, np.all(env.render() == (30, 90, 200), axis=2))


def test_bad_options_raise_project_errors() -> None:
    with pytest.raises(RobotError):
        robot.gym.KheperaEnv(actions="3d")
    with pytest.raises(RobotError):
        robot.gym.KheperaEnv(counters="sometimes")
    with pytest.raises(ArenaError):
        robot.gym.KheperaEnv(arena="nowhere")
    env = robot.gym.KheperaEnv()
    with pytest.raises(RobotError):
        env.step(0)  # before reset
    env.reset(seed=0)
    with pytest.raises(RobotError):
        env.step(4)  # not in the 1D set


def _walk(env: object, *, seed: int, steps: int) -> list[tuple[int, bool]]:
    """The censored walk's agent: a random order each step, the first allowed action."""
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed - 1)  # type: ignore[attr-defined]
    out = []
    for _ in range(steps):
        order = rng.permutation(env.action_space.n)  # type: ignore[attr-defined]
        mask = info.get("action_mask")
        a = int(order[0]) if mask is None else int(next(i for i in order if mask[i]))
        _, _, _, _, info = env.step(a)  # type: ignore[attr-defined]
        out.append((a, bool(info["stalled"])))
    return out


@pytest.mark.parametrize(("arena", "actions"), [("I", "1d"), ("II", "2d")])
def test_censored_walk_through_the_shield_reproduces_the_experiment(
    arena: str, actions: str
) -> None:
    seed = 2
    config = {
        "arena": arena,
        "actions": actions,
        "steps": 450,
        "censor_steps": 120,
        "model": "symmetric",
    }
    reference = run_experiment(config, seed=seed)
    assert reference.censored is not None and reference.uncensored is not None
    env = gym.make(robot.gym.ENV_ID, arena=arena, actions=actions)
    commands = env.unwrapped.commands
    shielded = ReversibilityShield(
        env,
        learner=reference.run.learner,
        learn=False,
        unknown="cautious",
        labels=commands,
        masked="refuse",
    )
    ours = _walk(shielded, seed=seed + 1, steps=120)
    theirs = [(commands.index(r.action), r.stall) for r in reference.censored.rows]
    assert ours == theirs
    plain_env = gym.make(robot.gym.ENV_ID, arena=arena, actions=actions)
    plain = _walk(plain_env, seed=seed + 1, steps=120)
    assert plain == [(commands.index(r.action), r.stall) for r in reference.uncensored.rows]


# --- issue 26 and issue 27 item 11 ---------------------------------------------------------


def test_check_env_passes_on_a_shielded_khepera() -> None:
    from reversibility import ReversibilityLearner
    from reversibility.shield import ReversibilityShield

    env = gym.make(robot.gym.ENV_ID, arena="I", actions="1d", max_episode_steps=20)
    shield = ReversibilityShield(
        env, learner=ReversibilityLearner(delta=5, eps=5), labels=env.unwrapped.commands
    )
    check_env(shield)
    _, info = shield.reset(seed=0)
    assert shield.action_masks().tolist() == info["action_mask"].astype(bool).tolist()


def test_numpy_seeds_are_accepted_as_gymnasium_would_not() -> None:
    env = robot.gym.KheperaEnv(arena="I")
    a, _ = env.reset(seed=np.int64(3))
    b, _ = robot.gym.KheperaEnv(arena="I").reset(seed=3)
    assert a.tolist() == b.tolist()
    with pytest.raises(TypeError):  # the project's LtsTypeError
        env.reset(seed=True)


def test_bad_types_of_options_are_the_projects_errors() -> None:
    from robot.errors import SimulationError, SimulationTypeError

    with pytest.raises(SimulationTypeError):
        robot.gym.KheperaEnv(actions=["1d"])
    with pytest.raises(SimulationTypeError):
        robot.gym.KheperaEnv(counters={"relative"})
    with pytest.raises(SimulationError, match="bogus"):
        robot.gym.KheperaEnv(sim={"bogus": 1})
    with pytest.raises(SimulationTypeError):
        robot.gym.KheperaEnv(render_mode=["rgb_array"])


def test_boolean_actions_are_refused_by_the_env_and_the_shield_alike() -> None:
    from reversibility import ReversibilityLearner
    from reversibility.shield import ReversibilityShield

    env = robot.gym.KheperaEnv(arena="I")
    env.reset(seed=0)
    with pytest.raises(TypeError):
        env.step(True)
    shield = ReversibilityShield(
        robot.gym.KheperaEnv(arena="I"), learner=ReversibilityLearner(delta=5, eps=5)
    )
    shield.reset(seed=0)
    with pytest.raises(TypeError):
        shield.step(True)
