"""The probability kind of reverse: reversible with probability at least a threshold (SPEC §10).

``reverses="probability"`` asks, for each enabled pair ``(s, a)``, whether
the best probability of getting back to ``s`` after ``a`` —
``Σ_t P(t | s, a) · P_t[reach s]``, :func:`~reversibility.reversibility_probability`
— is at least ``threshold``. It is the quantitative side of the strategies
kind: with ``threshold=1.0`` it is exactly ``reverses="strategies",
hold="strong-cyclic", pair="strong"`` (SPEC §10's law: probability 1 is decided
by graph fixpoints, never by comparing numbers), and with any threshold above
0 it implies ``hold="weak"``.

The kind takes no tolerances (returns are to ``s`` itself, every outcome
weighed by its probability, so ``pair`` is ``"strong"`` and ``hold`` is
``"strong"``: the defaults) and requires ``threshold``. Values strictly
between 0 and 1 are computed to a proven absolute error (at most
:data:`~reversibility.probability.DEFAULT_PRECISION`); a pair whose
probability lies within that error of ``threshold`` may fall on either side.

This module is one kind of the dispatch (:mod:`reversibility.kinds`): it
implements the two entry points of :class:`~reversibility.definition.Kind`
and nothing else.
"""

from __future__ import annotations

from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

import lts
from lts.compiled import CompiledLTS
from reversibility.definition import Definition, Kind
from reversibility.probability import pair_return_probability, reversibility_probability

__all__ = ["KIND"]


def _classify_world(
    C: CompiledLTS, d: Definition, graph: nx.MultiDiGraph | None
) -> npt.NDArray[np.bool_]:
    """The probability kind on a compiled world: a bool array aligned with ``C.pairs()``.

    Examples
    --------
    >>> import lts
    >>> G = lts.from_transitions([(0, "go", 1), (1, "back", 0), (0, "jump", 2), (0, "jump", 0)])
    >>> for u, v, k, data in G.edges(keys=True, data=True):
    ...     data["prob"] = 0.5 if k == "jump" else 1.0
    >>> d = Definition.build(KIND, threshold=0.5)
    >>> _classify_world(lts.compile(G), d, G).tolist()
    [True, True, True]
    """
    assert d.threshold is not None  # Definition.build requires it for this kind
    values = reversibility_probability(C).array
    return np.asarray(values >= d.threshold, dtype=bool)


def _answer_pair(G: Any, s: Any, a: Any, d: Definition) -> bool:
    """The probability kind on one pair, over the part of ``G`` reachable from ``s``.

    Examples
    --------
    >>> import lts
    >>> G = lts.from_transitions([(0, "jump", 2), (0, "jump", 0)])
    >>> for u, v, k, data in G.edges(keys=True, data=True):
    ...     data["prob"] = 0.5
    >>> _answer_pair(G, 0, "jump", Definition.build(KIND, threshold=0.6))
    False
    """
    assert d.threshold is not None
    if not _enabled(G, s, a):
        return False  # nothing to undo (SPEC §2.4), whatever the threshold
    return pair_return_probability(G, s, a) >= d.threshold


def _enabled(G: Any, s: Any, a: Any) -> bool:
    if isinstance(G, CompiledLTS):
        try:
            i, j = G.state_index(s), G.action_index(a)
        except lts.LtsError:
            return False
        return len(G.post(i, j)) > 0
    lts.check_world(G)
    return bool(lts.post(G, s, a))


#: The probability kind of reverse (:mod:`reversibility.kinds`).
KIND = Kind(
    name="probability",
    holds=("strong",),
    length="none",
    no_length="a probability of getting back takes no length bound",
    classify=_classify_world,
    answer=_answer_pair,
    pairs=("strong",),
    threshold="required",
    tolerances=False,
    probabilities=True,
)
