"""``lts.explore(..., compiled=True)``: the compiled world of the graph result, built directly.

The compiled result must be the graph result compiled (``lts.compile``),
array for array: the same states in discovery order, actions numbered the
same way, the same transitions, probabilities, initial states and frontier.
It is checked on every system of the suite with bounds, on drawn systems,
on both implementations of the search's core, and through the consumers
that take compiled worlds.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np
import pytest
from hypothesis import given

import lts
import reversibility as rv
from lts import _search
from tests.lts.explore_support import (
    BOUNDS,
    SYSTEMS,
    Table,
    bounds,
    ledge,
    same_compiled,
    tables,
)


def _both(initial: Any, successors: Any, **options: Any) -> tuple[Any, lts.CompiledLTS]:
    G = lts.explore(initial, successors, **options)
    C = lts.explore(initial, successors, compiled=True, **options)
    return G, C


class TestEqualsTheGraphResult:
    @pytest.mark.parametrize("name", sorted(SYSTEMS))
    @pytest.mark.parametrize("options", BOUNDS, ids=str)
    def test_every_system_of_the_suite(self, name: str, options: dict[str, int]) -> None:
        initial, successors, key = SYSTEMS[name]()
        G, C = _both(initial, successors, key=key, **options)
        same_compiled(C, lts.compile(G))
        assert C.graph["initial"] == G.graph["initial"]
        assert C.graph["frontier"] == G.graph["frontier"]
        assert list(C.states) == list(G.nodes)

    @given(tables(), bounds())
    def test_drawn_systems(self, table: Table, options: dict[str, int]) -> None:
        G, C = _both(0, table.__getitem__, **options)
        same_compiled(C, lts.compile(G))

    @given(tables(), bounds())
    def test_the_python_core_gives_the_same_world(
        self, table: Table, options: dict[str, int]
    ) -> None:
        worlds = []
        for core in (_search.python_core, _search.compiled_core or _search.python_core):
            rec = _search.search_states(
                [0],
                table.__getitem__,
                None,
                max_states=options.get("max_states"),
                max_depth=options.get("max_depth"),
                progress=_search.ProgressBar(False, None, after=0),
                core=core,
                chunk=2,
            )
            worlds.append(_search.to_compiled(rec, core))
        same_compiled(*worlds)

    def test_the_states_are_in_discovery_order(self) -> None:
        C = lts.explore(0, lambda x: [("b", (x + 3) % 5), ("a", (x + 1) % 5)], compiled=True)
        assert C.states == [0, 3, 1, 4, 2]
        assert C.graph == {"initial": frozenset({0}), "frontier": frozenset()}

    def test_a_repeated_triple_is_one_transition_with_the_sum(self) -> None:
        def coin(s: str) -> list[tuple[str, str, float]]:
            if s != "toss":
                return []
            return [("flip", "heads", 0.25), ("flip", "tails", 0.5), ("flip", "heads", 0.25)]

        G, C = _both("toss", coin)
        assert C.prob.tolist() == [0.5, 0.5]
        assert G.edges["toss", "heads", "flip"] == {"prob": 0.5}


class TestConsumers:
    """Every consumer of compiled worlds that exists today takes the explored one."""

    @pytest.mark.parametrize(
        "options",
        [
            {},
            {"pair": "weak", "hold": "weak"},
            {"reverses": "sequences", "hold": "weak"},
            {"reverses": "sequences", "max_length": 3},
            {"reverses": "strategies", "hold": "strong-cyclic"},
        ],
        ids=str,
    )
    @pytest.mark.parametrize("name", ["sliding-puzzle-2x3", "migrations-3", "lava-grid"])
    def test_classify(self, name: str, options: dict[str, Any]) -> None:
        initial, successors, key = SYSTEMS[name]()
        G, C = _both(initial, successors, key=key, max_states=40)
        # classify answers a mapping (Verdicts) for both kinds of world.
        assert dict(rv.classify(C, **options)) == dict(rv.classify(G, **options))

    def test_classify_by_probability_and_the_probability_functions(self) -> None:
        G, C = _both("safe", ledge)
        assert dict(rv.classify(C, reverses="probability", threshold=0.5)) == dict(
            rv.classify(G, reverses="probability", threshold=0.5)
        )
        assert rv.reversibility_probability(C) == rv.reversibility_probability(G)
        assert rv.return_probability(C, {"safe"}) == rv.return_probability(G, {"safe"})
        assert rv.expected_return_time(C, {"safe"}) == rv.expected_return_time(G, {"safe"})

    def test_write_aut(self) -> None:
        initial, successors, _ = SYSTEMS["hanoi-3"]()
        G, C = _both(initial, successors)
        out_g, out_c = io.StringIO(), io.StringIO()
        lts.write_aut(G, out_g, initial=initial)
        lts.write_aut(C, out_c, initial=initial)
        assert out_c.getvalue() == out_g.getvalue()

    def test_what_check_reads_is_there(self) -> None:
        initial, successors, _ = SYSTEMS["counter-7"]()
        G, C = _both(initial, successors, max_depth=3)
        assert C.graph["initial"] == G.graph["initial"] == frozenset({0})
        assert C.graph["frontier"] == G.graph["frontier"] == frozenset({3})
        frontier = [C.state_index(x) for x in C.graph["frontier"]]
        assert all(C.out_ptr[i] == C.out_ptr[i + 1] for i in frontier)
        assert rv.check(C.to_graph()).frontier == rv.check(G).frontier

    def test_the_graph_of_the_compiled_world(self) -> None:
        G, C = _both("safe", ledge)
        H = C.to_graph()
        assert sorted(H.edges(keys=True)) == sorted(G.edges(keys=True))
        assert np.isclose(C.prob.sum(), len(C.pairs().src))  # one per pair
