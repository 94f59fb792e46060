"""The compiled end components (``reversibility._ec``) against their numpy twin.

``reversibility.probability._fixpoints.end_components`` runs the compiled
pass when ``setup.py`` built it and :func:`end_components_arrays` otherwise;
the two must give the same internal pairs and the same labels on every
world, and both the maximal end components a definition gives.
"""

from __future__ import annotations

import os

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
from lts.strategies import worlds
from reversibility.probability import _fixpoints as fx
from reversibility.probability._arrays import world_arrays

try:
    from reversibility import _ec
except ImportError:  # pragma: no cover - an install without a C compiler
    _ec = None  # type: ignore[assignment]


def test_the_extension_is_built() -> None:
    """CI builds ``reversibility._ec``; elsewhere its absence is a skip, not a failure."""
    if _ec is None:
        if os.environ.get("CI") == "true":
            pytest.fail("reversibility._ec is not built under CI (setup.py, a C compiler)")
        pytest.skip("reversibility._ec is not built here: end components run on numpy")


needs_extension = pytest.mark.skipif(_ec is None, reason="reversibility._ec is not built")


def both(C: lts.CompiledLTS, maybe: np.ndarray) -> tuple[tuple, tuple]:
    mdp = world_arrays(C)
    cand = mdp.all_outcomes(maybe[mdp.dst]) & maybe[mdp.ps]
    twin = fx.end_components_arrays(mdp, cand.copy())
    labels = np.empty(mdp.n, dtype=np.int64)
    compiled = cand.copy()
    _ec.end_components(
        mdp.n, mdp.ps, mdp.ptr, mdp.dst.astype(np.int32), compiled.view(np.uint8), labels
    )
    return (labels, compiled), twin


def reference(C: lts.CompiledLTS, maybe: np.ndarray) -> set[tuple[int, int]]:
    """The pairs inside maximal end components, by de Alfaro's loop on networkx."""
    ps, pa, ptr = C.pairs()
    alive = {
        k
        for k in range(len(ps))
        if maybe[ps[k]] and all(maybe[t] for t in C.dst[ptr[k] : ptr[k + 1]])
    }
    while True:
        H = nx.DiGraph()
        H.add_nodes_from(range(C.n_states))
        for k in alive:
            H.add_edges_from((int(ps[k]), int(t)) for t in C.dst[ptr[k] : ptr[k + 1]])
        comp = {}
        for i, c in enumerate(nx.strongly_connected_components(H)):
            comp.update(dict.fromkeys(c, i))
        keep = {k for k in alive if all(comp[t] == comp[ps[k]] for t in C.dst[ptr[k] : ptr[k + 1]])}
        # a state left without a pair cannot be in an end component
        states = {int(ps[k]) for k in keep}
        keep = {k for k in keep if all(int(t) in states for t in C.dst[ptr[k] : ptr[k + 1]])}
        if keep == alive:
            return {(int(ps[k]), int(pa[k])) for k in keep}
        alive = keep


@needs_extension
@given(worlds(max_transitions=30), st.data())
def test_the_compiled_pass_equals_its_twin_and_the_reference(
    G: nx.MultiDiGraph, data: st.DataObject
) -> None:
    C = lts.compile(G)
    maybe = np.array(
        data.draw(st.lists(st.booleans(), min_size=C.n_states, max_size=C.n_states)), dtype=bool
    )
    (labels, compiled), (twin_labels, twin) = both(C, maybe)
    assert np.array_equal(compiled, twin)
    assert np.array_equal(labels, twin_labels)
    ps, pa, _ = C.pairs()
    assert {(int(ps[k]), int(pa[k])) for k in np.flatnonzero(compiled)} == reference(C, maybe)


@needs_extension
def test_labels_number_components_by_their_smallest_state() -> None:
    # 0 <-> 2 is an end component, 1 a state of its own, 3 <-> 4 another.
    C = lts.compile(
        lts.from_transitions(
            [(0, "a", 2), (2, "b", 0), (1, "c", 0), (3, "a", 4), (4, "a", 3)], states=range(5)
        )
    )
    (labels, compiled), (twin_labels, _) = both(C, np.ones(C.n_states, dtype=bool))
    assert labels.tolist() == twin_labels.tolist() == [0, 1, 0, 2, 2]
    assert compiled.tolist() == [True, False, True, True, True]  # pairs by source: 0, 1, 2, 3, 4


@needs_extension
def test_a_long_chain_needs_no_deep_recursion() -> None:
    n = 200_000
    src = np.arange(n)
    C = lts.CompiledLTS.from_arrays(n, src, np.zeros(n, dtype=int), (src + 1) % n)
    (labels, compiled), _ = both(C, np.ones(n, dtype=bool))
    assert compiled.all() and (labels == 0).all()


@needs_extension
@pytest.mark.parametrize(
    "bad",
    [
        lambda: _ec.end_components(
            2,
            np.zeros(1, dtype=np.int32),
            np.array([0, 1]),
            np.array([1], dtype=np.int32),
            np.ones(1, dtype=np.uint8),
            np.empty(2, dtype=np.int64),
        ),
        lambda: _ec.end_components(
            2,
            np.zeros(1, dtype=np.int64),
            np.array([0, 1]),
            np.array([5], dtype=np.int32),
            np.ones(1, dtype=np.uint8),
            np.empty(2, dtype=np.int64),
        ),
        lambda: _ec.end_components(
            2,
            np.zeros(1, dtype=np.int64),
            np.array([0, 2]),
            np.array([1], dtype=np.int32),
            np.ones(1, dtype=np.uint8),
            np.empty(2, dtype=np.int64),
        ),
        lambda: _ec.end_components(
            2,
            np.zeros(1, dtype=np.int64),
            np.array([0, 1]),
            np.array([1], dtype=np.int32),
            np.ones(1, dtype=np.uint8),
            np.empty(3, dtype=np.int64),
        ),
    ],
    ids=["int32 sources", "target out of range", "offsets beyond the targets", "labels too long"],
)
def test_bad_arrays_are_refused_not_read(bad) -> None:
    with pytest.raises((TypeError, ValueError)):
        bad()
