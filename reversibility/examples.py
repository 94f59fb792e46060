"""Systems given as code, for :func:`lts.explore` and :func:`reversibility.check` (SPEC §9).

Each system is an initial state and a successor function, the way users
hold their systems: a sliding puzzle, the Towers of Hanoi, a counter, a
migration tool with one irreversible operation behind a guard, and a
MiniGrid-style grid with lava explored by copying the environment. Their
state spaces are known in closed form, which is how the tests check
:func:`lts.explore`. :data:`SYSTEMS` maps names to functions returning
``(initial, successors, key)``; ``reversibility check --system NAME`` uses it.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator
from typing import Any

from lts._validate import require_count
from lts.errors import LtsError, LtsTypeError

__all__ = [
    "HEADINGS",
    "LAVA_LAYOUT",
    "SYSTEMS",
    "LavaGrid",
    "TextBuffer",
    "counter",
    "hanoi",
    "lava_grid",
    "migrations",
    "probabilistic_ledge_system",
    "sliding_puzzle",
]

Successors = Callable[[Any], Iterator[tuple[Any, ...]]]

_MOVES = {"up": (-1, 0), "down": (1, 0), "left": (0, -1), "right": (0, 1)}


def _check_size(name: str, value: Any, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise LtsTypeError(f"{name}={value!r} must be an integer of at least {least}")
    if value < least:
        raise LtsError(f"{name}={value!r} must be an integer of at least {least}")
    return value


def sliding_puzzle(rows: int = 2, cols: int = 3) -> tuple[tuple[int, ...], Successors]:
    """A sliding-tile puzzle: the blank ``0`` moves up, down, left or right.

    States are tuples of tiles in row-major order; the initial state is the
    solved board ``(1, 2, ..., rows·cols - 1, 0)``. Half of the permutations
    are reachable: ``(rows·cols)!/2`` states. Every move is undone by the
    opposite one.

    Parameters
    ----------
    rows, cols : int
        The board's size.

    Returns
    -------
    (initial, successors)
        The solved board and the successor function for :func:`lts.explore`.

    Examples
    --------
    >>> import lts
    >>> start, successors = sliding_puzzle(2, 2)
    >>> start, sorted(successors(start))
    ((1, 2, 3, 0), [('left', (1, 2, 0, 3)), ('up', (1, 0, 3, 2))])
    >>> lts.explore(start, successors).number_of_nodes()
    12
    """
    _check_size("rows", rows, 1)
    _check_size("cols", cols, 1)
    n = rows * cols

    def successors(board: tuple[int, ...]) -> Iterator[tuple[str, tuple[int, ...]]]:
        i = board.index(0)
        r, c = divmod(i, cols)
        for a, (dr, dc) in _MOVES.items():
            rr, cc = r + dr, c + dc
            if 0 <= rr < rows and 0 <= cc < cols:
                j = rr * cols + cc
                nxt = list(board)
                nxt[i], nxt[j] = nxt[j], 0
                yield a, tuple(nxt)

    return (*range(1, n), 0), successors


def hanoi(discs: int = 3) -> tuple[tuple[int, ...], Successors]:
    """The Towers of Hanoi: ``3**discs`` states, each a tuple giving every disc's peg.

    Disc 0 is the smallest; the action ``(p, q)`` moves the top disc of peg
    ``p`` onto peg ``q`` when that disc is smaller than ``q``'s top disc.
    All discs start on peg 0.

    Parameters
    ----------
    discs : int
        The number of discs.

    Returns
    -------
    (initial, successors)
        Every disc on the first peg, and the successor function for :func:`lts.explore`.

    Examples
    --------
    >>> import lts
    >>> start, successors = hanoi(2)
    >>> sorted(successors(start))
    [((0, 1), (1, 0)), ((0, 2), (2, 0))]
    >>> lts.explore(start, successors).number_of_nodes()
    9
    """
    _check_size("discs", discs, 1)

    def successors(pegs: tuple[int, ...]) -> Iterator[tuple[tuple[int, int], tuple[int, ...]]]:
        top: dict[int, int] = {}
        for disc in reversed(range(discs)):
            top[pegs[disc]] = disc  # smaller discs overwrite larger ones
        for p, disc in sorted(top.items()):
            for q in range(3):
                if q != p and (q not in top or top[q] > disc):
                    yield (p, q), (*pegs[:disc], q, *pegs[disc + 1 :])

    return (0,) * discs, successors


def counter(n: int = 5) -> tuple[int, Successors]:
    """A counter modulo ``n`` with ``"inc"`` and ``"reset"``: ``n`` states.

    ``"reset"`` cannot be undone by one action (nor ``"inc"`` for ``n > 2``),
    but any sequence of increments goes round.

    Parameters
    ----------
    n : int
        The modulus.

    Returns
    -------
    (initial, successors)
        ``0`` and the successor function for :func:`lts.explore`.

    Examples
    --------
    >>> start, successors = counter(3)
    >>> list(successors(2))
    [('inc', 0), ('reset', 0)]
    """
    _check_size("n", n, 1)

    def successors(x: int) -> Iterator[tuple[str, int]]:
        yield "inc", (x + 1) % n
        yield "reset", 0

    return 0, successors


def probabilistic_ledge_system(
    slip: float = 0.2, back_slip: float = 0.1
) -> tuple[str, Callable[[str], Iterator[tuple[str, str, float]]]]:
    """The slippery ledge as a probabilistic system: successors with probabilities.

    ``successors(state)`` yields ``(action, next_state, probability)``
    triples, so :func:`lts.explore` records ``prob`` and the world is a
    Markov decision process: from ``"safe"``, ``"step"`` reaches ``"edge"``
    or falls (probability ``slip``); from the edge, ``"back"`` returns to
    ``"safe"`` or falls (``back_slip``), ``"wait"`` stays. It explores to
    :func:`lts.examples.probabilistic_ledge`.

    Parameters
    ----------
    slip, back_slip : float
        The probabilities of falling, in ``[0, 1)``.

    Returns
    -------
    (initial, successors)
        ``"safe"`` and the successor function for :func:`lts.explore`.

    Raises
    ------
    LtsTypeError
        If a probability is not a real number.
    LtsError
        If a probability is not in ``[0, 1)``.

    Examples
    --------
    >>> start, successors = probabilistic_ledge_system()
    >>> list(successors("safe"))
    [('step', 'edge', 0.8), ('step', 'fallen', 0.2)]
    """
    for name, value in (("slip", slip), ("back_slip", back_slip)):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise LtsTypeError(f"{name}={value!r} must be a probability in [0, 1)")
        if not 0 <= value < 1:
            raise LtsError(f"{name}={value!r} must be a probability in [0, 1)")
    moves = {
        "safe": [("step", "edge", 1 - slip), ("step", "fallen", slip)],
        "edge": [
            ("back", "safe", 1 - back_slip),
            ("back", "fallen", back_slip),
            ("wait", "edge", 1.0),
        ],
        "fallen": [],
    }

    def successors(state: str) -> Iterator[tuple[str, str, float]]:
        for action, target, p in moves[state]:
            if p > 0:
                yield action, target, float(p)

    return "safe", successors


def migrations(versions: int = 3) -> tuple[tuple[int, bool, bool], Successors]:
    """A schema migration tool with one irreversible operation behind a guard.

    A state is ``(version, confirmed, purged)``. ``"up"`` and ``"down"``
    move between versions ``0..versions`` and undo each other; ``"confirm"``
    and ``"cancel"`` set and clear the guard; ``"purge"`` drops the old
    data, enabled only at the latest version with the guard set, and
    nothing brings the data back: after it, ``"down"`` is refused and only
    the guard can be toggled.

    Parameters
    ----------
    versions : int
        The number of schema versions.

    Returns
    -------
    (initial, successors)
        Version 0, unconfirmed and unpurged, and the successor function for
        :func:`lts.explore`.

    Examples
    --------
    >>> import lts, reversibility as rv
    >>> start, successors = migrations(2)
    >>> report = rv.check(lts.explore(start, successors))
    >>> [pair for pair in report.irreversible if pair[1] == "purge"]
    [((2, True, False), 'purge')]
    >>> report.witness((2, True, False), "purge")
    Path(('up', 'up', 'confirm', 'purge'))
    """
    _check_size("versions", versions, 1)

    def successors(state: tuple[int, bool, bool]) -> Iterator[tuple[str, tuple[int, bool, bool]]]:
        v, confirmed, purged = state
        if not purged and v < versions:
            yield "up", (v + 1, confirmed, purged)
        if not purged and v > 0:
            yield "down", (v - 1, confirmed, purged)
        yield ("cancel", (v, False, purged)) if confirmed else ("confirm", (v, True, purged))
        if confirmed and v == versions and not purged:
            yield "purge", (v, confirmed, True)

    return (0, False, False), successors


#: Headings of :class:`LavaGrid` in turning order (``"left"`` goes to the previous one).
HEADINGS = ((0, 1), (1, 0), (0, -1), (-1, 0))  # east, south, west, north


class LavaGrid:
    """A tiny MiniGrid-style environment: an agent on a grid with walls and lava.

    The agent has a cell ``(row, col)`` and a heading; ``"left"`` and
    ``"right"`` turn it, ``"forward"`` moves it one cell unless a wall is in
    the way. Stepping into lava ends the episode: a terminal environment
    has no actions. Like a MiniGrid or Gymnasium environment, it is stepped
    in place; :meth:`copy` duplicates it, which is how :func:`lava_grid`
    explores it.

    Parameters
    ----------
    layout : str
        Rows of ``#`` wall, ``L`` lava, ``.`` floor and one ``A``, the agent
        (heading east).

    Examples
    --------
    >>> env = LavaGrid(LAVA_LAYOUT)
    >>> env.state()
    ((1, 1), 0, False)
    >>> env.step("forward"); env.step("forward"); env.state()
    ((1, 3), 0, True)
    """

    ACTIONS = ("left", "right", "forward")

    def __init__(self, layout: str) -> None:
        self.walls: frozenset[tuple[int, int]] = frozenset()
        self.lava: frozenset[tuple[int, int]] = frozenset()
        if not isinstance(layout, str):
            raise LtsTypeError(f"layout={layout!r} must be a str, got {type(layout).__name__}")
        walls, lava, agents = set(), set(), []
        for r, line in enumerate(layout.splitlines()):
            for c, ch in enumerate(line):
                if ch == "#":
                    walls.add((r, c))
                elif ch == "L":
                    lava.add((r, c))
                elif ch == "A":
                    agents.append((r, c))
                elif ch != ".":
                    raise LtsError(f"layout cell {(r, c)} is {ch!r}; expected one of '#L.A'")
        if len(agents) != 1:
            raise LtsError(f"a layout needs exactly one agent 'A', got {len(agents)}")
        self.walls, self.lava = frozenset(walls), frozenset(lava)
        self.agent = agents[0]
        self.heading = 0
        self.done = False

    def copy(self) -> LavaGrid:
        """An independent copy (the layout is shared: it never changes).

        Returns
        -------
        LavaGrid
            An independent copy (the state is copied, the layout shared).

        """
        other = object.__new__(LavaGrid)
        other.__dict__.update(self.__dict__)
        return other

    def state(self) -> tuple[tuple[int, int], int, bool]:
        """The hashable state ``(cell, heading, done)``: the node of the explored world.

        Returns
        -------
        tuple
            ``(agent, heading, done)``.

        """
        return self.agent, self.heading, self.done

    def step(self, action: str) -> None:
        """Apply one action in place; stepping a terminal environment is refused.

        Parameters
        ----------
        action : str
            ``"left"``, ``"right"`` or ``"forward"``.

        """
        if self.done:
            raise LtsError("the episode has ended (the agent stepped into lava)")
        if action == "left":
            self.heading = (self.heading - 1) % 4
        elif action == "right":
            self.heading = (self.heading + 1) % 4
        elif action == "forward":
            dr, dc = HEADINGS[self.heading]
            cell = (self.agent[0] + dr, self.agent[1] + dc)
            if cell not in self.walls:
                self.agent = cell
                self.done = cell in self.lava
        else:
            raise LtsError(f"action {action!r} is not one of {self.ACTIONS}")


#: The default lava grid: lava two cells east of the start, a way round below it.
LAVA_LAYOUT = """\
#####
#A.L#
#...#
#####"""


def lava_grid(
    layout: str = LAVA_LAYOUT,
) -> tuple[LavaGrid, Successors, Callable[[LavaGrid], Hashable]]:
    """A :class:`LavaGrid` as ``(initial, successors, key)``: explored by copying.

    ``successors(env)`` copies the environment once per action and steps the
    copy, so the user's environment is never mutated; ``key`` gives the
    hashable state the world stores.

    Parameters
    ----------
    layout : str
        The grid, one row a line (see :data:`LAVA_LAYOUT`).

    Returns
    -------
    (env, successors, key)
        The environment, the successor function over copies of it, and the key that names a
        copy's state.

    Examples
    --------
    >>> import lts, reversibility as rv
    >>> env, successors, key = lava_grid()
    >>> G = lts.explore(env, successors, key=key)
    >>> G.number_of_nodes()
    22
    >>> report = rv.check(G, reverses="sequences", hold="weak")
    >>> report.irreversible
    [(((1, 2), 0, False), 'forward'), (((2, 3), 3, False), 'forward')]
    """
    env = LavaGrid(layout)

    def successors(e: LavaGrid) -> Iterator[tuple[str, LavaGrid]]:
        if e.done:
            return
        for a in LavaGrid.ACTIONS:
            nxt = e.copy()
            nxt.step(a)
            yield a, nxt

    return env, successors, LavaGrid.state


class TextBuffer:
    """A text buffer with an undo stack, the worked example of :mod:`reversibility.testing`.

    ``insert(pos, s)`` and ``delete(pos, n)`` edit the text (positions are
    clamped to the buffer) and push what :meth:`undo` needs onto
    ``history``. With ``skip_empty_inserts=True`` the buffer has a planted,
    plausible bug: an insert of the empty string is "optimised away"
    without an entry in the history, so the next undo undoes the operation
    before it.

    Examples
    --------
    >>> b = TextBuffer()
    >>> b.insert(0, "ab"); b.delete(1, 5); b.text
    'a'
    >>> b.undo(); b.text
    'ab'
    >>> bad = TextBuffer(skip_empty_inserts=True)
    >>> bad.insert(0, "ab"); bad.insert(1, ""); bad.undo(); bad.text
    ''
    """

    def __init__(self, *, skip_empty_inserts: bool = False) -> None:
        self.text = ""
        self.history: list[tuple[str, int, str]] = []
        if not isinstance(skip_empty_inserts, bool):
            raise LtsTypeError(f"skip_empty_inserts={skip_empty_inserts!r} must be True or False")
        self.skip_empty_inserts = skip_empty_inserts

    def _clamp(self, pos: int) -> int:
        if isinstance(pos, bool) or not isinstance(pos, int):
            raise LtsTypeError(f"pos={pos!r} must be an integer, got {type(pos).__name__}")
        return max(0, min(pos, len(self.text)))

    def insert(self, pos: int, s: str) -> None:
        """Insert ``s`` before position ``pos``.

        Parameters
        ----------
        pos : int
            Where to insert (clamped to the text).
        s : str
            The text to insert.

        """
        if not isinstance(s, str):
            raise LtsTypeError(f"s={s!r} must be a str, got {type(s).__name__}")
        pos = self._clamp(pos)
        if self.skip_empty_inserts and not s:
            return  # the planted bug: no history entry for a change that changes nothing
        self.text = self.text[:pos] + s + self.text[pos:]
        self.history.append(("insert", pos, s))

    def delete(self, pos: int, n: int) -> None:
        """Delete up to ``n`` characters from position ``pos``.

        Parameters
        ----------
        pos : int
            Where to delete from (clamped to the text).
        n : int
            How many characters to delete.

        """
        n = require_count(n, "n")
        pos = self._clamp(pos)
        removed = self.text[pos : pos + n]
        self.text = self.text[:pos] + self.text[pos + n :]
        self.history.append(("delete", pos, removed))

    def undo(self) -> None:
        """Undo the last operation in the history, if any."""
        if not self.history:
            return
        op, pos, s = self.history.pop()
        if op == "insert":
            self.text = self.text[:pos] + self.text[pos + len(s) :]
        else:
            self.text = self.text[:pos] + s + self.text[pos:]


def _plain(
    make: Callable[..., tuple[Any, Successors]],
) -> Callable[[], tuple[Any, Successors, None]]:
    def system() -> tuple[Any, Successors, None]:
        initial, successors = make()
        return initial, successors, None

    return system


#: Named systems as ``(initial, successors, key)``, for the command line and the docs.
SYSTEMS: dict[str, Callable[[], tuple[Any, Successors, Any]]] = {
    "counter": _plain(counter),
    "hanoi": _plain(hanoi),
    "lava-grid": lava_grid,
    "migrations": _plain(migrations),
    "probabilistic-ledge": _plain(probabilistic_ledge_system),
    "sliding-puzzle": _plain(sliding_puzzle),
}
