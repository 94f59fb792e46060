"""Exceptions of the :mod:`reversibility` package, rooted in :class:`ReversibilityError`."""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any

from lts.errors import LtsError, ReversibilityError

__all__ = [
    "ConvergenceError",
    "LtsError",
    "OptionError",
    "ProbabilityError",
    "ReversibilityError",
    "check_option",
    "check_tolerance",
]


class OptionError(ReversibilityError, ValueError):
    """An option with a value that is not one of the accepted ones."""


def check_option(name: str, value: Any, accepted: Iterable[Any]) -> Any:
    """Return ``value`` if it is accepted, else raise :class:`OptionError` listing them.

    Examples
    --------
    >>> check_option("pair", "strong", ("strong", "weak"))
    'strong'
    >>> check_option("pair", "firm", ("strong", "weak"))
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: pair='firm' is not accepted; expected one of 'strong', 'weak'
    """
    accepted = tuple(accepted)
    if not isinstance(value, str) or value not in accepted:
        listed = ", ".join(repr(a) for a in accepted)
        raise OptionError(f"{name}={value!r} is not accepted; expected one of {listed}")
    return value


def check_tolerance(name: str, value: Any) -> float:
    """Return ``value`` as a float if it is a non-negative number (``inf`` allowed).

    Examples
    --------
    >>> check_tolerance("eps", 2), check_tolerance("eps_prime", float("inf"))
    (2.0, inf)
    >>> check_tolerance("eps", -1)
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: eps=-1 must be a non-negative number or math.inf
    >>> check_tolerance("eps", "1")
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: eps='1' must be a non-negative number or math.inf
    """
    # float("1") would succeed: a string is refused as a tolerance, not parsed.
    numeric = isinstance(value, numbers.Real) and not isinstance(value, bool)
    v = float(value) if numeric else float("nan")
    if not v >= 0.0:
        raise OptionError(f"{name}={value!r} must be a non-negative number or math.inf")
    return v


class ProbabilityError(ReversibilityError, ValueError):
    """A world that is not a Markov decision process: a pair without ``prob`` on a
    transition, a probability outside ``(0, 1]``, or a pair whose probabilities do
    not sum to 1 within ``1e-9``. The message names the pair.
    """


class ConvergenceError(ReversibilityError, ArithmeticError):
    """A sound numeric method that did not reach the requested precision within
    its iteration budget; the message gives the bound it did reach.
    """
