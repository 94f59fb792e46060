"""Property-test undo with Hypothesis: :class:`ReversibilityMachine` and :func:`undoable` (SPEC §9).

The commonest reversibility property in software is *every operation can be
undone*: editors, migrations up and down, do/undo stacks, transactions. A
:class:`ReversibilityMachine` is a :class:`hypothesis.stateful.RuleBasedStateMachine`
whose ``@undoable`` rules are each tried forward, undone, compared with the
state before, and applied again, so that Hypothesis searches for a sequence
of steps after which some undo fails, and shrinks it to a shortest one.

This module imports Hypothesis; ``import reversibility`` does not import it.
"""

from __future__ import annotations

import functools
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

try:
    from hypothesis import strategies as st
    from hypothesis.stateful import RuleBasedStateMachine, rule
except ImportError as err:  # pragma: no cover - Hypothesis comes with the test extra
    raise ImportError(
        "reversibility.testing needs Hypothesis: pip install 'reversibility-models[hypothesis]' "
        "(or pip install hypothesis)"
    ) from err

from lts.errors import ReversibilityError
from reversibility.errors import OptionError, OptionTypeError, check_tolerance

__all__ = ["IrreversibleStep", "ReversibilityMachine", "equality", "undoable"]


def equality(x: Any, y: Any) -> float:
    """The default distance: ``0.0`` if ``x == y``, else ``inf`` (the discrete metric).

    numpy arrays compare whole (:func:`numpy.array_equal`: same shape and
    elements), not element by element.

    Parameters
    ----------
    x, y : object
        Two snapshots.

    Returns
    -------
    float
        ``0.0`` or ``inf``.

    Raises
    ------
    OptionTypeError
        If ``x == y`` is not a truth value (an object whose ``==`` returns
        an array, say): give the machine a ``distance`` for such snapshots.

    Examples
    --------
    >>> equality((1, 2), (1, 2)), equality("a", "b")
    (0.0, inf)
    >>> equality(np.arange(3), np.arange(3)), equality(np.arange(3), np.zeros(3))
    (0.0, inf)
    """
    if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
        same = isinstance(x, np.ndarray) and isinstance(y, np.ndarray) and np.array_equal(x, y)
        return 0.0 if same else float("inf")
    result = x == y
    if not isinstance(result, bool | np.bool_):
        try:
            result = bool(result)
        except (TypeError, ValueError) as err:
            raise OptionTypeError(
                f"snapshots of type {type(x).__name__} compare to {type(result).__name__}, "
                "not a truth value; return a value whose == gives a bool from snapshot(), "
                "or give the machine a distance"
            ) from err
    return 0.0 if result else float("inf")


# Compared and shown as an exception is (by identity, by its message), not field by field.
@dataclass(eq=False, repr=False, kw_only=True)
class IrreversibleStep(AssertionError, ReversibilityError):
    """An ``@undoable`` rule whose undo did not bring the state back.

    An :class:`AssertionError` (so Hypothesis and pytest treat it as a
    failed property) and a :class:`~reversibility.ReversibilityError`.

    Attributes
    ----------
    rule, undo : str
        The names of the rule and of its undo.
    arguments : dict
        The rule's arguments.
    before, after : object
        ``snapshot()`` before the rule and after its undo.
    distance, eps : float
        ``distance(before, after)`` and the tolerance it exceeded.
    """

    rule: str
    undo: str
    arguments: dict[str, Any]
    before: Any
    after: Any
    distance: float
    eps: float

    def __post_init__(self) -> None:
        args = ", ".join(f"{k}={v!r}" for k, v in self.arguments.items())
        super().__init__(
            f"{self.undo} did not undo {self.rule}({args}):\n"
            f"  before {self.rule}:   {self.before!r}\n"
            f"  after {self.undo}: {self.after!r}\n"
            f"  distance {self.distance!r} > eps {self.eps!r}"
        )


class ReversibilityMachine(RuleBasedStateMachine):
    """A Hypothesis state machine whose ``@undoable`` rules check their undo.

    Subclasses define :meth:`snapshot` (the state compared after an undo)
    and rules decorated with :func:`undoable`; plain Hypothesis ``@rule``\\ s
    mix in as steps with no undo, and ``@precondition``, ``@invariant`` and
    bundles work as usual. ``TestCase`` runs the machine under pytest or
    unittest.

    Two class attributes set the comparison: ``distance(before, after) ->
    float`` (default :func:`equality`; any metric of :mod:`lts.metrics`
    fits) and ``eps``, how far the undo may land from the state before
    (``0.0`` by default; closed balls, as everywhere in the library:
    ``distance ≤ eps`` passes).

    Examples
    --------
    >>> from hypothesis import settings, strategies as st
    >>> from hypothesis.stateful import run_state_machine_as_test
    >>> class Stack(ReversibilityMachine):
    ...     def __init__(self):
    ...         super().__init__()
    ...         self.items = []
    ...     def snapshot(self):
    ...         return tuple(self.items)
    ...     @undoable(undo="pop_last", x=st.integers())
    ...     def push(self, x):
    ...         self.items.append(x)
    ...     def pop_last(self, x):
    ...         self.items.pop()
    >>> run_state_machine_as_test(Stack, settings=settings(max_examples=10, database=None))
    """

    distance: ClassVar[Callable[[Any, Any], float]] = staticmethod(equality)
    eps: ClassVar[float] = 0.0

    def __init_subclass__(cls, **kwargs: Any) -> None:
        # A bad tolerance or distance is a mistake in the test, not a property
        # of the system: refuse it when the class is defined.
        super().__init_subclass__(**kwargs)
        _check_eps(cls)
        if not callable(cls.__dict__.get("distance", cls.distance)):
            raise OptionTypeError(f"{cls.__name__}.distance must be callable, got {cls.distance!r}")

    def snapshot(self) -> Any:
        """The state compared before a rule and after its undo; must be a value, not a view.

        Return an immutable copy (a tuple, a string, a frozen dataclass):
        a live reference would change with the rule and always compare equal.
        """
        raise NotImplementedError(
            f"{type(self).__name__} must define snapshot(), the state compared after an undo"
        )


def undoable(
    *, undo: str | Callable[..., Any], **strategies: st.SearchStrategy[Any]
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Make a method a rule of a :class:`ReversibilityMachine` that checks its undo.

    Parameters
    ----------
    undo : str or callable
        The undo: the name of a method of the machine, or a function taking
        the machine; either way it is called with the rule's arguments.
    **strategies
        The rule's arguments, as for :func:`hypothesis.stateful.rule`
        (``target=``/``targets=`` are passed on too).

    Returns
    -------
    callable
        A decorator; the decorated method is a Hypothesis rule.

    Notes
    -----
    A step runs ``before = snapshot()``, the rule, its undo, ``after =
    snapshot()``; if ``distance(before, after) > eps`` it raises
    :class:`IrreversibleStep`, otherwise it applies the rule again and the
    run goes on from that outcome (the rule's second return value is what a
    ``target`` bundle receives). Each undoable step therefore calls the rule
    twice: the rule must be deterministic given the state and its arguments.

    Examples
    --------
    >>> from hypothesis import strategies as st
    >>> class Counter(ReversibilityMachine):
    ...     def __init__(self):
    ...         super().__init__()
    ...         self.n = 0
    ...     def snapshot(self):
    ...         return self.n
    ...     @undoable(undo="sub", k=st.integers(0, 3))
    ...     def add(self, k):
    ...         self.n += k
    ...     def sub(self, k):
    ...         self.n -= k
    >>> machine = Counter()
    >>> machine.add(k=2); machine.n
    2
    """
    if not isinstance(undo, str) and not callable(undo):
        raise OptionTypeError(
            f"undo={undo!r} must be the name of a method or a callable, got {type(undo).__name__}"
        )
    passed = {k: strategies.pop(k) for k in ("target", "targets") if k in strategies}

    def decorate(f: Callable[..., Any]) -> Callable[..., Any]:
        if not callable(f):
            raise OptionTypeError(f"undoable decorates a method, got {f!r}")
        name = getattr(f, "__name__", repr(f))
        undo_name = undo if isinstance(undo, str) else getattr(undo, "__name__", repr(undo))

        @functools.wraps(f)
        def step(self: ReversibilityMachine, **kwargs: Any) -> Any:
            cls = type(self)
            eps = _check_eps(cls)
            before = self.snapshot()
            f(self, **kwargs)
            if isinstance(undo, str):
                method = getattr(self, undo, None)
                if not callable(method):
                    raise OptionError(
                        f"@undoable rule {name!r} names undo={undo!r}, which is not a method "
                        f"of {cls.__name__}"
                    )
                method(**kwargs)
            else:
                undo(self, **kwargs)
            after = self.snapshot()
            _check_snapshots(cls, before, after)
            d = _distance(cls, before, after)
            if not d <= eps:  # a NaN distance fails too
                raise IrreversibleStep(
                    rule=name,
                    undo=undo_name,
                    arguments=dict(kwargs),
                    before=before,
                    after=after,
                    distance=d,
                    eps=eps,
                )
            return f(self, **kwargs)

        make_rule: Callable[..., Any] = rule  # its overloads cannot see through **passed
        return make_rule(**passed, **strategies)(step)

    return decorate


def _check_eps(cls: type) -> float:
    """The machine's ``eps``: a non-negative number (``inf`` allowed), never NaN or a string."""
    eps = getattr(cls, "eps", 0.0)
    try:
        return check_tolerance(f"{cls.__name__}.eps", eps)
    except OptionError as err:
        raise type(err)(f"{err}; it is how far an undo may land from the state before") from None


def _distance(cls: type, before: Any, after: Any) -> float:
    """``cls.distance(before, after)``, which must be a real number (not a bool or a string)."""
    d = cls.distance(before, after)  # type: ignore[attr-defined]
    if isinstance(d, bool | np.bool_) or not isinstance(d, numbers.Real):
        raise OptionTypeError(
            f"{cls.__name__}.distance returned {d!r} ({type(d).__name__}); a distance must be "
            "a real number (0 for the same state)"
        )
    return float(d)


def _check_snapshots(cls: type, before: Any, after: Any) -> None:
    """Refuse a snapshot that is the live state: it changes with the rule, so it always matches."""
    live = (before is after and _unhashable(before)) or (
        isinstance(before, np.ndarray)
        and isinstance(after, np.ndarray)
        and np.shares_memory(before, after)
    )
    if live:
        raise OptionError(
            f"{cls.__name__}.snapshot() returned the same mutable {type(before).__name__} "
            "before the rule and after its undo, so any undo would pass: return a copy "
            "(a tuple, a string, array.copy())"
        )


def _unhashable(x: Any) -> bool:
    try:
        hash(x)
    except TypeError:
        return True
    return False
