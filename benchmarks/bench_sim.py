"""The pymunk simulator against the clock (SPEC §8, issue: "far faster than real time").

For random full-speed actions, 1D and 2D, in each arena, this runs
:class:`robot.sim.KheperaSim` and reads the state after every action, as
the experiment does, and prints:

* actions per second of wall-clock time;
* the baseline in the same process, the clock a real robot runs on: the
  simulated seconds those actions take, beside the wall seconds they took,
  and their ratio (the real-time factor);
* how many actions stalled; how many times the robot's centre was outside
  the arena shrunk by its radius less 0.5 mm (contacts overlap a little), and
  the deepest overlap of body and wall seen (checked after the clock stops).

A second table compares the two ray casters on the same poses: numpy on
arrays (the default) against pymunk's ``segment_query_first``, eight calls.

Run::

    python benchmarks/bench_sim.py                     # 10^4 actions per case
    python benchmarks/bench_sim.py --actions 100000    # the long run: 10^5 per case
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from robot.constants import BODY_RADIUS_MM
from robot.interface import ACTIONS_1D, ACTIONS_2D
from robot.sim import KheperaSim

#: The robot's centre may come this close to a wall: contacts overlap a little.
OVERLAP_MM = 0.5


def run_case(
    arena: str, actions: tuple[tuple[int, int], ...], n: int, seed: int
) -> dict[str, float]:
    """Run ``n`` random actions from ``actions`` in ``arena``; time it, then check containment.

    The poses are kept and checked after the clock stops, so the check does
    not count against the simulator.
    """
    sim = KheperaSim(arena, seed=seed, record=False)
    rng = np.random.default_rng(seed)
    picks = rng.integers(len(actions), size=n)
    poses = np.empty((n, 2))
    stalls = 0
    start = time.perf_counter()
    for i, k in enumerate(picks):
        stalls += sim.move(*actions[k]).stalled
        sim.state()
        x, y, _ = sim.pose()
        poses[i] = x, y
    wall = time.perf_counter() - start
    margin = BODY_RADIUS_MM - OVERLAP_MM
    escaped = sum(not sim.arena.contains((x, y), margin=margin) for x, y in poses)
    nearest = min(sim.arena.clearance((x, y)) for x, y in poses)
    return {
        "wall": wall,
        "simulated": sim.time,
        "actions_per_s": n / wall,
        "stalls": stalls / n,
        "escaped": escaped,
        "overlap": BODY_RADIUS_MM - nearest,
    }


def ray_case(arena: str, n: int, seed: int) -> tuple[float, float]:
    """Readings per second of the two ray casters, both timed at each pose of a random run."""
    sim = KheperaSim(arena, seed=seed, record=False)
    rng = np.random.default_rng(seed)
    spent = {"arrays": 0.0, "pymunk": 0.0}
    for k in rng.integers(len(ACTIONS_2D), size=n):
        sim.move(*ACTIONS_2D[k])
        for method in ("arrays", "pymunk"):
            start = time.perf_counter()
            sim.ray_distances(method=method)  # type: ignore[arg-type]
            spent[method] += time.perf_counter() - start
    return n / spent["arrays"], n / spent["pymunk"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--actions", type=int, default=10_000, help="actions per case")
    parser.add_argument("--arenas", nargs="+", default=["I", "II", "box"])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    print(f"{args.actions} random full-speed actions per case, state read after each")
    header = (
        f"{'arena':>5} {'set':>3} {'actions/s':>10} {'wall s':>8} {'simulated s':>12} "
        f"{'real-time x':>12} {'stalls':>7} {'left arena':>10} {'overlap mm':>10}"
    )
    print(header)
    print("-" * len(header))
    for arena in args.arenas:
        for label, actions in (("1D", ACTIONS_1D), ("2D", ACTIONS_2D)):
            r = run_case(arena, actions, args.actions, args.seed)
            print(
                f"{arena:>5} {label:>3} {r['actions_per_s']:>10.0f} {r['wall']:>8.2f} "
                f"{r['simulated']:>12.1f} {r['simulated'] / r['wall']:>12.0f} "
                f"{r['stalls']:>7.1%} {r['escaped']:>10d} {r['overlap']:>10.2f}"
            )
    print()
    n_rays = min(args.actions, 5_000)
    print(f"ray casting, {n_rays} poses of a 2D run: readings (8 rays) per second")
    print(f"{'arena':>5} {'arrays':>10} {'pymunk':>10} {'ratio':>7}")
    for arena in args.arenas:
        arrays, queries = ray_case(arena, n_rays, args.seed)
        print(f"{arena:>5} {arrays:>10.0f} {queries:>10.0f} {arrays / queries:>7.2f}")


if __name__ == "__main__":
    main()
