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
    "ExplorationInterrupted",
    "LtsError",
    "LtsFormatError",
    "LtsTypeError",
    "OutcomeError",
    "OutcomeTypeError",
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


class OutcomeError(ExplorationError, LtsError):
    """The successor function gave outcomes that do not make a world.

    A probability outside ``[0, 1]``, the probabilities of a state-action
    pair that do not sum to 1 (within ``1e-9``), a pair given both with and
    without probabilities, or (for :func:`lts.explore_arrays`) arrays whose
    shapes, indices or action ids are wrong. Both an
    :class:`ExplorationError` (it names the state and a shortest trace to
    it) and an :class:`LtsError`, the class :func:`lts.from_gymnasium`
    raises for a table whose probabilities do not sum to 1.

    Examples
    --------
    >>> import lts
    >>> try:
    ...     lts.explore("s", lambda s: [("go", "s", 0.5)] if s == "s" else [])
    ... except lts.OutcomeError as err:
    ...     print(err)
    the probabilities of pair ('s', 'go') sum to 0.5, not 1 (within 1e-09); it is an initial state
    """


class OutcomeTypeError(OutcomeError, LtsTypeError):
    """An outcome of the wrong type: a probability that is not a real number, arrays of floats.

    Both an :class:`OutcomeError` and an :class:`LtsTypeError` (so a
    :class:`TypeError`).

    Examples
    --------
    >>> import lts
    >>> try:
    ...     lts.explore(0, lambda s: [("go", 0, "1")])
    ... except TypeError as err:
    ...     print(type(err).__name__)
    OutcomeTypeError
    """


class ExplorationInterrupted(KeyboardInterrupt):
    """An exploration stopped by an interrupt (``Ctrl-C``), with how far it got.

    A :class:`KeyboardInterrupt`, so that an interrupt still ends a program
    that does not catch it (and ``except Exception`` does not swallow it);
    raised ``from`` the original interrupt once every worker process the
    exploration started has ended.

    Parameters
    ----------
    message : str
        What was interrupted, and where.
    states : int
        States seen so far.
    transitions : int
        Transitions recorded so far.
    level : int
        The breadth-first level being expanded.

    Examples
    --------
    >>> err = ExplorationInterrupted("stopped", states=10, transitions=25, level=3)
    >>> isinstance(err, KeyboardInterrupt), err.states, err.transitions, err.level
    (True, 10, 25, 3)
    """

    def __init__(self, message: str, *, states: int, transitions: int, level: int) -> None:
        self.states = states
        self.transitions = transitions
        self.level = level
        super().__init__(message)
