"""The boundary validators of ``lts._validate``, shared by every package."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

import lts
from lts import _validate as v


class TestRequireHashable:
    def test_returns_the_value(self) -> None:
        assert v.require_hashable((1, "a"), "state") == (1, "a")

    @pytest.mark.parametrize("bad", [[1], {1: 2}, {1}, (1, [2])])
    def test_unhashable_is_a_type_error(self, bad) -> None:
        with pytest.raises(lts.LtsTypeError, match="not hashable"):
            v.require_hashable(bad, "state")


class TestRequireState:
    def test_member(self) -> None:
        assert v.require_state({0, 1}, 1) == 1

    def test_unknown_is_a_value_error_unhashable_a_type_error(self) -> None:
        with pytest.raises(lts.LtsError, match="source 2 is not a state") as err:
            v.require_state({0, 1}, 2, "source")
        assert not isinstance(err.value, TypeError)
        with pytest.raises(lts.LtsTypeError):
            v.require_state({0, 1}, [0])


class TestRequireCountAndIndex:
    def test_integers_of_numpy_too(self) -> None:
        assert (
            v.require_count(np.int64(3), "n") == 3 and type(v.require_count(np.int8(3), "n")) is int
        )
        assert v.require_index(np.uint8(2), 3, "state") == 2

    @pytest.mark.parametrize("bad", [1.0, True, np.bool_(True), "1", None])
    def test_non_integers_are_type_errors(self, bad) -> None:
        with pytest.raises(lts.LtsTypeError):
            v.require_count(bad, "n")
        with pytest.raises(lts.LtsTypeError):
            v.require_index(bad, 3, "state")

    def test_ranges(self) -> None:
        with pytest.raises(lts.LtsError, match="n=0 must be an integer >= 1"):
            v.require_count(0, "n", minimum=1)
        for bad in (-1, 3, 2**64):
            with pytest.raises(lts.LtsError, match=r"out of range 0\.\.2"):
                v.require_index(bad, 3, "state")

    def test_index_arrays(self) -> None:
        assert v.require_index_array(np.array([2], dtype=np.uint64), 3, "s").dtype == np.int32
        with pytest.raises(lts.LtsError, match=r"out of range 0\.\.2: -1"):
            v.require_index_array([0, -1], 3, "s")
        with pytest.raises(lts.LtsError, match="1-D"):
            v.require_index_array([[0]], 3, "s")
        with pytest.raises(lts.LtsTypeError):
            v.require_index_array("01", 3, "s")


class TestRequireNumbers:
    @pytest.mark.parametrize("good", [0, 1.5, np.float32(2), np.int64(-3), math.inf, math.nan])
    def test_real_numbers(self, good) -> None:
        assert isinstance(v.require_number(good, "x"), float)

    @pytest.mark.parametrize("bad", [None, "1", True, 1j, [1]])
    def test_others_are_type_errors(self, bad) -> None:
        with pytest.raises(lts.LtsTypeError):
            v.require_number(bad, "x")
        with pytest.raises(lts.LtsTypeError):
            v.require_finite(bad, "x")

    @pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
    def test_finite_refuses_inf_and_nan(self, bad) -> None:
        with pytest.raises(lts.LtsError, match="not a finite number"):
            v.require_finite(bad, "speed")


class TestRequireSeed:
    def test_accepted(self) -> None:
        g = np.random.default_rng(0)
        assert v.require_seed(None) is None and v.require_seed(g) is g
        assert v.require_seed(np.int64(5)) == 5

    @pytest.mark.parametrize(
        ("bad", "error"),
        [
            (-1, lts.LtsError),
            (1.5, lts.LtsTypeError),
            ("7", lts.LtsTypeError),
            (True, lts.LtsTypeError),
        ],
    )
    def test_refused(self, bad, error) -> None:
        with pytest.raises(error, match="seed"):
            v.require_seed(bad)


class TestRequirePath:
    def test_accepted(self) -> None:
        p = pathlib.Path("x.aut")
        assert v.require_path(p) is p and v.require_path("x") == "x"

    @pytest.mark.parametrize(
        ("bad", "error"),
        [
            (None, lts.LtsTypeError),
            (b"x", lts.LtsTypeError),
            ("", lts.LtsError),
            ("a\x00b", lts.LtsError),
        ],
    )
    def test_refused(self, bad, error) -> None:
        with pytest.raises(error):
            v.require_path(bad)
