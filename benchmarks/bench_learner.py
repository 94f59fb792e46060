"""The reversibility learner's predictions per second with 10^5 memories (SPEC §8).

The learner holds ``--memories`` memories of one action (the worst case: all
in one index) and answers one ``predict(s, a)`` call at a time, as the robot
does. Ours is the KD-tree path of :class:`reversibility.empirical.NearestIndex`
(scipy's ``cKDTree`` with ``p=1`` plus a scan of recent memories); the
baseline, in the same process, is the same learner with ``brute_force=True``,
a numpy scan of every memory per prediction. Both must give the same
predictions (same seed); the script checks it.

Two kinds of state:

* ``robot-like`` — the wheel counters at zero (as at a test's start) and the
  eight proximity readings of a robot at a random distance (0–150 mm) and
  heading from a straight wall, through the simulator's IR response table,
  with its sensor noise: most channels at the ambient floor, a few high;
* ``uniform`` — eight readings uniform in 0–1023: no structure at all, the
  worst case for a KD-tree.

A second table times the online case, as in the experiment: after the
memories are in, each step adds one memory and answers three predictions
(about the robot's ratio of forward actions to all actions), so the index
keeps rebuilding its tree and scanning the memories added since.

Run::

    python benchmarks/bench_learner.py                    # 10^5 memories
    python benchmarks/bench_learner.py --memories 10000
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from reversibility.empirical import ReversibilityLearner
from robot.constants import IR_FACING_DEG, IR_NOISE_SD, ir_value

ACTION = (100, 100)
#: The learner's tolerances in the benchmark: the experiment's calibrated ones.
DELTA, EPS = 600.0, 60.0


def robot_like(rng: np.random.Generator, n: int) -> np.ndarray:
    """States of a robot near a straight wall: ``(0, 0, d1, ..., d8)``."""
    dist = rng.uniform(0.0, 150.0, size=n)
    heading = rng.uniform(-math.pi, math.pi, size=n)
    facing = np.radians(np.asarray(IR_FACING_DEG))
    cos = np.cos(facing[None, :] - heading[:, None])
    ray = np.where(cos > 1e-3, dist[:, None] / np.maximum(cos, 1e-3), np.inf)
    table = np.vectorize(ir_value)(ray) + rng.normal(0.0, IR_NOISE_SD, size=ray.shape)
    out = np.zeros((n, 10), dtype=int)
    out[:, 2:] = np.clip(np.rint(table), 0, 1023)
    return out


def uniform(rng: np.random.Generator, n: int) -> np.ndarray:
    """States with eight uniform readings."""
    out = np.zeros((n, 10), dtype=int)
    out[:, 2:] = rng.integers(0, 1024, size=(n, 8))
    return out


def build(states: np.ndarray, returns: np.ndarray, *, brute: bool) -> ReversibilityLearner:
    learner = ReversibilityLearner(delta=DELTA, eps=EPS, seed=0, brute_force=brute)
    for s, r in zip(states, returns, strict=True):
        learner.remember(s, ACTION, r)
    return learner


def rate(learner: ReversibilityLearner, queries: np.ndarray) -> tuple[float, float, list[bool]]:
    """Predictions per second of wall-clock time and of this process's CPU time."""
    learner.predict(queries[0], ACTION)  # the first call builds the tree
    wall, cpu = time.perf_counter(), time.process_time()
    preds = [learner.predict(q, ACTION) for q in queries]
    n = len(queries)
    return n / (time.perf_counter() - wall), n / (time.process_time() - cpu), preds


def online_rate(
    learner: ReversibilityLearner, states: np.ndarray, returns: np.ndarray, queries: np.ndarray
) -> tuple[float, list[bool]]:
    """Predictions per CPU second while memories keep coming: one added per three predictions."""
    learner.predict(queries[0], ACTION)
    preds = []
    cpu = time.process_time()
    for s, r, qs in zip(states, returns, queries.reshape(len(states), 3, -1), strict=True):
        learner.remember(s, ACTION, r)
        preds += [learner.predict(q, ACTION) for q in qs]
    return len(preds) / (time.process_time() - cpu), preds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--memories", type=int, default=100_000)
    parser.add_argument("--queries", type=int, default=10_000)
    parser.add_argument("--baseline-queries", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--online-steps", type=int, default=20_000)
    parser.add_argument("--baseline-steps", type=int, default=100)
    args = parser.parse_args()
    print(f"{args.memories} memories of one action, one predict() call at a time")
    print("(per second of wall clock, and of this process's CPU time: on a shared machine")
    print(" the CPU-time figure is what one free core would do)")
    print("| states | ours, wall | ours, CPU | baseline, wall | baseline, CPU | ratio (CPU) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, draw in (("robot-like", robot_like), ("uniform", uniform)):
        rng = np.random.default_rng(args.seed)
        states = draw(rng, args.memories)
        returns = np.where(rng.random(args.memories) < 0.1, 500.0, 20.0)
        queries = draw(rng, args.queries)
        ours = build(states, returns, brute=False)
        brute = build(states, returns, brute=True)
        ours_wall, ours_cpu, _ = rate(ours, queries)
        # The baseline on a prefix of the same queries, with a fresh learner
        # for both so the random predictions are drawn in the same order.
        fresh = build(states, returns, brute=False)
        _, _, check = rate(fresh, queries[: args.baseline_queries])
        base_wall, base_cpu, base_preds = rate(brute, queries[: args.baseline_queries])
        if check != base_preds:
            raise SystemExit(f"{name}: the KD-tree and the brute-force scan disagree")
        print(
            f"| {name} | {ours_wall:,.0f}/s | {ours_cpu:,.0f}/s | {base_wall:,.0f}/s | "
            f"{base_cpu:,.0f}/s | {ours_cpu / base_cpu:.0f}x |"
        )
    print()
    print(f"online: from {args.memories} memories, one added per three predict() calls")
    print("| states | ours, CPU | baseline, CPU | ratio (CPU) |")
    print("| --- | ---: | ---: | ---: |")
    for name, draw in (("robot-like", robot_like), ("uniform", uniform)):
        rng = np.random.default_rng(args.seed)
        states = draw(rng, args.memories + args.online_steps)
        returns = np.where(rng.random(len(states)) < 0.1, 500.0, 20.0)
        queries = draw(rng, 3 * args.online_steps)
        old, new, few = (
            slice(args.memories),
            slice(args.memories, None),
            slice(args.memories, args.memories + args.baseline_steps),
        )
        ours = build(states[old], returns[old], brute=False)
        ours_cpu, _ = online_rate(ours, states[new], returns[new], queries)
        fresh = build(states[old], returns[old], brute=False)
        brute = build(states[old], returns[old], brute=True)
        first = queries[: 3 * args.baseline_steps]
        _, check = online_rate(fresh, states[few], returns[few], first)
        base_cpu, base_preds = online_rate(brute, states[few], returns[few], first)
        if check != base_preds:
            raise SystemExit(f"{name}, online: the KD-tree and the brute-force scan disagree")
        print(f"| {name} | {ours_cpu:,.0f}/s | {base_cpu:,.0f}/s | {ours_cpu / base_cpu:.0f}x |")


if __name__ == "__main__":
    main()
