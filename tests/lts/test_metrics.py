"""Tests of the metrics and their vectorised forms (lts.metrics)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
from lts.metrics import discrete, manhattan, weighted_manhattan

vectors = st.lists(st.integers(-50, 50), min_size=1, max_size=6)


class TestDiscrete:
    def test_values(self) -> None:
        assert discrete("x", "x") == 0.0
        assert discrete("x", "y") == math.inf

    def test_batch_on_objects_and_arrays(self) -> None:
        assert discrete.batch(["a", "b"], ["a", "c"]).tolist() == [0.0, math.inf]
        X = np.array([[0, 1], [2, 3]])
        assert discrete.batch(X, np.array([[0, 1], [2, 4]])).tolist() == [0.0, math.inf]


class TestManhattan:
    def test_paper_example(self) -> None:
        assert manhattan((0, 0, 8), (0, 0, 10)) == 2.0

    def test_length_mismatch_is_an_error(self) -> None:
        with pytest.raises(lts.LtsError, match="different lengths"):
            manhattan((0,), (0, 1))
        with pytest.raises(lts.LtsError, match="different lengths"):
            manhattan.batch(np.zeros((2, 2)), np.zeros((2, 3)))

    def test_non_numeric_is_an_error(self) -> None:
        with pytest.raises(lts.LtsError, match="not a numeric tuple"):
            manhattan(("a",), (1,))

    @given(st.lists(st.tuples(vectors, vectors), min_size=1, max_size=8))
    def test_batch_equals_scalar(self, pairs: list[tuple[list[int], list[int]]]) -> None:
        k = len(pairs[0][0])
        pairs = [(x[:k] + [0] * (k - len(x)), y[:k] + [0] * (k - len(y))) for x, y in pairs]
        X = np.array([x[:k] for x, _ in pairs])
        Y = np.array([y[:k] for _, y in pairs])
        expected = [manhattan(tuple(x), tuple(y)) for x, y in zip(X, Y, strict=True)]
        assert manhattan.batch(X, Y).tolist() == expected

    @given(vectors, vectors, vectors)
    def test_triangle_inequality(self, x: list[int], y: list[int], z: list[int]) -> None:
        k = min(len(x), len(y), len(z))
        x, y, z = x[:k], y[:k], z[:k]
        assert manhattan(x, z) <= manhattan(x, y) + manhattan(y, z)


class TestWeighted:
    def test_weights_apply(self) -> None:
        assert weighted_manhattan([2, 0])((0, 5), (1, 9)) == 2.0

    def test_bad_weights(self) -> None:
        with pytest.raises(lts.LtsError, match="non-negative"):
            weighted_manhattan([-1, 1])

    def test_wrong_length(self) -> None:
        with pytest.raises(lts.LtsError, match="2 weights"):
            weighted_manhattan([1, 1])((0, 0, 0), (0, 0, 0))

    def test_unit_weights_are_manhattan(self) -> None:
        X, Y = np.array([[1, 2, 3], [0, 0, 0]]), np.array([[3, 2, 1], [1, 1, 1]])
        d = weighted_manhattan([1, 1, 1])
        assert d.batch(X, Y).tolist() == manhattan.batch(X, Y).tolist()


# --------------------------------------------------------------------------
# batch agrees with the scalar metric exactly (issue 15, item 4)

HASHABLES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.sampled_from([0, 1, 2**53, 2**53 + 1, -0.0, 0.5, math.inf, math.nan])
    | st.floats(allow_nan=True)
    | st.text(max_size=3)
    | st.sampled_from(["0", "a", "ab", "ab\x00", "1", "1.0"])
    | st.binary(max_size=2),
    lambda inner: st.tuples(inner) | st.tuples(inner, inner) | st.frozensets(inner, max_size=2),
    max_leaves=6,
)


@st.composite
def state_pairs(draw):
    """Two equally long lists of states, the second often reusing the first's."""
    X = draw(st.lists(HASHABLES, max_size=6))
    Y = [x if draw(st.booleans()) else draw(HASHABLES) for x in X]
    return X, Y


class TestBatchAgreesWithScalar:
    @pytest.mark.parametrize(
        ("x", "y"),
        [
            ((0, "a"), ("0", "a")),
            ("ab", "ab\x00"),
            ((2**53, 0.5), (2**53 + 1, 0.5)),
            ((1, "a"), (1.0, "a")),
        ],
    )
    def test_the_cases_of_the_issue(self, x, y) -> None:
        assert discrete.batch([x], [y]).tolist() == [discrete(x, y)]
        assert discrete.batch([x, y], [y, x]).tolist() == [discrete(x, y), discrete(y, x)]

    @given(state_pairs())
    def test_discrete_on_mixed_values(self, pair) -> None:
        X, Y = pair
        assert discrete.batch(X, Y).tolist() == [discrete(x, y) for x, y in zip(X, Y, strict=True)]
        assert discrete.batch(X, X).tolist() == [0.0] * len(X)  # one object is one state

    @given(
        st.sampled_from([np.int8, np.int64, np.uint32, np.float64, np.bool_]),
        st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=1, max_size=5),
        st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=1, max_size=5),
    )
    def test_discrete_on_arrays_compares_rows_as_tuples(self, dtype, xs, ys) -> None:
        k = min(len(xs), len(ys))
        X, Y = np.array(xs[:k]).astype(dtype), np.array(ys[:k]).astype(dtype)
        expected = [discrete(tuple(x), tuple(y)) for x, y in zip(X, Y, strict=True)]
        assert discrete.batch(X, Y).tolist() == expected
        assert discrete.batch(X[:, 0], Y[:, 0]).tolist() == [
            discrete(x, y) for x, y in zip(X[:, 0], Y[:, 0], strict=True)
        ]

    @given(
        st.lists(
            st.tuples(
                st.tuples(st.integers(-9, 9) | st.floats(allow_nan=True), st.integers(0, 2**60)),
                st.tuples(st.integers(-9, 9) | st.floats(allow_nan=True), st.integers(0, 2**60)),
            ),
            max_size=5,
        )
    )
    def test_manhattan_on_mixed_numbers(self, pairs) -> None:
        X, Y = [x for x, _ in pairs], [y for _, y in pairs]
        expected = [manhattan(x, y) for x, y in pairs]
        got = manhattan.batch(
            np.array(X, dtype=float).reshape(-1, 2), np.array(Y, dtype=float).reshape(-1, 2)
        )
        np.testing.assert_array_equal(got, expected)
        if pairs:
            np.testing.assert_array_equal(manhattan.batch(X, Y), expected)


class TestNonNumericCoordinates:
    @pytest.mark.parametrize("bad", [None, "1", b"1", 1j, object()])
    def test_manhattan_refuses_them_with_a_type_error(self, bad) -> None:
        for call in (
            lambda: manhattan((bad, 0), (0, 0)),
            lambda: manhattan.batch([(bad, 0)], [(0, 0)]),
            lambda: weighted_manhattan([1, 1])((0, bad), (0, 0)),
        ):
            with pytest.raises(lts.LtsTypeError, match="not a numeric tuple"):
                call()

    def test_none_is_not_nan_for_the_bulk_classification_either(self) -> None:
        import reversibility as rv

        G = lts.from_transitions([((None, 0), "a", (1, 0)), ((1, 0), "b", (None, 0))])
        for classify in (rv.classify, rv.classify_reference):
            with pytest.raises(lts.LtsTypeError):
                classify(G, metric=manhattan, eps=1)

    def test_big_integers_and_infinities_are_numbers(self) -> None:
        assert manhattan((2**70, 0), (2**70, 1)) == 1.0
        assert manhattan((math.inf, 0), (0, 0)) == math.inf


# --------------------------------------------------------------------------
# NaN states: one node is one state (docs/theory.md)

NAN_A, NAN_B = float("nan"), float("nan")  # two objects: two states of a world


class TestNaNStates:
    def test_a_nan_state_is_at_distance_zero_from_itself_only(self) -> None:
        assert discrete(NAN_A, NAN_A) == 0.0
        assert discrete(NAN_A, NAN_B) == math.inf
        assert discrete.batch([NAN_A, NAN_A], [NAN_A, NAN_B]).tolist() == [0.0, math.inf]

    def test_the_issue_world(self) -> None:
        import reversibility as rv

        G = lts.from_transitions([(NAN_A, "a", 1), (1, "b", NAN_A)])
        assert rv.classify(G) == rv.classify_reference(G) == {(NAN_A, "a"): True, (1, "b"): True}

    @given(
        lts.strategies.worlds(states=st.sampled_from([NAN_A, NAN_B, 0, 1]), max_transitions=8),
        st.sampled_from(["strong", "weak"]),
        st.sampled_from(["strong", "weak"]),
    )
    def test_classify_agrees_with_the_reference(self, G, pair, hold) -> None:
        import reversibility as rv

        assert rv.classify(G, pair=pair, hold=hold) == rv.classify_reference(
            G, pair=pair, hold=hold
        )

    @given(
        lts.strategies.vector_worlds(
            coordinates=st.sampled_from([0, 1, math.nan, math.inf]), max_transitions=8
        ),
        st.sampled_from([0.0, 1.0, math.inf]),
        st.sampled_from([0.0, math.inf]),
    )
    def test_nan_coordinates_agree_under_manhattan(self, G, eps, eps_prime) -> None:
        import reversibility as rv

        options = {"metric": manhattan, "eps": eps, "eps_prime": eps_prime}
        assert rv.classify(G, **options) == rv.classify_reference(G, **options)
