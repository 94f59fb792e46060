"""Benchmark: classification over sequences and over return strategies.

Prints the project's figure beside a straightforward baseline run in the same
process, and their ratio:

* ``classify(reverses="sequences", hold="weak")`` on ~10⁶ transitions
  (strongly connected components, array code) against one
  ``networkx.has_path(G, t, s)`` per transition, timed on a sample and
  scaled to all transitions;
* ``classify(reverses="strategies")`` for each guarantee on ~10⁴ and ~10⁵
  transitions against a naive per-source fixpoint over the whole world
  (sets, as in the textbook definition), timed on a sample of sources and
  scaled to all sources.

The worlds are "rooms": clusters of states with random (for strategies,
nondeterministic) moves inside a room and one-way doors to later rooms, so
there are many strongly connected components of moderate size; and, for
strategies, slippery grids that are one strongly connected component (the
hard case for the per-component games).

Run: ``python benchmarks/bench_reversals.py`` (``--quick`` for a smaller run).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import networkx as nx
import numpy as np

import reversibility as rv
from lts.compiled import CompiledLTS


def rooms_world(
    n_transitions: int,
    *,
    room: int,
    actions: int,
    branching: int,
    door_rate: float,
    seed: int,
) -> CompiledLTS:
    """A random world of rooms; about ``n_transitions`` transitions.

    Each state has ``actions`` actions with ``1..branching`` outcomes each,
    mostly inside its room; a fraction ``door_rate`` of the outcomes go to a
    random state of a later room (one-way doors).
    """
    rng = np.random.default_rng(seed)
    per_state = actions * (1 + branching) / 2
    n = max(room, int(n_transitions / per_state) // room * room)
    src_l, act_l, dst_l = [], [], []
    states = np.arange(n)
    for a in range(actions):
        k = rng.integers(1, branching + 1, size=n)
        src = np.repeat(states, k)
        base = src // room * room
        dst = base + rng.integers(0, room, size=len(src))
        door = rng.random(len(src)) < door_rate
        later = base[door] + room + rng.integers(0, max(1, n - room), size=int(door.sum()))
        dst[door] = np.minimum(later, n - 1)
        src_l.append(src)
        act_l.append(np.full(len(src), a))
        dst_l.append(dst)
    return CompiledLTS.from_arrays(
        n, np.concatenate(src_l), np.concatenate(act_l), np.concatenate(dst_l)
    )


def slippery_grid(width: int) -> CompiledLTS:
    """A FrozenLake-like slippery grid without holes: one strongly connected component.

    Each of the four moves goes in its direction or one of the two
    perpendicular ones; walls keep the agent in place.
    """
    moves = [(0, -1), (1, 0), (0, 1), (-1, 0)]
    r, c = np.divmod(np.arange(width * width), width)
    src_l, act_l, dst_l = [], [], []
    for a in range(4):
        for k in (a - 1, a, a + 1):
            dr, dc = moves[k % 4]
            rr = np.clip(r + dr, 0, width - 1)
            cc = np.clip(c + dc, 0, width - 1)
            src_l.append(r * width + c)
            act_l.append(np.full(width * width, a))
            dst_l.append(rr * width + cc)
    return CompiledLTS.from_arrays(
        width * width, np.concatenate(src_l), np.concatenate(act_l), np.concatenate(dst_l)
    )


def timed(f: Callable[[], Any], repeat: int = 1) -> tuple[float, Any]:
    best, value = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = f()
        best = min(best, time.perf_counter() - t0)
    return best, value


def bench_sequences(m: int, sample: int, seed: int) -> None:
    C = rooms_world(m, room=100, actions=5, branching=1, door_rate=0.05, seed=seed)
    print(f"sequences, hold=weak: {C.n_states} states, {C.n_transitions} transitions")
    t_mask, verdicts = timed(lambda: rv.classify(C, reverses="sequences", hold="weak"), repeat=3)
    mask = verdicts.array
    t_keys, result = timed(lambda: C.pair_dict(mask), repeat=1)
    t_dict = t_mask + t_keys
    print(f"  {mask.mean():.0%} of the {len(mask)} pairs are reversible")
    print(f"  ours, rv.classify(compiled world, reverses='sequences'): {t_mask:8.3f} s")
    print(f"  ours, plus the {{(s, a): bool}} dictionary a graph gets: {t_dict:8.3f} s")
    D = nx.DiGraph()
    D.add_nodes_from(range(C.n_states))
    D.add_edges_from(zip(C.src.tolist(), C.dst.tolist(), strict=True))
    rng = np.random.default_rng(seed + 1)
    picks = rng.integers(0, C.n_transitions, size=sample)
    src, dst = C.src.tolist(), C.dst.tolist()
    t0 = time.perf_counter()
    answers = [nx.has_path(D, dst[e], src[e]) for e in picks.tolist()]
    t_sample = time.perf_counter() - t0
    baseline = t_sample / sample * C.n_transitions
    print(
        f"  baseline networkx.has_path per transition: {t_sample:.3f} s for {sample}, "
        f"scaled to {C.n_transitions}: {baseline:8.1f} s"
    )
    print(
        f"  ratio baseline / ours: {baseline / t_mask:,.0f}x (array), "
        f"{baseline / t_dict:,.0f}x (dictionary)"
    )
    # the sample agrees with our answer (each sampled pair has one outcome here)
    _, _, ptr = C.pairs()
    pair_of = np.searchsorted(ptr, picks, side="right") - 1
    assert all(bool(mask[p]) == ans for p, ans in zip(pair_of.tolist(), answers, strict=True))
    assert len(result) == len(mask)


def naive_winning(succ: dict[int, dict[int, set[int]]], target: int, hold: str) -> set[int]:
    """The textbook fixpoints on Python sets, over the whole world."""

    def mu(ok: Callable[[set[int], set[int]], bool]) -> set[int]:
        Y = {target}
        grown = True
        while grown:
            grown = False
            for x, acts in succ.items():
                if x not in Y and any(ok(outs, Y) for outs in acts.values()):
                    Y.add(x)
                    grown = True
        return Y

    if hold == "weak":
        return mu(lambda outs, Y: bool(outs & Y))
    if hold == "strong":
        return mu(lambda outs, Y: outs <= Y)
    W = set(succ)
    while True:
        S = mu(lambda outs, Y, W=W: bool(outs & Y) and outs <= W)
        if S == W:
            return W
        W = S


def bench_strategies(m: int, sample: int, seed: int, *, grid: int = 0) -> None:
    if grid:
        C = slippery_grid(grid)
        kind = f"slippery {grid}x{grid} grid, one component"
    else:
        C = rooms_world(m, room=40, actions=4, branching=3, door_rate=0.03, seed=seed)
        kind = "rooms"
    n_sources = len(np.unique(C.pairs()[0]))
    print(f"strategies ({kind}): {C.n_states} states, {C.n_transitions} transitions")
    succ: dict[int, dict[int, set[int]]] = {i: {} for i in range(C.n_states)}
    for s, a, t in zip(C.src.tolist(), C.act.tolist(), C.dst.tolist(), strict=True):
        succ[s].setdefault(a, set()).add(t)
    rng = np.random.default_rng(seed + 2)
    sources = rng.choice(n_sources, size=min(sample, n_sources), replace=False).tolist()
    for hold in ("weak", "strong", "strong-cyclic"):
        t_ours, verdicts = timed(lambda hold=hold: rv.classify(C, reverses="strategies", hold=hold))
        result = C.pair_dict(verdicts.array)
        t0 = time.perf_counter()
        for s in sources:
            win = naive_winning(succ, s, hold)
            for a, outs in succ[s].items():
                assert result[s, a] == (outs <= win), (s, a, hold)
        t_sample = time.perf_counter() - t0
        baseline = t_sample / len(sources) * n_sources
        share = sum(result.values()) / len(result)
        print(
            f"  hold={hold:13s} ({share:4.0%} reversible) ours {t_ours:7.3f} s | "
            f"baseline naive per-source fixpoint {t_sample:.2f} s for {len(sources)} "
            f"sources, scaled to {n_sources}: "
            f"{baseline:9.1f} s | ratio {baseline / t_ours:,.0f}x"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller worlds")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.quick:
        bench_sequences(100_000, 100, args.seed)
        bench_strategies(10_000, 3, args.seed)
    else:
        bench_sequences(1_000_000, 300, args.seed)
        bench_strategies(10_000, 5, args.seed)
        bench_strategies(100_000, 3, args.seed)
        bench_strategies(0, 2, args.seed, grid=60)
        bench_strategies(0, 1, args.seed, grid=100)


if __name__ == "__main__":
    main()
