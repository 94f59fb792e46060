"""Benchmark: the modes of exploration beside a hand-written BFS, each in a process of its own.

Modes, on the same system:

* ``hand`` — what a user writes without the library: a ``dict`` of seen
  states, a ``deque`` and a list of ``(s, a, t)`` triples;
* ``graph`` — ``lts.explore`` (a networkx world) and ``compiled`` —
  ``lts.explore(..., compiled=True)`` (a ``CompiledLTS``, no networkx);
* ``arrays`` — ``lts.explore_arrays`` with the successor function written
  on int64 arrays;
* ``workers`` — ``lts.explore(..., workers=2, compiled=True)`` on local
  processes, and ``cluster`` the same on a Dask ``LocalCluster``.

Systems:

* ``moves5`` — states ``0..n-1`` with five arithmetic moves each (``x+1``,
  ``2x``, ``x+7``, ``3x``, ``x-1`` modulo ``n``): ``n = 200 000`` is 10⁶
  transitions, ``2 000 000`` is 10⁷. A successor function about as cheap as
  one can be, so the exploration's own cost shows. (``graph`` is run at 10⁶
  only: a networkx world of 10⁷ edges needs about 5 GB.)
* ``double`` — states ``0..2**24-1`` (16.7 M), two moves (``x+1``, ``2x``
  modulo ``n``: 2 transitions per state), for ``arrays`` alone, with and
  without ``max_states`` (which sizes the table once).
* ``puzzle15`` — the 4×4 sliding puzzle in 64 bits (a tile per nibble),
  explored from the solved board up to ``max_states=2**24`` (about 2.9
  transitions per state; the bound cuts the search in its 22nd level, so
  the frontier is most of the world).
* ``puzzle50`` — the 3×3 and 2×5 sliding puzzles (181 440 and 1 814 400
  states) whose successor function (written on tuples, as a user would)
  also computes (a loop calibrated on its own calls to cost at least 60 µs a call, so
  at least 50 µs a state, as printed), serial against
  two workers; ``--quick`` takes the 2×4 puzzle (20 160 states).

Every measurement runs in a fresh subprocess (``--child``), so peaks of
memory do not mix: it prints wall and CPU time, states per second and bytes
per state (peak RSS of the process, interpreter included, over the states;
for ``workers``, of the coordinator, with the workers' peak beside it).
Ratios are against ``hand`` on the same system (wall time), or against the
serial ``compiled`` run for ``puzzle50``. Timings on a shared machine move
with its load: the load average is printed at the start and the end.

Run: ``python benchmarks/bench_explore.py`` (about ten minutes on a quiet 2-core machine;
``--quick`` for 10⁵ and 10⁶ transitions, 2**20 states and the 2×4 puzzle, in
about two; ``--only SYSTEM`` for one system).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

import lts

ACTIONS5 = ["inc", "double", "jump", "triple", "dec"]


# --------------------------------------------------------------------------- systems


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


class Moves5:
    """The same five moves on an array of codes (action ids index :data:`ACTIONS5`)."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __call__(self, codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k, n = len(codes), self.n
        index = np.tile(np.arange(k, dtype=np.int64), 5)
        action = np.repeat(np.arange(5, dtype=np.int8), k)
        nxt = np.concatenate(
            [(codes + 1) % n, (2 * codes) % n, (codes + 7) % n, (3 * codes) % n, (codes - 1) % n]
        )
        return index, action, nxt


class Double:
    """States ``0..n-1``, ``x+1`` and ``2x`` modulo ``n``: two transitions per state."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __call__(self, codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = len(codes)
        index = np.empty(2 * k, dtype=np.int64)
        index[:k] = np.arange(k)
        index[k:] = index[:k]
        nxt = np.empty(2 * k, dtype=np.int64)
        np.add(codes, 1, out=nxt[:k])
        np.multiply(codes, 2, out=nxt[k:])
        nxt %= self.n
        action = np.zeros(2 * k, dtype=np.int8)
        action[k:] = 1
        return index, action, nxt


class Puzzle15:
    """The 4×4 sliding puzzle on codes: the tile at cell ``i`` in bits ``4i..4i+3``, 0 the blank.

    A move slides a tile into the blank (the blank goes up, down, left or
    right: actions 0..3); the code changes in the two nibbles.
    """

    SHIFTS = np.arange(0, 64, 4, dtype=np.int64)

    def __call__(self, codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = len(codes)
        nibbles = (codes[:, None] >> self.SHIFTS) & 15
        blank = np.argmax(nibbles == 0, axis=1)
        row, col = blank // 4, blank % 4
        rows = np.arange(k)
        index, action, nxt = [], [], []
        for a, (ok, delta) in enumerate(((row > 0, -4), (row < 3, 4), (col > 0, -1), (col < 3, 1))):
            i = np.flatnonzero(ok)
            other = blank[i] + delta
            tile = nibbles[rows[i], other]
            index.append(i)
            action.append(np.full(len(i), a, dtype=np.int8))
            nxt.append(codes[i] + (tile << (4 * blank[i])) - (tile << (4 * other)))
        return np.concatenate(index), np.concatenate(action), np.concatenate(nxt)


#: The 15-puzzle solved: tile i+1 at cell i, the blank last.
PUZZLE15_GOAL = sum((i + 1) << (4 * i) for i in range(15))


def puzzle_successors(cols: int) -> Callable[[tuple[int, ...]], list[tuple[str, tuple[int, ...]]]]:
    """The sliding puzzle with ``cols`` columns on tuples (the blank is 0), as a user writes it."""

    def successors(board: tuple[int, ...]) -> list[tuple[str, tuple[int, ...]]]:
        b = board.index(0)
        r, c = divmod(b, cols)
        out = []
        for name, ok, j in (
            ("up", r > 0, b - cols),
            ("down", b + cols < len(board), b + cols),
            ("left", c > 0, b - 1),
            ("right", c < cols - 1, b + 1),
        ):
            if ok:
                cells = list(board)
                cells[b], cells[j] = cells[j], 0
                out.append((name, tuple(cells)))
        return out

    return successors


#: What the puzzle50 successor function is calibrated to cost a call: above the 50 µs of
#: issue 23 by a margin, as the machine's speed drifts by a fifth between calibration and run.
SUCCESSOR_COST = 60e-6


def busy(iterations: int) -> int:
    """Computation standing for an expensive step of a simulator."""
    x = 0
    for i in range(iterations):
        x += i * i
    return x


class Slow:
    """A successor function that also computes for a while (picklable: module level)."""

    def __init__(self, successors: Callable[[Any], Any], iterations: int) -> None:
        self.successors, self.iterations = successors, iterations

    def __call__(self, state: Any) -> Any:
        busy(self.iterations)
        return self.successors(state)


def calibrate(seconds: float = 50e-6) -> int:
    """Iterations of :func:`busy` that take about ``seconds`` here (the fastest of a few)."""
    n = 2000
    best = min(_time(lambda: busy(n)) for _ in range(200))
    return max(1, int(n * seconds / best))


def sample_states(cols: int, size: int, count: int = 2000) -> list[tuple[int, ...]]:
    """The first ``count`` states of the puzzle's breadth-first search."""
    C = lts.explore((*range(1, size), 0), puzzle_successors(cols), max_states=count, compiled=True)
    return list(C.states)


def call_cost(successors: Callable[[Any], Any], states: list[Any]) -> float:
    """Mean seconds per call of ``successors`` over ``states`` (the median of five passes)."""
    passes = []
    for _ in range(5):
        t = time.perf_counter()
        for x in states:
            successors(x)
        passes.append(time.perf_counter() - t)
    return sorted(passes)[2] / len(states)


def calibrate_successor(cols: int, size: int, seconds: float) -> tuple[int, float]:
    """Iterations of busy work that make the puzzle's successor function cost ``seconds`` a call.

    Measured on the calls themselves (puzzle logic included, as the search
    makes them) and raised until a measurement is at least ``seconds``, so
    the function costs at least that per state. Returns the iterations and
    the last measured cost.
    """
    states = sample_states(cols, size)
    n = calibrate(seconds)
    for _ in range(20):
        cost = call_cost(Slow(puzzle_successors(cols), n), states)
        if cost >= seconds:
            return n, cost
        n = max(n + 1, int(n * seconds / cost) + 1)
    raise SystemExit(f"could not calibrate a {seconds * 1e6:.0f} µs successor function")


def _time(f: Callable[[], Any]) -> float:
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def hand_bfs(initial: Any, successors: Callable[[Any], Any]) -> tuple[dict[Any, None], list[Any]]:
    """The baseline: breadth-first search with a dict and a deque, keeping the transitions."""
    seen: dict[Any, None] = {initial: None}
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


# --------------------------------------------------------------------------- one measurement


def measure(mode: str, system: str, size: int, extra: dict[str, Any]) -> dict[str, Any]:
    """One run of ``mode`` on ``system``, in this (fresh) process."""
    if system == "moves5":
        initial: Any = 0
        successors: Any = make_successors(size)
        vectorised: Any = Moves5(size)
        actions: list[Any] | None = ACTIONS5
    elif system == "double":
        initial, vectorised, actions = 0, Double(size), ["inc", "double"]
    elif system == "puzzle15":
        initial, vectorised, actions = PUZZLE15_GOAL, Puzzle15(), ["up", "down", "left", "right"]
    elif system == "puzzle50":
        cols = extra["cols"]
        initial = (*range(1, size), 0)
        successors = Slow(puzzle_successors(cols), extra["iterations"])
    else:
        raise SystemExit(f"unknown system {system!r}")
    gc.collect()
    t, c = time.perf_counter(), time.process_time()
    if mode == "hand":
        seen, ts = hand_bfs(initial, successors)
        states, transitions = len(seen), len(set(ts))
    elif mode == "graph":
        G = lts.explore(initial, successors, progress=False)
        states, transitions = G.number_of_nodes(), G.number_of_edges()
    elif mode in ("compiled", "workers", "cluster"):
        options: dict[str, Any] = {}
        if mode == "workers":
            options = {"workers": 2}
        elif mode == "cluster":
            options = {"workers": 2, "scheduler": "local-cluster"}
        C = lts.explore(initial, successors, compiled=True, progress=False, **options)
        states, transitions = C.n_states, C.n_transitions
    elif mode == "arrays":
        C = lts.explore_arrays(
            initial,
            vectorised,
            actions=actions,
            max_states=extra.get("max_states"),
            progress=False,
        )
        states, transitions = C.n_states, C.n_transitions
    else:
        raise SystemExit(f"unknown mode {mode!r}")
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    return {
        "mode": mode,
        "system": system,
        "size": size,
        "wall": wall,
        "cpu": cpu,
        "states": states,
        "transitions": transitions,
        "peak": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "children_peak": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024,
        "children_cpu": _children_cpu(),
        **{k: v for k, v in extra.items() if k == "max_states"},
    }


def _children_cpu() -> float:
    """CPU seconds of this process's ended children (the worker processes)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_child(mode: str, system: str, size: int, extra: dict[str, Any]) -> dict[str, Any]:
    """``measure`` in a fresh interpreter (its peak memory is its own)."""
    out = subprocess.run(
        [sys.executable, __file__, "--child", mode, system, str(size), json.dumps(extra)],
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode != 0:
        raise SystemExit(f"{mode} on {system} failed:\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- the table


def load() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def report(title: str, rows: list[dict[str, Any]], base: str) -> None:
    ref = next((r for r in rows if r["mode"] == base), None)
    print(f"\n{title}: {rows[0]['states']:,} states, {rows[0]['transitions']:,} transitions")
    print(f"  {'mode':<24}{'wall s':>9}{'cpu s':>9}{'states/s':>13}{'B/state':>9}{'ratio':>8}")
    for r in rows:
        name = r["mode"] + (f" (max_states={r['max_states']:,})" if "max_states" in r else "")
        ratio = f"{r['wall'] / ref['wall']:.2f}x" if ref is not None else ""
        peak = r["peak"] / r["states"]
        extra = (
            f"  (workers: peak {r['children_peak'] / 2**20:.0f} MB, {r['children_cpu']:.2f} CPU s)"
            if r["mode"] in ("workers", "cluster")
            else f"  ({r['wall'] / r['states'] * 1e6:.1f} µs per state)"
            if r["mode"] == "compiled" and r["system"] == "puzzle50"
            else ""
        )
        print(
            f"  {name:<24}{r['wall']:9.2f}{r['cpu']:9.2f}{r['states'] / r['wall']:13,.0f}"
            f"{peak:9.1f}{ratio:>8}{extra}"
        )
        assert r["states"] == rows[0]["states"] and r["transitions"] == rows[0]["transitions"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, in about two minutes")
    parser.add_argument(
        "--only", choices=["moves5", "double", "puzzle15", "puzzle50"], help="one system only"
    )
    parser.add_argument(
        "--rounds", type=int, default=1, help="puzzle50: rounds of the three modes (default 1)"
    )
    parser.add_argument(
        "--puzzles", nargs="*", default=None, help="puzzle50: only these boards (3x3, 2x5)"
    )
    parser.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        mode, system, size, extra = args.child
        print(json.dumps(measure(mode, system, int(size), json.loads(extra))))
        return
    print(f"load average at the start: {load()}")
    quick = args.quick
    if args.only in (None, "moves5"):
        for transitions in (10**5, 10**6) if quick else (10**6, 10**7):
            n = transitions // 5
            modes = ["hand", "graph", "compiled", "arrays", "workers"]
            if transitions > 10**6:
                modes.remove("graph")  # about 5 GB of networkx world
            rows = [run_child(m, "moves5", n, {}) for m in modes]
            report(f"moves5, {transitions:.0e} transitions", rows, "hand")
    if args.only in (None, "double"):
        n = 2**20 if quick else 2**24
        rows = [
            run_child("arrays", "double", n, {}),
            run_child("arrays", "double", n, {"max_states": n}),
        ]
        report("double (2 transitions per state), explore_arrays", rows, "")
    if args.only in (None, "puzzle15"):
        bound = 2**20 if quick else 2**24
        rows = [run_child("arrays", "puzzle15", 16, {"max_states": bound})]
        report("15-puzzle in 64 bits, explore_arrays", rows, "")
    if args.only in (None, "puzzle50"):
        boards = ((2, 4),) if quick else ((3, 3), (2, 5))
        if args.puzzles:
            boards = tuple(b for b in boards if f"{b[0]}x{b[1]}" in args.puzzles)
        for rows_, cols in boards:
            iterations, cost = calibrate_successor(cols, rows_ * cols, SUCCESSOR_COST)
            print(
                f"\npuzzle50 {rows_}x{cols}: {iterations} iterations of busy work; the "
                f"successor function costs {cost * 1e6:.1f} µs a call here (mean over "
                "2000 states, median of five passes)"
            )
            extra = {"iterations": iterations, "cols": cols}
            # Rounds of the three modes one after another: the machine's speed drifts
            # over minutes, so each ratio is of runs seconds apart, and their median
            # is the figure.
            ratios: dict[str, list[float]] = {"workers": [], "cluster": []}
            for r in range(args.rounds):
                rows = [
                    run_child(m, "puzzle50", rows_ * cols, extra)
                    for m in ("compiled", "workers", "cluster")
                ]
                report(
                    f"{rows_}x{cols} sliding puzzle with a ≥ 50 µs successor function, serial "
                    f"against 2 workers (round {r + 1} of {args.rounds})",
                    rows,
                    "compiled",
                )
                for row in rows[1:]:
                    ratios[row["mode"]].append(row["wall"] / rows[0]["wall"])
            if args.rounds > 1:
                print(
                    f"  median ratios over {args.rounds} rounds: "
                    + ", ".join(
                        f"{mode} {statistics.median(v):.2f}x ({', '.join(f'{x:.2f}' for x in v)})"
                        for mode, v in ratios.items()
                    )
                )
    print(f"\nload average at the end: {load()}")


if __name__ == "__main__":
    main()
