"""State and action labels, and graph attributes, as JSON that gives them back exactly.

Used by the saved-world format (:mod:`lts.storage`), the names sidecar of
``.aut`` files (:mod:`lts.aut`) and the name comments of DRN files
(:mod:`lts.drn`); ``docs/interchange.md`` documents the encoding. The module
is private; its names carry no underscore because those modules import them.

A label is encoded as the JSON value that stands for it where there is one,
and as a one-key object naming its type where there is not:

=====================  ==========================================
label                  JSON
=====================  ==========================================
``None``, bool, str    ``null``, ``true``/``false``, a string
int                    a number without a point (any size)
float                  a number with a point or an exponent;
                       ``{"float": "nan"}`` (``"inf"``, ``"-inf"``)
tuple                  an array of the encoded items
``lts.Path``           ``{"Path": [items]}``
frozenset              ``{"frozenset": [items]}``, items sorted by
                       their encoding, so equal sets encode alike
=====================  ==========================================

Graph attributes may also hold the unhashable ``list`` (``{"list": [...]}``),
``set`` (``{"set": [...]}``) and ``dict`` (``{"dict": [[key, value], ...]}``).
Only these exact types are written: a subclass (an ``IntEnum``, a
``numpy.int64``) would come back as another type, so it is refused with an
error naming the label rather than written unfaithfully.

Examples
--------
>>> from lts.labels import Path
>>> encode(("a", 1, 2.5, None, frozenset({3, 2}), Path(["x"])), "state")
['a', 1, 2.5, None, {'frozenset': [2, 3]}, {'Path': ['x']}]
>>> decode(['a', 1, {'float': 'nan'}], "state")
('a', 1, nan)
"""

from __future__ import annotations

import json
import math
from collections.abc import Hashable
from typing import Any

from lts.errors import LtsFormatError, LtsTypeError
from lts.labels import Path

__all__ = ["decode", "decode_all", "encode", "encode_all"]

_SCALARS = (type(None), bool, int, str)
_SPECIAL_FLOATS = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


def _float(x: float) -> Any:
    if math.isfinite(x):
        return x
    return {"float": "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")}


def _sort_key(encoded: Any) -> str:
    return json.dumps(encoded, sort_keys=True, allow_nan=False)


def encode(value: Any, what: str, *, attribute: bool = False) -> Any:
    """``value`` as JSON-able data; ``what`` names it in the error (``"state"``, ...).

    ``attribute=True`` also accepts lists, sets and dicts (graph attributes).
    Raises :class:`~lts.LtsTypeError` for a value it cannot write faithfully.
    """
    kind = type(value)
    if kind in _SCALARS:
        return value
    if kind is float:
        return _float(value)
    if kind is tuple:
        return [encode(x, what, attribute=attribute) for x in value]
    if kind is Path:
        return {"Path": [encode(x, what, attribute=attribute) for x in value]}
    if kind is frozenset:
        items = [encode(x, what, attribute=attribute) for x in value]
        return {"frozenset": sorted(items, key=_sort_key)}
    if attribute:
        if kind is list:
            return {"list": [encode(x, what, attribute=True) for x in value]}
        if kind is set:
            items = [encode(x, what, attribute=True) for x in value]
            return {"set": sorted(items, key=_sort_key)}
        if kind is dict:
            pairs = [
                [encode(k, what, attribute=True), encode(v, what, attribute=True)]
                for k, v in value.items()
            ]
            return {"dict": pairs}
    accepted = "None, bool, int, float, str, tuple, frozenset or lts.Path"
    if attribute:
        accepted += " (or list, set, dict)"
    raise LtsTypeError(
        f"cannot write the {what} {value!r} faithfully: its type is {kind.__qualname__}, "
        f"and only {accepted} values of exactly those types are written"
    )


def encode_all(values: Any, what: str) -> list[Any]:
    """The encodings of ``values`` (labels), strings and ints as they are."""
    out = []
    for x in values:
        kind = type(x)
        out.append(x if kind is str or kind is int else encode(x, what))
    return out


def _bad(data: Any, what: str) -> LtsFormatError:
    shown = repr(data)
    if len(shown) > 60:
        shown = shown[:60] + "..."
    return LtsFormatError(f"the {what} {shown} is not an encoded label")


def decode(data: Any, what: str, *, attribute: bool = False) -> Any:
    """The value ``data`` encodes; :class:`~lts.LtsFormatError` if it encodes none."""
    kind = type(data)
    if kind in _SCALARS or kind is float:
        return data
    if kind is list:
        return tuple(decode(x, what, attribute=attribute) for x in data)
    if kind is dict and len(data) == 1:
        ((tag, body),) = data.items()
        if tag == "float" and body in _SPECIAL_FLOATS:
            return _SPECIAL_FLOATS[body]
        if type(body) is list:
            if tag == "Path":
                return Path(decode(x, what, attribute=attribute) for x in body)
            if tag == "frozenset":
                return _hashable_set(body, what, attribute)
            if attribute and tag == "list":
                return [decode(x, what, attribute=True) for x in body]
            if attribute and tag == "set":
                return set(_hashable_set(body, what, True))
            if attribute and tag == "dict":
                out = {}
                for pair in body:
                    if type(pair) is not list or len(pair) != 2:
                        raise _bad(data, what)
                    key = decode(pair[0], what, attribute=True)
                    _require_hashable(key, data, what)
                    out[key] = decode(pair[1], what, attribute=True)
                return out
    raise _bad(data, what)


def _require_hashable(value: Any, data: Any, what: str) -> None:
    try:
        hash(value)
    except TypeError:
        raise _bad(data, what) from None


def _hashable_set(body: list[Any], what: str, attribute: bool) -> frozenset[Any]:
    items = [decode(x, what, attribute=attribute) for x in body]
    for item in items:
        _require_hashable(item, body, what)
    return frozenset(items)


def decode_all(data: Any, what: str) -> list[Hashable]:
    """The labels a JSON array encodes (strings and ints as they are)."""
    if type(data) is not list:
        raise LtsFormatError(f"the {what}s must be a JSON array, got {type(data).__name__}")
    out: list[Hashable] = []
    for x in data:
        kind = type(x)
        out.append(x if kind is str or kind is int else decode(x, what))
    return out
