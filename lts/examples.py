"""Small example worlds shipped with the package, for docs, tests and the CLI.

Each function returns a fresh world. :data:`EXAMPLES` maps their names to
the functions, which is what ``reversibility check --example NAME`` uses.
"""

from __future__ import annotations

from collections.abc import Callable

import networkx as nx

from lts._validate import require_count
from lts.core import from_transitions
from lts.errors import LtsError, LtsTypeError

__all__ = [
    "EXAMPLES",
    "SOKOBAN_LEVEL",
    "door",
    "probabilistic_ledge",
    "pushing_corridor",
    "slippery_ledge",
    "sokoban",
    "wheel_line",
]


def door() -> nx.MultiDiGraph:
    """A door that opens and closes, and can be broken, which cannot be undone.

    Returns
    -------
    networkx.MultiDiGraph
        States ``"closed"``, ``"open"``, ``"broken"``; ``G.graph["initial"]``
        is ``"closed"``.

    Examples
    --------
    >>> G = door()
    >>> sorted((s, a, t) for s, t, a in G.edges(keys=True))
    [('closed', 'break', 'broken'), ('closed', 'open', 'open'), ('open', 'close', 'closed')]
    """
    G = from_transitions(
        [("closed", "open", "open"), ("open", "close", "closed"), ("closed", "break", "broken")]
    )
    G.graph["initial"] = "closed"
    return G


def slippery_ledge() -> nx.MultiDiGraph:
    """A nondeterministic world: stepping towards the ledge may slip over it.

    From ``"safe"``, ``"step"`` reaches ``"edge"`` or, sometimes, ``"fallen"``;
    ``"back"`` returns from the edge; nothing returns from ``"fallen"``.
    The pair ``("safe", "step")`` is weakly but not strongly reversible.

    Returns
    -------
    networkx.MultiDiGraph
        States ``"safe"``, ``"edge"``, ``"fallen"``; ``G.graph["initial"]``
        is ``"safe"``.

    Examples
    --------
    >>> sorted(slippery_ledge().successors("safe"))
    ['edge', 'fallen']
    """
    G = from_transitions(
        [
            ("safe", "step", "edge"),
            ("safe", "step", "fallen"),
            ("edge", "back", "safe"),
            ("edge", "wait", "edge"),
        ]
    )
    G.graph["initial"] = "safe"
    return G


def probabilistic_ledge(slip: float = 0.2, back_slip: float = 0.1) -> nx.MultiDiGraph:
    """The slippery ledge with probabilities: a Markov decision process.

    From ``"safe"``, ``"step"`` reaches ``"edge"``, or slips over it to
    ``"fallen"`` with probability ``slip``; from the edge ``"back"`` returns
    to ``"safe"``, or slips with probability ``back_slip``, and ``"wait"``
    stays; nothing returns from ``"fallen"``. Every edge carries ``prob``.
    With the defaults, ``("safe", "step")`` gets back with probability
    ``0.8 * 0.9 = 0.72``. (:func:`slippery_ledge` is the same world without
    probabilities.)

    Parameters
    ----------
    slip : float
        The probability that ``"step"`` falls, in ``[0, 1)``.
    back_slip : float
        The probability that ``"back"`` falls, in ``[0, 1)``.

    Returns
    -------
    networkx.MultiDiGraph
        States ``"safe"``, ``"edge"``, ``"fallen"``; ``G.graph["initial"]`` is ``"safe"``.

    Raises
    ------
    LtsTypeError
        If a probability is not a real number.
    LtsError
        If a probability is not in ``[0, 1)``.

    Examples
    --------
    >>> G = probabilistic_ledge()
    >>> sorted((s, a, t, d["prob"]) for s, t, a, d in G.edges(keys=True, data=True))
    ... # doctest: +NORMALIZE_WHITESPACE
    [('edge', 'back', 'fallen', 0.1), ('edge', 'back', 'safe', 0.9),
     ('edge', 'wait', 'edge', 1.0), ('safe', 'step', 'edge', 0.8), ('safe', 'step', 'fallen', 0.2)]
    """
    for name, value in (("slip", slip), ("back_slip", back_slip)):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise LtsTypeError(f"{name}={value!r} must be a probability in [0, 1)")
        if not 0 <= value < 1:
            raise LtsError(f"{name}={value!r} must be a probability in [0, 1)")
    G = nx.MultiDiGraph()
    G.add_nodes_from(["safe", "edge", "fallen"])
    for s, a, t, p in (
        ("safe", "step", "edge", 1 - slip),
        ("safe", "step", "fallen", slip),
        ("edge", "back", "safe", 1 - back_slip),
        ("edge", "back", "fallen", back_slip),
        ("edge", "wait", "edge", 1.0),
    ):
        if p > 0:
            G.add_edge(s, t, key=a, prob=float(p))
    G.graph["initial"] = "safe"
    return G


def wheel_line(length: int = 4, *, step: int = 100) -> nx.MultiDiGraph:
    """The paper's coarse wheel world in 1D, on a bounded line of wheel states.

    States are wheel-counter pairs ``(w, w)`` for ``w = 0, step, ..., length·step``;
    ``(step, step)`` moves forward and ``(-step, -step)`` back, where possible.

    Parameters
    ----------
    length : int, default 4
        The number of forward steps from ``(0, 0)`` to the far end.
    step : int, default 100
        The wheel displacement of one move, in encoder pulses.

    Returns
    -------
    networkx.MultiDiGraph
        The ``length + 1`` wheel states and the moves between them.

    Examples
    --------
    >>> G = wheel_line(2)
    >>> sorted(G.nodes)
    [(0, 0), (100, 100), (200, 200)]
    >>> G.number_of_edges()
    4
    """
    length = require_count(length, "length", minimum=1)
    if isinstance(step, bool) or not isinstance(step, int):
        raise LtsTypeError(f"step={step!r} must be a non-zero integer, got {type(step).__name__}")
    if step == 0:
        raise LtsError("step=0 must be a non-zero integer")
    ts = []
    for i in range(length):
        x, y = (i * step, i * step), ((i + 1) * step, (i + 1) * step)
        ts.append((x, (step, step), y))
        ts.append((y, (-step, -step), x))
    G = from_transitions(ts)
    G.graph["initial"] = (0, 0)
    return G


def pushing_corridor(length: int = 5) -> nx.MultiDiGraph:
    """The paper's pushing case: a corridor with a movable object and a side lane.

    A state is ``(x, lane, obj)``: the robot's cell ``x`` (``0..length-1``)
    in lane ``0`` (the corridor, which holds the object at cell ``obj``) or
    lane ``1`` (a parallel lane, free). ``"forward"`` and ``"back"`` move
    along the lane, ``"up"`` and ``"down"`` change lanes. Walking into the
    object pushes it: pushed forward it slides one cell or, where there is
    room, two (the paper's Case 2, the object that slides); pushed back it
    moves one cell. Moves into a wall, or pushes of an object against one,
    are not enabled. The initial state is ``(0, 0, 1)``, facing the object.

    The one-step reverse of the push fails (stepping back leaves the object
    where it slid), but the path world undoes it by a detour: go around the
    object and push it back (paper §II; see
    :func:`reversibility.conformant_reversal`).

    Parameters
    ----------
    length : int
        The number of cells of each lane (at least 3).

    Returns
    -------
    networkx.MultiDiGraph
        The reachable states ``(x, lane, obj)`` and their moves, from
        ``G.graph["initial"] = (0, 0, 1)``.

    Examples
    --------
    >>> from lts import post
    >>> G = pushing_corridor()
    >>> sorted(post(G, (0, 0, 1), "forward"))
    [(1, 0, 2), (1, 0, 3)]
    >>> sorted(post(G, (1, 0, 2), "back"))
    [(0, 0, 2)]
    """
    if isinstance(length, bool) or not isinstance(length, int):
        raise LtsTypeError(f"length={length!r} must be an integer of at least 3")
    if length < 3:
        raise LtsError(f"length={length!r} must be an integer of at least 3")
    cells = range(length)
    states = [(x, lane, o) for o in cells for lane in (0, 1) for x in cells if (x, lane) != (o, 0)]
    ts = []
    for x, lane, o in states:
        for a, dx in (("forward", 1), ("back", -1)):
            y = x + dx
            if y not in cells:
                continue
            if lane == 1 or y != o:
                ts.append(((x, lane, o), a, (y, lane, o)))
                continue
            slides = (1, 2) if dx == 1 else (1,)
            for k in slides:
                if o + dx * k in cells:
                    ts.append(((x, lane, o), a, (y, lane, o + dx * k)))
        if lane == 0:
            ts.append(((x, 0, o), "up", (x, 1, o)))
        elif x != o:
            ts.append(((x, 1, o), "down", (x, 0, o)))
    G = from_transitions(ts, states=states)
    G.graph["initial"] = (0, 0, 1)
    return G


#: A one-box Sokoban level: ``#`` wall, ``@`` player, ``$`` box, ``.`` goal.
SOKOBAN_LEVEL = """\
######
#    #
#@$ .#
#    #
######"""

_SOKOBAN_MOVES = {"up": (-1, 0), "down": (1, 0), "left": (0, -1), "right": (0, 1)}


def sokoban(level: str = SOKOBAN_LEVEL) -> nx.MultiDiGraph:
    """A one-box Sokoban level as a world: pushes into corners cannot be undone.

    States are ``(player, box)`` with cells as ``(row, column)``; actions
    are ``"up"``, ``"down"``, ``"left"``, ``"right"``. Walking into the box
    pushes it if the cell beyond is free; moves into walls and blocked
    pushes are not enabled. Only the states reachable from the level's
    start are built. ``G.graph["initial"]`` is the start and
    ``G.graph["goal"]`` the set of states with the box on a goal cell.

    Parameters
    ----------
    level : str
        The level: ``#`` wall, ``@`` player (``+`` on a goal), ``$`` box
        (``*`` on a goal), ``.`` goal, space floor. Exactly one player and
        one box.

    Returns
    -------
    networkx.MultiDiGraph
        The states reachable from the start, with ``G.graph["initial"]``
        and ``G.graph["goal"]``.

    Raises
    ------
    LtsError
        If the level does not have exactly one player and one box.
    LtsTypeError
        If ``level`` is not a string.

    Examples
    --------
    >>> G = sokoban()
    >>> G.graph["initial"]
    ((2, 1), (2, 2))
    >>> G.number_of_nodes(), len(G.graph["goal"])
    (132, 11)
    """
    if not isinstance(level, str):
        raise LtsTypeError(f"level must be a string, got {type(level).__name__}")
    floor: set[tuple[int, int]] = set()
    goals: set[tuple[int, int]] = set()
    players, boxes = [], []
    for r, line in enumerate(level.splitlines()):
        for c, ch in enumerate(line):
            cell = (r, c)
            if ch == "#":
                continue
            if ch not in " .@+$*":
                raise LtsError(f"level cell {cell} is {ch!r}; expected one of '# .@+$*'")
            floor.add(cell)
            if ch in ".+*":
                goals.add(cell)
            if ch in "@+":
                players.append(cell)
            if ch in "$*":
                boxes.append(cell)
    if len(players) != 1 or len(boxes) != 1:
        raise LtsError(
            f"a level needs exactly one player and one box, got {len(players)} and {len(boxes)}"
        )
    start = (players[0], boxes[0])
    ts = []
    seen = {start}
    frontier = [start]
    while frontier:
        nxt = []
        for player, box in frontier:
            for a, (dr, dc) in _SOKOBAN_MOVES.items():
                step = (player[0] + dr, player[1] + dc)
                if step not in floor:
                    continue
                moved = box
                if step == box:
                    moved = (box[0] + dr, box[1] + dc)
                    if moved not in floor:
                        continue
                t = (step, moved)
                ts.append(((player, box), a, t))
                if t not in seen:
                    seen.add(t)
                    nxt.append(t)
        frontier = nxt
    G = from_transitions(ts, states=[start])
    G.graph["initial"] = start
    G.graph["goal"] = {x for x in G if x[1] in goals}
    return G


EXAMPLES: dict[str, Callable[[], nx.MultiDiGraph]] = {
    "door": door,
    "probabilistic-ledge": probabilistic_ledge,
    "pushing-corridor": pushing_corridor,
    "slippery-ledge": slippery_ledge,
    "sokoban": sokoban,
    "wheel-line": wheel_line,
}
