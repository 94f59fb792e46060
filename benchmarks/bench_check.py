"""``rv.check`` on compiled worlds beside ``classify``, and the memory of every question.

Two parts:

* **time** (issue 24, criterion 3): on a compiled world of ``m`` transitions
  of which half cannot be reached from the initial state, times
  ``rv.classify(C)`` on the whole world beside ``rv.check(C)`` (which finds
  the reachable half, classifies it and keeps shortest witnesses), checks
  that the verdicts agree on every reachable pair and that the witnesses
  are as long as the breadth-first distance, and prints the ratio;
* **memory** (issue 24, "every question on arrays"): each question runs in
  a process of its own on a world loaded from ``.npy`` files; the peak
  resident memory the question adds beyond the world (``VmHWM`` after the
  question minus ``VmRSS`` before it, the peak reset through
  ``/proc/self/clear_refs``) is printed in bytes per transition. The world's
  backward index is built before the question, as part of the world
  (``CompiledLTS.nbytes`` counts it).

The world (:func:`half_reachable_world`) has two halves of ``m / 2``
transitions on ``m / 8`` states each: a random spanning tree from state 0
plus random transitions, half of them with a return transition, over the
first half; the second half is drawn the same way, and a tenth of its
transitions lead into the first half, so nothing leads out of the first
half and the second cannot be reached from state 0. With ``--prob`` every
transition of a pair gets probability ``1 / |post(s, a)|``.

Run::

    python benchmarks/bench_check.py time --sizes 1000000 10000000
    python benchmarks/bench_check.py memory --sizes 1000000 10000000
    python benchmarks/bench_check.py memory --sizes 1000000 --questions check classify-actions
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import lts
import reversibility as rv

#: Actions of the generated worlds.
N_ACTIONS = 8
#: The definitions the time part checks (the options of rv.check and rv.classify).
DEFINITIONS: dict[str, dict[str, Any]] = {
    "actions": {},
    "sequences-weak": {"reverses": "sequences", "hold": "weak"},
    "strategies-strong-cyclic": {"reverses": "strategies", "hold": "strong-cyclic"},
}


def _half(rng: np.random.Generator, n: int, m: int) -> tuple[Any, Any, Any]:
    """``m`` transitions over ``0..n-1``: a spanning tree from 0, then random ones with returns."""
    child = np.arange(1, n)
    parent = (rng.random(n - 1) * child).astype(np.int64)  # uniform in 0..child-1
    extra = max(int((m - (n - 1)) / 1.5), 0)  # the returns add half of them again
    s = rng.integers(0, n, extra)
    t = rng.integers(0, n, extra)
    back = rng.random(extra) < 0.5  # half of them come with a return transition
    src = np.concatenate([parent, s, t[back]])
    dst = np.concatenate([child, t, s[back]])
    act = rng.integers(0, N_ACTIONS, len(src))
    return src, act, dst


def _blocks(rng: np.random.Generator, n: int, m: int, size: int) -> tuple[Any, Any, Any]:
    """``m`` transitions over ``0..n-1`` in strongly connected blocks of ``size`` states.

    A cycle through each block, a tree of transitions from block to later
    block (so that state 0 reaches every block), then random transitions:
    seven in ten inside a block (half of them with a return), the rest to
    the same or a later block. Blocks are the components: nothing leads
    back to an earlier block.
    """
    x = np.arange(n)
    block = x // size
    first = block * size
    last = np.minimum(first + size, n)
    cycle = np.where(x + 1 < last, x + 1, first)
    nb = int(block[-1]) + 1
    child = np.arange(1, nb)
    parent = (rng.random(nb - 1) * child).astype(np.int64)
    tree_src = parent * size + rng.integers(0, size, nb - 1) % np.maximum(
        np.minimum(size, n - parent * size), 1
    )
    tree_dst = child * size
    extra = max(int((m - n - (nb - 1)) / 1.35), 0)
    s = rng.integers(0, n, extra)
    inside = rng.random(extra) < 0.7
    span = last[s] - first[s]
    t_in = first[s] + rng.integers(0, 1 << 30, extra) % span
    later = np.minimum(block[s] + rng.integers(0, 3, extra), nb - 1)
    t_out = np.minimum(later * size + rng.integers(0, size, extra), n - 1)
    t = np.where(inside, t_in, t_out)
    back = inside & (rng.random(extra) < 0.5)
    src = np.concatenate([x, tree_src, s, t[back]])
    dst = np.concatenate([cycle, tree_dst, t, s[back]])
    act = rng.integers(0, N_ACTIONS, len(src))
    return src, act, dst


def half_reachable_world(
    m: int, *, seed: int, prob: bool = False, block: int | None = None
) -> lts.CompiledLTS:
    """A world of about ``m`` transitions, half of them out of reach of state 0 (see above).

    With ``block``, the components have ``block`` states each
    (:func:`_blocks`); otherwise each half is one random world, most of it
    one strongly connected component.
    """
    rng = np.random.default_rng(seed)
    n = max(m // 8, 2)
    if block is None:
        s1, a1, d1 = _half(rng, n, m // 2)
        s2, a2, d2 = _half(rng, n, m // 2)
    else:
        s1, a1, d1 = _blocks(rng, n, m // 2, block)
        s2, a2, d2 = _blocks(rng, n, m // 2, block)
    into = rng.random(len(d2)) < 0.1
    d2 = np.where(into, rng.integers(0, n, len(d2)), d2 + n)
    C = lts.CompiledLTS.from_arrays(
        2 * n,
        np.concatenate([s1, s2 + n]),
        np.concatenate([a1, a2]),
        np.concatenate([d1, d2]),
        actions=[f"a{j}" for j in range(N_ACTIONS)],
        graph={"initial": 0},
    )
    if prob:
        size = C.pairs().size
        C.prob = 1.0 / np.repeat(size, size)
    return C


def _bfs_distance(C: lts.CompiledLTS, start: int) -> np.ndarray:
    """Breadth-first distances from ``start`` (``-1`` where unreached), by scipy."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import shortest_path

    n = C.n_states
    M = csr_matrix((np.ones(C.n_transitions), (C.src, C.dst)), shape=(n, n))
    dist = shortest_path(M, unweighted=True, indices=start)
    return np.where(np.isinf(dist), -1, dist).astype(np.int64)


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def run_time(m: int, names: list[str], *, seed: int, repeat: int, witnesses: int) -> None:
    t0 = time.perf_counter()
    C = half_reachable_world(m, seed=seed)
    built = time.perf_counter() - t0
    print(
        f"world: {C.n_states} states, {C.n_transitions} transitions "
        f"(built in {built:.1f} s); load average {_load()}"
    )
    dist = _bfs_distance(C, 0)
    reached = dist >= 0
    for name in names:
        options = DEFINITIONS[name]
        times: dict[str, list[float]] = {"classify": [], "check": []}
        verdicts = report = None
        for _ in range(repeat):
            for what in ("classify", "check"):
                t0 = time.perf_counter()
                if what == "classify":
                    verdicts = rv.classify(C, **options)
                else:
                    report = rv.check(C, **options)
                times[what].append(time.perf_counter() - t0)
        assert verdicts is not None and report is not None
        # The verdicts of the reachable pairs, in pair order, against check's.
        ps = C.pairs().src
        same = np.array_equal(verdicts.array[reached[ps]], report.codes == 1)
        # Shortest witnesses: a sample of pairs, against the breadth-first distance.
        rng = np.random.default_rng(seed + 1)
        H = report.world
        hp, ha, _ = H.pairs()
        pick = rng.choice(len(hp), size=min(witnesses, len(hp)), replace=False)
        kept = np.flatnonzero(reached)
        shortest = all(
            len(report.witness(H.states[int(hp[k])], H.actions[int(ha[k])]))
            == dist[kept[int(hp[k])]] + 1
            for k in pick.tolist()
        )
        cl, ch = min(times["classify"]), min(times["check"])
        print(
            f"  {name:<26} classify {cl:7.2f} s   check {ch:7.2f} s   ratio {ch / cl:5.2f}   "
            f"[{report.n_states} reachable states, {report.n_transitions} transitions; "
            f"verdicts equal: {same}; {len(pick)} witnesses shortest: {shortest}; "
            f"best of {repeat}; load average {_load()}]"
        )
        if not (same and shortest):
            raise SystemExit(f"check and classify disagree on {name}")


# --------------------------------------------------------------------------- memory

#: The questions of the memory part: name -> (needs probabilities, the call on C).
QUESTIONS: dict[str, tuple[bool, Callable[[lts.CompiledLTS], Any]]] = {
    "classify-actions": (False, lambda C: rv.classify(C)),
    "classify-actions-weak": (False, lambda C: rv.classify(C, pair="weak", hold="weak")),
    "classify-sequences-weak": (False, lambda C: rv.classify(C, reverses="sequences", hold="weak")),
    "classify-strategies-weak": (
        False,
        lambda C: rv.classify(C, reverses="strategies", hold="weak"),
    ),
    "classify-strategies-strong": (
        False,
        lambda C: rv.classify(C, reverses="strategies", hold="strong"),
    ),
    "classify-strategies-strong-cyclic": (
        False,
        lambda C: rv.classify(C, reverses="strategies", hold="strong-cyclic"),
    ),
    "classify-strategies-strong-cyclic-weak-pairs": (
        False,
        lambda C: rv.classify(C, reverses="strategies", hold="strong-cyclic", pair="weak"),
    ),
    "classify-probability": (
        True,
        lambda C: rv.classify(C, reverses="probability", threshold=0.5),
    ),
    "check": (False, lambda C: rv.check(C)),
    "check-sequences-weak": (False, lambda C: rv.check(C, reverses="sequences", hold="weak")),
    "check-frontier": (False, lambda C: rv.check(C, reverses="sequences", hold="weak")),
    "return-strategy-strong-cyclic": (
        False,
        lambda C: rv.return_strategy(C, {0}, hold="strong-cyclic"),
    ),
    "reversibility-probability": (True, lambda C: rv.reversibility_probability(C)),
}


def _status() -> dict[str, int]:
    fields = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines())
    return {k: int(fields[k].split()[0]) * 1024 for k in ("VmRSS", "VmHWM")}


def measure(folder: str, question: str) -> dict[str, Any]:
    """In this process: load the world, build its backward index, run one question."""
    d = Path(folder)
    meta = json.loads((d / "meta.json").read_text())
    arrays = {k: np.load(d / f"{k}.npy") for k in ("src", "act", "dst")}
    C = lts.CompiledLTS(
        range(meta["n_states"]),
        meta["actions"],
        arrays["src"],
        arrays["act"],
        arrays["dst"],
        graph={"initial": 0, **({"frontier": meta["frontier"]} if "frontier" in question else {})},
        presorted=True,
    )
    prob, call = QUESTIONS[question]
    if prob:
        C.prob = np.load(d / "prob.npy")
    C.in_src  # noqa: B018  (the backward index is part of the world)
    C.pairs()
    world = C.nbytes + sum(a.nbytes for a in C.pairs()) + (C.prob.nbytes if prob else 0)
    Path("/proc/self/clear_refs").write_text("5")  # the peak from here on
    before = _status()["VmRSS"]
    t0 = time.perf_counter()
    call(C)
    seconds = time.perf_counter() - t0
    peak = _status()["VmHWM"]
    return {
        "question": question,
        "transitions": C.n_transitions,
        "seconds": seconds,
        "extra": peak - before,
        "world": world,
    }


def run_memory(m: int, questions: list[str], *, seed: int, block: int | None) -> None:
    C = half_reachable_world(m, seed=seed, prob=True, block=block)
    from reversibility._kernels import scc_labels

    largest = int(np.bincount(scc_labels(C)).max())
    print(
        f"world: {C.n_states} states, {C.n_transitions} transitions, largest component "
        f"{largest} states; "
        f"arrays {C.nbytes / C.n_transitions:.1f} B/transition with the backward index; "
        f"load average {_load()}"
    )
    with tempfile.TemporaryDirectory() as folder:
        for k in ("src", "act", "dst"):
            np.save(Path(folder) / f"{k}.npy", getattr(C, k))
        assert C.prob is not None
        np.save(Path(folder) / "prob.npy", C.prob)
        # A frontier for "check-frontier": one state in a hundred of the reachable half.
        frontier = list(range(1, C.n_states // 2, 100))
        meta = {"n_states": C.n_states, "actions": C.actions, "frontier": frontier}
        (Path(folder) / "meta.json").write_text(json.dumps(meta))
        del C
        for q in questions:
            out = subprocess.run(
                [sys.executable, __file__, "_measure", folder, q],
                capture_output=True,
                text=True,
                check=False,
            )
            if out.returncode:
                print(f"  {q:<45} failed: {out.stderr.strip().splitlines()[-1:]}")
                continue
            r = json.loads(out.stdout)
            print(
                f"  {q:<45} {r['seconds']:8.2f} s   peak beyond the world "
                f"{r['extra'] / 2**20:8.1f} MB = {r['extra'] / r['transitions']:6.1f} B/transition"
                f"   [load average {_load()}]",
                flush=True,
            )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="part", required=True)
    t = sub.add_parser("time")
    t.add_argument("--sizes", type=int, nargs="+", default=[1_000_000, 10_000_000])
    t.add_argument("--definitions", nargs="+", default=list(DEFINITIONS), choices=DEFINITIONS)
    t.add_argument("--repeat", type=int, default=2)
    t.add_argument("--witnesses", type=int, default=2000)
    t.add_argument("--seed", type=int, default=0)
    mem = sub.add_parser("memory")
    mem.add_argument("--sizes", type=int, nargs="+", default=[1_000_000, 10_000_000])
    mem.add_argument("--questions", nargs="+", default=list(QUESTIONS), choices=QUESTIONS)
    mem.add_argument("--seed", type=int, default=0)
    mem.add_argument(
        "--block",
        type=int,
        default=None,
        help="components of this many states (default: one random world per half)",
    )
    inner = sub.add_parser("_measure")
    inner.add_argument("folder")
    inner.add_argument("question")
    args = parser.parse_args(argv)
    if args.part == "_measure":
        print(json.dumps(measure(args.folder, args.question)))
        return
    for m in args.sizes:
        if args.part == "time":
            run_time(
                m, args.definitions, seed=args.seed, repeat=args.repeat, witnesses=args.witnesses
            )
        else:
            run_memory(m, args.questions, seed=args.seed, block=args.block)


if __name__ == "__main__":
    main()
