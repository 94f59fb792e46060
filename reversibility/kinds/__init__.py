"""The registry of kinds of reverse, and the one dispatch on ``reverses=``.

Each kind of reverse is one module of this package, named by it, exposing a
:class:`~reversibility.definition.Kind` as ``KIND``: single actions and
models (:mod:`reversibility.kinds.actions`), sequences
(:mod:`reversibility.kinds.sequences`), closed-loop strategies
(:mod:`reversibility.kinds.strategies`) and probabilities
(:mod:`reversibility.kinds.probability`). :func:`define` turns the keyword
options of a public function into the kind and its validated
:class:`~reversibility.definition.Definition`; :func:`~reversibility.classify`,
:func:`~reversibility.is_reversible`, :func:`~reversibility.check`, the
shield and :func:`~reversibility.check_plan` go through it, and the kinds
read the definition only. A new kind is a new module and one line in
:data:`KINDS`.
"""

from __future__ import annotations

from typing import Any

from reversibility.definition import (
    DEFAULT_BUDGET,
    PAIRS,
    Definition,
    Kind,
)
from reversibility.errors import OptionError, OptionTypeError, check_metric
from reversibility.kinds import actions, probability, sequences, strategies
from reversibility.model import ModelBase

__all__ = ["KINDS", "PAIRS", "REVERSES", "define", "kind_of"]

#: The kinds of reverse by the value of ``reverses=`` that selects them.
KINDS: dict[str, Kind] = {
    kind.name: kind
    for kind in (
        actions.KIND,
        sequences.KIND,
        strategies.KIND,
        probability.KIND,
    )
}
#: The accepted string values of ``reverses=``; a model is accepted as well.
REVERSES: tuple[str, ...] = tuple(KINDS)


def kind_of(reverses: Any) -> Kind:
    """The kind selected by ``reverses=``: a name of :data:`KINDS`, or a model (``"actions"``).

    Parameters
    ----------
    reverses : str or ModelBase
        The value of ``reverses=``.

    Returns
    -------
    Kind
        Its entry in :data:`KINDS`.

    Raises
    ------
    OptionError
        Listing the accepted values (an :class:`~reversibility.errors.OptionTypeError`
        when ``reverses`` is neither a string nor a model).

    Examples
    --------
    >>> kind_of("sequences").name, kind_of(ModelBase()).name
    ('sequences', 'actions')
    >>> kind_of("paths")
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: reverses='paths' is not accepted; expected one of \
'actions', 'sequences', 'strategies', 'probability' or a reversibility model (a \
reversibility.ModelBase)
    """
    if isinstance(reverses, ModelBase):
        return KINDS["actions"]
    kind = KINDS.get(reverses) if isinstance(reverses, str) else None
    if kind is None:
        listed = ", ".join(repr(r) for r in KINDS)
        cls = OptionError if isinstance(reverses, str) else OptionTypeError
        raise cls(
            f"reverses={reverses!r} is not accepted; expected one of {listed} "
            "or a reversibility model (a reversibility.ModelBase)"
        )
    return kind


def define(
    *,
    reverses: Any = "actions",
    pair: Any = "strong",
    hold: Any = "strong",
    metric: Any = None,
    eps: Any = 0.0,
    eps_prime: Any = 0.0,
    max_length: Any = None,
    budget: Any = DEFAULT_BUDGET,
    threshold: Any = None,
) -> tuple[Kind, Definition]:
    """The kind and the validated definition of one question (the public options, once).

    Parameters
    ----------
    reverses : str or ModelBase
        The kind of reverse (a model selects ``"actions"``).
    pair, hold, metric, eps, eps_prime, max_length, budget, threshold
        The options of :func:`~reversibility.classify`.

    Returns
    -------
    (Kind, Definition)
        The kind that answers, and the question it answers.

    Raises
    ------
    OptionError
        On any option value that is not accepted.

    Examples
    --------
    >>> kind, d = define(reverses="strategies", hold="strong-cyclic")
    >>> kind.name, d.hold, d.pair
    ('strategies', 'strong-cyclic', 'strong')
    """
    kind = kind_of(reverses)
    model = reverses if isinstance(reverses, ModelBase) else None
    return kind, Definition.build(
        kind,
        model=model,
        pair=pair,
        hold=hold,
        metric=check_metric("metric", metric),
        eps=eps,
        eps_prime=eps_prime,
        max_length=max_length,
        budget=budget,
        threshold=threshold,
    )
