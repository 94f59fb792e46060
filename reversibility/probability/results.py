"""What the probability functions return: values by state or by pair, and the exact regions.

:class:`StateValues` and :class:`PairProbabilities` are read-only mappings
over arrays aligned with the compiled world (:mod:`reversibility.views`),
with how the values were found (``bound``, ``method``); :class:`Regions`
holds the two qualitative sets of :func:`~reversibility.probability.probability_regions`.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS
from reversibility.views import PairMapping, StateMapping

__all__ = ["PairProbabilities", "Regions", "StateValues"]

BoolArray = npt.NDArray[np.bool_]


class StateValues(StateMapping):
    """Per-state answers: a read-only mapping ``state -> float``, plus how they were found.

    Parameters
    ----------
    array : array_like of float
        The answers by state index of the compiled world (``C.states[i]``).
    states : sequence
        The state labels, by index.
    bound : float
        A proven absolute error bound of every value.
    method : str
        How the values were found.
    iterations : int
        Sweeps of the numeric method.
    policy : Mapping or None
        The policy, when asked for.

    Attributes
    ----------
    array : numpy.ndarray of float64
        The answers by state index (read-only).
    states : sequence
        The state labels, by index.
    bound : float
        A proven absolute error bound of every value (``0.0`` for answers found
        exactly: the qualitative sets, bounded horizons, and worlds without
        numeric states). Up to floating-point rounding; see the Notes of
        :func:`~reversibility.return_probability`.
    method : str
        ``"fixpoint"`` (no numeric part), ``"interval-iteration"``,
        ``"finite-horizon"`` or ``"policy-iteration"``.
    iterations : int
        Sweeps of the numeric method.
    policy : Mapping or None
        When asked for (``policy=True``), a read-only mapping: ``state ->
        action``; for a bounded horizon, ``(steps_left, state) -> action``,
        the choice with ``steps_left`` steps to go. ``None`` otherwise.

    Examples
    --------
    >>> import lts, reversibility as rv
    >>> G = lts.from_transitions([(0, "go", 1)])
    >>> G[0][1]["go"]["prob"] = 1.0
    >>> r = rv.return_probability(G, {1})
    >>> dict(r), r.bound, r.method
    ({0: 1.0, 1: 1.0}, 0.0, 'fixpoint')
    """

    bound: float
    method: str
    iterations: int
    policy: Mapping[Any, Any] | None

    def __init__(
        self,
        array: npt.ArrayLike,
        states: Sequence[Hashable],
        bound: float = 0.0,
        method: str = "fixpoint",
        iterations: int = 0,
        policy: Mapping[Any, Any] | None = None,
    ) -> None:
        super().__init__(states, np.asarray(array, dtype=np.float64))
        self._set(bound=float(bound), method=method, iterations=int(iterations), policy=policy)

    def _value(self, entry: Any) -> float:
        return float(entry)

    def __repr__(self) -> str:
        return (
            f"StateValues({len(self.states)} states, bound={self.bound:.3g}, "
            f"method={self.method!r})"
        )


class PairProbabilities(PairMapping):
    """Per-pair answers: a read-only mapping ``(s, a) -> float``.

    Parameters
    ----------
    world : lts.CompiledLTS
        The world the values are aligned with.
    array : array_like of float
        One value per pair of ``world.pairs()``.
    bound : float
        A proven absolute error bound of every value.
    method : str
        How the values were found.

    Attributes
    ----------
    array : numpy.ndarray of float64
        Aligned with the compiled world's :meth:`~lts.CompiledLTS.pairs`
        (what a classification kind works with); read-only.
    world : lts.CompiledLTS
        That world.
    bound : float
        A proven absolute error bound of every value (see :class:`StateValues`).
    method : str
        As for :class:`StateValues`.

    Examples
    --------
    >>> import lts, reversibility as rv
    >>> G = lts.from_transitions([(0, "go", 1), (1, "back", 0)])
    >>> for _, _, d in G.edges(data=True):
    ...     d["prob"] = 1.0
    >>> p = rv.reversibility_probability(G)
    >>> dict(p), p.array.tolist()
    ({(0, 'go'): 1.0, (1, 'back'): 1.0}, [1.0, 1.0])
    """

    dtype = np.float64
    bound: float
    method: str

    def __init__(
        self,
        world: CompiledLTS,
        array: npt.ArrayLike,
        bound: float = 0.0,
        method: str = "fixpoint",
    ) -> None:
        super().__init__(world, array)
        self._set(bound=float(bound), method=method)

    def _value(self, entry: Any) -> float:
        return float(entry)

    def __repr__(self) -> str:
        return (
            f"PairProbabilities({len(self)} pairs, bound={self.bound:.3g}, method={self.method!r})"
        )


@dataclass(frozen=True)
class Regions:
    """Where the best probability of reaching the targets is exactly 0 or exactly 1.

    Attributes
    ----------
    zero, one : numpy.ndarray of bool
        By state index of the compiled world.

    Examples
    --------
    >>> import numpy as np
    >>> r = Regions(zero=np.array([False, True]), one=np.array([True, False]))
    >>> r.zero.tolist(), r.one.tolist()
    ([False, True], [True, False])
    """

    zero: BoolArray
    one: BoolArray
