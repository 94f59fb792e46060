"""Benchmark: ``lts.explore`` against a hand-written BFS loop calling the same function.

The system is implicit: states ``0..n-1`` with five actions each (``x+1``,
``2x``, ``x+7``, ``3x``, ``x-1`` modulo ``n``), so ``n = 200 000`` gives
10⁶ transitions, all reachable from ``0``. The baseline is what a user would
write without the library: a ``dict`` of seen states, a ``deque``, and a
list of ``(s, a, t)`` triples. ``lts.explore`` does the same search and
returns a ready networkx world (nodes, successor and predecessor maps). A
second baseline adds what a user needs to get that world by hand:
``MultiDiGraph.add_edges_from`` on the triples. All call the same successor
function once per state. One run each, in the same process; the ratios are
printed (aim: ≤ 1.5× the plain loop). A second system, the 3×3 sliding
puzzle (181 440 states), has a successor function of realistic cost.

Run: ``python benchmarks/bench_explore.py`` (``--quick`` for 10⁵ transitions).
"""

from __future__ import annotations

import argparse
import gc
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import networkx as nx

import lts
from reversibility.examples import sliding_puzzle

ACTIONS = 5


def make_successors(n: int) -> Callable[[int], list[tuple[str, int]]]:
    """The implicit system on ``0..n-1``: five moves per state."""

    def successors(x: int) -> list[tuple[str, int]]:
        return [
            ("inc", (x + 1) % n),
            ("double", (2 * x) % n),
            ("jump", (x + 7) % n),
            ("triple", (3 * x) % n),
            ("dec", (x - 1) % n),
        ]

    return successors


def hand_bfs(initial: int, successors: Callable[[int], Any]) -> tuple[dict[int, None], list[Any]]:
    """The baseline: breadth-first search with a dict and a deque, keeping the transitions."""
    seen: dict[int, None] = {initial: None}
    queue = deque([initial])
    transitions = []
    while queue:
        x = queue.popleft()
        for a, y in successors(x):
            transitions.append((x, a, y))
            if y not in seen:
                seen[y] = None
                queue.append(y)
    return seen, transitions


def timed(f: Callable[[], Any]) -> tuple[float, Any]:
    gc.collect()
    t = time.perf_counter()
    result = f()
    return time.perf_counter() - t, result


def hand_world(initial: Any, successors: Callable[[Any], Any]) -> nx.MultiDiGraph:
    """The second baseline: the same loop, then the world built with ``add_edges_from``."""
    _, transitions = hand_bfs(initial, successors)
    G = nx.MultiDiGraph()
    G.add_edges_from((s, t, a) for s, a, t in transitions)
    return G


def compare(name: str, initial: Any, successors: Callable[[Any], Any]) -> None:
    """One run of each, in this order, and the ratios."""
    t_hand, (seen, ts) = timed(lambda: hand_bfs(initial, successors))
    t_explore, G = timed(lambda: lts.explore(initial, successors, progress=False))
    assert G.number_of_nodes() == len(seen)
    # A repeated (s, a, t) is one transition in a world; the hand loop keeps every one.
    assert G.number_of_edges() == len(set(ts))
    del ts, G
    t_world, H = timed(lambda: hand_world(initial, successors))
    print(f"{name}: {len(seen)} states, {H.number_of_edges()} transitions")
    print(f"  hand-written BFS (dict + deque + list of triples): {t_hand:7.3f} s")
    print(f"  the same, then nx.MultiDiGraph.add_edges_from:    {t_world:7.3f} s")
    print(f"  lts.explore (a networkx world):                   {t_explore:7.3f} s")
    print(
        f"  ratio explore / hand-written BFS: {t_explore / t_hand:.2f}x; "
        f"explore / BFS + add_edges_from: {t_explore / t_world:.2f}x"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="10^5 transitions instead of 10^6")
    args = parser.parse_args()
    n = 20_000 if args.quick else 200_000
    compare("implicit system (5 arithmetic moves)", 0, make_successors(n))
    rows, cols = (2, 4) if args.quick else (3, 3)
    start, successors = sliding_puzzle(rows, cols)
    compare(f"sliding puzzle {rows}x{cols}", start, successors)


if __name__ == "__main__":
    main()
