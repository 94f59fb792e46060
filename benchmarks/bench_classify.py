"""Bulk classification against a straightforward networkx loop (SPEC §8).

For random worlds of 10⁴, 10⁵ and 10⁶ transitions, deterministic and not,
this times :func:`reversibility.classify` on the compiled form beside a
plain networkx loop over the same definition (strong pair, strong holding,
single-action reverses, discrete metric, ``ε = ε' = 0``), checks that the
two agree, and prints transitions per second and the ratio. A second part
times the tolerance-aware array path (Manhattan metric, ``ε = 1``, on a
slippery grid) beside the per-pair reference :func:`reversibility.is_reversible`.

The baseline loop only looks at ``G.succ`` of a pair's source and of its
outcomes, so for large worlds (``--sample``) it is timed on a random sample
of pairs, run on the subgraph holding exactly the edges it reads, and
scaled to all pairs; the output says so.

Run::

    python benchmarks/bench_classify.py            # 10^4, 10^5, 10^6
    python benchmarks/bench_classify.py --sizes 10000 --repeat 5
    python benchmarks/bench_classify.py --sizes 1000000 --graph-only

The first line printed compares ``classify`` on a networkx world of the
largest size with one bare pass over its edges, and times ``classify`` on
the compiled form (issue 13, criterion 4).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Iterable
from typing import Any
from unittest import mock

import networkx as nx
import numpy as np

import lts
import lts.compiled
import reversibility as rv
from lts.metrics import manhattan

#: Worlds with at least this many transitions time the baseline on a sample.
SAMPLE_FROM = 200_000
SAMPLE_PAIRS = 20_000


def random_world(m: int, *, deterministic: bool, seed: int) -> lts.CompiledLTS:
    """A random world of ``m`` transitions, about half of them with a return edge.

    ``m / 4`` states and 8 actions. Transitions come in three kinds: drawn
    uniformly, pairs ``s -a-> t``, ``t -b-> s`` (so that every branch of the
    definition occurs: undoable or not, one outcome or several), and
    nondeterminism from repeated ``(s, a)``. A deterministic world keeps the
    first transition of each ``(s, a)``. Extra transitions are drawn and the
    world is cut down to exactly ``m`` distinct ones.
    """
    rng = np.random.default_rng(seed)
    n, k = max(m // 4, 2), 8
    draw = int(m * 1.6)
    s = rng.integers(0, n, draw // 2)
    a = rng.integers(0, k, draw // 2)
    t = rng.integers(0, n, draw // 2)
    # Interleave each forward transition with its return so that the cut
    # below keeps both halves of most pairs.
    src = np.stack([s, t], axis=1).ravel()
    act = np.stack([a, rng.integers(0, k, draw // 2)], axis=1).ravel()
    dst = np.stack([t, s], axis=1).ravel()
    # Every third return is replaced by a uniform transition.
    noise = np.arange(1, len(src), 6)
    dst[noise] = rng.integers(0, n, len(noise))
    key = (src.astype(np.int64) * k + act) * n + dst
    if deterministic:
        key = src.astype(np.int64) * k + act
    _, first = np.unique(key, return_index=True)
    first = np.sort(first)[:m]
    return lts.CompiledLTS.from_arrays(
        n, src[first], act[first], dst[first], actions=list(range(k))
    )


def baseline(G: nx.MultiDiGraph, pairs: Iterable[tuple[Any, Any]]) -> dict[tuple[Any, Any], bool]:
    """Strong pair, strong holding, single actions, exact: a plain networkx loop."""
    result = {}
    for s, a in pairs:
        outcomes = [t for t, keys in G.succ[s].items() if a in keys]
        ok = True
        for t in outcomes:
            by_action: dict[Any, set[Any]] = {}
            for y, keys in G.succ[t].items():
                for b in keys:
                    by_action.setdefault(b, set()).add(y)
            if not any(ys == {s} for ys in by_action.values()):
                ok = False
                break
        result[(s, a)] = ok
    return result


def subgraph_for(C: lts.CompiledLTS, sources: np.ndarray) -> nx.MultiDiGraph:
    """The edges the baseline reads for pairs at ``sources``: theirs and their outcomes'."""
    ptr = C.out_ptr

    def out_edges(states: np.ndarray) -> np.ndarray:
        lo, hi = ptr[states], ptr[states + 1]
        ranges = [np.arange(a, b) for a, b in zip(lo, hi, strict=True)]
        return np.concatenate(ranges) if ranges else np.zeros(0, dtype=np.int64)

    first = out_edges(np.unique(sources)).astype(np.int64)
    second = out_edges(np.unique(C.dst[first])).astype(np.int64)
    edges = np.union1d(first, second)
    G = nx.MultiDiGraph()
    G.add_edges_from(
        zip(C.src[edges].tolist(), C.dst[edges].tolist(), C.act[edges].tolist(), strict=True)
    )
    return G


def best_of(repeat: int, fn: Callable[[], Any]) -> tuple[float, Any]:
    best, value = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value


def run(m: int, *, deterministic: bool, repeat: int, seed: int) -> None:
    C = random_world(m, deterministic=deterministic, seed=seed)
    ps, pa, _ = C.pairs()
    ours_s, verdicts = best_of(repeat, lambda: rv.classify(C))
    ours = verdicts.array
    kind = "det" if deterministic else "nondet"
    if C.n_transitions >= SAMPLE_FROM:
        rng = np.random.default_rng(seed + 1)
        pick = np.sort(rng.choice(len(ps), size=min(SAMPLE_PAIRS, len(ps)), replace=False))
        G = subgraph_for(C, ps[pick])
        sample = list(zip(ps[pick].tolist(), pa[pick].tolist(), strict=True))
        base_s, base = best_of(1, lambda: baseline(G, sample))
        base_s *= len(ps) / len(pick)
        agree = all(base[p] == bool(ours[i]) for p, i in zip(sample, pick, strict=True))
        how = f"baseline timed on {len(pick)} of {len(ps)} pairs and scaled"
    else:
        G = C.to_graph()
        pairs = list(zip(ps.tolist(), pa.tolist(), strict=True))
        base_s, base = best_of(1, lambda: baseline(G, pairs))
        agree = all(base[p] == bool(v) for p, v in zip(pairs, ours, strict=True))
        graph_s, answers = best_of(1, lambda: rv.classify(G))
        agree = agree and answers == base
        how = f"baseline on all pairs; classify(graph) incl. compile {graph_s * 1e3:.1f} ms"
    if not agree:
        raise SystemExit(f"classify and the baseline disagree on the {kind} world of {m}")
    mt = C.n_transitions
    print(
        f"{mt:>9} transitions {kind:>6}: classify {ours_s * 1e3:8.1f} ms "
        f"({mt / ours_s / 1e6:6.2f} M tr/s)  networkx loop {base_s * 1e3:9.1f} ms "
        f"({mt / base_s / 1e6:6.3f} M tr/s)  ratio {base_s / ours_s:6.1f}x  "
        f"[{how}; {int(ours.sum())} of {len(ps)} pairs reversible]"
    )


def grid_world(m: int, *, seed: int) -> lts.CompiledLTS:
    """A slippery grid of about ``m`` transitions on ``(x, y)`` states.

    ``m / 2`` cells; each transition moves one step east, west, north or
    south, and one in five slips a second step (clipped at the walls), so
    tolerances matter: a return one cell off is within ``ε = 1``.
    """
    rng = np.random.default_rng(seed)
    side = max(int(np.sqrt(m / 2)), 2)
    n = side * side
    s = rng.integers(0, n, m)
    a = rng.integers(0, 4, m)
    x, y = s // side, s % side
    dx = np.array([1, -1, 0, 0])[a]
    dy = np.array([0, 0, 1, -1])[a]
    step = 1 + (rng.random(m) < 0.2)
    tx = np.clip(x + dx * step, 0, side - 1)
    ty = np.clip(y + dy * step, 0, side - 1)
    states = [(i // side, i % side) for i in range(n)]
    return lts.CompiledLTS.from_arrays(
        n, s, a, tx * side + ty, states=states, actions=["E", "W", "N", "S"]
    )


def run_metric(m: int, *, repeat: int, seed: int, sample: int = 2000) -> None:
    """Manhattan with ε = 1: our array path beside the per-pair reference on a sample."""
    C = grid_world(m, seed=seed)
    options: dict[str, Any] = {"metric": manhattan, "eps": 1.0}
    ours_s, verdicts = best_of(repeat, lambda: rv.classify(C, **options))
    ours = verdicts.array
    ps, pa, _ = C.pairs()
    rng = np.random.default_rng(seed + 2)
    pick = np.sort(rng.choice(len(ps), size=min(sample, len(ps)), replace=False))
    H = subgraph_for(C, ps[pick])
    # The subgraph has index labels; the reference needs the tuple states and action names.
    G = nx.MultiDiGraph()
    G.add_edges_from((C.states[u], C.states[v], C.actions[k]) for u, v, k in H.edges(keys=True))
    pairs = [(C.states[s], C.actions[a]) for s, a in zip(ps[pick], pa[pick], strict=True)]

    def reference() -> list[bool]:
        return [rv.is_reversible(G, s, a, **options) for s, a in pairs]

    ref_s, ref = best_of(1, reference)
    ref_s *= len(ps) / len(pick)
    if ref != [bool(ours[i]) for i in pick]:
        raise SystemExit(f"classify and the reference disagree on the grid world of {m}")
    mt = C.n_transitions
    print(
        f"{mt:>9} transitions grid, manhattan eps=1: classify {ours_s * 1e3:8.1f} ms "
        f"({mt / ours_s / 1e6:6.2f} M tr/s)  reference {ref_s * 1e3:9.1f} ms "
        f"({mt / ref_s / 1e6:6.3f} M tr/s)  ratio {ref_s / ours_s:6.1f}x  "
        f"[reference timed on {len(pick)} of {len(ps)} pairs and scaled]"
    )


def run_definitions(m: int, *, repeat: int, seed: int) -> None:
    """Our time for the other definitions and tolerances (no baseline)."""
    C = random_world(m, deterministic=False, seed=seed)
    definitions: list[dict[str, Any]] = [
        {"pair": "strong", "hold": "strong"},
        {"pair": "strong", "hold": "weak"},
        {"pair": "weak", "hold": "strong"},
        {"pair": "weak", "hold": "weak"},
        {"eps_prime": float("inf")},
        {"eps": float("inf")},
    ]
    for options in definitions:
        secs, _ = best_of(repeat, lambda: rv.classify(C, **options))  # noqa: B023
        shown = ", ".join(f"{k}={v!r}" for k, v in options.items())
        print(f"{C.n_transitions:>9} transitions nondet: classify({shown}) {secs * 1e3:8.1f} ms")


def clocks(repeat: int, fn: Callable[[], Any]) -> tuple[float, float]:
    """Best wall-clock and best CPU seconds of ``repeat`` runs of ``fn``.

    The result is held until the clocks are read, so freeing it (or the
    previous run's) is not timed: a caller keeps what ``classify`` returns.
    """
    wall = cpu = float("inf")
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        result = fn()
        wall = min(wall, time.perf_counter() - w)
        cpu = min(cpu, time.process_time() - c)
        del result
    return wall, cpu


def run_graph(m: int, *, repeat: int, seed: int) -> None:
    """``classify`` on a networkx world beside one bare pass over its edges (issue 13, crit. 4).

    The target: ``classify(G)`` — checking, compiling, classifying and
    building the dictionary — within 2x one ``for _ in G.edges(keys=True)``;
    ``classify`` on the compiled form within 0.2 s. CPU time is printed
    beside wall-clock time because the machine is shared.
    """
    C = random_world(m, deterministic=False, seed=seed)
    G = C.to_graph()

    def bare() -> None:
        for _ in G.edges(keys=True):
            pass

    b_wall, b_cpu = clocks(repeat, bare)
    k_wall, k_cpu = clocks(repeat, lambda: lts.compile(G))
    g_wall, g_cpu = clocks(repeat, lambda: rv.classify(G))
    # The answer read whole, as the dictionary it used to be: every key built.
    d_wall, _ = clocks(repeat, lambda: dict(rv.classify(G).items()))
    Cg = lts.compile(G)
    c_wall, c_cpu = clocks(repeat, lambda: rv.classify(Cg))
    assert rv.classify(Cg).array.tolist() == list(rv.classify(G).values())
    built = lts.compiled.walk is not None
    print(
        f"{G.number_of_edges():>9} edges networkx: bare pass {b_wall * 1e3:7.1f} ms "
        f"(cpu {b_cpu * 1e3:7.1f}) | compile {k_wall * 1e3:7.1f} ms ({k_wall / b_wall:4.2f}x, "
        f"cpu {k_cpu / b_cpu:4.2f}x) | classify(G) {g_wall * 1e3:7.1f} ms "
        f"ratio {g_wall / b_wall:4.2f}x (cpu {g_cpu / b_cpu:4.2f}x; target <= 2) | "
        f"dict(classify(G).items()) {d_wall * 1e3:7.1f} ms ratio {d_wall / b_wall:4.2f}x | "
        f"classify(C) {c_wall * 1e3:6.1f} ms (cpu {c_cpu * 1e3:6.1f}; target <= 200) | "
        f"lts._adjacency {'built' if built else 'NOT built: pure Python'}"
    )
    if built:  # the same calls as an install without the extension makes them
        with (
            mock.patch.object(lts.compiled, "walk", None),
            mock.patch.object(lts.compiled, "label_pairs", None),
        ):
            p_wall, _ = clocks(repeat, lambda: lts.compile(G))
            q_wall, q_cpu = clocks(repeat, lambda: rv.classify(G))
        print(
            f"{'':>9} without lts._adjacency (pure Python): compile {p_wall * 1e3:7.1f} ms "
            f"({p_wall / b_wall:4.2f}x) | classify(G) {q_wall * 1e3:7.1f} ms "
            f"ratio {q_wall / b_wall:4.2f}x (cpu {q_cpu / b_cpu:4.2f}x)"
        )
    # lts.compile(G) on the same world with a probability on every edge (an
    # MDP, as lts.from_gymnasium makes): it reads each edge's data too.
    for _, _, attrs in G.edges(data=True):
        attrs["prob"] = 0.5
    m_wall, _ = clocks(repeat, lambda: lts.compile(G))
    ratio = m_wall / b_wall
    line = f"{'':>9} with prob on every edge: compile {m_wall * 1e3:7.1f} ms ({ratio:4.2f}x)"
    if built:
        with mock.patch.object(lts.compiled, "walk", None):
            n_wall, _ = clocks(repeat, lambda: lts.compile(G))
        line += f" | without lts._adjacency {n_wall * 1e3:7.1f} ms ({n_wall / b_wall:4.2f}x)"
    print(line)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10**4, 10**5, 10**6])
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs of ours")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--graph-only", action="store_true", help="only the networkx-world comparison"
    )
    args = parser.parse_args()
    run_graph(max(args.sizes), repeat=args.repeat, seed=args.seed)
    if args.graph_only:
        return
    for m in args.sizes:
        for deterministic in (True, False):
            run(m, deterministic=deterministic, repeat=args.repeat, seed=args.seed)
    run_definitions(max(args.sizes), repeat=args.repeat, seed=args.seed)
    for m in args.sizes:
        run_metric(m, repeat=args.repeat, seed=args.seed)


if __name__ == "__main__":
    main()
