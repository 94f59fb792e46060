"""The shared option checks of :mod:`reversibility.errors`."""

from __future__ import annotations

import numpy as np
import pytest

from reversibility.errors import OptionError, OptionTypeError, check_integer
from reversibility.shield import ShieldError, ShieldTypeError


class TestCheckInteger:
    def test_returns_a_python_int_for_numpy_integers(self) -> None:
        value = check_integer("n", np.int32(7))
        assert value == 7
        assert type(value) is int

    @pytest.mark.parametrize(
        ("least", "expected"),
        [
            (0, "a non-negative integer"),
            (1, "a positive integer"),
            (6, "an integer of at least 6"),
        ],
    )
    def test_the_message_names_the_least_value(self, least: int, expected: str) -> None:
        with pytest.raises(OptionError, match=f"^n=-1 must be {expected}$"):
            check_integer("n", -1, least=least)
        assert check_integer("n", least, least=least) == least

    def test_no_least_accepts_any_integer(self) -> None:
        assert check_integer("seed", -5, least=None) == -5
        with pytest.raises(OptionTypeError, match=r"^seed=0\.5 must be an integer$"):
            check_integer("seed", 0.5, least=None)

    @pytest.mark.parametrize("value", [True, np.bool_(False), "3", 3.0, None])
    def test_refuses_what_is_not_an_integer(self, value: object) -> None:
        with pytest.raises(OptionTypeError):
            check_integer("n", value)

    def test_raises_the_classes_it_is_given(self) -> None:
        errors = (ShieldTypeError, ShieldError)
        with pytest.raises(ShieldError, match="must be a non-negative integer or None"):
            check_integer("seed", -1, expected="a non-negative integer or None", errors=errors)
        with pytest.raises(ShieldTypeError):
            check_integer("seed", "1", errors=errors)
