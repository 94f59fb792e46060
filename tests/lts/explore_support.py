"""Systems for the exploration tests: the suite's own, and drawn ones that shrink well.

A drawn system is a successor table on the states ``0..n-1``: each state
lists its outcomes, pairs ``(action, next)`` or, for a probabilistic pair,
triples ``(action, next, probability)`` whose probabilities sum to 1. The
tables shrink towards few states and few outcomes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import networkx as nx
import numpy as np
from hypothesis import strategies as st

import lts
from reversibility.examples import counter, hanoi, lava_grid, migrations, sliding_puzzle

Table = dict[int, list[tuple[Any, ...]]]


def ledge(state: str) -> list[tuple[str, str, float]]:
    """A slippery ledge with probabilities: stepping on the edge slips one time in four."""
    return {
        "safe": [("step", "edge", 0.75), ("step", "fallen", 0.25)],
        "edge": [("back", "safe", 0.9), ("back", "edge", 0.1), ("wait", "edge", 1.0)],
        "fallen": [],
    }[state]


#: The suite's systems: name -> (initial, successors, key).
SYSTEMS: dict[str, Callable[[], tuple[Any, Any, Any]]] = {
    "sliding-puzzle-2x3": lambda: (*sliding_puzzle(2, 3), None),
    "hanoi-3": lambda: (*hanoi(3), None),
    "counter-7": lambda: (*counter(7), None),
    "migrations-3": lambda: (*migrations(3), None),
    "lava-grid": lambda: lava_grid(),
    "slippery-ledge": lambda: ("safe", ledge, None),
}

#: Bounds every system is explored with.
BOUNDS: list[dict[str, int]] = [
    {},
    {"max_depth": 0},
    {"max_depth": 2},
    {"max_states": 1},
    {"max_states": 5},
    {"max_states": 5, "max_depth": 3},
]


@st.composite
def tables(draw: st.DrawFn, *, probabilities: bool = True, max_states: int = 8) -> Table:
    """A successor table on ``0..n-1``; with ``probabilities``, some pairs are distributions."""
    n = draw(st.integers(1, max_states))
    table: Table = {}
    for x in range(n):
        outcomes: list[tuple[Any, ...]] = []
        for a in draw(st.lists(st.sampled_from("abc"), max_size=3, unique=True)):
            targets = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=3))
            if probabilities and draw(st.booleans()):
                weights = draw(
                    st.lists(st.integers(1, 4), min_size=len(targets), max_size=len(targets))
                )
                total = sum(weights)
                outcomes += [(a, t, w / total) for t, w in zip(targets, weights, strict=True)]
            else:
                outcomes += [(a, t) for t in targets]
        table[x] = draw(st.permutations(outcomes))
    return table


@st.composite
def bounds(draw: st.DrawFn) -> dict[str, int]:
    """Bounds for a drawn system: none, a depth, a number of states, or both."""
    out: dict[str, int] = {}
    if draw(st.booleans()):
        out["max_depth"] = draw(st.integers(0, 4))
    if draw(st.booleans()):
        out["max_states"] = draw(st.integers(1, 9))
    return out


def same_graph(G: nx.MultiDiGraph, H: nx.MultiDiGraph) -> None:
    """The two worlds are identical: nodes, edges and their data in order, graph attributes."""
    assert list(G.nodes) == list(H.nodes)
    assert list(G.edges(keys=True, data=True)) == list(H.edges(keys=True, data=True))
    assert {v: list(G.pred[v]) for v in G} == {v: list(H.pred[v]) for v in H}
    assert G.graph == H.graph


def same_compiled(C: lts.CompiledLTS, D: lts.CompiledLTS) -> None:
    """The two compiled worlds are identical, array for array."""
    assert list(C.states) == list(D.states)
    assert C.actions == D.actions
    for name in ("src", "act", "dst", "out_ptr"):
        assert np.array_equal(getattr(C, name), getattr(D, name)), name
    if C.prob is None or D.prob is None:
        assert C.prob is None and D.prob is None
    else:
        assert np.array_equal(C.prob, D.prob, equal_nan=True)
    assert C.graph == D.graph


def labelled(C: lts.CompiledLTS) -> set[tuple[Any, Any, Any]]:
    """The transitions of a compiled world, by label."""
    st_, ac = list(C.states), C.actions
    return {
        (st_[s], ac[a], st_[t])
        for s, a, t in zip(C.src.tolist(), C.act.tolist(), C.dst.tolist(), strict=True)
    }
