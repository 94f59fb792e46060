"""The Khepera II's eight infrared proximity sensors, as the simulator models them.

Responsibility: where the sensors sit on the body and which way they look,
the distance each ray travels to the first wall or object edge, and the
reading that distance gives (the response table
:data:`~robot.constants.IR_TABLE`, an ambient floor, seeded Gaussian noise).
Nothing here moves the robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Literal

import numpy as np

from robot.constants import (
    BODY_RADIUS_MM,
    IR_AMBIENT,
    IR_FACING_DEG,
    IR_MAX,
    IR_POSITION_DEG,
    IR_RANGE_MM,
    IR_TABLE,
)
from robot.errors import SimulationError, SimulationTypeError

__all__ = ["IR_INSET_MM", "InfraredSensors", "ray_hits"]

#: The rays start this far behind the sensors, inside the body, so a sensor pressed
#: against a wall (contacts overlap by a fraction of a millimetre) still sees it.
IR_INSET_MM = 2.0
IR_DIST = np.array([d for d, _ in IR_TABLE])
IR_VALUE = np.array([v for _, v in IR_TABLE])
_IR_POS = np.radians(IR_POSITION_DEG)
_IR_FACE = np.radians(IR_FACING_DEG)
# The sensors in the body frame: where they sit, which way they look, and where
# their rays start: IR_INSET_MM behind the sensor along the ray, inside the body
# (every sensor looks within 22 degrees of straight out).
SENSOR_LOCAL = BODY_RADIUS_MM * np.column_stack((np.cos(_IR_POS), np.sin(_IR_POS)))
DIR_LOCAL = np.column_stack((np.cos(_IR_FACE), np.sin(_IR_FACE)))
START_LOCAL = SENSOR_LOCAL - IR_INSET_MM * DIR_LOCAL
REACH = IR_RANGE_MM + IR_INSET_MM


def ray_hits(
    origins: np.ndarray, dirs: np.ndarray, a: np.ndarray, e: np.ndarray, max_t: float
) -> np.ndarray:
    """Distance along each ray ``origins + t * dirs`` to the first segment ``a + u * e``, or inf.

    All rays against all segments at once: ``(k, m)`` arrays of the two
    cross-product solutions, ``0 <= t <= max_t`` and ``0 <= u <= 1``.
    """
    dx, dy = dirs[:, 0:1], dirs[:, 1:2]
    ex, ey = e[:, 0], e[:, 1]
    aox = a[:, 0] - origins[:, 0:1]
    aoy = a[:, 1] - origins[:, 1:2]
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (aox * ey - aoy * ex) / denom
        u = (aox * dy - aoy * dx) / denom
    hit = (t >= 0) & (t <= max_t) & (u >= 0) & (u <= 1)  # NaN (parallel) compares False
    return np.where(hit, t, np.inf).min(axis=1)


class InfraredSensors:
    """The eight sensors of a robot among fixed walls and movable objects.

    Parameters
    ----------
    walls : sequence of ((x, y), (x, y))
        The arena's wall segments.

    Examples
    --------
    >>> ir = InfraredSensors([((0.0, 100.0), (300.0, 100.0))])  # a wall 100 mm above
    >>> rot, centre = np.eye(2), np.array([100.0, 0.0])
    >>> d = ir.distances(rot, centre)
    >>> float(d[0].round(3)), ir.readings(d, sd=0.0, rng=None)[:3]
    (67.549, (114, 53, 10))
    """

    def __init__(self, walls: Sequence[tuple[Any, Any]]) -> None:
        if isinstance(walls, str | bytes) or not isinstance(walls, Sequence):
            raise SimulationTypeError(f"walls must be a sequence of segments, got {walls!r}")
        self.wall_a = np.array([a for a, _ in walls], dtype=float).reshape(-1, 2)
        self.wall_e = np.array([b for _, b in walls], dtype=float).reshape(-1, 2) - self.wall_a

    @staticmethod
    def rays(rot: np.ndarray, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where each sensor sits and which way it looks, for a body at ``rot``, ``centre``."""
        return SENSOR_LOCAL @ rot + centre, DIR_LOCAL @ rot

    def distances(
        self,
        rot: np.ndarray,
        centre: np.ndarray,
        movables: Sequence[tuple[Any, np.ndarray, np.ndarray]] = (),
        *,
        method: Literal["arrays", "pymunk"] = "arrays",
        query: Any = None,
    ) -> np.ndarray:
        """Distance from each sensor to the first thing it sees, mm; ``inf`` beyond range.

        ``movables`` holds each object's pymunk body, outline and edges in its
        own frame; ``query(start, end)`` is the pymunk segment query of the
        ``"pymunk"`` method (the distance's fraction of the ray, or ``None``).
        """
        starts = START_LOCAL @ rot + centre
        dirs = DIR_LOCAL @ rot
        reach = REACH
        if method == "arrays":
            a, e = self.wall_a, self.wall_e
            if movables:
                parts_a, parts_e = [a], [e]
                for body, verts, edges in movables:
                    c, s = math.cos(body.angle), math.sin(body.angle)
                    m_rot = np.array([[c, s], [-s, c]])
                    p = body.position
                    parts_a.append(verts @ m_rot + (p.x, p.y))
                    parts_e.append(edges @ m_rot)
                a, e = np.concatenate(parts_a), np.concatenate(parts_e)
            t = ray_hits(starts, dirs, a, e, reach)
        elif method == "pymunk" and query is not None:
            t = np.full(len(starts), np.inf)
            for i, (s, d) in enumerate(zip(starts.tolist(), dirs.tolist(), strict=True)):
                end = (s[0] + reach * d[0], s[1] + reach * d[1])
                alpha = query((s[0], s[1]), end)
                if alpha is not None:
                    t[i] = alpha * reach
        else:
            raise SimulationError(f"method must be 'arrays' or 'pymunk', got {method!r}")
        return np.maximum(t - IR_INSET_MM, 0.0)

    @staticmethod
    def readings(
        distances: np.ndarray, *, sd: float, rng: Any, noiseless: bool = False
    ) -> tuple[int, ...]:
        """The readings, 0–1023, of sensors at ``distances``, with noise of ``sd`` from ``rng``."""
        values = np.interp(distances, IR_DIST, IR_VALUE, right=IR_AMBIENT)
        if sd > 0 and not noiseless:
            values = values + rng.normal(0.0, sd, values.shape)
        return tuple(int(v) for v in np.clip(np.rint(values), 0, IR_MAX))
