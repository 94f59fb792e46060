"""Exceptions of the :mod:`reversibility` package, rooted in :class:`ReversibilityError`.

A wrong *value* raises a class that is also a :class:`ValueError`, a wrong
*type* one that is also a :class:`TypeError`, so callers may catch either
the project's root or the built-in they expect.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np

from lts.errors import LtsError, ReversibilityError

__all__ = [
    "ConvergenceError",
    "LtsError",
    "ModelError",
    "ModelTypeError",
    "OptionError",
    "OptionTypeError",
    "ProbabilityError",
    "ReversibilityError",
    "SearchBudgetExceeded",
    "check_integer",
    "check_metric",
    "check_option",
    "check_tolerance",
]


class OptionError(ReversibilityError, ValueError):
    """An option with a value that is not one of the accepted ones."""


class OptionTypeError(OptionError, TypeError):
    """An option of the wrong type (a string where a number is expected, say).

    Also an :class:`OptionError`, so code catching that keeps working.

    Examples
    --------
    >>> issubclass(OptionTypeError, TypeError), issubclass(OptionTypeError, OptionError)
    (True, True)
    """


class ModelError(LtsError):
    """A malformed reversibility or reversibility model (a bad rule, shift or claim).

    A subclass of :class:`lts.LtsError` for one release, so code that caught
    the :mod:`lts` error these cases raised before keeps working.
    """


class ModelTypeError(ModelError, TypeError):
    """A reversibility or model built from a value of the wrong type (unhashable, not callable)."""


class SearchBudgetExceeded(ReversibilityError):
    """A bounded search stored its budget of belief states before it could decide.

    Raised by ``classify(G, reverses="sequences", hold="strong", ...)`` and
    the other entry points of the sequences kind (which must answer ``True``
    or ``False`` and cannot when the budget runs out);
    :func:`~reversibility.conformant_reversal` reports the same situation as
    ``status="exhausted"`` instead.

    Attributes
    ----------
    result : ConformantResult
        The search that ran out.

    Examples
    --------
    >>> import reversibility as rv
    >>> from lts.examples import pushing_corridor
    >>> try:
    ...     rv.classify(
    ...         pushing_corridor(), reverses="sequences", hold="strong", max_length=12, budget=2
    ...     )
    ... except rv.SearchBudgetExceeded as err:
    ...     print(err.result.status, err.result.explored)
    exhausted 2
    """

    def __init__(self, message: str, result: Any) -> None:
        super().__init__(message)
        self.result = result


def check_option(name: str, value: Any, accepted: Iterable[Any]) -> Any:
    """Return ``value`` if it is accepted, else raise :class:`OptionError` listing them.

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : object
        The value given.
    accepted : iterable of str
        The accepted values.

    Returns
    -------
    str
        ``value``.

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
        cls = OptionError if isinstance(value, str) else OptionTypeError
        raise cls(f"{name}={value!r} is not accepted; expected one of {listed}")
    return value


def check_metric(name: str, value: Any) -> Any:
    """Return ``value`` if it is a metric ``d(x, y)`` (a callable) or ``None``.

    ``None`` stands for the discrete metric. A string such as
    ``"manhattan"`` is refused rather than looked up: pass
    :data:`lts.metrics.manhattan` itself.

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : object
        The value given.

    Returns
    -------
    callable or None
        ``value``.

    Examples
    --------
    >>> from lts.metrics import manhattan
    >>> check_metric("metric", manhattan) is manhattan, check_metric("metric", None)
    (True, None)
    >>> check_metric("metric", "manhattan")
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionTypeError: metric='manhattan' must be a callable d(x, y) or None \
(the discrete metric), got str
    """
    if value is not None and not callable(value):
        raise OptionTypeError(
            f"{name}={value!r} must be a callable d(x, y) or None (the discrete metric), "
            f"got {type(value).__name__}"
        )
    return value


def check_integer(
    name: str,
    value: Any,
    *,
    least: int | None = 0,
    expected: str | None = None,
    errors: tuple[type[Exception], type[Exception]] = (OptionTypeError, OptionError),
) -> int:
    """Return ``value`` as an int if it is an integer (not a bool) of at least ``least``.

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : object
        The value given; numpy integers are accepted and converted.
    least : int or None
        The smallest value accepted (``None``: any integer).
    expected : str, optional
        What the message says ``value`` must be; by default ``"a
        non-negative integer"``, ``"a positive integer"``, ``"an integer of
        at least {least}"`` or ``"an integer"``, from ``least``.
    errors : (type, type)
        The classes raised for a wrong type and for a wrong value (a
        package's own, e.g. the shield's).

    Returns
    -------
    int
        ``value`` as a Python int.

    Raises
    ------
    OptionTypeError
        If ``value`` is not an integer (the first of ``errors``).
    OptionError
        If it is below ``least`` (the second of ``errors``).

    Examples
    --------
    >>> import numpy as np
    >>> check_integer("budget", np.int64(3), least=1)
    3
    >>> check_integer("budget", 0, least=1)
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: budget=0 must be a positive integer
    >>> check_integer("max_length", True)
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionTypeError: max_length=True must be a non-negative integer
    """
    if expected is None:
        named = {None: "an integer", 0: "a non-negative integer", 1: "a positive integer"}
        expected = named.get(least, f"an integer of at least {least}")
    wrong_type, wrong_value = errors
    # A bool is an int to Python, never a count here.
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise wrong_type(f"{name}={value!r} must be {expected}")
    if least is not None and value < least:
        raise wrong_value(f"{name}={value!r} must be {expected}")
    return int(value)


def check_tolerance(name: str, value: Any) -> float:
    """Return ``value`` as a float if it is a non-negative number (``inf`` allowed).

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : object
        The value given.

    Returns
    -------
    float
        ``value`` as a float.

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
    reversibility.errors.OptionTypeError: eps='1' must be a non-negative number or math.inf
    """
    # float("1") would succeed: a string is refused as a tolerance, not parsed.
    numeric = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if not numeric:
        raise OptionTypeError(f"{name}={value!r} must be a non-negative number or math.inf")
    v = float(value)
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
