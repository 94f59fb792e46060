"""Action labels: single actions and :class:`Path`, a sequence as one label.

Robot actions are pairs ``(m1, m2)``, so a plain tuple cannot mean "a
sequence of actions". A sequence is marked explicitly as a :class:`Path`,
the label of a transition of the path world ``Path W`` (paper §II).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from lts.errors import LtsTypeError

__all__ = ["Path"]


class Path(tuple[Any, ...]):
    """A sequence of actions, used as one label of the path world.

    A :class:`Path` is a tuple subclass; any other value, a plain tuple
    included, is a single action.

    Parameters
    ----------
    actions : iterable
        The actions in the order they are executed; each must be hashable.

    Raises
    ------
    LtsTypeError
        If ``actions`` is not an iterable (``Path(None)``, ``Path(3)``) or
        holds an unhashable action.

    Examples
    --------
    >>> b = Path([(10, 10), (-10, -10)])
    >>> len(b), b[0]
    (2, (10, 10))
    >>> b
    Path(((10, 10), (-10, -10)))

    A path never equals a plain tuple, which is one action:

    >>> Path("ab") == ("a", "b"), Path("ab") == Path(("a", "b"))
    (False, True)
    """

    __slots__ = ()

    def __new__(cls, actions: Iterable[Any] = ()) -> Path:
        try:
            items = tuple(actions)
        except TypeError as err:
            raise LtsTypeError(
                f"a Path is made from an iterable of actions, got {type(actions).__name__}"
            ) from err
        try:
            hash(items)
        except TypeError as err:
            raise LtsTypeError(f"the actions of a Path must be hashable, got {items!r}") from err
        return super().__new__(cls, items)

    def __repr__(self) -> str:
        return f"Path({tuple(self)!r})"

    def __add__(self, other: Any) -> Path:
        return Path((*self, *Path(other)))

    def __hash__(self) -> int:
        # A path is never equal to a plain tuple (that is one action), so its
        # hash is kept apart from the tuple's as well.
        return hash((Path, tuple(self)))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Path) and tuple.__eq__(self, other)

    def __ne__(self, other: object) -> bool:
        return not self == other
