"""Arenas for the simulated Khepera: walls, movable objects and a start pose (paper §III.B).

An arena is a small declarative value, :class:`Arena`: the polygon that
bounds the floor, optional inner walls, the movable objects and where the
robot starts. The paper's two environments are :func:`rectangle` (its
Environment I) and :func:`triangle` (Environment II, "only slightly larger
than the robot, in which collisions are more probable"); :func:`box_arena`
adds a light box the robot can push (the paper's Case 2: pushing an object
makes the return leave the proximity readings changed).

:data:`ARENAS` maps names to arenas; add your own to it, or pass an
:class:`Arena` to :class:`robot.sim.KheperaSim` directly.

Examples
--------
>>> sorted(ARENAS)
['I', 'II', 'box']
>>> get_arena("II").name
'II'
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lts._validate import require_finite, require_number
from robot.constants import BODY_RADIUS_MM
from robot.errors import ArenaError, ArenaTypeError

__all__ = [
    "ARENAS",
    "Arena",
    "Movable",
    "Point",
    "Pose",
    "box_arena",
    "get_arena",
    "rectangle",
    "triangle",
]

Point = tuple[float, float]
#: ``(x, y, heading)``: millimetres, and radians from the x axis, CCW positive.
Pose = tuple[float, float, float]

#: Mass of the default movable box: a light object (our choice; paper §III does
#: not give one), well within what the robot's drive pushes.
BOX_MASS_G = 30.0
#: Coefficient of floor friction of the box (our choice: card on a table).
BOX_FLOOR_FRICTION = 0.4
#: Side of the default box, mm.
BOX_SIDE_MM = 40.0
#: Gap between the robot's front and the box in :func:`box_arena`, mm.
BOX_GAP_MM = 40.0
#: Arena I: a rectangle, its sides in mm. The paper gives no size; this one
#: makes collisions neither rare nor constant under the paper's random motion
#: (the experiment calibrates further, so it is a parameter of :func:`rectangle`).
#: ``robot.experiment.experiment_arena("I")`` is the calibrated 200 x 150 mm one,
#: which ``reversibility run`` and ``khepera-sim://?arena=I`` use.
ARENA_I_SIZE_MM = (300.0, 200.0)
#: Arena II: an equilateral triangle's side in mm, "only slightly larger than
#: the robot": the robot's centre has about 23 mm to spare towards each edge.
ARENA_II_SIDE_MM = 200.0


def _as_point(p: Sequence[float], what: str) -> Point:
    if isinstance(p, str | bytes) or not isinstance(p, Sequence | np.ndarray):
        raise ArenaTypeError(f"{what} must be a point (x, y), got {type(p).__name__} {p!r}")
    if len(p) != 2:
        raise ArenaError(f"{what} must be a point (x, y), got {p!r}")
    x, y = require_number(p[0], f"{what}'s x"), require_number(p[1], f"{what}'s y")
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ArenaError(f"{what} must have finite coordinates, got {p!r}")
    return (x, y)


def _points(points: Any, what: str) -> tuple[Point, ...]:
    if isinstance(points, str | bytes) or not isinstance(points, Iterable):
        raise ArenaTypeError(f"{what} must be a sequence of points, got {type(points).__name__}")
    return tuple(_as_point(p, f"{what} point") for p in points)


def _size(value: Any, what: str) -> float:
    """A finite length > 0 (mm, g), or an :class:`ArenaError` (a wrong type: also a TypeError)."""
    x = require_number(value, what)
    if not (math.isfinite(x) and x > 0):
        raise ArenaError(f"{what} must be a finite number > 0, got {value!r}")
    return x


def _signed_area(poly: Sequence[Point]) -> float:
    return 0.5 * sum(
        x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(poly, (*poly[1:], poly[0]), strict=True)
    )


def _segment_distance(p: Point, a: Point, b: Point) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def _inside(p: Point, poly: Sequence[Point]) -> bool:
    """Even-odd rule: whether ``p`` lies inside the polygon ``poly``."""
    x, y = p
    inside = False
    for (x0, y0), (x1, y1) in zip(poly, (*poly[1:], poly[0]), strict=True):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


@dataclass(frozen=True)
class Movable:
    """A convex object on the floor that the robot can push.

    Parameters
    ----------
    vertices : tuple of Point
        The outline in the object's own frame (mm), counterclockwise or not.
    position : Point
        Where the object's frame sits in the arena (mm).
    angle : float
        Its rotation, radians.
    mass : float
        Grams.
    friction : float
        Coefficient of floor friction: the floor holds the object back with at
        most ``friction * mass * g``, so it slides when the robot pushes harder.

    Examples
    --------
    >>> b = Movable.box(40, 20, position=(100, 50))
    >>> b.vertices
    ((-20.0, -10.0), (20.0, -10.0), (20.0, 10.0), (-20.0, 10.0))
    """

    vertices: tuple[Point, ...]
    position: Point
    angle: float = 0.0
    mass: float = BOX_MASS_G
    friction: float = BOX_FLOOR_FRICTION

    def __post_init__(self) -> None:
        verts = _points(self.vertices, "a movable's vertex")
        if len(verts) < 3:
            raise ArenaError(f"a movable needs at least 3 vertices, got {len(verts)}")
        if abs(_signed_area(verts)) <= 0:
            raise ArenaError(f"a movable's outline must enclose an area, got {verts!r}")
        if not self.mass > 0:
            raise ArenaError(f"a movable's mass must be positive, got {self.mass!r}")
        if not self.friction >= 0:
            raise ArenaError(f"a movable's floor friction must be >= 0, got {self.friction!r}")
        object.__setattr__(self, "vertices", verts)
        object.__setattr__(self, "position", _as_point(self.position, "a movable's position"))

    @classmethod
    def box(
        cls,
        width: float = BOX_SIDE_MM,
        height: float | None = None,
        *,
        position: Point,
        angle: float = 0.0,
        mass: float = BOX_MASS_G,
        friction: float = BOX_FLOOR_FRICTION,
    ) -> Movable:
        """A rectangular box centred on ``position``; square when ``height`` is omitted.

        Examples
        --------
        >>> Movable.box(position=(0, 0)).mass
        30.0
        """
        width = _size(width, "the box's width")
        h = width if height is None else _size(height, "the box's height")
        w2, h2 = width / 2, h / 2
        return cls(
            ((-w2, -h2), (w2, -h2), (w2, h2), (-w2, h2)),
            position,
            angle,
            mass,
            friction,
        )

    def world_vertices(self) -> tuple[Point, ...]:
        """The outline placed at :attr:`position` and :attr:`angle`.

        Examples
        --------
        >>> Movable.box(2, position=(10, 0)).world_vertices()
        ((9.0, -1.0), (11.0, -1.0), (11.0, 1.0), (9.0, 1.0))
        """
        c, s = math.cos(self.angle), math.sin(self.angle)
        px, py = self.position
        return tuple((px + c * x - s * y, py + s * x + c * y) for x, y in self.vertices)


@dataclass(frozen=True)
class Arena:
    """Where the simulated robot runs: a floor bounded by walls, objects on it, a start.

    Parameters
    ----------
    name : str
        How the arena is called (the key in :data:`ARENAS`).
    boundary : tuple of Point
        The floor's outline, a simple polygon (mm); its edges are static walls.
        The robot must start inside it.
    start : Pose
        The robot's start ``(x, y, heading)``.
    walls : tuple of tuple of Point
        Inner walls as polylines (each at least two points), static like the boundary.
    movables : tuple of Movable
        Objects the robot can push.

    Raises
    ------
    ArenaError
        When the boundary is not a polygon, or the robot does not fit at the start.

    Examples
    --------
    >>> a = Arena("square", boundary=((0, 0), (200, 0), (200, 200), (0, 200)), start=(100, 100, 0))
    >>> len(a.segments())
    4
    >>> a.contains((100, 100), margin=35), a.contains((20, 100), margin=35)
    (True, False)
    """

    name: str
    boundary: tuple[Point, ...]
    start: Pose
    walls: tuple[tuple[Point, ...], ...] = ()
    movables: tuple[Movable, ...] = field(default=())

    def __post_init__(self) -> None:
        boundary = _points(self.boundary, f"arena {self.name!r}: a boundary")
        if len(boundary) < 3 or abs(_signed_area(boundary)) <= 0:
            raise ArenaError(
                f"arena {self.name!r}: the boundary must be a polygon of at least 3 points "
                f"enclosing an area, got {self.boundary!r}"
            )
        walls = []
        for wall in self.walls:
            line = tuple(_as_point(p, f"arena {self.name!r}: a wall point") for p in wall)
            if len(line) < 2:
                raise ArenaError(
                    f"arena {self.name!r}: a wall needs at least two points, got {wall!r}"
                )
            walls.append(line)
        if len(self.start) != 3:
            raise ArenaError(
                f"arena {self.name!r}: the start must be a pose (x, y, heading), got {self.start!r}"
            )
        start = (float(self.start[0]), float(self.start[1]), float(self.start[2]))
        object.__setattr__(self, "boundary", boundary)
        object.__setattr__(self, "walls", tuple(walls))
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "movables", tuple(self.movables))
        if not self.contains(start[:2], margin=BODY_RADIUS_MM):
            raise ArenaError(
                f"arena {self.name!r}: the robot (radius {BODY_RADIUS_MM} mm) does not fit "
                f"at the start {start!r}"
            )

    def segments(self) -> tuple[tuple[Point, Point], ...]:
        """Every static wall as segments ``(a, b)``: the boundary's edges, then the inner walls.

        Examples
        --------
        >>> rectangle(100, 80).segments()[0]
        ((0.0, 0.0), (100.0, 0.0))
        """
        b = self.boundary
        edges = list(zip(b, (*b[1:], b[0]), strict=True))
        for line in self.walls:
            edges.extend(itertools.pairwise(line))
        return tuple(edges)

    def contains(self, point: Sequence[float], *, margin: float = 0.0) -> bool:
        """Whether ``point`` is on the floor at least ``margin`` mm from every wall.

        With ``margin`` the robot's radius, this says whether the robot's body
        fits there. Movable objects are not walls and do not count.

        Examples
        --------
        >>> triangle().contains((0, 0), margin=35)
        True
        """
        p = _as_point(point, "a point")
        margin = require_finite(margin, "margin")
        if not _inside(p, self.boundary):
            return False
        return all(_segment_distance(p, a, b) >= margin for a, b in self.segments())

    def clearance(self, point: Sequence[float]) -> float:
        """Distance from ``point`` to the nearest wall, mm; negative outside the boundary.

        A robot centred at ``point`` overlaps a wall by ``BODY_RADIUS_MM - clearance``.

        Examples
        --------
        >>> rectangle(300, 200).clearance((150, 30)), rectangle(300, 200).clearance((150, -5))
        (30.0, -5.0)
        """
        p = _as_point(point, "a point")
        d = min(_segment_distance(p, a, b) for a, b in self.segments())
        return d if _inside(p, self.boundary) else -d

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the boundary.

        Examples
        --------
        >>> rectangle(100, 80).bounds()
        (0.0, 0.0, 100.0, 80.0)
        """
        xs = [p[0] for p in self.boundary]
        ys = [p[1] for p in self.boundary]
        return (min(xs), min(ys), max(xs), max(ys))


def rectangle(
    width: float = ARENA_I_SIZE_MM[0],
    height: float = ARENA_I_SIZE_MM[1],
    *,
    name: str = "I",
    start: Pose | None = None,
    movables: tuple[Movable, ...] = (),
) -> Arena:
    """A rectangular arena with its corner at the origin (the paper's Environment I).

    The robot starts in the middle facing along the long side (+x), so the
    paper's 1D actions run along the longest line.

    Examples
    --------
    >>> rectangle().start
    (150.0, 100.0, 0.0)
    """
    w, h = _size(width, "the rectangle's width"), _size(height, "the rectangle's height")
    corners = ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h))
    return Arena(
        name, corners, start if start is not None else (w / 2, h / 2, 0.0), movables=movables
    )


def triangle(
    side: float = ARENA_II_SIDE_MM, *, name: str = "II", start: Pose | None = None
) -> Arena:
    """An equilateral triangle centred on the origin (the paper's Environment II).

    One vertex points along +x, where the robot looks at the start: its 1D
    actions run from the opposite edge towards that corner.

    Examples
    --------
    >>> [tuple(round(c, 1) for c in p) for p in triangle(200).boundary]
    [(115.5, 0.0), (-57.7, 100.0), (-57.7, -100.0)]
    """
    r = _size(side, "the triangle's side") / math.sqrt(3.0)  # circumradius
    corners = tuple(
        (r * math.cos(2 * math.pi * k / 3), r * math.sin(2 * math.pi * k / 3)) for k in range(3)
    )
    return Arena(name, corners, start if start is not None else (0.0, 0.0, 0.0))


def box_arena(
    width: float = 400.0,
    height: float = 300.0,
    *,
    name: str = "box",
    box: Movable | None = None,
    start: Pose | None = None,
) -> Arena:
    """A rectangle with a light box ahead of the robot (the paper's Case 2: pushing).

    The robot starts left of centre facing +x; the box sits 40 mm ahead of its
    front, so two long steps forward push it.

    Examples
    --------
    >>> a = box_arena()
    >>> a.movables[0].position
    (255.0, 150.0)
    """
    w, h = _size(width, "the box arena's width"), _size(height, "the box arena's height")
    start = start if start is not None else (w / 2 - 40.0, h / 2, 0.0)
    if box is None:
        x = start[0] + BODY_RADIUS_MM + BOX_GAP_MM + BOX_SIDE_MM / 2
        box = Movable.box(BOX_SIDE_MM, position=(x, start[1]))
    return rectangle(w, h, name=name, start=start, movables=(box,))


#: The named arenas. Add your own: ``ARENAS["mine"] = Arena("mine", ...)``.
ARENAS: dict[str, Arena] = {"I": rectangle(), "II": triangle(), "box": box_arena()}


def get_arena(arena: str | Arena) -> Arena:
    """The arena called ``arena`` in :data:`ARENAS`, or ``arena`` itself when it is one.

    Raises
    ------
    ArenaError
        For a name that is not in :data:`ARENAS`; the message lists the known ones.

    Examples
    --------
    >>> get_arena("I").boundary[2]
    (300.0, 200.0)
    >>> get_arena("III")
    Traceback (most recent call last):
    ...
    robot.errors.ArenaError: unknown arena 'III'; known arenas: 'I', 'II', 'box'
    """
    if isinstance(arena, Arena):
        return arena
    known = ", ".join(repr(k) for k in ARENAS)
    if not isinstance(arena, str):
        raise ArenaTypeError(
            f"unknown arena {arena!r}; known arenas: {known} (a name is a str, "
            f"got {type(arena).__name__})"
        )
    try:
        return ARENAS[arena]
    except KeyError:
        raise ArenaError(f"unknown arena {arena!r}; known arenas: {known}") from None
