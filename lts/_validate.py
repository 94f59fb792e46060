"""Validation at the public boundary: one helper per kind of value.

Every public function checks its arguments here before any work, so that a
misuse raises an :class:`~lts.LtsError` saying what was expected and what
came, and a wrong *type* an :class:`~lts.LtsTypeError` (also a
:class:`TypeError`). The module is private to the library, its names are
not: the packages above :mod:`lts` import them too, so that one kind of
value is checked one way everywhere.

Examples
--------
>>> from lts._validate import require_index
>>> require_index(2, 3, "state")
2
>>> require_index(0.5, 3, "state")
Traceback (most recent call last):
...
lts.errors.LtsTypeError: state index 0.5 is float, expected an integer
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Container
from typing import Any

import numpy as np
import numpy.typing as npt

from lts.errors import LtsError, LtsTypeError

__all__ = [
    "require_count",
    "require_finite",
    "require_hashable",
    "require_index",
    "require_index_array",
    "require_number",
    "require_path",
    "require_seed",
    "require_state",
]


def _is_integer(value: Any) -> bool:
    # bool is an int subclass, but True is not a count or an index.
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def require_hashable(value: Any, what: str) -> Any:
    """Return ``value`` if it is hashable (a possible state or action).

    Raises
    ------
    LtsTypeError
        If ``hash(value)`` fails.

    Examples
    --------
    >>> require_hashable((0, 1), "state")
    (0, 1)
    >>> require_hashable([0, 1], "state")
    Traceback (most recent call last):
    ...
    lts.errors.LtsTypeError: state [0, 1] is not hashable; states and actions must be
    """
    try:
        hash(value)
    except TypeError as err:
        raise LtsTypeError(f"{what} {value!r} is not hashable; states and actions must be") from err
    return value


def require_state(states: Container[Any], s: Any, what: str = "state") -> Any:
    """Return ``s`` if it is hashable and one of ``states`` (a world, a set).

    Raises
    ------
    LtsTypeError
        If ``s`` is unhashable.
    LtsError
        If ``s`` is not in ``states``.

    Examples
    --------
    >>> require_state({0, 1}, 1)
    1
    >>> require_state({0, 1}, 2)
    Traceback (most recent call last):
    ...
    lts.errors.LtsError: state 2 is not a state of the world
    """
    require_hashable(s, what)
    if s not in states:
        raise LtsError(f"{what} {s!r} is not a state of the world")
    return s


def require_count(value: Any, name: str, *, minimum: int = 0) -> int:
    """Return ``value`` as an ``int`` if it is an integer ``>= minimum``.

    For bounds and budgets (``max_length``, ``budget``); ``bool`` is refused.

    Raises
    ------
    LtsTypeError
        If ``value`` is not an integer.
    LtsError
        If it is below ``minimum``.

    Examples
    --------
    >>> require_count(3, "max_length")
    3
    >>> require_count(-1, "max_length")
    Traceback (most recent call last):
    ...
    lts.errors.LtsError: max_length=-1 must be an integer >= 0
    """
    if not _is_integer(value):
        raise LtsTypeError(
            f"{name}={value!r} must be an integer >= {minimum}, got {type(value).__name__}"
        )
    if value < minimum:
        raise LtsError(f"{name}={value!r} must be an integer >= {minimum}")
    return int(value)


def require_index(value: Any, bound: int, what: str) -> int:
    """Return ``value`` as an ``int`` if it is an integer index in ``0..bound-1``.

    Raises
    ------
    LtsTypeError
        If ``value`` is not an integer (a float, a bool, a string).
    LtsError
        If it is out of range.

    Examples
    --------
    >>> require_index(3, 3, "action")
    Traceback (most recent call last):
    ...
    lts.errors.LtsError: action index 3 out of range 0..2
    """
    if not _is_integer(value):
        raise LtsTypeError(f"{what} index {value!r} is {type(value).__name__}, expected an integer")
    if not 0 <= value < bound:
        raise LtsError(f"{what} index {value!r} out of range 0..{bound - 1}")
    return int(value)


def require_index_array(value: Any, bound: int, what: str) -> npt.NDArray[np.int32]:
    """Return ``value`` as a 1-D ``int32`` array of indices in ``0..bound-1``.

    Nothing is cast silently: floats (even ``1.0``), booleans, objects and
    Python integers beyond ``int64`` are refused rather than truncated or
    wrapped; the range is checked before the conversion to ``int32``.

    Raises
    ------
    LtsTypeError
        If ``value`` is not a sequence or an array of integers.
    LtsError
        If it is not 1-D or holds an index out of range.

    Examples
    --------
    >>> require_index_array([0, 2], 3, "source").tolist()
    [0, 2]
    >>> require_index_array([2**32], 3, "source")
    Traceback (most recent call last):
    ...
    lts.errors.LtsError: source index out of range 0..2: 4294967296
    >>> require_index_array([1.0], 3, "source")
    Traceback (most recent call last):
    ...
    lts.errors.LtsTypeError: source indices must be integers, got an array of float64
    """
    if isinstance(value, str | bytes) or not hasattr(value, "__len__"):
        raise LtsTypeError(
            f"{what} indices must be a sequence or an array of integers, got {type(value).__name__}"
        )
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as err:  # ragged
        raise LtsError(f"{what} indices must form a 1-D array: {err}") from err
    if arr.ndim != 1:
        raise LtsError(f"{what} indices must form a 1-D array, got shape {arr.shape}")
    if arr.size == 0:
        return np.empty(0, dtype=np.int32)
    if arr.dtype.kind not in "iu":
        if arr.dtype.kind == "O" and all(_is_integer(x) for x in arr):
            # Python integers too large for int64: out of range whatever the bound.
            bad = next(x for x in arr if not 0 <= x < bound)
            raise LtsError(f"{what} index out of range 0..{bound - 1}: {bad!r}")
        raise LtsTypeError(f"{what} indices must be integers, got an array of {arr.dtype}")
    lo, hi = arr.min(), arr.max()
    if lo < 0 or hi >= bound:
        raise LtsError(
            f"{what} index out of range 0..{bound - 1}: {int(lo) if lo < 0 else int(hi)}"
        )
    return arr.astype(np.int32)


def require_number(value: Any, what: str) -> float:
    """Return ``value`` as a ``float`` if it is a real number (``±inf`` and NaN included).

    ``None``, strings, booleans and complex numbers are refused, where
    ``float()`` or numpy would turn ``None`` into NaN or ``"1"`` into 1.

    Raises
    ------
    LtsTypeError
        If ``value`` is not a real number.

    Examples
    --------
    >>> require_number(2, "coordinate")
    2.0
    >>> require_number(None, "coordinate")
    Traceback (most recent call last):
    ...
    lts.errors.LtsTypeError: coordinate None is NoneType, expected a real number
    """
    if not isinstance(value, numbers.Real) or isinstance(value, bool | np.bool_):
        raise LtsTypeError(f"{what} {value!r} is {type(value).__name__}, expected a real number")
    return float(value)


def require_finite(value: Any, what: str) -> float:
    """Return ``value`` as a ``float`` if it is a finite real number.

    Raises
    ------
    LtsTypeError
        If ``value`` is not a real number.
    LtsError
        If it is infinite or NaN.

    Examples
    --------
    >>> require_finite(0.5, "reward")
    0.5
    >>> require_finite(float("nan"), "reward")
    Traceback (most recent call last):
    ...
    lts.errors.LtsError: reward nan is not a finite number
    """
    x = require_number(value, what)
    if not math.isfinite(x):
        raise LtsError(f"{what} {value!r} is not a finite number")
    return x


def require_seed(seed: Any, name: str = "seed") -> Any:
    """Return ``seed`` if :func:`numpy.random.default_rng` takes it as documented.

    Accepted: ``None`` (fresh entropy), a non-negative integer, or a
    :class:`numpy.random.Generator` (used as is).

    Raises
    ------
    LtsTypeError
        If ``seed`` is of another type (a float, a string, a bool).
    LtsError
        If it is a negative integer.

    Examples
    --------
    >>> require_seed(7)
    7
    >>> require_seed(-1)
    Traceback (most recent call last):
    ...
    lts.errors.LtsError: seed=-1 must be a non-negative integer, None or a numpy Generator
    """
    if seed is None or isinstance(seed, np.random.Generator):
        return seed
    if not _is_integer(seed):
        raise LtsTypeError(
            f"{name}={seed!r} must be a non-negative integer, None or a numpy Generator, "
            f"got {type(seed).__name__}"
        )
    if seed < 0:
        raise LtsError(f"{name}={seed!r} must be a non-negative integer, None or a numpy Generator")
    return int(seed)


def require_path(value: Any, what: str = "path") -> str | os.PathLike[str]:
    """Return ``value`` if it is a usable file-system path (``str`` or path-like).

    Raises
    ------
    LtsTypeError
        If ``value`` is not a ``str`` or :class:`os.PathLike` (``None``,
        bytes, a number).
    LtsError
        If it is empty or holds a NUL character (which ``open`` refuses
        with a bare :class:`ValueError`).

    Examples
    --------
    >>> require_path("world.aut")
    'world.aut'
    >>> require_path("")
    Traceback (most recent call last):
    ...
    lts.errors.LtsError: path '' is empty
    """
    if not isinstance(value, str | os.PathLike):
        raise LtsTypeError(f"{what} {value!r} is {type(value).__name__}, expected a str or a path")
    text = os.fspath(value)
    if not isinstance(text, str):
        raise LtsTypeError(f"{what} {value!r} names bytes, expected a str path")
    if not text:
        raise LtsError(f"{what} {value!r} is empty")
    if "\x00" in text:
        raise LtsError(f"{what} {value!r} holds a NUL character")
    return value
