"""Per-pair answers are local: a question reads only the part of the world it reaches.

A world of ``--components`` disjoint copies (1,000 by default) of a random
component of about 100 transitions is built as a networkx graph. For
``reverses="sequences"`` and ``reverses="strategies"``, 200
:func:`reversibility.is_reversible` calls on pairs spread over the whole
world are timed beside the same 200 questions asked of one component alone
(a graph of ~100 transitions), in the same process; the ratio whole / alone
should be about 1 (criterion 3 of issue 13). For scale, one compile of the
whole world is timed too: what every call paid before the answers were local.
The answers of both runs are checked to agree.

Run::

    python benchmarks/bench_local.py
    python benchmarks/bench_local.py --components 300 --calls 100
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import networkx as nx
import numpy as np

import lts
import reversibility as rv


def component(seed: int, *, states: int = 30, transitions: int = 100) -> list[tuple[int, str, int]]:
    """A random nondeterministic component: a ring (so returns exist) plus random transitions."""
    rng = np.random.default_rng(seed)
    ring = [(i, "a", (i + 1) % states) for i in range(states)]
    extra = [
        (int(s), str(a), int(t))
        for s, a, t in zip(
            rng.integers(0, states, transitions - states),
            rng.choice(["a", "b", "c"], transitions - states),
            rng.integers(0, states, transitions - states),
            strict=True,
        )
    ]
    return ring + extra


def world(parts: list[tuple[int, str, int]], copies: int) -> nx.MultiDiGraph:
    """``copies`` disjoint copies of one component, states ``(copy, state)``."""
    return lts.from_transitions(((c, s), a, (c, t)) for c in range(copies) for s, a, t in parts)


def timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--components", type=int, default=1000)
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    parts = component(args.seed)
    G = world(parts, args.components)
    alone = world(parts, 1)
    rng = np.random.default_rng(args.seed + 1)
    picks = rng.integers(0, len(parts), args.calls).tolist()
    copies = rng.integers(0, args.components, args.calls).tolist()
    questions = [((c, parts[k][0]), parts[k][1]) for k, c in zip(picks, copies, strict=True)]
    local = [((0, s[1]), a) for s, a in questions]
    print(
        f"world: {args.components} components, {G.number_of_nodes()} states, "
        f"{G.number_of_edges()} transitions; one component: {alone.number_of_edges()}"
    )
    t_compile, _ = timed(lambda: lts.compile(G))
    print(f"  one whole-world compile: {t_compile * 1e3:8.1f} ms (x{args.calls} = what calls paid)")
    options: list[dict[str, Any]] = [
        {"reverses": "sequences", "hold": "weak"},
        {"reverses": "sequences", "hold": "strong", "max_length": 3},
        {"reverses": "strategies", "hold": "strong"},
        {"reverses": "strategies", "hold": "strong-cyclic"},
    ]
    for opts in options:
        rv.is_reversible(alone, *local[0], **opts)  # warm caches and imports once
        t_whole, whole = timed(
            lambda o=opts: [rv.is_reversible(G, s, a, **o) for s, a in questions]
        )
        t_alone, one = timed(lambda o=opts: [rv.is_reversible(alone, s, a, **o) for s, a in local])
        assert whole == one, "a local answer differs from the component's own"
        shown = ", ".join(f"{k}={v!r}" for k, v in opts.items())
        print(
            f"  {shown:45s} {args.calls} calls: whole world {t_whole * 1e3:8.1f} ms | "
            f"one component {t_alone * 1e3:8.1f} ms | ratio {t_whole / t_alone:5.2f} | "
            f"{sum(whole)} reversible"
        )


if __name__ == "__main__":
    main()
