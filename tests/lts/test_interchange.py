"""Files that keep names (issue 25, criterion 3): every world of the test suite round-trips.

``write_aut`` + ``read_aut`` (the names sidecar beside the file), ``write_drn``
+ ``read_drn``, ``save`` + ``load`` (memory-mapped or not) and ``write_prism``
+ ``read_prism`` give back the world written: the same states (the user's
labels, not numbers), actions, transitions, ``prob`` and graph attributes.
The worlds are those of ``tests/lts/worlds.py`` (the shipped examples,
explorations, path worlds, shared ``.aut`` files, Gymnasium's toy-text
worlds) and drawn ones.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lts
from lts import strategies
from tests.lts.worlds import GYM, example_worlds, gym_world, shared_worlds

# Labels of every type the formats keep (None is no node or key of networkx).
LABELS = st.one_of(
    st.integers(-5, 5),
    st.text(max_size=3),
    st.tuples(st.integers(0, 2), st.booleans()),
    st.frozensets(st.integers(0, 3), max_size=2),
    st.builds(lts.Path, st.lists(st.sampled_from("ab"), max_size=2)),
    st.floats(allow_nan=False, allow_infinity=False, width=16),
)


def canonical(W: Any) -> tuple[Any, ...]:
    """A world's states, transitions (with ``prob``) and graph attributes, comparably."""
    if isinstance(W, nx.MultiDiGraph):
        edges = {(s, a, t): d.get("prob") for s, t, a, d in W.edges(keys=True, data=True)}
        states = frozenset(W.nodes)
    else:
        st_, ac = list(W.states), W.actions
        probs = [None] * W.n_transitions if W.prob is None else W.prob.tolist()
        triples = zip(W.src.tolist(), W.act.tolist(), W.dst.tolist(), probs, strict=True)
        edges = {(st_[s], ac[a], st_[t]): p for s, a, t, p in triples}
        states = frozenset(st_)
    graph = {k: v for k, v in W.graph.items() if k != "duplicates"}
    return states, edges, graph


def assert_same(W: Any, V: Any) -> None:
    a, b = canonical(W), canonical(V)
    assert a[0] == b[0], "the states differ"
    assert a[1].keys() == b[1].keys(), "the transitions differ"
    for edge, p in a[1].items():
        q = b[1][edge]
        assert (p is None and q is None) or p == q or (math.isnan(p) and math.isnan(q)), edge
    assert a[2] == b[2], "the graph attributes differ"


def round_trips(W: Any, folder: Path, *, uniform: bool = False) -> None:
    """Every writer, then its reader, gives ``W`` back."""
    A = W
    if W.graph.get("initial") is None:  # an .aut file names an initial state
        A = W.copy() if isinstance(W, nx.MultiDiGraph) else lts.compile(W.to_graph())
        if isinstance(W, lts.CompiledLTS):
            A.prob = W.prob
        A.graph["initial"] = next(iter(A.states if isinstance(A, lts.CompiledLTS) else A.nodes))
    path = folder / "w.aut"
    lts.write_aut(A, path)
    assert_same(A, lts.read_aut(path))
    assert_same(A, lts.read_aut(path, compiled=True))
    out = io.StringIO()
    lts.write_drn(W, out, uniform=uniform)
    assert_same(W, lts.read_drn(io.StringIO(out.getvalue())))
    for mmap in (False, True):
        lts.save(W, folder / "w.lts")
        assert_same(W, lts.load(folder / "w.lts", mmap=mmap))


def needs_uniform(W: nx.MultiDiGraph) -> bool:
    """A world without ``prob`` whose pairs have several outcomes (DRN needs numbers)."""
    if any("prob" in d for _, _, d in W.edges(data=True)):
        return False
    outcomes: dict[tuple[Any, Any], int] = {}
    for s, _, a in W.edges(keys=True):
        outcomes[(s, a)] = outcomes.get((s, a), 0) + 1
    return any(k > 1 for k in outcomes.values())


@pytest.mark.parametrize(("name", "W"), list(example_worlds()), ids=lambda x: str(x)[:40])
def test_the_shipped_examples_and_explorations_round_trip(name, W, tmp_path) -> None:
    round_trips(W, tmp_path, uniform=needs_uniform(W))
    round_trips(lts.compile(W), tmp_path, uniform=needs_uniform(W))


def test_the_shared_aut_files_round_trip(shared_data, tmp_path) -> None:
    for name, W in shared_worlds(shared_data):
        round_trips(W, tmp_path, uniform=needs_uniform(W))
        C = lts.read_aut(shared_data / "aut" / name, compiled=True)
        lts.save(C, tmp_path / "c.lts")
        D = lts.load(tmp_path / "c.lts", mmap=True)
        assert D.states == C.states and D.actions == C.actions
        for field in ("src", "act", "dst", "out_ptr"):
            assert np.array_equal(getattr(D, field), getattr(C, field)), (name, field)


@pytest.mark.parametrize(("env_id", "options", "_"), GYM, ids=lambda x: str(x)[:30])
def test_the_gymnasium_worlds_round_trip(env_id, options, _, tmp_path) -> None:
    pytest.importorskip("gymnasium")
    W = gym_world(env_id, options)
    round_trips(W, tmp_path)
    round_trips(lts.compile(W), tmp_path)
    prefix = tmp_path / "w"
    numbering = lts.write_prism(W, prefix)
    H = lts.read_prism(f"{prefix}.tra")
    assert set(H.nodes) == set(W.nodes) and numbering == {s: s for s in W.nodes}
    # PRISM's actions are identifiers: Gymnasium's action 0 is written a_0.
    assert {(s, a, t): d["prob"] for s, t, a, d in H.edges(keys=True, data=True)} == {
        (s, f"a_{a}", t): d["prob"] for s, t, a, d in W.edges(keys=True, data=True)
    }


@settings(max_examples=40, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    strategies.worlds(states=LABELS, actions=LABELS, max_transitions=8),
    st.data(),
)
def test_drawn_worlds_round_trip(tmp_path, G, data) -> None:
    nodes = list(G.nodes)
    if nodes:
        initial = data.draw(
            st.one_of(st.sampled_from(nodes), st.frozensets(st.sampled_from(nodes), min_size=1))
        )
        G.graph["initial"] = initial
    G.graph["frontier"] = frozenset(data.draw(st.lists(st.sampled_from(nodes or [0]), max_size=2)))
    G.graph["note"] = data.draw(st.sampled_from([None, "drawn", ("a", 1), [1, 2], {"k": 1.5}]))
    if data.draw(st.booleans()):  # an MDP: each pair's outcomes get probabilities summing to 1
        pairs: dict[tuple[Any, Any], list[tuple[Any, Any]]] = {}
        for s, t, a in G.edges(keys=True):
            pairs.setdefault((s, a), []).append((t, a))
        for (s, _), outs in pairs.items():
            weights = data.draw(st.lists(st.integers(1, 4), min_size=len(outs), max_size=len(outs)))
            for (t, a), w in zip(outs, weights, strict=True):
                G.edges[s, t, a]["prob"] = w / sum(weights)
    if any("\n" in str(a) or "\r" in str(a) for a in lts.actions(G)) or len(
        {str(a) for a in lts.actions(G)}
    ) < len(lts.actions(G)):
        # .aut cannot write a line break, nor two labels that print alike.
        uniform = needs_uniform(G)
        out = io.StringIO()
        lts.write_drn(G, out, uniform=uniform)
        assert_same(G, lts.read_drn(io.StringIO(out.getvalue())))
        return
    if not nodes:
        return  # .aut needs an initial state
    round_trips(G, tmp_path, uniform=needs_uniform(G))


def test_a_world_without_prob_is_written_uniform_and_read_back_without(tmp_path) -> None:
    G = lts.from_transitions([(0, "a", 0), (0, "a", 1), (1, "b", 0)])
    G.graph["initial"] = 0
    with pytest.raises(lts.LtsError, match="uniform=True"):
        lts.write_drn(G, io.StringIO())
    out = io.StringIO()
    lts.write_drn(G, out, uniform=True)
    assert "\t\t0 : 0.5\n\t\t1 : 0.5\n" in out.getvalue()
    H = lts.read_drn(io.StringIO(out.getvalue()))
    assert all("prob" not in d for _, _, d in H.edges(data=True))
    assert_same(G, H)
