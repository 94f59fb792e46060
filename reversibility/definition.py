"""What a reversibility question is: one frozen, validated value (paper §II, SPEC §2.4).

Every public entry point (:func:`~reversibility.classify`,
:func:`~reversibility.is_reversible`, :func:`~reversibility.check`, the
shield, :func:`~reversibility.check_plan`) turns its keyword options into
one :class:`Definition` with :func:`reversibility.kinds.define` (which calls
:meth:`Definition.build`), validating them here and only here. The
algorithms receive the value, never the loose keywords. The accepted option
values, and the checks of the other options (lengths, budgets, precisions),
are defined once, below.

A :class:`Kind` describes one kind of reverse (single actions and models,
sequences, strategies, probabilities): which ``hold`` values it accepts,
whether it takes a length bound, and its two entry points. The registry of
kinds is :data:`reversibility.kinds.KINDS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from lts.compiled import CompiledLTS
from lts.metrics import Discrete
from reversibility.errors import (
    OptionError,
    OptionTypeError,
    check_integer,
    check_option,
    check_tolerance,
)

if TYPE_CHECKING:
    import networkx as nx

__all__ = [
    "DEFAULT_BUDGET",
    "GUARANTEES",
    "PAIRS",
    "STRENGTHS",
    "Definition",
    "Hold",
    "Kind",
    "Pair",
    "check_budget",
    "check_hold",
    "check_length",
    "check_precision",
    "check_threshold",
]

Pair = Literal["strong", "weak"]
Hold = Literal["strong", "weak", "strong-cyclic"]

#: The pair definitions: every outcome (strong) or some outcome (weak) undoable.
PAIRS: tuple[Pair, ...] = ("strong", "weak")
#: How a reversibility holds (:func:`~reversibility.holds`).
STRENGTHS: tuple[Pair, ...] = ("strong", "weak")
#: The guarantees of a return strategy, weakest first.
GUARANTEES: tuple[Hold, ...] = ("weak", "strong", "strong-cyclic")
#: Default number of belief states (sets of states) a conformant search may store.
DEFAULT_BUDGET = 100_000


def check_length(name: str, value: Any, *, required: bool) -> int | None:
    """Return ``value`` as an ``int`` if it is a non-negative integer (``None`` if allowed).

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : object
        The value given.
    required : bool
        Whether ``None`` is refused.

    Returns
    -------
    int or None
        The bound.

    Examples
    --------
    >>> check_length("max_length", 3, required=True), check_length("k", None, required=False)
    (3, None)
    >>> check_length("max_length", -1, required=False)
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: max_length=-1 must be a non-negative integer
    """
    if value is None:
        if required:
            raise OptionError(f"{name} is required here (a bound on the search), got None")
        return None
    return check_integer(name, value, least=0)


def check_budget(budget: Any, *, name: str = "budget") -> int:
    """Return ``budget`` as an ``int`` if it is a positive integer.

    Parameters
    ----------
    budget : object
        The value given.
    name : str
        The option's name, for the message (``"budget"``, ``"max_iterations"``).

    Returns
    -------
    int
        The budget.

    Examples
    --------
    >>> check_budget(10)
    10
    >>> check_budget(0)
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: budget=0 must be a positive integer
    """
    return check_integer(name, budget, least=1)


def check_precision(precision: Any) -> float:
    """Return ``precision`` as a float if it is a number strictly between 0 and 1.

    Parameters
    ----------
    precision : object
        The absolute precision asked of a numeric answer.

    Returns
    -------
    float
        The precision.

    Raises
    ------
    OptionError
        Outside ``(0, 1)`` (an :class:`~reversibility.errors.OptionTypeError`
        for a non-number).

    Examples
    --------
    >>> check_precision(1e-6)
    1e-06
    >>> check_precision(1)
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: precision=1 must be a number in (0, 1)
    """
    if isinstance(precision, bool) or not isinstance(precision, int | float | np.floating):
        raise OptionTypeError(f"precision={precision!r} must be a number in (0, 1)")
    if not 0.0 < float(precision) < 1.0:  # also refuses nan
        raise OptionError(f"precision={precision!r} must be a number in (0, 1)")
    return float(precision)


def check_threshold(threshold: Any, *, required: bool, kind: str) -> float | None:
    """Validate ``threshold``: a probability in ``[0, 1]`` where the kind needs one, else ``None``.

    Parameters
    ----------
    threshold : object
        The value given.
    required : bool
        Whether the kind answers "reversible with probability at least
        ``threshold``".
    kind : str
        The kind's name, for the message.

    Returns
    -------
    float or None
        The threshold as a float, or ``None`` where it does not apply.

    Raises
    ------
    OptionError
        On a missing, misplaced or out-of-range threshold (an
        :class:`~reversibility.errors.OptionTypeError` for a non-number).

    Examples
    --------
    >>> check_threshold(0.9, required=True, kind="probability")
    0.9
    >>> check_threshold(None, required=False, kind="actions") is None
    True
    >>> check_threshold(1.5, required=True, kind="probability")
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: threshold=1.5 must be a probability in [0, 1]
    """
    if not required:
        if threshold is not None:
            raise OptionError(
                f"threshold={threshold!r} only applies to reverses='probability'; "
                f"reverses={kind!r} answers yes or no"
            )
        return None
    if threshold is None:
        raise OptionError(
            f"threshold is required for reverses={kind!r}: the least probability of getting "
            "back that counts as reversible (1.0 for almost surely)"
        )
    if isinstance(threshold, bool) or not isinstance(threshold, int | float):
        raise OptionTypeError(f"threshold={threshold!r} must be a probability in [0, 1]")
    if not 0.0 <= threshold <= 1.0:  # also refuses nan
        raise OptionError(f"threshold={threshold!r} must be a probability in [0, 1]")
    return float(threshold)


def check_hold(hold: Any, *, alias: str, value: Any, default: str = "strong") -> Any:
    """The holding asked for: ``hold``, or the same option under the alias SPEC gives it.

    :func:`~reversibility.holds` also takes ``strength=`` (SPEC §4) and
    :func:`~reversibility.return_strategy` ``guarantee=`` (SPEC §2.7): one
    option, two spellings, of which a call gives at most one.

    Parameters
    ----------
    hold : object
        The value of ``hold=`` (``None`` when not given).
    alias : str
        The alias's name, for the message.
    value : object
        The value of the alias (``None`` when not given).
    default : str
        The value when neither is given.

    Returns
    -------
    object
        The value given, or ``default``; the caller checks it against the
        values its question accepts.

    Raises
    ------
    OptionTypeError
        If both are given.

    Examples
    --------
    >>> check_hold(None, alias="strength", value="weak"), check_hold("weak", alias="x", value=None)
    ('weak', 'weak')
    >>> check_hold("weak", alias="strength", value="strong")
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionTypeError: hold='weak' and strength='strong' are one option; \
give one of them
    """
    if hold is not None and value is not None:
        raise OptionTypeError(
            f"hold={hold!r} and {alias}={value!r} are one option; give one of them"
        )
    if hold is not None:
        return hold
    return default if value is None else value


@dataclass(frozen=True)
class Kind:
    """One kind of reverse: its options and its two entry points.

    Attributes
    ----------
    name : str
        The value of ``reverses=`` that selects it (models select ``"actions"``).
    holds : tuple of str
        The accepted values of ``hold``.
    length : {"none", "strong"}
        ``"none"``: ``max_length`` must stay ``None``; ``"strong"``: it is
        required with ``hold="strong"`` and refused otherwise.
    no_length : str
        Why a length bound is refused, for the message.
    classify : callable
        ``classify(C, definition, graph)``: a bool array aligned with
        ``C.pairs()``; ``graph`` is the networkx world ``C`` came from, or
        ``None``.
    answer : callable
        ``answer(G, s, a, definition)``: whether one pair of the world ``G``
        (a graph or a :class:`~lts.CompiledLTS`) is reversible, looking only
        at the part of the world the question reaches.
    reach : {"step", "paths"}
        How far past a pair's outcomes its answer reads: ``"step"``, their own
        transitions only (single-action reverses); ``"paths"``, everything
        reachable from them. :func:`~reversibility.check` decides which
        answers a truncated exploration can settle by it.
    pairs : tuple of str
        The accepted values of ``pair`` (all of :data:`PAIRS` by default).
    threshold : {"none", "required"}
        ``"required"``: the kind answers "reversible with probability at
        least ``threshold``" and needs it; ``"none"``: it must stay ``None``.
    tolerances : bool
        Whether ``metric``, ``eps`` and ``eps_prime`` apply; a kind without
        them accepts only the defaults (exact returns, every outcome).
    probabilities : bool
        Whether the kind reads the transitions' ``prob`` (so a graph is
        compiled with them; the others skip that pass over the edge data).

    Examples
    --------
    >>> from reversibility.kinds import KINDS
    >>> [(k.name, k.holds) for k in KINDS.values()]  # doctest: +NORMALIZE_WHITESPACE
    [('actions', ('strong', 'weak')), ('sequences', ('strong', 'weak')),
     ('strategies', ('weak', 'strong', 'strong-cyclic')), ('probability', ('strong',))]
    """

    name: str
    holds: tuple[str, ...]
    length: Literal["none", "strong"]
    no_length: str
    classify: Callable[[CompiledLTS, Definition, nx.MultiDiGraph | None], npt.NDArray[np.bool_]]
    answer: Callable[[Any, Any, Any, Definition], bool]
    reach: Literal["step", "paths"] = "paths"
    pairs: tuple[Pair, ...] = PAIRS
    threshold: Literal["none", "required"] = "none"
    tolerances: bool = True
    probabilities: bool = False


@dataclass(frozen=True)
class Definition:
    """One reversibility question: which pairs count as reversible, and how.

    Build it with :meth:`build`, which validates every field; the fields
    are then exactly what the algorithms read.

    Attributes
    ----------
    kind : str
        The kind of reverse (``"actions"``, ``"sequences"``, ``"strategies"``).
    model : ModelBase or None
        With ``kind="actions"``, a reversibility model restricting the
        reverses; ``None`` means any single action.
    pair : {"strong", "weak"}
        Every outcome, or some outcome, must be undoable.
    hold : {"strong", "weak", "strong-cyclic"}
        How each return must hold (``"strong-cyclic"`` for strategies only).
    metric : callable or None
        ``d(x, y)``; ``None`` is the discrete metric.
    eps, eps_prime : float
        The tolerances, non-negative, ``inf`` allowed.
    max_length : int or None
        The length bound of a conformant search (sequences, strong holding).
    budget : int
        Belief states each conformant search may store.
    threshold : float or None
        With ``kind="probability"``, the least probability of getting back
        that counts as reversible, in ``[0, 1]``; ``None`` for other kinds.

    Examples
    --------
    >>> from reversibility.kinds import KINDS
    >>> d = Definition.build(KINDS["sequences"], hold="strong", max_length=3, eps=1)
    >>> d.kind, d.pair, d.hold, d.eps, d.max_length, d.discrete
    ('sequences', 'strong', 'strong', 1.0, 3, True)
    >>> Definition.build(KINDS["actions"], hold="strong-cyclic")
    Traceback (most recent call last):
    ...
    reversibility.errors.OptionError: hold='strong-cyclic' is not accepted; expected one of \
'strong', 'weak'
    """

    kind: str
    model: Any = None
    pair: Pair = "strong"
    hold: Hold = "strong"
    metric: Any = None
    eps: float = 0.0
    eps_prime: float = 0.0
    max_length: int | None = None
    budget: int = DEFAULT_BUDGET
    threshold: float | None = None

    @classmethod
    def build(
        cls,
        kind: Kind,
        *,
        model: Any = None,
        pair: Any = "strong",
        hold: Any = "strong",
        metric: Any = None,
        eps: Any = 0.0,
        eps_prime: Any = 0.0,
        max_length: Any = None,
        budget: Any = DEFAULT_BUDGET,
        threshold: Any = None,
    ) -> Definition:
        """Validate the options of one question of ``kind`` and freeze them.

        Parameters
        ----------
        kind : Kind
            The kind of reverse (an entry of :data:`reversibility.kinds.KINDS`).
        model : ModelBase, optional
            With the single-action kind, the model whose reverses count.
        pair, hold, metric, eps, eps_prime, max_length, budget, threshold
            The options, as for :func:`~reversibility.classify`.

        Returns
        -------
        Definition
            The validated question.

        Raises
        ------
        OptionError
            On a value that is not accepted, with the message users get from
            every public function (an :class:`OptionTypeError` for a wrong type).
        """
        if not isinstance(kind, Kind):
            raise OptionTypeError(
                f"kind={kind!r} must be a Kind (an entry of reversibility.kinds.KINDS; "
                "reversibility.kinds.define builds a definition from the option values)"
            )
        check_option("pair", pair, kind.pairs)
        check_option("hold", hold, kind.holds)
        e = check_tolerance("eps", eps)
        ep = check_tolerance("eps_prime", eps_prime)
        if not kind.tolerances and (metric is not None or e != 0.0 or ep != 0.0):
            raise OptionError(
                f"reverses={kind.name!r} answers for exact returns: metric, eps and eps_prime "
                f"must keep their defaults (None, 0, 0), got metric={metric!r}, eps={e!r}, "
                f"eps_prime={ep!r}"
            )
        p = check_threshold(threshold, required=kind.threshold == "required", kind=kind.name)
        bound = check_length("max_length", max_length, required=False)
        if kind.length == "strong":
            if hold == "strong" and bound is None:
                raise OptionError(
                    f"max_length is required for reverses={kind.name!r} with hold='strong' "
                    "(it bounds the conformant search), got None"
                )
            if hold != "strong" and bound is not None:
                raise OptionError(
                    f"max_length={bound!r} only applies to hold='strong'; with hold='weak' a "
                    "sequence return is plain reachability, which needs no bound"
                )
        elif bound is not None:
            raise OptionError(
                f"max_length={bound!r} only applies to reverses='sequences' with "
                f"hold='strong'; {kind.no_length}"
            )
        return cls(
            kind=kind.name,
            model=model,
            pair=pair,
            hold=hold,
            metric=metric,
            eps=e,
            eps_prime=ep,
            max_length=bound,
            budget=check_budget(budget),
            threshold=p,
        )

    @property
    def discrete(self) -> bool:
        """Whether the metric is the discrete one (``B(s, ε) = {s}`` for finite ``ε``)."""
        return self.metric is None or isinstance(self.metric, Discrete)
