"""Bulk classification against the per-pair reference (SPEC §2.4, §8)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.examples import door, slippery_ledge, wheel_line
from lts.metrics import manhattan, weighted_manhattan
from lts.strategies import vector_worlds, worlds
from reversibility import ReversibilityModel, Shift
from reversibility.bulk import Layout, classify_compiled, fast_undoable, general_undoable
from reversibility.classification import enabled_pairs
from reversibility.kinds import define

DEFINITIONS = list(itertools.product(["strong", "weak"], ["strong", "weak"]))  # (pair, hold)
TOLERANCES = st.sampled_from([0.0, 1.0, 2.0, math.inf])


@st.composite
def models(draw, G, *, vectors: bool):
    """Models over ``G``: rules and entries, half of them drawn from actual returns.

    A *return* is ``(s, a, t, b)`` with ``(s, a, t)`` and ``(t, b, s)``
    transitions of ``G``. Rules and entries are drawn from the returns or
    from the world's actions (plus one it lacks); for vector worlds a rule's
    expectation is then the shift of that transition. So a good share of the
    candidates hold, weakly or strongly, and a good share fail.
    """
    ts = sorted(lts.transitions(G), key=repr)
    returns = [
        (s, a, t, b)
        for s, a, t in ts
        for b in sorted(lts.enabled(G, t), key=repr)
        if s in lts.post(G, t, b)
    ]
    acts = st.sampled_from(sorted(lts.actions(G) | {"z"}, key=repr))

    def reversibility():
        if returns and draw(st.booleans()):
            return draw(st.sampled_from(returns))
        s, a, t = draw(st.sampled_from(ts))
        return s, a, t, draw(acts)

    R = ReversibilityModel()
    for _ in range(draw(st.integers(0, 3)) if ts else 0):
        s, a, t, b = reversibility()
        shift = vectors and draw(st.booleans())
        R.add_rule(
            a, b, expect=Shift(tuple(v - u for u, v in zip(s, t, strict=True))) if shift else None
        )
    for _ in range(draw(st.integers(0, 4)) if ts else 0):
        R.add(reversibility())
    return R


def bulk_of(C, **options):
    """The array path alone, for the definition of ``options``."""
    return classify_compiled(C, define(**options)[1])


def as_dict(C, answers):
    ps, pa, _ = C.pairs()
    return {
        (C.states[s], C.actions[a]): bool(v)
        for s, a, v in zip(ps.tolist(), pa.tolist(), answers, strict=True)
    }


def check_against_reference(G, **options):
    """Bulk (taken, not fallen back) equals the reference, for all four definitions."""
    C = lts.compile(G)
    for pair, hold in DEFINITIONS:
        expected = rv.classify_reference(G, pair=pair, hold=hold, **options)
        bulk = bulk_of(C, pair=pair, hold=hold, **options)
        assert bulk is not None, "the bulk path should apply here"
        assert as_dict(C, bulk) == expected, (pair, hold)
        answers = rv.classify(G, pair=pair, hold=hold, **options)
        assert answers == expected, (pair, hold)
        assert list(answers) == list(expected)  # the same order, too


class TestBulkEqualsReference:
    @given(worlds(), TOLERANCES, TOLERANCES)
    def test_worlds_discrete(self, G, eps, eps_prime):
        check_against_reference(G, eps=eps, eps_prime=eps_prime)

    @given(vector_worlds(), TOLERANCES, TOLERANCES)
    def test_vector_worlds_manhattan(self, G, eps, eps_prime):
        check_against_reference(G, metric=manhattan, eps=eps, eps_prime=eps_prime)

    @given(vector_worlds(dimension=3, deterministic=True), TOLERANCES, TOLERANCES)
    def test_deterministic_vector_worlds_weighted(self, G, eps, eps_prime):
        d = weighted_manhattan([1.0, 0.5, 2.0])
        check_against_reference(G, metric=d, eps=eps, eps_prime=eps_prime)

    @given(vector_worlds(), TOLERANCES, TOLERANCES)
    def test_vector_worlds_discrete(self, G, eps, eps_prime):
        check_against_reference(G, eps=eps, eps_prime=eps_prime)

    @given(st.data(), TOLERANCES, TOLERANCES)
    def test_worlds_with_models(self, data, eps, eps_prime):
        G = data.draw(worlds())
        R = data.draw(models(G, vectors=False))
        check_against_reference(G, reverses=R, eps=eps, eps_prime=eps_prime)

    @given(st.data(), TOLERANCES, TOLERANCES)
    def test_vector_worlds_with_models(self, data, eps, eps_prime):
        G = data.draw(vector_worlds())
        R = data.draw(models(G, vectors=True))
        check_against_reference(G, reverses=R, metric=manhattan, eps=eps, eps_prime=eps_prime)

    @given(worlds(max_transitions=6), TOLERANCES)
    def test_path_worlds(self, G, eps_prime):
        # In Path G the labels are lts.Path values, and each is one action.
        check_against_reference(lts.path_closure(G, 2), eps_prime=eps_prime)

    @given(st.data())
    def test_path_worlds_with_models(self, data):
        P = lts.path_closure(data.draw(worlds(max_transitions=5)), 2)
        check_against_reference(P, reverses=data.draw(models(P, vectors=False)))

    @pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
    @given(
        vector_worlds(coordinates=st.sampled_from([0, 1, math.inf]), max_transitions=8),
        TOLERANCES,
        TOLERANCES,
    )
    def test_infinite_coordinates(self, G, eps, eps_prime):
        # inf - inf is nan under Manhattan: no ball contains such a state,
        # not even its own, in the reference and in the bulk path alike.
        check_against_reference(G, metric=manhattan, eps=eps, eps_prime=eps_prime)

    @given(worlds(max_transitions=20), st.sampled_from([0.0, math.inf]))
    def test_fast_and_general_paths_agree(self, G, eps_prime):
        # The general path handles single actions too; on the discrete
        # metric it must agree with the fast path it never serves.
        C = lts.compile(G)
        if not C.n_transitions:
            return
        L = Layout(C)
        D = rv.bulk._distances(C, None)
        for eps, hold in itertools.product([0.0, math.inf], ["strong", "weak"]):
            fast = fast_undoable(L, pooled=eps_prime == math.inf, exact=eps < math.inf, hold=hold)
            general = general_undoable(
                L, D, hold=hold, eps=eps, eps_prime=eps_prime, candidates=None
            )
            assert fast.tolist() == general.tolist()


class TestKnownAnswers:
    def test_a_large_ring_with_traps(self):
        # Ring of n states with "f"/"b" inverse to each other; every 7th state
        # also has a "trap" into a sink, and every 11th an "f" that may slip.
        n = 3000
        ts = [(i, "f", (i + 1) % n) for i in range(n)] + [((i + 1) % n, "b", i) for i in range(n)]
        ts += [(i, "trap", "sink") for i in range(0, n, 7)]
        ts += [(i, "f", (i + 2) % n) for i in range(0, n, 11)]
        G = lts.from_transitions(ts)
        strong = rv.classify(G)
        weak = rv.classify(G, pair="weak")
        for i in range(n):
            assert strong[(i, "f")] is (i % 11 != 0)
            assert weak[(i, "f")] is True
            # "b" from i+1 lands at i; "f" at i may slip to i+2, so undoing b
            # strongly needs i not a slippery state.
            assert strong[((i + 1) % n, "b")] is (i % 11 != 0)
        assert not any(strong[(i, "trap")] or weak[(i, "trap")] for i in range(0, n, 7))
        assert strong == rv.classify_reference(G)

    def test_compiled_input_gives_an_array_aligned_with_the_pairs(self):
        G = slippery_ledge()
        C = lts.compile(G)
        out = rv.classify(C, pair="weak", hold="weak")
        assert isinstance(out, rv.Verdicts) and out.world is C
        assert isinstance(out.array, np.ndarray) and out.array.dtype == bool
        assert as_dict(C, out.array) == rv.classify(G, pair="weak", hold="weak")

    def test_the_dictionary_is_in_compiled_pair_order(self):
        G = lts.from_transitions([(1, "b", 0), (0, "a", 1), (0, "b", 0), (0, "a", 0)])
        assert list(rv.classify(G)) == enabled_pairs(G) == [(1, "b"), (0, "b"), (0, "a")]
        assert list(rv.classify_reference(G)) == enabled_pairs(G)

    def test_the_wheel_world_and_the_papers_model(self):
        G = wheel_line(5)
        R = ReversibilityModel()
        R.add_rule((100, 100), (-100, -100), expect=Shift((100, 100)))
        answers = rv.classify(G, reverses=R)
        assert answers == {
            pair: pair[1] == (100, 100) for pair in enabled_pairs(G)
        }  # the model has no rule for stepping back
        assert all(rv.classify(G).values())

    def test_the_path_world(self):
        G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 2)])
        P = lts.path_closure(G, 2)
        assert rv.classify(P) == {
            (0, lts.Path("a")): True,
            (0, lts.Path("ab")): True,  # undone by a again
            (0, lts.Path("ac")): False,
            (1, lts.Path("b")): True,
            (1, lts.Path("c")): False,
            (1, lts.Path("ba")): True,
        }
        assert rv.is_reversible(P, 0, lts.Path("a"))

    def test_an_empty_world(self):
        G = lts.from_transitions([], states=["alone"])
        assert rv.classify(G) == {}
        assert rv.classify(lts.compile(G)).array.tolist() == []


class TestFallback:
    def test_an_unknown_metric_uses_the_reference(self):
        G = lts.from_transitions([(0, "a", 3), (3, "b", 1), (3, "c", 5)])
        d = lambda x, y: abs(x - y)  # noqa: E731 - a metric the bulk path does not know
        assert bulk_of(lts.compile(G), metric=d) is None
        assert rv.classify(G, metric=d, eps=1) == {(0, "a"): True, (3, "b"): False, (3, "c"): False}
        assert rv.classify(lts.compile(G), metric=d, eps=1).array.tolist() == [True, False, False]

    def test_states_the_metric_cannot_stack_raise_as_in_the_reference(self):
        G = lts.from_transitions([((0, 0), "a", "x"), ("x", "b", (0, 0))])
        assert bulk_of(lts.compile(G), metric=manhattan) is None
        with pytest.raises(lts.LtsError, match="not a numeric tuple"):
            rv.classify(G, metric=manhattan)

    def test_a_model_with_sequence_reverses_uses_the_reference(self):
        G = lts.from_transitions([(0, "a", 1), (1, "b", 2), (2, "c", 0)])
        R = ReversibilityModel([(0, "a", 1, lts.Path("bc"))])
        assert bulk_of(lts.compile(G), reverses=R) is None
        assert rv.classify(G, reverses=R) == {(0, "a"): True, (1, "b"): False, (2, "c"): False}

    def test_a_world_mixing_path_labels_with_their_actions_uses_the_reference(self):
        # Path(("b", "c")) labels a transition at 1 only; at 3 the reference
        # runs it as the sequence b, c of the world's own labels.
        G = lts.from_transitions(
            [(0, "a", 1), (0, "a", 3), (1, lts.Path("bc"), 0), (3, "b", 4), (4, "c", 0)]
        )
        C = lts.compile(G)
        assert bulk_of(C) is None
        R = ReversibilityModel(rules=[("a", lts.Path("bc"))])
        # Worked out by hand: from 1 the label Path("bc") leads to 0; from 3
        # the path runs as b, c and leads to 0 too, so (0, a) is undone both
        # ways. No other action has a reverse in the model.
        expected = {(0, "a"): True, (1, lts.Path("bc")): False, (3, "b"): False, (4, "c"): False}
        assert rv.classify(G, reverses=R) == expected
        assert rv.classify_reference(G, reverses=R) == expected
        assert rv.classify(G, reverses=R)[(0, "a")] is True
        assert rv.classify(G, reverses=R, eps_prime=math.inf, hold="strong")[(0, "a")] is True

    def test_a_graph_is_checked(self):
        import networkx as nx

        with pytest.raises(lts.LtsError, match="MultiDiGraph"):
            rv.classify(nx.DiGraph())

    def test_door(self):
        assert rv.classify(door()) == {
            ("closed", "open"): True,
            ("closed", "break"): False,
            ("open", "close"): True,
        }
