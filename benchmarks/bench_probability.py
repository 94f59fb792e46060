"""Benchmark: probabilistic reversibility against Storm, in the same run.

On a random MDP of about 10⁶ transitions in compiled form, prints our time
beside the peer's and their ratio:

* the qualitative regions (probability 0 and probability 1 of reaching the
  goals, maximised over policies) — :func:`reversibility.probability.probability_regions`
  against Storm's ``compute_prob01_states`` for ``Pmax=? [F "goal"]``;
* :func:`reversibility.return_probability` to an absolute precision of
  ``1e-6`` (interval iteration) against Storm's sound numeric method
  (``stormpy.environments.sound()``, absolute precision ``1e-6``), and the
  largest difference of the two answers (each within ``1e-6`` of the truth,
  so at most ``2e-6`` apart).

A second part (issue 22, criterion 3) takes the same grid with 100 goals
and times, beside Storm's prob0/1 on that model, the qualitative questions
that share the one strong-cyclic solver and the one MDP array type:
:func:`reversibility.return_strategy` with ``hold="strong-cyclic"`` to the
goals, and ``classify(C, reverses="strategies")`` with the default hold
(``"strong"``) and with ``hold="strong-cyclic"``, printing each ratio.

Storm is optional (``pip install stormpy``): without it the benchmark says so
and compares with a straightforward value iteration instead (stopped when
successive iterates are within the precision: fast, and unsound).

The MDP: a FrozenLake-like slippery grid (each move goes its way or to
either side, 1/3 each) with 15 % holes and four goals, all absorbing; the
targets are the goals. Paths are long, so value iteration needs many sweeps
and its stopping rule is far off: the hard case for sound methods.

Run: ``python benchmarks/bench_probability.py`` (``--quick`` for 10⁵ transitions;
``--large`` for 10⁷, about 980 × 980 cells: several GB and tens of minutes, most
of them in the two numeric answers; ``--part strategies`` for the second part
alone).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

import reversibility as rv
from lts.compiled import CompiledLTS
from reversibility.probability import probability_regions
from reversibility.probability._certificates import Quotient

PRECISION = 1e-6


def slippery_lake(
    n_transitions: int, *, hole_rate: float = 0.15, goals: int = 4, seed: int = 0
) -> tuple[CompiledLTS, np.ndarray]:
    """A FrozenLake-like slippery square grid of about ``n_transitions`` transitions.

    Each of the four moves goes in its direction or one of the two
    perpendicular ones, with probability 1/3 each (a wall keeps the agent in
    place); a fraction ``hole_rate`` of the cells are holes and ``goals``
    cells are goals, all absorbing. Returns the world and the goal indices.
    """
    rng = np.random.default_rng(seed)
    side = int(np.sqrt(n_transitions / 10.4))  # ~10.4 transitions per cell after merging
    n = side * side
    cells = np.arange(n)
    row, col = cells // side, cells % side
    special = rng.permutation(n)
    goal = special[:goals]
    hole = special[goals : goals + int(hole_rate * n)]
    sink = np.zeros(n, dtype=bool)
    sink[goal] = sink[hole] = True
    moves = [(-1, 0), (0, 1), (1, 0), (0, -1)]
    movers, sinks = cells[~sink], cells[sink]
    srcs, acts, dsts = [sinks], [np.zeros(len(sinks), dtype=np.int64)], [sinks]
    for a in range(4):
        for d in (a, (a + 1) % 4, (a + 3) % 4):
            dr, dc = moves[d]
            to = np.clip(row + dr, 0, side - 1) * side + np.clip(col + dc, 0, side - 1)
            srcs.append(movers)
            acts.append(np.full(len(movers), a))
            dsts.append(to[movers])
    src, act, dst = (np.concatenate(x) for x in (srcs, acts, dsts))
    C = CompiledLTS.from_arrays(n, src, act, dst)
    # Outcomes that coincide (against a wall) merged into one transition: weigh by count.
    key = (src.astype(np.int64) * 4 + act) * n + dst
    ckey = (C.src.astype(np.int64) * 4 + C.act) * n + C.dst
    weight = np.bincount(np.searchsorted(ckey, key), minlength=C.n_transitions).astype(float)
    _, _, ptr = C.pairs()
    C.prob = weight / np.repeat(np.add.reduceat(weight, ptr[:-1]), np.diff(ptr))
    return C, goal


@contextlib.contextmanager
def counting_factorisations() -> Iterator[list[int]]:
    """Count the sparse LU factorisations of certified policy iteration (one per round)."""
    count = [0]
    factor = Quotient.factor

    def counted(self: Quotient, rows: np.ndarray) -> Any:
        count[0] += 1
        return factor(self, rows)

    Quotient.factor = counted  # type: ignore[method-assign]
    try:
        yield count
    finally:
        Quotient.factor = factor  # type: ignore[method-assign]


def best_of(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def storm_model(C: CompiledLTS, goals: np.ndarray) -> tuple[Any, Any]:
    """The same MDP for Storm: one row group per state, one row per pair."""
    import stormpy
    from stormpy import datastructures as ds
    from stormpy import models as md

    ps, _, ptr = C.pairs()
    group_start = np.searchsorted(ps, np.arange(C.n_states))
    rows = np.repeat(np.arange(len(ps)), np.diff(ptr))
    builder = ds.SparseMatrixBuilder[float](
        len(ps), C.n_states, C.n_transitions, True, True, C.n_states
    )
    builder.add_next_values(rows.tolist(), C.dst.tolist(), C.prob.tolist(), group_start.tolist())
    labels = md.StateLabeling(C.n_states)
    labels.add_label("goal")
    labels.set_states("goal", ds.BitVector(C.n_states, goals.tolist()))
    components = md.SparseModelComponents[float](
        transition_matrix=builder.build(), state_labeling=labels
    )
    model = md.SparseMdp[float](components)
    prop = stormpy.parse_properties('Pmax=? [F "goal"]')[0]
    return model, prop


def storm_sound_environment() -> Any:
    from stormpy import environments as en

    env = en.sound()
    mm = env.solver().min_max()
    mm.relative_termination_criterion = False
    return env


def value_iteration(C: CompiledLTS, goals: np.ndarray, tol: float) -> np.ndarray:
    """The straightforward baseline: Jacobi value iteration stopped when iterates are close."""
    import scipy.sparse as sp

    ps, _, ptr = C.pairs()
    P = sp.csr_matrix((C.prob, C.dst, ptr), shape=(len(ps), C.n_states))
    starts = np.flatnonzero(np.r_[True, ps[1:] != ps[:-1]])
    owner = ps[starts]
    v = np.zeros(C.n_states)
    v[goals] = 1.0
    while True:
        new = np.zeros(C.n_states)
        new[owner] = np.maximum.reduceat(P @ v, starts)
        new[goals] = 1.0
        if np.max(np.abs(new - v)) < tol:
            return new
        v = new


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sizes = parser.add_mutually_exclusive_group()
    sizes.add_argument("--quick", action="store_true", help="10⁵ transitions instead of 10⁶")
    sizes.add_argument(
        "--large", action="store_true", help="10⁷ transitions instead of 10⁶ (several GB)"
    )
    parser.add_argument(
        "--repeat", type=int, default=3, help="best of this many runs of the regions"
    )
    parser.add_argument(
        "--part",
        choices=("all", "probability", "strategies"),
        default="all",
        help="which part to run (default: all)",
    )
    parser.add_argument(
        "--goals", type=int, default=100, help="goals of the strategies part (default: 100)"
    )
    args = parser.parse_args()
    size = 100_000 if args.quick else 10_000_000 if args.large else 1_000_000
    if args.part != "strategies":
        probability_part(size, args.repeat)
    if args.part != "probability":
        strategies_part(size, args.repeat, args.goals)


def strategies_part(size: int, repeat: int, goals: int) -> None:
    """The qualitative questions of one solver beside Storm's prob0/1 on the same model."""
    C, goal = slippery_lake(size, goals=goals, seed=0)
    targets = [C.states[g] for g in goal.tolist()]
    print(f"load average: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")
    print(f"strategies part: the same grid with {goals} goals, {C.n_transitions} transitions")
    asks: list[tuple[str, Callable[[], Any]]] = [
        ("probability_regions(C, goals)", lambda: probability_regions(C, targets)),
        (
            'return_strategy(C, goals, hold="strong-cyclic")',
            lambda: rv.return_strategy(C, targets, hold="strong-cyclic"),
        ),
        ('classify(C, reverses="strategies")', lambda: rv.classify(C, reverses="strategies")),
        (
            'classify(C, reverses="strategies", hold="strong-cyclic")',
            lambda: rv.classify(C, reverses="strategies", hold="strong-cyclic"),
        ),
    ]
    ours = [(label, *best_of(ask, repeat)) for label, ask in asks]
    try:
        import stormpy
    except ImportError:
        print("stormpy is not installed: no comparison with Storm here.")
        for label, t, _ in ours:
            print(f"ours  {label:58s} {t * 1e3:8.1f} ms")
        return
    model, prop = storm_model(C, goal)
    t_storm, (p0, p1) = best_of(lambda: stormpy.analysis.compute_prob01_states(model, prop), repeat)
    print(f"Storm prob0/1 (compute_prob01_states)                         {t_storm * 1e3:8.1f} ms")
    for label, t, _ in ours:
        print(f"ours  {label:58s} {t * 1e3:8.1f} ms   ratio ours/Storm {t / t_storm:.2f}x")
    strategy, weak = ours[1][2], rv.return_strategy(C, targets, hold="weak")
    one = {C.state_index(x) for x in strategy.winning}
    positive = {C.state_index(x) for x in weak.winning}
    zero = set(range(C.n_states)) - positive
    print(
        f"strong-cyclic region = Storm's prob1: {one == set(p1)}; "
        f"weak region = the complement of Storm's prob0: {zero == set(p0)}"
    )


def probability_part(size: int, repeat: int) -> None:
    """Regions and ``Pmax`` to four goals beside Storm's."""
    args = argparse.Namespace(repeat=repeat)
    C, goals = slippery_lake(size, seed=0)
    targets = [C.states[g] for g in goals.tolist()]
    print(f"load average: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")
    print(f"MDP: {C.n_states} states, {len(C.pairs()[0])} pairs, {C.n_transitions} transitions")

    t_regions, regions = best_of(lambda: probability_regions(C, targets), args.repeat)
    with counting_factorisations() as factorisations:
        t_prob, ours = best_of(lambda: rv.return_probability(C, targets, precision=PRECISION), 1)
    zero, one = int(regions.zero.sum()), int(regions.one.sum())
    print(f"probability 0: {zero} states, probability 1: {one}, numeric: {C.n_states - zero - one}")
    print(f"ours  prob0/1   {t_regions * 1e3:9.1f} ms")
    print(
        f"ours  Pmax      {t_prob * 1e3:9.1f} ms  ({ours.iterations} sweeps, "
        f"{factorisations[0]} sparse LU factorisations, then {ours.method}; "
        f"bound {ours.bound:.2g}; load average {os.getloadavg()[0]:.2f})"
    )
    try:
        import stormpy
    except ImportError:
        print("stormpy is not installed: no comparison with Storm here.")
        t_vi, vi = best_of(lambda: value_iteration(C, goals, PRECISION), args.repeat)
        print(f"naive value iteration (1e-6 stopping rule) {t_vi * 1e3:9.1f} ms")
        print(f"Pmax / naive VI: {t_prob / t_vi:.2f}x")
        print(f"largest difference: {np.max(np.abs(vi - ours.array)):.2g}")
        return
    model, prop = storm_model(C, goals)
    t_s01, (p0, p1) = best_of(
        lambda: stormpy.analysis.compute_prob01_states(model, prop), args.repeat
    )
    env = storm_sound_environment()
    t_sval, result = best_of(
        lambda: stormpy.model_checking(model, prop, only_initial_states=False, environment=env), 1
    )
    storm_values = np.array(result.get_value_vector())
    agree = np.array_equal(np.array(list(p0)), np.flatnonzero(regions.zero)) and np.array_equal(
        np.array(list(p1)), np.flatnonzero(regions.one)
    )
    print(f"Storm prob0/1   {t_s01 * 1e3:9.1f} ms   ratio ours/Storm {t_regions / t_s01:.2f}x")
    print(f"Storm Pmax      {t_sval * 1e3:9.1f} ms   ratio ours/Storm {t_prob / t_sval:.2f}x")
    print(f"load average: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")
    print(f"regions agree with Storm's: {agree}")
    print(f"largest difference of the values: {np.max(np.abs(storm_values - ours.array)):.2g}")


if __name__ == "__main__":
    main()
