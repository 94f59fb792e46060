"""Pictures of a simulated run: the arena, the robot's trajectory and its sensor rays.

For the documentation and for debugging a run: where the robot went, what
it pushed, and what each infrared sensor sees at the end. Drawn with
matplotlib's object-oriented API on a :class:`~matplotlib.figure.Figure`, so
no display or pyplot backend is needed; :func:`save_picture` writes a PNG.

``python -m robot.pictures DIR`` writes the pictures of the robot-model page.

Examples
--------
>>> from robot.sim import KheperaSim
>>> sim = KheperaSim("I", seed=0)
>>> _ = [sim.move(300, 300) for _ in range(3)]
>>> fig = picture(sim)
>>> len(fig.axes)
1
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from lts._validate import require_count, require_finite, require_path
from lts.errors import LtsError, LtsTypeError
from robot.constants import BODY_RADIUS_MM, IR_RANGE_MM
from robot.sim import KheperaSim

__all__ = ["draw", "picture", "response_picture", "save_picture"]

#: Colours: walls, floor, objects at the start and now, the path, the robot, rays that hit.
_WALL, _FLOOR, _OBJ0, _OBJ, _PATH, _ROBOT, _HIT, _MISS = (
    "0.15",
    "0.97",
    "0.8",
    "tab:orange",
    "tab:blue",
    "tab:green",
    "tab:red",
    "0.6",
)


def _check_sim(sim: object) -> None:
    if not isinstance(sim, KheperaSim):
        raise LtsTypeError(f"sim must be a KheperaSim, got {type(sim).__name__}")


def _size(size: object) -> tuple[float, float]:
    if not isinstance(size, tuple | list) or len(size) != 2:
        raise LtsTypeError(f"size must be (width, height) in inches, got {size!r}")
    w, h = require_finite(size[0], "width"), require_finite(size[1], "height")
    if not (w > 0 and h > 0):
        raise LtsError(f"size must be positive, got {size!r}")
    return (w, h)


def draw(
    sim: KheperaSim,
    ax: Axes,
    *,
    rays: bool = True,
    trajectory: bool = True,
    title: str | None = None,
) -> Axes:
    """Draw ``sim``'s arena, objects, trajectory, robot and sensor rays on ``ax``.

    Parameters
    ----------
    sim : KheperaSim
        The simulator, as it is now; the trajectory is its record so far.
    ax : matplotlib.axes.Axes
        Where to draw.
    rays : bool
        Draw each sensor's ray: red up to what it hits, grey to the end of its
        range when it sees nothing; labelled with the reading (noiseless).
    trajectory : bool
        Draw the robot's centre after each command, and its start.
    title : str or None
        The axes' title; by default the arena's name and the number of commands.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``.

    Examples
    --------
    >>> from robot.sim import KheperaSim
    >>> fig = Figure()
    >>> ax = draw(KheperaSim("box"), fig.add_subplot())
    >>> ax.get_title()
    'arena box, 0 commands'
    """
    _check_sim(sim)
    if not isinstance(ax, Axes):
        raise LtsTypeError(f"ax must be matplotlib Axes, got {type(ax).__name__}")
    arena = sim.arena
    ax.add_patch(Polygon(arena.boundary, closed=True, facecolor=_FLOOR, edgecolor=_WALL, lw=2))
    for wall in arena.walls:
        xs, ys = zip(*wall, strict=True)
        ax.plot(xs, ys, color=_WALL, lw=2)
    for movable in arena.movables:
        ax.add_patch(
            Polygon(movable.world_vertices(), closed=True, fc="none", ec=_OBJ0, ls="--", lw=1)
        )
    for outline in sim.object_outlines():
        ax.add_patch(Polygon(outline, closed=True, fc=_OBJ, ec="0.3", alpha=0.8, lw=1))
    if trajectory and len(sim.trajectory):
        path = sim.trajectory
        ax.plot(path[:, 0], path[:, 1], color=_PATH, lw=0.8, alpha=0.7)
        ax.plot(path[0, 0], path[0, 1], "o", color=_PATH, ms=4, label="start")
    x, y, th = sim.pose()
    ax.add_patch(Circle((x, y), BODY_RADIUS_MM, fc=_ROBOT, ec="0.2", alpha=0.35, lw=1))
    ax.plot(
        [x, x + BODY_RADIUS_MM * math.cos(th)], [y, y + BODY_RADIUS_MM * math.sin(th)], color="0.2"
    )
    if rays:
        origins, dirs = sim.sensor_rays()
        dist = sim.ray_distances()
        readings = sim.proximity(noiseless=True)
        for i, (o, d, t, v) in enumerate(zip(origins, dirs, dist, readings, strict=True)):
            hit = bool(np.isfinite(t))
            end = o + (t if hit else IR_RANGE_MM) * d
            ax.plot(
                [o[0], end[0]],
                [o[1], end[1]],
                color=_HIT if hit else _MISS,
                lw=1,
                ls="-" if hit else ":",
            )
            ax.annotate(
                f"{i + 1}:{v}",
                o + 6 * d,
                fontsize=6,
                ha="center",
                va="center",
                color="0.1",
            )
    xmin, ymin, xmax, ymax = arena.bounds()
    pad = 10.0
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title if title is not None else f"arena {arena.name}, {sim.commands} commands")
    return ax


def picture(
    sim: KheperaSim,
    *,
    size: tuple[float, float] = (5.0, 4.0),
    rays: bool = True,
    trajectory: bool = True,
    title: str | None = None,
) -> Figure:
    """A new figure of ``size`` inches with :func:`draw`'s picture of ``sim``.

    Examples
    --------
    >>> from robot.sim import KheperaSim
    >>> picture(KheperaSim("II"), rays=False).axes[0].get_aspect()
    1.0
    """
    _check_sim(sim)
    fig = Figure(figsize=_size(size), layout="constrained")
    draw(sim, fig.add_subplot(), rays=rays, trajectory=trajectory, title=title)
    return fig


def save_picture(
    sim: KheperaSim,
    path: str | Path,
    *,
    dpi: int = 100,
    size: tuple[float, float] = (5.0, 4.0),
    rays: bool = True,
    trajectory: bool = True,
    title: str | None = None,
) -> Path:
    """Write :func:`picture` of ``sim`` to ``path`` (PNG by its suffix) and return the path.

    Examples
    --------
    >>> import tempfile, os
    >>> from robot.sim import KheperaSim
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = save_picture(KheperaSim("I"), os.path.join(tmp, "run.png"))
    ...     out.stat().st_size > 0
    True
    """
    path = Path(require_path(path, "picture path"))
    if not path.name:
        raise LtsError(f"picture path {str(path)!r} names no file")
    require_count(dpi, "dpi", minimum=1)
    fig = picture(sim, size=size, rays=rays, trajectory=trajectory, title=title)
    fig.savefig(path, dpi=dpi)
    return path


def response_picture(*, seed: int = 0, size: tuple[float, float] = (5.0, 3.0)) -> Figure:
    """The front sensors' readings against the distance to a wall, measured in the simulator.

    The robot is put facing a wall at each distance; the line is the response
    table, the dots are noisy readings of sensor 3.

    Examples
    --------
    >>> len(response_picture().axes[0].lines)
    2
    """
    from robot.constants import IR_TABLE

    sim = KheperaSim("I", seed=seed)
    xmax = sim.arena.bounds()[2]
    gaps = np.arange(0.0, 140.0, 1.0)
    readings = []
    for gap in gaps:
        sim.set_pose(xmax - BODY_RADIUS_MM - float(gap), 100.0, 0.0)
        readings.append(sim.proximity()[2])
    fig = Figure(figsize=_size(size), layout="constrained")
    ax = fig.add_subplot()
    d, v = zip(*IR_TABLE, strict=True)
    ax.plot(d, v, "-", color="0.3", lw=1, label="response table (to the sensor)")
    ax.plot(gaps, readings, ".", color=_HIT, ms=3, label="sensor 3, robot facing a wall")
    ax.set_xlabel("gap between the robot's front and the wall (mm)")
    ax.set_ylabel("reading")
    ax.legend(fontsize=7)
    return fig


def _docs_pictures(out: Path, *, seed: int = 0) -> list[Path]:
    """The robot-model page's pictures: runs in the three named arenas, the IR response."""
    from robot.interface import A2, A4, ACTIONS_1D, ACTIONS_2D

    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    written = []
    sim = KheperaSim("I", seed=seed)
    for _ in range(300):
        sim.move(*ACTIONS_2D[int(rng.integers(len(ACTIONS_2D)))])
    title = "arena I: 300 random 2D actions"
    written.append(save_picture(sim, out / "arena-I.png", dpi=72, title=title))
    sim = KheperaSim("II", seed=seed)
    for _ in range(100):
        sim.move(*ACTIONS_1D[int(rng.integers(len(ACTIONS_1D)))])
    title = "arena II: 100 random 1D actions"
    written.append(save_picture(sim, out / "arena-II.png", dpi=72, title=title))
    sim = KheperaSim("box", seed=seed)
    for action in (A2, A2, A2, A2, A4, A4, A4):
        sim.move(*action)
    title = "arena box: 4 long steps forward, 3 back"
    written.append(save_picture(sim, out / "arena-box.png", dpi=72, title=title))
    path = out / "ir-response.png"
    response_picture(seed=seed).savefig(path, dpi=72)
    written.append(path)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m robot.pictures DIR``: write the robot-model page's pictures into ``DIR``."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print("usage: python -m robot.pictures DIR", file=sys.stderr)
        return 2
    for path in _docs_pictures(Path(args[0])):
        print(path)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
