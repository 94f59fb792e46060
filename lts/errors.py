"""The project's exception hierarchy, rooted in :class:`ReversibilityError`.

Every package raises a narrow subclass of :class:`ReversibilityError`, so a
caller can catch everything the library raises with one ``except`` clause.
The root lives here, in the lowest layer, because every other package
depends on :mod:`lts`. A wrong *type* raises a class that is also a
:class:`TypeError` (:class:`LtsTypeError`), a wrong value one that is also a
:class:`ValueError` (:class:`LtsError`), and work that would run past its
budget :class:`BudgetExceeded`.
"""

from __future__ import annotations

__all__ = [
    "BudgetExceeded",
    "ExplorationError",
    "LtsError",
    "LtsFormatError",
    "LtsTypeError",
    "ReversibilityError",
]


class ReversibilityError(Exception):
    """Root of every exception raised by the reversibility-models packages."""


class LtsError(ReversibilityError, ValueError):
    """A value that is not a valid world, state, action or label.

    Subclasses :class:`ValueError` as well, so code that already catches
    ``ValueError`` for bad arguments keeps working.
    """


class LtsTypeError(LtsError, TypeError):
    """A value of the wrong type: an unhashable state, a float index, ``None`` for a file.

    Both a :class:`LtsError` (so ``except LtsError`` still catches it) and a
    :class:`TypeError`.

    Examples
    --------
    >>> import lts
    >>> try:
    ...     lts.from_transitions(None)
    ... except TypeError as err:
    ...     print(type(err).__name__, isinstance(err, lts.ReversibilityError))
    LtsTypeError True
    """


class LtsFormatError(LtsError):
    """Malformed input in an interchange format such as ``.aut``.

    Parameters
    ----------
    message : str
        What was expected and what came.
    line : int or None
        The 1-based line number of the offending input, when known.

    Examples
    --------
    >>> err = LtsFormatError("expected ')'", line=3)
    >>> str(err)
    "line 3: expected ')'"
    >>> err.line
    3
    """

    def __init__(self, message: str, *, line: int | None = None) -> None:
        self.line = line
        self.message = message
        super().__init__(f"line {line}: {message}" if line is not None else message)


class BudgetExceeded(ReversibilityError):
    """A bounded enumeration reached its budget before it finished.

    Raised by :func:`lts.path_closure` and :func:`lts.loops` (whose output
    can grow exponentially with ``max_length``) instead of running on; the
    message says which budget and how to raise it.

    Attributes
    ----------
    budget : int
        The budget that ran out.

    Examples
    --------
    >>> import lts
    >>> G = lts.from_transitions([(0, "a", 0), (0, "b", 0)])
    >>> try:
    ...     lts.path_closure(G, 30, budget=1000)
    ... except lts.BudgetExceeded as err:
    ...     print(err.budget)
    1000
    """

    def __init__(self, message: str, *, budget: int) -> None:
        super().__init__(message)
        self.budget = budget


class ExplorationError(ReversibilityError):
    """The user's ``successors`` function failed while :func:`lts.explore` built a world.

    Raised ``from`` the original exception, which stays available as
    ``__cause__``.

    Parameters
    ----------
    message : str
        What failed.
    state : object
        The state (its key, when ``key=`` was given) whose successors failed.
    trace : lts.Path
        A shortest action sequence from an initial state to ``state``.

    Examples
    --------
    >>> from lts.labels import Path
    >>> err = ExplorationError("boom", state=3, trace=Path(["inc", "inc"]))
    >>> err.state, err.trace
    (3, Path(('inc', 'inc')))
    """

    def __init__(self, message: str, *, state: object, trace: tuple[object, ...]) -> None:
        self.state = state
        self.trace = trace
        super().__init__(message)
