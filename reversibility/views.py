"""Read-only mappings over the arrays of a compiled world (the answers of SPEC §2.4 and §10).

The algorithms answer on arrays aligned with a :class:`lts.CompiledLTS`: one
value per enabled pair (:meth:`~lts.CompiledLTS.pairs`) or per state. The
public functions hand those arrays out as read-only mappings keyed by
labels, so that a world of millions of pairs costs no Python object per pair
until one is asked for:

* :class:`Verdicts` — ``{(s, a): bool}``, what :func:`~reversibility.classify`
  returns for a graph and for a compiled world alike;
* :class:`PairMapping` and :class:`StateMapping` — the shared machinery,
  also behind the probability results
  (:class:`~reversibility.probability.StateValues`,
  :class:`~reversibility.probability.PairProbabilities`) and the policy and
  rank of a :class:`~reversibility.Strategy`.

A mapping compares equal to any mapping with the same items (a ``dict``
included), and its ``repr`` reads like the dictionary's.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS, IntegerStates, Pairs
from lts.errors import LtsError, LtsTypeError

__all__ = ["PairMapping", "StateMapping", "Verdicts"]


def _frozen(values: Any, dtype: Any, count: int, what: str) -> npt.NDArray[Any]:
    """``values`` as a one-dimensional read-only view of ``count`` entries."""
    array = np.asarray(values, dtype=dtype).reshape(-1)
    if len(array) != count:
        raise LtsError(f"{what} needs one value per entry: {count}, got {len(array)}")
    view = array.view()
    view.setflags(write=False)
    return view


class _ArrayMapping(Mapping[Any, Any]):
    """A read-only mapping whose values are ``array[position(key)]``.

    Subclasses say how keys are found (:meth:`_position`) and listed
    (:meth:`_keys`), and how an entry of the array becomes a value.
    """

    __slots__ = ()
    array: npt.NDArray[Any]

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only: {name} cannot be set")

    def _set(self, **attributes: Any) -> None:
        for name, value in attributes.items():
            object.__setattr__(self, name, value)

    def _position(self, key: Any) -> int:
        raise NotImplementedError

    def _keys(self) -> Iterator[Any]:
        raise NotImplementedError

    def _value(self, entry: Any) -> Any:
        return entry.item() if isinstance(entry, np.generic) else entry

    def __getitem__(self, key: Any) -> Any:
        return self._value(self.array[self._position(key)])

    def __iter__(self) -> Iterator[Any]:
        return self._keys()

    def __len__(self) -> int:
        return len(self.array)

    def items(self) -> Any:  # the values in one pass, not one lookup per key
        return zip(self._keys(), map(self._value, self.array.tolist()), strict=True)

    def values(self) -> Any:
        return [self._value(v) for v in self.array.tolist()]

    def __repr__(self) -> str:
        return "{" + ", ".join(f"{k!r}: {v!r}" for k, v in self.items()) + "}"


class PairMapping(_ArrayMapping):
    """``{(s, a): value}`` over the enabled pairs of a compiled world, in pair order.

    Parameters
    ----------
    world : lts.CompiledLTS
        The world whose :meth:`~lts.CompiledLTS.pairs` the values are aligned with.
    array : array_like
        One value per pair; kept read-only.

    Raises
    ------
    LtsTypeError
        If ``world`` is not a :class:`~lts.CompiledLTS`.
    LtsError
        If ``array`` does not hold one value per pair.

    Notes
    -----
    A lookup finds the state and the action by their indices
    (:meth:`~lts.CompiledLTS.state_index`) and the pair by a binary search
    over the pairs' ``(state, action)`` keys, built on the first lookup:
    ``O(log P)`` for ``P`` pairs, and no Python object per pair.

    Examples
    --------
    >>> import lts
    >>> C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0)]))
    >>> m = PairMapping(C, [0.5, 1.0])
    >>> m[1, "b"], list(m), m == {(0, "a"): 0.5, (1, "b"): 1.0}
    (1.0, [(0, 'a'), (1, 'b')], True)
    """

    __slots__ = ("_keys_sorted", "array", "world")

    dtype: Any = None
    world: CompiledLTS
    _keys_sorted: npt.NDArray[np.int64] | None

    def __init__(self, world: CompiledLTS, array: npt.ArrayLike) -> None:
        if not isinstance(world, CompiledLTS):
            raise LtsTypeError(f"world={world!r} is {type(world).__name__}, expected a CompiledLTS")
        self._set(
            world=world,
            array=_frozen(array, self.dtype, len(world.pairs().src), "a pair mapping"),
            _keys_sorted=None,
        )

    @property
    def pairs(self) -> Pairs:
        """The pairs the values are aligned with (``world.pairs()``)."""
        return self.world.pairs()

    def _position(self, key: Any) -> int:
        if not isinstance(key, tuple) or len(key) != 2:
            raise KeyError(key)
        C = self.world
        try:
            i, j = C.state_index(key[0]), C.action_index(key[1])
        except LtsTypeError:
            raise
        except LtsError:
            raise KeyError(key) from None
        keys = self._keys_sorted
        if keys is None:
            ps, pa, _ = C.pairs()
            keys = ps.astype(np.int64) * max(C.n_actions, 1) + pa
            self._set(_keys_sorted=keys)
        wanted = i * max(C.n_actions, 1) + j
        k = int(np.searchsorted(keys, wanted))
        if k == len(keys) or keys[k] != wanted:
            raise KeyError(key)
        return k

    def _keys(self) -> Iterator[tuple[Hashable, Hashable]]:
        C = self.world
        ps, pa, _ = C.pairs()
        st, ac = C.states, C.actions
        return zip(map(st.__getitem__, ps.tolist()), map(ac.__getitem__, pa.tolist()), strict=True)


class Verdicts(PairMapping):
    """Whether each enabled pair is reversible: a read-only ``{(s, a): bool}``.

    What :func:`~reversibility.classify` returns, for a networkx world and a
    compiled one alike. ``verdicts.array`` is the bool array aligned with
    ``verdicts.world.pairs()``, for array code; looking a pair up, iterating
    or printing builds only what it reads.

    Parameters
    ----------
    world : lts.CompiledLTS
        The world the verdicts are aligned with (for a graph, its compiled form).
    array : array_like of bool
        One verdict per pair of ``world.pairs()``.

    Raises
    ------
    LtsTypeError
        If ``world`` is not a :class:`~lts.CompiledLTS`, or ``array`` holds
        numbers rather than bools.
    LtsError
        If ``array`` does not hold one value per pair.

    See Also
    --------
    reversibility.classify : Returns one.

    Examples
    --------
    >>> import lts, reversibility as rv
    >>> from lts.examples import door
    >>> v = rv.classify(door())
    >>> v
    {('closed', 'open'): True, ('closed', 'break'): False, ('open', 'close'): True}
    >>> v["closed", "break"], v.array.tolist(), v == dict(v)
    (False, [True, False, True], True)
    """

    __slots__ = ("_whole",)

    dtype = bool
    _whole: dict[tuple[Hashable, Hashable], bool] | None

    def __init__(self, world: CompiledLTS, array: npt.ArrayLike) -> None:
        given = np.asarray(array)
        if given.dtype != np.bool_ and given.size:
            raise LtsTypeError(f"verdicts are bools, got an array of {given.dtype}")
        super().__init__(world, given)
        self._set(_whole=None)

    def _value(self, entry: Any) -> bool:
        return bool(entry)

    def _dict(self) -> dict[tuple[Hashable, Hashable], bool]:
        # Read whole (iterated, printed, compared): the dictionary, built once
        # by the compiled pass of lts (CompiledLTS.pair_dict) and kept.
        whole = self._whole
        if whole is None:
            whole = self.world.pair_dict(self.array)
            self._set(_whole=whole)
        return whole

    def __getitem__(self, key: Any) -> bool:
        whole = self._whole
        return super().__getitem__(key) if whole is None else whole[key]

    def __iter__(self) -> Iterator[tuple[Hashable, Hashable]]:
        return iter(self._dict())

    def items(self) -> Any:
        """The ``((s, a), verdict)`` items, in pair order.

        Returns
        -------
        ItemsView
            The items of the verdicts read whole (built once, then kept).

        Examples
        --------
        >>> import reversibility as rv
        >>> from lts.examples import door
        >>> [p for p, ok in rv.classify(door()).items() if not ok]
        [('closed', 'break')]
        """
        return self._dict().items()

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Verdicts):
            return self._dict() == other._dict()
        if isinstance(other, Mapping):
            return self._dict() == dict(other.items())
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]  # a mapping, as a dict is


class StateMapping(_ArrayMapping):
    """``{state: value}`` over some states of a world, by state index.

    Parameters
    ----------
    states : sequence
        The state labels by index (a compiled world's ``states``).
    array : array_like
        One value per entry of ``where`` (or per state, when ``where`` is ``None``).
    where : array_like of int, optional
        The state indices that have a value, ascending; ``None`` for every state.
    labels : sequence, optional
        When given, ``array`` holds indices into it (action indices, say) and
        the values are its entries.

    Raises
    ------
    LtsError
        If ``array`` and ``where`` differ in length.

    Examples
    --------
    >>> m = StateMapping(["a", "b", "c"], [1, 2], where=[0, 2])
    >>> m["c"], "b" in m, dict(m)
    (2, False, {'a': 1, 'c': 2})
    >>> StateMapping(["a", "b"], [1, 0], labels=["go", "stay"])
    {'a': 'stay', 'b': 'go'}
    """

    __slots__ = ("_index", "array", "labels", "states", "where")

    states: Sequence[Hashable]
    where: npt.NDArray[np.int64] | None
    labels: Sequence[Hashable] | None
    _index: dict[Hashable, int] | None

    def __init__(
        self,
        states: Sequence[Hashable],
        array: npt.ArrayLike,
        *,
        where: npt.ArrayLike | None = None,
        labels: Sequence[Hashable] | None = None,
    ) -> None:
        values = np.asarray(array)
        count = len(states) if where is None else len(values)
        self._set(
            states=states,
            where=None if where is None else _frozen(where, np.int64, len(values), "the states"),
            array=_frozen(values, values.dtype, count, "a state mapping"),
            labels=labels,
            _index=None,
        )

    def _value(self, entry: Any) -> Any:
        if self.labels is not None:
            return self.labels[entry]
        return entry.item() if isinstance(entry, np.generic) else entry

    def _position(self, key: Any) -> int:
        st = self.states
        if isinstance(st, IntegerStates):
            # Integer states find their index by arithmetic or a binary search.
            try:
                i = st.index(key)
            except LtsError:  # not a label (the key is no state): as a dict says it
                raise KeyError(key) from None
            if self.where is None:
                return i
            k = int(np.searchsorted(self.where, i))
            if k == len(self.where) or self.where[k] != i:
                raise KeyError(key)
            return k
        index = self._index
        if index is None:
            rows = range(len(st)) if self.where is None else self.where.tolist()
            index = {st[i]: k for k, i in enumerate(rows)}
            self._set(_index=index)
        return index[key]

    def _keys(self) -> Iterator[Hashable]:
        if self.where is None:
            return iter(self.states)
        return map(self.states.__getitem__, self.where.tolist())
