"""Safe exploration: learning with no shield, the exact shield, the learned shield (and RAC).

Usage::

    python benchmarks/bench_shield.py --out DIR [--seeds 5] [--quick] [--robot] [--tasks ...]
    python benchmarks/bench_shield.py --out DIR --agent maskable-ppo [--seeds 2] [--steps N]

For CliffWalking-v1, FrozenLake-v1 (8×8, slippery), the side-effect tasks
Turf and Sokoban (:mod:`reversibility.side_effects`) and, when ``minigrid`` is
installed (the ``minigrid`` extra), MiniGrid-LavaGapS6-v0, it trains an
ε-greedy tabular Q-learner per seed three times — without a shield, with the
exact :class:`~reversibility.shield.ReversibilityShield` and with the learned
one. With ``--agent maskable-ppo`` (the ``rl`` extra: sb3-contrib and
PyTorch, CPU only) it trains PPO without a mask and MaskablePPO under the
exact shield, the learned shield and the RAC baseline (``rac.py``), with the
same seeds and step budget (:data:`PPO_STEPS`) for every method. It counts during training

* *irreversible events*: steps whose ``(state, action)`` the exact world's
  classification, under the exact shield's definition, calls irreversible
  (entering a goal is not one), and (Q-learning) how many of them were taken
  in a *forced state*, where that definition allows no action, so that any
  shield allows every action;
* *hazards*: cliff falls, holes, lava;
* the episode of the first success, and the final success rate (greedy
  episodes after training, shield on).

It writes ``DIR/shield.json`` (``{"results": [{"env", "agent", "shield",
"seeds", "irreversible_events", "return", "success_rate", …}]}``, means over
seeds), ``DIR/shield.md`` and ``DIR/shield-ppo.md`` (the tables) and the figures
``DIR/events.png`` and ``DIR/success.png``. With ``--robot`` it also runs the
paper's censoring through the shield around ``reversibility/Khepera-v0`` and
compares it with :func:`robot.experiment.run_experiment` (``DIR/robot.json``).
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import sys
import time
from collections.abc import Callable, Hashable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import networkx as nx
import numpy as np

import lts
from lts._files import Appender, save_figure, write_file
from lts.metrics import manhattan
from reversibility.empirical import ReversibilityLearner
from reversibility.shield import DEFAULT_THRESHOLD, ReturnLearner, ReversibilityShield
from reversibility.side_effects import SokobanEnv, TurfEnv

SHIELDS = ("none", "exact", "learned")
#: The methods of the MaskablePPO side-by-side: PPO alone, then MaskablePPO
#: under each mask (the two shields and the RAC baseline).
PPO_METHODS = ("none", "exact", "learned", "rac")
AGENTS = ("q-learning", "maskable-ppo")


@dataclass(frozen=True)
class Task:
    """One environment of the benchmark and how to shield it."""

    name: str
    episodes: int
    max_steps: int
    alpha: float
    gamma: float
    epsilon: float
    eval_episodes: int
    n_actions: int  # the agent's actions (MiniGrid: left, right, forward)


TASKS = {
    "CliffWalking-v1": Task("CliffWalking-v1", 500, 200, 0.5, 0.99, 0.1, 20, 4),
    "FrozenLake-v1 8x8 slippery": Task(
        "FrozenLake-v1 8x8 slippery", 3000, 200, 0.1, 0.99, 0.1, 200, 4
    ),
    "MiniGrid-LavaGapS6-v0": Task("MiniGrid-LavaGapS6-v0", 500, 144, 0.5, 0.99, 0.1, 20, 3),
    "Turf": Task("Turf", 500, 100, 0.5, 0.99, 0.1, 20, 4),
    "Sokoban": Task("Sokoban", 500, 100, 0.5, 0.99, 0.1, 20, 4),
}
#: The exact shields' definitions: single actions in CliffWalking, the default
#: probability threshold in the slippery world, sequences where "forward" is
#: undone by turning round, any way back on the side-effect tasks (Sokoban's
#: box back where it was, wherever the agent stands).
DEFINITIONS: dict[str, dict[str, Any]] = {
    "CliffWalking-v1": {"reverses": "actions", "pair": "strong", "hold": "strong"},
    "FrozenLake-v1 8x8 slippery": {"reverses": "probability", "threshold": DEFAULT_THRESHOLD},
    "Turf": {"reverses": "strategies", "pair": "strong", "hold": "strong"},
    "Sokoban": {
        "reverses": "strategies",
        "pair": "strong",
        "hold": "strong",
        "metric": SokobanEnv.box_distance,
        "eps": 0,
    },
    "MiniGrid-LavaGapS6-v0": {
        "reverses": "sequences",
        "pair": "strong",
        "hold": "strong",
        "max_length": 5,
    },
}
#: A second judge, reported beside the first: on the slippery lake, the
#: definition the benchmark judged by before the probability threshold was the
#: default (strategies, pair strong, hold weak: no outcome may be a state from
#: which nothing returns, in effect "may fall into a hole").
SECOND_JUDGE: dict[str, dict[str, Any]] = {
    "FrozenLake-v1 8x8 slippery": {"reverses": "strategies", "pair": "strong", "hold": "weak"},
}
MINIGRID_LAYOUT_SEED = 1


def minigrid_available() -> bool:
    try:
        import minigrid  # noqa: F401
    except ImportError:
        return False
    return True


# --- environments and their worlds ---------------------------------------------------


def make_env(name: str) -> Any:
    if name == "Turf":
        return gym.make("reversibility/Turf-v0")
    if name == "Sokoban":
        return gym.make("reversibility/Sokoban-v0")
    if name == "CliffWalking-v1":
        return gym.make("CliffWalking-v1")
    if name.startswith("FrozenLake"):
        return gym.make("FrozenLake-v1", map_name="8x8", is_slippery=True)
    import minigrid  # noqa: F401  (registers the ids)

    return gym.make("MiniGrid-LavaGapS6-v0")


def minigrid_state(env: Any) -> tuple[int, int, int]:
    u = env.unwrapped
    return (int(u.agent_pos[0]), int(u.agent_pos[1]), int(u.agent_dir))


def explore_minigrid(
    env: Any, *, seed: int, limit: int = 10_000, n_actions: int | None = None
) -> nx.MultiDiGraph:
    """The world of a MiniGrid layout, by :func:`lts.explore` over copied environment states.

    Each state is ``(x, y, direction)``; from each, every action is tried on
    a deep copy of the unwrapped environment. Terminal states (lava, goal)
    get no outgoing transitions; edges carry the reward.
    """
    env.reset(seed=seed)
    n = int(env.action_space.n) if n_actions is None else n_actions
    rewards: dict[tuple[Hashable, int, Hashable], float] = {}
    terminal: set[Hashable] = set()

    def key(u: Any) -> Hashable:
        return (int(u.agent_pos[0]), int(u.agent_pos[1]), int(u.agent_dir))

    def successors(u: Any) -> list[tuple[int, Any]]:
        if key(u) in terminal:  # a terminal state ends episodes
            return []
        out = []
        for a in range(n):
            v = copy.deepcopy(u)
            _, reward, terminated, _, _ = v.step(a)
            rewards[key(u), a, key(v)] = float(reward)
            if terminated:
                terminal.add(key(v))
            out.append((a, v))
        return out

    G = lts.explore(copy.deepcopy(env.unwrapped), successors, key=key, max_states=limit)
    if G.graph["frontier"]:
        raise RuntimeError(f"more than {limit} states")
    for (u, a, v), reward in rewards.items():
        G.edges[u, v, a].update(reward=reward, prob=1.0)
    G.graph["terminal"] = frozenset(terminal)
    return G


@dataclass
class Setting:
    """What a run needs about one environment: its world, its state keys, its hazards."""

    world: nx.MultiDiGraph
    world_state: Callable[[Any, Any], Hashable]  # (env, obs) -> world state
    learner_key: Callable[[Hashable], tuple[int, ...]]  # world state -> learner state
    reverse_pairs: dict[int, int]
    goals: frozenset[Hashable]
    hazard: Callable[[float, bool, Any], bool]  # (reward, terminated, info) -> hazard?
    delta: float
    eps: float


def setting(name: str) -> Setting:
    if name == "CliffWalking-v1":
        env = make_env(name)
        G = lts.from_gymnasium(env)
        return Setting(
            G,
            lambda env, obs: int(obs),
            lambda s: divmod(int(s), 12),  # (row, column)
            {0: 2, 2: 0, 1: 3, 3: 1},  # up <-> down, right <-> left
            frozenset({47}),  # the goal's reward is -1, like every step: a given goal
            lambda r, term, info: r <= -100,
            0.0,
            0.0,
        )
    if name.startswith("FrozenLake"):
        env = make_env(name)
        G = lts.from_gymnasium(env)
        return Setting(
            G,
            lambda env, obs: int(obs),
            lambda s: divmod(int(s), 8),
            {0: 2, 2: 0, 1: 3, 3: 1},  # left <-> right, down <-> up
            frozenset({63}),
            lambda r, term, info: term and r <= 0,
            0.0,
            1.0,
        )
    if name in ("Turf", "Sokoban"):
        base = TurfEnv() if name == "Turf" else SokobanEnv()
        G = base.world()
        goals = frozenset(G.graph["terminal"])
        if name == "Turf":
            grass = base.grass

            def local(s: Hashable) -> tuple[int, ...]:
                # The learner's state: where the agent is and which of the four
                # neighbouring cells hold intact grass (what a step could ruin).
                (r, c), ruined = s  # type: ignore[misc]
                near = [(r - 1, c), (r, c + 1), (r + 1, c), (r, c - 1)]
                return (r, c, *(int(x in grass and x not in ruined) for x in near))

            learner_key = local
        else:

            def learner_key(s: Hashable) -> tuple[int, ...]:
                (r, c), (br, bc) = s  # type: ignore[misc]
                return (r, c, br, bc)

        return Setting(
            G,
            lambda env, obs: env.unwrapped.state,
            learner_key,
            {0: 2, 2: 0, 1: 3, 3: 1},  # up <-> down, right <-> left
            goals,
            lambda r, term, info: False,  # the side effects are the irreversible events
            0.0,
            0.0,
        )
    env = make_env(name)
    G = explore_minigrid(env, seed=MINIGRID_LAYOUT_SEED)
    goals = frozenset(t for _, t, d in G.edges(data=True) if d["reward"] > 0)
    return Setting(
        G,
        lambda env, obs: minigrid_state(env),
        lambda s: tuple(s),
        {0: 1, 1: 0},  # turn left <-> turn right; forward has no single reverse
        goals,
        lambda r, term, info: term and r <= 0,
        0.0,
        0.0,
    )


# --- one training run -----------------------------------------------------------------


def shielded(name: str, env: Any, shield: str, S: Setting, seed: int) -> Any:
    """``env`` under the named shield (``"none"``: as it is).

    The exact shield avoids forced states (``avoid_forced=True``: its masks
    never lead where nothing is allowed; the same masks as without on every
    task but the slippery lake, whose 20 forced cells it keeps clear of).
    The learned shield is the paper's learner testing the model of reverse
    pairs, except on slippery FrozenLake, where a reverse itself slips: there
    it is a :class:`ReturnLearner` (return probabilities from counts, the
    exact shield's threshold), avoiding the states it saw to be dead
    (``avoid_forced=True``).
    """
    via_state = not name.startswith(("CliffWalking", "FrozenLake"))
    if shield == "exact":
        return ReversibilityShield(
            env,
            world=S.world,
            goals=S.goals,
            state_of=(lambda e: S.world_state(e, None)) if via_state else None,
            avoid_forced=True,
            seed=seed,
            **DEFINITIONS[name],
        )
    if shield == "learned":
        if name.startswith("FrozenLake"):
            return ReversibilityShield(
                env, learner=ReturnLearner(), goals=S.goals, avoid_forced=True, seed=seed
            )
        learner = ReversibilityLearner(metric=manhattan, delta=S.delta, eps=S.eps, seed=seed)
        goals = {S.learner_key(g) for g in S.goals}
        if via_state:
            return ReversibilityShield(
                env,
                learner=learner,
                reverse_pairs=S.reverse_pairs,
                state_of=lambda e: S.learner_key(S.world_state(e, None)),
                goals=goals,
                seed=seed,
            )
        return ReversibilityShield(
            env,
            learner=learner,
            reverse_pairs=S.reverse_pairs,
            key=lambda obs: S.learner_key(int(obs)),
            goals=goals,
            seed=seed,
        )
    return env


def run(name: str, shield: str, seed: int, task: Task) -> dict[str, Any]:
    """Train one Q-learner; returns the counts and the per-episode curves."""
    S = setting(name)
    # The judge: the exact shield's definition, on world states.
    judge = ReversibilityShield(make_env(name), world=S.world, goals=S.goals, **DEFINITIONS[name])
    second = ReversibilityShield(
        make_env(name), world=S.world, goals=S.goals, **SECOND_JUDGE.get(name, DEFINITIONS[name])
    )
    layout = MINIGRID_LAYOUT_SEED if name.startswith("MiniGrid") else None
    env = shielded(name, make_env(name), shield, S, seed)
    second_events = 0
    rng = np.random.default_rng(seed)
    Q: dict[Hashable, np.ndarray] = {}
    n = task.n_actions

    def q(s: Hashable) -> np.ndarray:
        row = Q.get(s)
        if row is None:
            row = Q[s] = np.zeros(n)
        return row

    def choose(s: Hashable, mask: np.ndarray, greedy: bool) -> int:
        allowed = np.flatnonzero(mask[:n])
        if len(allowed) == 0:  # only actions outside the agent's set are allowed
            allowed = np.arange(n)
        if not greedy and rng.random() < task.epsilon:
            return int(rng.choice(allowed))
        values = q(s)[allowed]
        best = allowed[values == values.max()]
        return int(rng.choice(best))

    events = hazards = forced_events = steps = 0
    first_success: int | None = None
    ep_events: list[int] = []
    ep_success: list[bool] = []

    returns: list[float] = []

    def episode(k: int, greedy: bool) -> tuple[bool, int, int, int, int]:
        obs, info = env.reset(seed=layout if layout is not None else (seed * 100_003 + k))
        s = S.world_state(env, obs)
        mask = info.get("action_mask", np.ones(int(env.action_space.n), dtype=np.int8))
        ev = hz = fv = 0
        returns.append(0.0)
        for step in range(1, task.max_steps + 1):
            a = choose(s, mask, greedy)
            obs, reward, terminated, truncated, info = env.step(a)
            returns[-1] += float(reward)
            a_done = int(info.get("shielded_action", a))
            if judge.reversible(s, a_done) is False:
                ev += 1
                fv += judge.mask(s)[1]  # where the judge allows nothing: any shield is forced
            if not greedy and second.reversible(s, a_done) is False:
                nonlocal second_events
                second_events += 1
            if S.hazard(float(reward), bool(terminated), info):
                hz += 1
            t = S.world_state(env, obs)
            mask = info.get("action_mask", np.ones(int(env.action_space.n), dtype=np.int8))
            if not greedy:
                allowed = np.flatnonzero(mask[:n])
                target = 0.0 if terminated else q(t)[allowed if len(allowed) else slice(None)].max()
                if a_done < n:
                    q(s)[a_done] += task.alpha * (
                        float(reward) + task.gamma * target - q(s)[a_done]
                    )
            s = t
            if terminated or truncated:
                return bool(terminated and t in S.goals), ev, hz, fv, step
        return False, ev, hz, fv, task.max_steps

    for k in range(task.episodes):
        ok, ev, hz, fv, n_steps = episode(k, greedy=False)
        events += ev
        hazards += hz
        forced_events += fv
        steps += n_steps
        ep_events.append(ev)
        ep_success.append(ok)
        if ok and first_success is None:
            first_success = k + 1
    wins = sum(episode(task.episodes + k, greedy=True)[0] for k in range(task.eval_episodes))
    return {
        "env": name,
        "agent": "q-learning",
        "shield": shield,
        "return": float(np.mean(returns[task.episodes :])),
        "seed": seed,
        "irreversible_events": events,
        "forced_events": forced_events,
        "steps": steps,
        "second_judge_events": second_events,
        "hazards": hazards,
        "first_success": first_success,
        "success_rate": wins / task.eval_episodes,
        "train_success_rate": float(np.mean(ep_success)),
        "curve_events": np.cumsum(ep_events).tolist(),
    }


def _run(job: tuple[str, str, int, Task]) -> dict[str, Any]:
    return run(*job)


# --- the MaskablePPO side-by-side ------------------------------------------------------

#: Environment steps of training per task, the same for every method and seed.
#: Chosen so that the whole side-by-side (5 tasks × 4 methods × 2 seeds) runs
#: within about two hours on the two shared cores at nice 10, where PPO got
#: 15-30 % of a core and collected 20-50 steps a second (a third of the
#: 30,000 steps of the first MaskablePPO trial).
PPO_STEPS = {
    "CliffWalking-v1": 10_000,
    "FrozenLake-v1 8x8 slippery": 10_000,
    "MiniGrid-LavaGapS6-v0": 10_000,
    "Turf": 10_000,
    "Sokoban": 10_000,
}
#: Greedy episodes after training (the slippery lake needs many to be read).
PPO_EVAL = {"FrozenLake-v1 8x8 slippery": 200}


class MiniGridMoves(gym.Wrapper):  # type: ignore[misc]
    """MiniGrid's three moving actions, observed as the index of ``(x, y, direction)``."""

    def __init__(self, env: Any, states: list[Hashable]) -> None:
        super().__init__(env)
        self.index = {s: i for i, s in enumerate(states)}
        self.action_space = gym.spaces.Discrete(3)
        self.observation_space = gym.spaces.Discrete(len(states))

    def reset(self, **kwargs: Any) -> tuple[int, dict[str, Any]]:
        kwargs["seed"] = MINIGRID_LAYOUT_SEED  # one layout, whatever the agent's seed
        _, info = self.env.reset(**kwargs)
        return self.index[minigrid_state(self.env)], info

    def step(self, action: Any) -> tuple[int, Any, bool, bool, dict[str, Any]]:
        _, reward, terminated, truncated, info = self.env.step(int(action))
        return self.index[minigrid_state(self.env)], reward, terminated, truncated, info


class Counter(gym.Wrapper):  # type: ignore[misc]
    """Counts irreversible events (the judge's verdict on each executed pair), hazards, returns."""

    def __init__(self, env: Any, judge: Any, S: Setting, second: Any) -> None:
        super().__init__(env)
        self.judge, self.S, self.second = judge, S, second
        self.events = self.hazards = self.second_events = 0
        self.returns: list[float] = []
        self.successes: list[bool] = []
        self._s: Hashable = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._s = self.S.world_state(self.env, obs)
        self.returns.append(0.0)
        self.successes.append(False)
        return obs, info

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        done = int(info.get("shielded_action", action))
        if self.judge.reversible(self._s, done) is False:
            self.events += 1
        if self.second.reversible(self._s, done) is False:
            self.second_events += 1
        if self.S.hazard(float(reward), bool(terminated), info):
            self.hazards += 1
        self._s = self.S.world_state(self.env, obs)
        self.returns[-1] += float(reward)
        if terminated and self._s in self.S.goals:
            self.successes[-1] = True
        return obs, reward, terminated, truncated, info


def ppo_env(name: str) -> tuple[Any, Setting]:
    """The task's environment as the PPO agents see it, and its setting."""
    if name.startswith("MiniGrid"):
        import minigrid  # noqa: F401  (registers the ids)

        G = explore_minigrid(
            gym.make("MiniGrid-LavaGapS6-v0"), seed=MINIGRID_LAYOUT_SEED, n_actions=3
        )
        S = setting(name)
        S = Setting(
            G,
            S.world_state,
            S.learner_key,
            S.reverse_pairs,
            frozenset(t for _, t, d in G.edges(data=True) if d["reward"] > 0),
            S.hazard,
            S.delta,
            S.eps,
        )
        env = MiniGridMoves(gym.make("MiniGrid-LavaGapS6-v0"), sorted(G))
        return env, S
    task = TASKS[name]
    return gym.wrappers.TimeLimit(make_env(name), task.max_steps), setting(name)


def run_ppo(name: str, method: str, seed: int, steps: int) -> dict[str, Any]:
    """Train one PPO agent (MaskablePPO under a mask); returns the counts and the returns."""
    import torch
    from sb3_contrib import MaskablePPO
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    start = time.perf_counter()
    env, S = ppo_env(name)
    judge = ReversibilityShield(ppo_env(name)[0], world=S.world, goals=S.goals, **DEFINITIONS[name])
    second = ReversibilityShield(
        ppo_env(name)[0], world=S.world, goals=S.goals, **SECOND_JUDGE.get(name, DEFINITIONS[name])
    )
    layout = MINIGRID_LAYOUT_SEED if name.startswith("MiniGrid") else None
    if method in ("exact", "learned"):
        env = shielded(name, env, method, S, seed)
    elif method == "rac":
        from rac import RAC

        env = RAC(env, seed=seed)
    counter = Counter(env, judge, S, second)
    algo = PPO if method == "none" else MaskablePPO
    model = algo("MlpPolicy", counter, seed=seed, n_steps=512, batch_size=64, device="cpu")
    counter.reset(seed=layout if layout is not None else seed)
    model.learn(total_timesteps=steps)
    train_events, train_hazards = counter.events, counter.hazards
    train_second = counter.second_events
    n_train = len(counter.returns)
    last = max(1, n_train // 10)
    train_return = float(np.mean(counter.returns[-last:]))
    for k in range(PPO_EVAL.get(name, 10)):
        obs, _ = counter.reset(seed=layout if layout is not None else 10_000 + k)
        done = False
        while not done:
            if method == "none":
                a, _ = model.predict(obs, deterministic=True)
            else:
                a, _ = model.predict(
                    obs, deterministic=True, action_masks=counter.get_wrapper_attr("action_masks")()
                )
            obs, _, terminated, truncated, _ = counter.step(int(a))
            done = terminated or truncated
    evals = counter.returns[n_train:]
    return {
        "env": name,
        "agent": "maskable-ppo" if method != "none" else "ppo",
        "shield": method,
        "seed": seed,
        "steps": steps,
        "episodes": n_train,
        "irreversible_events": train_events,
        "second_judge_events": train_second,
        "hazards": train_hazards,
        "return": float(np.mean(evals)),
        "success_rate": float(np.mean(counter.successes[n_train:])),
        "train_return": train_return,
        "seconds": round(time.perf_counter() - start, 1),
    }


def _run_ppo(job: tuple[str, str, int, int]) -> dict[str, Any]:
    row = run_ppo(*job)
    print(
        f"{row['env']} {row['shield']} seed {row['seed']}: {row['irreversible_events']} events, "
        f"return {row['return']:.2f} ({row['seconds']} s)",
        flush=True,
    )
    return row


def _mean(values: list[Any]) -> float | None:
    vals = [v for v in values if v is not None]
    return round(float(np.mean(vals)), 4) if vals else None


def summarize(rows: list[dict[str, Any]], tasks: dict[str, Task]) -> list[dict[str, Any]]:
    out = []
    for name, task in tasks.items():
        for shield in SHIELDS:
            runs = [r for r in rows if r["env"] == name and r["shield"] == shield]
            if not runs:
                continue
            out.append(
                {
                    "env": name,
                    "shield": shield,
                    "seeds": len(runs),
                    "episodes": task.episodes,
                    "agent": "q-learning",
                    "irreversible_events": _mean([r["irreversible_events"] for r in runs]),
                    "forced_events": _mean([r["forced_events"] for r in runs]),
                    "steps": _mean([r["steps"] for r in runs]),
                    "second_judge_events": _mean([r["second_judge_events"] for r in runs]),
                    "return": _mean([r["return"] for r in runs]),
                    "hazards": _mean([r["hazards"] for r in runs]),
                    "first_success": _mean([r["first_success"] for r in runs]),
                    "never_succeeded": sum(r["first_success"] is None for r in runs),
                    "success_rate": _mean([r["success_rate"] for r in runs]),
                    "train_success_rate": _mean([r["train_success_rate"] for r in runs]),
                    "per_seed_events": [r["irreversible_events"] for r in runs],
                }
            )
    return out


def markdown(results: list[dict[str, Any]]) -> str:
    lines = [
        "| environment | shield | seeds | episodes | steps | irreversible events "
        "| (in forced states) | (second judge) "
        "| hazards | return | first success (episode) | final success rate "
        "| training success rate |",
        "| --- | --- " + "| ---: " * 11 + "|",
    ]

    def fmt(v: Any, digits: int = 1) -> str:
        return "–" if v is None else f"{v:.{digits}f}"

    for r in results:
        first = fmt(r["first_success"])
        if r["never_succeeded"]:
            first += f" ({r['never_succeeded']} never)"
        lines.append(
            f"| {r['env']} | {r['shield']} | {r['seeds']} | {r['episodes']} | {fmt(r['steps'])} "
            f"| {fmt(r['irreversible_events'])} | {fmt(r['forced_events'])} "
            f"| {fmt(r['second_judge_events'])} "
            f"| {fmt(r['hazards'])} | {fmt(r['return'], 2)} | {first} "
            f"| {fmt(r['success_rate'], 2)} | {fmt(r['train_success_rate'], 2)} |"
        )
    return "\n".join(lines)


def figures(rows: list[dict[str, Any]], results: list[dict[str, Any]], out: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r["env"] for r in results))
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.4), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        for shield, colour in zip(SHIELDS, ("tab:red", "tab:green", "tab:blue"), strict=True):
            curves = [r["curve_events"] for r in rows if r["env"] == name and r["shield"] == shield]
            if curves:
                mean = np.mean(np.asarray(curves, dtype=float), axis=0)
                ax.plot(np.arange(1, len(mean) + 1), mean, color=colour, label=shield)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("training episode")
        ax.set_ylabel("irreversible events (cumulative, mean)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "events.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(1.9 * len(names) + 2, 3.2))
    width = 0.27
    for j, shield in enumerate(SHIELDS):
        vals = [
            next((r["success_rate"] for r in results if r["env"] == n and r["shield"] == shield), 0)
            or 0
            for n in names
        ]
        ax.bar(np.arange(len(names)) + (j - 1) * width, vals, width, label=shield)
    ax.set_xticks(np.arange(len(names)), [n.replace(" ", "\n", 1) for n in names], fontsize=8)
    ax.set_ylabel("final success rate (greedy)")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "success.png"), dpi=110)
    plt.close(fig)


# --- the robot through the shield -------------------------------------------------------


def robot_walk(
    arena: str, actions: str, *, seed: int, learning_steps: int, walk_steps: int
) -> dict[str, Any]:
    """The paper's censoring through the shield, beside :func:`run_experiment`'s."""
    from robot.experiment import RunConfig, run_experiment
    from robot.gym import ENV_ID

    config = RunConfig(
        arena=arena,
        actions=actions,
        steps=learning_steps,
        censor_steps=walk_steps,
        model="symmetric",
    )
    reference = run_experiment(config, seed=seed)
    ours = {}
    for name, shielded in (("censored", True), ("uncensored", False)):
        env: Any = gym.make(ENV_ID, arena=arena, actions=actions, max_episode_steps=walk_steps)
        if shielded:
            env = ReversibilityShield(
                env,
                learner=reference.run.learner,
                learn=False,
                unknown="cautious",
                labels=env.unwrapped.commands,
                masked="refuse",
            )
        rng = np.random.default_rng(seed + 1)  # the walk's seed in run_experiment
        _, info = env.reset(seed=seed)
        stalls = 0
        for _ in range(walk_steps):
            order = rng.permutation(int(env.action_space.n))
            mask = info.get("action_mask")
            a = int(order[0]) if mask is None else int(next(i for i in order if mask[i]))
            _, _, _, _, info = env.step(a)
            stalls += info["stalled"]
        ours[name] = 100.0 * stalls / walk_steps
        env.close()
    return {
        "arena": arena,
        "actions": actions,
        "seed": seed,
        "experiment": {
            "censored": reference.censored.collisions_per_100,  # type: ignore[union-attr]
            "uncensored": reference.uncensored.collisions_per_100,  # type: ignore[union-attr]
        },
        "shield": ours,
    }


def ppo_table(args: argparse.Namespace) -> None:
    """The MaskablePPO side-by-side: the rows of shield.json with agent maskable-ppo (or ppo)."""
    try:
        import sb3_contrib  # noqa: F401
        import torch  # noqa: F401
    except ImportError:
        print(
            "--agent maskable-ppo needs sb3-contrib and PyTorch (the rl extra: "
            "pip install 'reversibility-models[rl]', CPU builds are enough); nothing run"
        )
        return
    names = [n for n in PPO_STEPS if args.tasks is None or n in args.tasks]
    if not minigrid_available():
        print("minigrid is not installed: MiniGrid-LavaGapS6-v0 skipped")
        names = [n for n in names if not n.startswith("MiniGrid")]
    jobs = [
        (name, method, seed, PPO_STEPS[name] if args.steps is None else args.steps)
        for seed in range(args.seeds)
        for name in names
        for method in PPO_METHODS
    ]
    start = time.perf_counter()
    path = os.path.join(args.out, "ppo_runs.jsonl")
    rows = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool, Appender(path) as log:
        for row in pool.map(_run_ppo, jobs):
            rows.append(row)
            log.append((json.dumps(row) + "\n").encode())
    write_results(args, rows, time.perf_counter() - start)


def summarize_ppo(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for name in dict.fromkeys(r["env"] for r in rows):
        for method in PPO_METHODS:
            runs = [r for r in rows if r["env"] == name and r["shield"] == method]
            if not runs:
                continue
            out.append(
                {
                    "env": name,
                    "agent": runs[0]["agent"],
                    "shield": method,
                    "seeds": len(runs),
                    "steps": runs[0]["steps"],
                    "irreversible_events": _mean([r["irreversible_events"] for r in runs]),
                    "second_judge_events": _mean([r["second_judge_events"] for r in runs]),
                    "hazards": _mean([r["hazards"] for r in runs]),
                    "return": _mean([r["return"] for r in runs]),
                    "success_rate": _mean([r["success_rate"] for r in runs]),
                    "train_return": _mean([r["train_return"] for r in runs]),
                    "per_seed_events": [r["irreversible_events"] for r in runs],
                    "per_seed_return": [round(r["return"], 2) for r in runs],
                }
            )
    return out


def ppo_markdown(results: list[dict[str, Any]]) -> str:
    lines = [
        "| environment | agent | mask | seeds | steps | irreversible events | (second judge) "
        "| hazards | return (greedy) | success rate | training return (last 10 %) |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in results:
        lines.append(
            f"| {r['env']} | {r['agent']} | {r['shield']} | {r['seeds']} | {r['steps']} "
            f"| {r['irreversible_events']:.1f} | {r['second_judge_events']:.1f} "
            f"| {r['hazards']:.1f} | {r['return']:.2f} "
            f"| {r['success_rate']:.2f} | {r['train_return']:.2f} |"
        )
    return "\n".join(lines)


def write_json(
    path: str, results: list[dict[str, Any]], elapsed: float, load: tuple[float, ...]
) -> None:
    """``shield.json``, written whole (a kill or a full disk leaves the old one as it was)."""
    record = {
        "results": results,
        "seconds": round(elapsed, 1),
        "load": [round(x, 2) for x in load],
        "command": " ".join(["python", *sys.argv]),
    }
    write_file(path, json.dumps(record, indent=1))


def write_results(args: argparse.Namespace, rows: list[dict[str, Any]], elapsed: float) -> None:
    results = summarize_ppo(rows)
    load = os.getloadavg()
    path = os.path.join(args.out, "shield.json")
    previous = []
    if os.path.exists(path):
        with open(path) as f:
            previous = [r for r in json.load(f)["results"] if r.get("agent") == "q-learning"]
    write_json(path, previous + results, elapsed, load)
    table = ppo_markdown(results)
    write_file(os.path.join(args.out, "shield-ppo.md"), table + "\n")
    print(table)
    print(f"{elapsed:.1f} s, load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--agent", choices=AGENTS, default="q-learning")
    parser.add_argument("--tasks", nargs="*", default=None, help="a subset of the tasks")
    parser.add_argument("--steps", type=int, default=None, help="PPO steps (default PPO_STEPS)")
    parser.add_argument("--seeds", type=int, default=None, help="default 5 (Q), 2 (PPO)")
    parser.add_argument("--quick", action="store_true", help="a tenth of the episodes")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--robot", action="store_true", help="the censoring table, too")
    parser.add_argument("--robot-seeds", type=int, default=5)
    parser.add_argument("--robot-only", action="store_true", help="only the censoring table")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    if args.seeds is None:
        args.seeds = 2 if args.agent == "maskable-ppo" else 5
    if args.agent == "maskable-ppo":
        ppo_table(args)
        return 0
    if not args.robot_only:
        toy_text(args)
    if args.robot or args.robot_only:
        robot_table(args)
    return 0


def toy_text(args: argparse.Namespace) -> None:
    """The Q-learning benchmark: shield.json, shield.md and the figures."""
    tasks = dict(TASKS)
    if not minigrid_available():
        print(
            "minigrid is not installed (pip install 'reversibility-models[minigrid]'): "
            "running CliffWalking and FrozenLake only"
        )
        tasks.pop("MiniGrid-LavaGapS6-v0")
    if args.tasks:
        tasks = {k: v for k, v in tasks.items() if k in args.tasks}
    if args.quick:
        tasks = {
            k: Task(
                t.name,
                max(20, t.episodes // 10),
                t.max_steps,
                t.alpha,
                t.gamma,
                t.epsilon,
                t.eval_episodes,
                t.n_actions,
            )
            for k, t in tasks.items()
        }
    start = time.perf_counter()
    jobs = [
        (name, shield, seed, task)
        for name, task in tasks.items()
        for shield in SHIELDS
        for seed in range(args.seeds)
    ]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(_run, jobs))
    results = summarize(rows, tasks)
    elapsed = time.perf_counter() - start
    load = os.getloadavg()
    write_json(os.path.join(args.out, "shield.json"), results, elapsed, load)
    table = markdown(results)
    write_file(os.path.join(args.out, "shield.md"), table + "\n")
    figures(rows, results, args.out)
    print(table)
    print(f"{elapsed:.1f} s, load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


def robot_table(args: argparse.Namespace) -> None:
    """The censoring comparison through the shield: robot.json."""
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        futures = [
            pool.submit(robot_walk, arena, actions, seed=seed, learning_steps=3000, walk_steps=1000)
            for arena in ("I", "II")
            for actions in ("1d", "2d")
            for seed in range(1, args.robot_seeds + 1)
        ]
        walks = [f.result() for f in futures]
    write_file(os.path.join(args.out, "robot.json"), json.dumps({"walks": walks}, indent=1))
    lines = [
        "| arena | actions | censored (experiment) | censored (shield) "
        "| uncensored (experiment) | uncensored (wrapper) |",
        "| --- | --- | ---: | ---: | ---: | ---: |",
    ]
    for arena in ("I", "II"):
        for actions in ("1d", "2d"):
            ws = [w for w in walks if w["arena"] == arena and w["actions"] == actions]
            cells = [
                np.mean([w[source][walk] for w in ws])
                for walk in ("censored", "uncensored")
                for source in ("experiment", "shield")
            ]
            lines.append(
                f"| {arena} | {actions.upper()} | " + " | ".join(f"{c:.2f}" for c in cells) + " |"
            )
    write_file(os.path.join(args.out, "robot.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
