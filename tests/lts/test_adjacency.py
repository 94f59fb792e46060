"""The compiled passes of ``lts/_adjacency.c`` against their pure-Python twins.

``lts.compile`` walks networkx's adjacency in C, and ``CompiledLTS.pair_dict``
builds its dictionary in C, when the extension is built (``setup.py``); an
install without a C compiler gets the same results from Python. Both paths
are held to each other here on drawn worlds of every kind of label, and to
the straightforward pass over ``G.edges(keys=True)`` in ``test_compiled.py``.
"""

from __future__ import annotations

import gc
import os
import pickle
from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any
from unittest import mock

import networkx as nx
import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

import lts
import lts.compiled
import reversibility as rv
from lts.strategies import worlds

#: Labels of every shape a world may use: the ints 0..n-1 (read without a
#: lookup), other ints (beyond int32 and int64 too), strings, tuples, None
#: and a float, mixed in one world (networkx takes no ``None``).
LABELS = st.one_of(
    st.integers(0, 6),
    st.integers(-(2**70), 2**70),
    st.text(max_size=2),
    st.tuples(st.integers(0, 2), st.integers(0, 2)),
    st.just(0.5),
)


@st.composite
def numbered_worlds(draw: st.DrawFn) -> nx.MultiDiGraph:
    """Worlds whose states are the ints ``0..n-1`` in node order (no lookup needed)."""
    n = draw(st.integers(1, 8))
    G = nx.MultiDiGraph()
    G.add_nodes_from(range(n))
    edges = st.tuples(st.integers(0, n - 1), st.integers(0, n - 1), st.sampled_from("abc"))
    G.add_edges_from(draw(st.lists(edges, max_size=20)))
    return G


@st.composite
def worlds_with_fresh_targets(draw: st.DrawFn) -> nx.MultiDiGraph:
    """Drawn worlds rebuilt so that edges name their targets by equal, new objects."""
    G = draw(worlds(states=LABELS, actions=LABELS, max_transitions=16))
    H = nx.MultiDiGraph()
    H.add_nodes_from(G)
    H.add_edges_from((u, pickle.loads(pickle.dumps(v)), a) for u, v, a in G.edges(keys=True))
    return H


@contextmanager
def pure_python() -> Iterator[None]:
    """Run ``lts.compile`` and ``pair_dict`` as an install without the extension does."""
    with (
        mock.patch.object(lts.compiled, "walk", None),
        mock.patch.object(lts.compiled, "label_pairs", None),
    ):
        yield


def _arrays(C: lts.CompiledLTS) -> tuple[Any, ...]:
    return (C.states, C.actions, C.src.tolist(), C.act.tolist(), C.dst.tolist())


def test_the_extension_is_built_under_ci() -> None:
    """CI builds ``lts._adjacency``; elsewhere its absence is a skip, not a failure."""
    if lts.compiled.walk is None:
        if os.environ.get("CI") == "true":
            pytest.fail("lts._adjacency is not built under CI (setup.py, a C compiler)")
        pytest.skip("lts._adjacency is not built here: compile runs in pure Python")
    assert lts.compiled.label_pairs is not None


needs_extension = pytest.mark.skipif(
    lts.compiled.walk is None, reason="lts._adjacency is not built (see the test above)"
)


@needs_extension
class TestTheTwoWalksAgree:
    @given(
        G=st.one_of(
            numbered_worlds(),
            worlds_with_fresh_targets(),
            worlds(max_transitions=16),
            worlds(states=LABELS, actions=LABELS, max_transitions=16, max_extra_states=3),
        )
    )
    def test_on_drawn_worlds(self, G: nx.MultiDiGraph) -> None:
        states = list(G)
        identity = bool(states) and states == list(range(len(states)))
        event("states 0..n-1" if identity else "states looked up")
        event("parallel edges" if any(len(k) > 1 for _, _, k in _keydicts(G)) else "no parallel")
        keys = {id(x) for x in G}
        event(
            "some target not its node's own object"
            if any(id(v) not in keys for _, v, _ in _keydicts(G))
            else "every target is its node's object"
        )
        fast = lts.compiled._walk_compiled(G, states, False)
        assert fast is not None
        slow = lts.compiled._walk_python(G, states)
        assert [a.tolist() for a in fast[:3]] == [a.tolist() for a in slow[:3]]
        assert fast[3] == slow[3] and fast[4] is None
        C = lts.compile(G)
        with pure_python():
            P = lts.compile(G)
        assert _arrays(C) == _arrays(P)

    def test_the_states_0_to_n_minus_1_are_their_own_indices(self) -> None:
        G = lts.from_transitions([(0, "a", 2), (2, "b", 1), (1, "a", 0), (1, "a", 2)])
        assert list(G) == [0, 2, 1]  # not in order: looked up, not read
        C = lts.compile(G)
        assert C.dst.tolist() == [1, 2, 0, 1]
        H = lts.from_transitions([(0, "a", 1), (1, "b", 2), (2, "a", 0)])
        assert lts.compile(H).dst.tolist() == [1, 2, 0]

    def test_targets_equal_to_a_node_but_not_the_same_object(self) -> None:
        # The walk finds a target by identity first, then by value: here
        # the edges name their targets by fresh tuples and big ints.
        G = nx.MultiDiGraph()
        nodes = [(0, 0), (0, 1), 2**70, "x"]
        G.add_nodes_from(nodes)
        G.add_edge((0, 0), tuple([0, 1]), key="a")
        G.add_edge((0, 1), (0, 0), key="b")
        G.add_edge(2**70, int("1" + "0" * 30), key="a")  # a node added by the edge
        G.add_edge("x", 2**70 + 0, key="a")
        G.add_edge("x", (0, 0), key="a")
        G.add_edge(int("1" + "0" * 30), "".join(["x"]), key="c")
        assert any(v is not w for v in G._succ[(0, 0)] for w in G if v == w)
        C = lts.compile(G)
        with pure_python():
            P = lts.compile(G)
        assert _arrays(C) == _arrays(P)
        assert sorted(lts.transitions(C.to_graph()), key=repr) == sorted(
            lts.transitions(G), key=repr
        )

    def test_large_fanout_spans_several_chunks(self) -> None:
        # More neighbours than the C walk gathers at once (256), with parallel edges.
        G = nx.MultiDiGraph()
        for t in range(1, 700):
            G.add_edge(0, t, key="a")
            if t % 3 == 0:
                G.add_edge(0, t, key="b")
        C = lts.compile(G)
        with pure_python():
            P = lts.compile(G)
        assert _arrays(C) == _arrays(P)
        assert C.n_transitions == 699 + 233

    def test_a_label_whose_comparison_fails_raises_its_error(self) -> None:
        class Clash:
            """Equal hashes, and a comparison that fails."""

            def __hash__(self) -> int:
                return 1

            def __eq__(self, other: object) -> bool:
                if isinstance(other, Clash) and other is not self:
                    raise RuntimeError("cannot compare")
                return other is self

        G = nx.MultiDiGraph()
        G.add_edge(0, 1, key=Clash())
        G.add_edge(1, 0, key=Clash())
        with pytest.raises(RuntimeError, match="cannot compare"):
            lts.compile(G)
        with pure_python(), pytest.raises(RuntimeError, match="cannot compare"):
            lts.compile(G)

    def test_other_mapping_types_are_walked_in_python(self) -> None:
        class Ordered(nx.MultiDiGraph):
            adjlist_outer_dict_factory = OrderedDict
            adjlist_inner_dict_factory = OrderedDict
            edge_key_dict_factory = OrderedDict

        G = Ordered()
        G.add_edges_from([(0, 1, "a"), (1, 2, "b"), (2, 0, "a"), (1, 0, "a")])
        G._succ[1].move_to_end(2)  # an order a raw walk of the dict would not see
        assert lts.compiled._walk_compiled(G, list(G), False) is None
        H = nx.MultiDiGraph()
        H.add_edges_from(G.edges(keys=True))
        assert _arrays(lts.compile(G)) == _arrays(lts.compile(H))


@st.composite
def worlds_with_data(draw: st.DrawFn) -> nx.MultiDiGraph:
    """Worlds whose edges may carry ``prob`` (a float, an int, ``None``) and other data."""
    G = draw(worlds(max_transitions=14))
    value = st.one_of(st.floats(0, 1), st.integers(0, 1), st.none())
    data = st.one_of(
        st.just({}),
        st.fixed_dictionaries({"prob": value}),
        st.fixed_dictionaries({"reward": st.integers(-1, 1)}),
        st.fixed_dictionaries({"prob": value, "reward": st.integers(-1, 1)}),
    )
    for _, _, attrs in G.edges(data=True):
        attrs.update(draw(data))
    return G


@needs_extension
class TestProbabilities:
    @given(G=worlds_with_data())
    def test_the_prob_of_each_edge_is_read_the_same_either_way(self, G: nx.MultiDiGraph) -> None:
        C = lts.compile(G)
        with pure_python():
            P = lts.compile(G)
        assert _arrays(C) == _arrays(P)
        event("no prob" if P.prob is None else "some prob")
        if P.prob is None:
            assert C.prob is None
        else:
            assert C.prob is not None
            np.testing.assert_array_equal(C.prob, P.prob)  # nan where an edge has none

    def test_probabilities_false_reads_no_data(self) -> None:
        G = nx.MultiDiGraph()
        G.add_edge(0, 1, key="a", prob=0.5)
        assert lts.compile(G, probabilities=False).prob is None
        assert lts.compile(G).prob.tolist() == [0.5]

    def test_edge_data_of_another_mapping_type_is_read_in_python(self) -> None:
        class Data(nx.MultiDiGraph):
            edge_attr_dict_factory = OrderedDict

        G = Data()
        G.add_edge(0, 1, key="a", prob=0.25)
        G.add_edge(0, 1, key="b")
        assert lts.compiled._walk_compiled(G, list(G), True) is None
        assert lts.compiled._walk_compiled(G, list(G), False) is not None
        assert np.isnan(lts.compile(G).prob).tolist() == [False, True]


def _keydicts(G: nx.MultiDiGraph) -> Iterator[tuple[Any, Any, Any]]:
    for u, nbrs in G._succ.items():
        for v, keys in nbrs.items():
            yield u, v, keys


@needs_extension
class TestPairDict:
    @given(G=worlds(states=LABELS, actions=LABELS, max_transitions=16), data=st.data())
    def test_the_compiled_dictionary_equals_the_python_one(
        self, G: nx.MultiDiGraph, data: st.DataObject
    ) -> None:
        C = lts.compile(G)
        n = len(C.pairs().src)
        values = np.array(data.draw(st.lists(st.booleans(), min_size=n, max_size=n)), dtype=bool)
        fast = C.pair_dict(values)
        with pure_python():
            slow = C.pair_dict(values)
        assert fast == slow and list(fast) == list(slow)
        assert all(type(v) is bool for v in fast.values())

    def test_strided_values_are_read_in_order(self) -> None:
        C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 2)]))
        every_other = np.array([True, False, False, True, True, False])[::2]
        column = np.array([[True, False], [False, True], [True, True]])[:, 0]
        expected = {(0, "a"): True, (1, "b"): False, (1, "c"): True}
        assert not every_other.flags["C_CONTIGUOUS"] and not column.flags["C_CONTIGUOUS"]
        assert C.pair_dict(every_other) == C.pair_dict(column) == expected
        with pure_python():
            assert C.pair_dict(every_other) == expected

    def test_keys_of_untracked_labels_leave_the_collector_alone(self) -> None:
        # Pairs of ints and strings cannot be in a cycle: neither they nor the
        # dictionary are tracked. A label the collector tracks keeps its key
        # (and so the dictionary) tracked.
        C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0)]))
        d = C.pair_dict([True, False])
        assert not gc.is_tracked(d) and not any(map(gc.is_tracked, d))
        label = frozenset({1})
        D = lts.compile(lts.from_transitions([(label, "a", 1)]))
        e = D.pair_dict([False])
        assert gc.is_tracked(label) and gc.is_tracked(e)
        assert all(map(gc.is_tracked, e))

    def test_classify_of_a_graph_is_the_same_either_way(self) -> None:
        G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 2)])
        with pure_python():
            slow = rv.classify(G)
        assert rv.classify(G) == slow == {(0, "a"): True, (1, "b"): True, (1, "c"): False}


class TestPairDictRefuses:
    C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0)]))

    @pytest.mark.parametrize("values", [[1, 0], [0.0, 1.0], ["x", "y"], [None, None]])
    def test_values_that_are_not_bools(self, values: list[Any]) -> None:
        with pytest.raises(lts.LtsTypeError, match="bool values"):
            self.C.pair_dict(values)

    @pytest.mark.parametrize("values", [[True], [True, True, True], [[True], [False]]])
    def test_values_of_the_wrong_shape(self, values: list[Any]) -> None:
        with pytest.raises(lts.LtsError, match="one value per pair"):
            self.C.pair_dict(values)

    def test_an_empty_world_takes_an_empty_list(self) -> None:
        assert lts.compile(nx.MultiDiGraph()).pair_dict([]) == {}

    def test_a_mapping_of_pairs_is_already_the_dict(self) -> None:
        verdicts = rv.classify(self.C)  # classify's answer, a mapping: not one bool per pair
        with pytest.raises(lts.LtsTypeError, match=r"dict\(verdicts\)"):
            self.C.pair_dict(verdicts)
        with pytest.raises(lts.LtsTypeError, match="mapping"):
            self.C.pair_dict({(0, "a"): True, (1, "b"): True})
