"""The simulated Khepera II as a Gymnasium environment (SPEC §11).

Importing this module registers ``reversibility/Khepera-v0``::

    import gymnasium as gym
    import robot.gym
    env = gym.make("reversibility/Khepera-v0", arena="I", actions="1d")

This is the only module of :mod:`robot` that imports Gymnasium (a test
extra); ``import robot`` does not.

The environment wraps :class:`robot.sim.KheperaSim` in an arena of the
experiment (:func:`robot.experiment.experiment_arena`). An action is the
index of a wheel command in the paper's action set (``"1d"``:
``a1 … a4``, ``"2d"``: ``a1 … a6``, :data:`robot.routine.ACTION_SETS`);
the observation is the robot's state ``(w1, w2, d1, …, d8)``, the wheel
counters then the eight proximity readings; the reward is the paper's
(:func:`robot.qlearning.reward`: the distance moved, ``−5`` for a stall) and
``info["stalled"]`` says whether the motors stalled (the paper's collision).
"""

from __future__ import annotations

import math
from typing import Any, SupportsFloat

import numpy as np
import numpy.typing as npt

from lts._validate import require_seed
from robot.constants import BODY_RADIUS_MM, IR_MAX
from robot.errors import RobotError, SimulationError, SimulationTypeError
from robot.experiment import experiment_arena
from robot.interface import Action
from robot.qlearning import reward as paper_reward
from robot.routine import ACTION_SETS

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as err:  # pragma: no cover - gymnasium is installed with the test extra
    raise ImportError(
        "robot.gym needs gymnasium: pip install 'reversibility-models[test]' "
        "(or pip install gymnasium)"
    ) from err

__all__ = ["ENV_ID", "KheperaEnv"]

#: The id ``import robot.gym`` registers.
ENV_ID = "reversibility/Khepera-v0"
#: The bound of the wheel counters in the observation space: the Khepera II's
#: counters are 32-bit.
COUNTER_LIMIT = 2**31 - 1
#: Counter modes: zeroed before every action (the paper's relative states,
#: SPEC §5.3) or never.
COUNTERS = ("relative", "absolute")
_BACKGROUND = (255, 255, 255)
_FLOOR = (235, 235, 220)
_WALL = (40, 40, 40)
_OBJECT = (170, 120, 60)
_ROBOT = (30, 90, 200)
_HEADING = (250, 250, 250)


class KheperaEnv(gymnasium.Env[npt.NDArray[np.int64], np.int64]):
    """The simulated Khepera II in an arena of the paper, as a Gymnasium environment.

    Parameters
    ----------
    arena : str
        ``"I"`` (the calibrated rectangle), ``"II"`` (the triangle) or a
        name of :data:`robot.arenas.ARENAS` (``"box"``), as
        :func:`robot.experiment.experiment_arena`.
    actions : {"1d", "2d"}
        The paper's action set; action ``i`` is the ``i``-th wheel command.
    counters : {"relative", "absolute"}
        ``"relative"`` (the paper's): the wheel counters are zeroed before
        every action, and the observation is the state the next action starts
        from (counters ``(0, 0)``, fresh proximity readings), exactly what
        :func:`robot.routine.censored_walk` reads; ``info["after"]`` holds
        the state right after the move (counters = the move's displacement).
        ``"absolute"``: the counters are never zeroed and the observation is
        the state after the move.
    render_mode : {"rgb_array"} or None
        ``"rgb_array"`` draws the arena, its objects and the robot.
    sim : mapping, optional
        Keyword options of :class:`robot.sim.KheperaSim` (``noise``,
        ``faults``, …); ``record`` is ``False``.

    Notes
    -----
    ``reset(seed=s)`` builds the simulator with seed ``s``, the robot that
    :func:`robot.experiment.make_robot` gives for that seed; ``reset()``
    without a seed draws the simulator's seed from :attr:`np_random`. The
    environment never terminates; ``gym.make`` truncates episodes after
    ``max_episode_steps`` (1000 by default).

    Examples
    --------
    >>> env = KheperaEnv(arena="II", actions="1d")
    >>> obs, info = env.reset(seed=1)
    >>> obs.shape, obs.dtype.name, env.action_space
    ((10,), 'int64', Discrete(4))
    >>> obs, reward, terminated, truncated, info = env.step(1)
    >>> sorted(info), type(info["stalled"]).__name__
    (['after', 'contact', 'stalled'], 'bool')
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}  # noqa: RUF012

    def __init__(
        self,
        arena: str = "I",
        actions: str = "1d",
        *,
        counters: str = "relative",
        render_mode: str | None = None,
        sim: dict[str, Any] | None = None,
    ) -> None:
        for name, value, accepted in (
            ("actions", actions, sorted(ACTION_SETS)),
            ("counters", counters, list(COUNTERS)),
        ):
            if not isinstance(value, str):
                raise SimulationTypeError(
                    f"{name} must be one of {accepted} (a string), got {value!r}"
                )
            if value not in accepted:
                raise SimulationError(f"{name} must be one of {accepted}, got {value!r}")
        if render_mode is not None and (
            not isinstance(render_mode, str) or render_mode not in self.metadata["render_modes"]
        ):
            bad = SimulationError if isinstance(render_mode, str) else SimulationTypeError
            raise bad(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        if sim is not None and not isinstance(sim, dict):
            raise SimulationTypeError(f"sim must be a dict of KheperaSim options, got {sim!r}")
        unknown = sorted(set(sim or {}) - set(_sim_options()), key=repr)
        if unknown:
            raise SimulationError(
                f"sim has {unknown!r}, which KheperaSim does not take; its options are "
                f"{sorted(_sim_options())}"
            )
        self.arena_name = arena
        self.arena = experiment_arena(arena)  # raises ArenaError on an unknown name
        self.commands: tuple[Action, ...] = ACTION_SETS[actions]
        self.counters = counters
        self.render_mode = render_mode
        self.sim_options = {**(sim or {}), "record": False}
        self.action_space = spaces.Discrete(len(self.commands))
        low = np.array([-COUNTER_LIMIT] * 2 + [0] * 8, dtype=np.int64)
        high = np.array([COUNTER_LIMIT] * 2 + [IR_MAX] * 8, dtype=np.int64)
        self.observation_space = spaces.Box(low, high, dtype=np.int64)
        self.robot: Any = None

    def _observe(self) -> npt.NDArray[np.int64]:
        return np.asarray(self.robot.state(), dtype=np.int64)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[npt.NDArray[np.int64], dict[str, Any]]:
        """Put a fresh simulated robot at the arena's start; see the class notes on seeds."""
        require_seed(seed)
        if isinstance(seed, np.random.Generator):
            raise SimulationTypeError("seed must be a non-negative integer or None")
        if seed is not None:
            seed = int(seed)  # gymnasium seeds with Python integers only
        super().reset(seed=seed)
        from robot.sim import KheperaSim

        sim_seed = int(seed) if seed is not None else int(self.np_random.integers(2**63))
        if self.robot is not None:
            self.robot.close()
        self.robot = KheperaSim(self.arena, seed=sim_seed, **self.sim_options)
        if self.counters == "relative":
            self.robot.reset_counters()
        return self._observe(), {}

    def step(
        self, action: Any
    ) -> tuple[npt.NDArray[np.int64], SupportsFloat, bool, bool, dict[str, Any]]:
        """Execute the wheel command ``action``; ``info["stalled"]`` reports a stall."""
        if self.robot is None:
            raise RobotError("call reset() before step()")
        if isinstance(action, bool | np.bool_) or not isinstance(action, int | np.integer):
            # Discrete.contains takes True for 1; the shield refuses booleans too.
            raise SimulationTypeError(
                f"action must be an integer of {self.action_space}, got {action!r} "
                f"({type(action).__name__})"
            )
        if not self.action_space.contains(action):
            raise SimulationError(f"action must be in {self.action_space}, got {action!r}")
        command = self.commands[int(action)]
        result = self.robot.move(*command)
        after = self._observe()
        info: dict[str, Any] = {"stalled": bool(result.stalled), "contact": bool(result.contact)}
        if self.counters == "relative":
            info["after"] = after
            self.robot.reset_counters()
            obs = self._observe()
        else:
            obs = after
        return obs, paper_reward(command, result.stalled), False, False, info

    def sense(self) -> tuple[int, ...]:
        """The current state as a tuple of ints (the key a learner uses), without moving.

        Examples
        --------
        >>> env = KheperaEnv(arena="I")
        >>> _ = env.reset(seed=0)
        >>> len(env.sense())
        10
        """
        if self.robot is None:
            raise RobotError("call reset() before sense()")
        return tuple(int(x) for x in self.robot.state())

    def render(self) -> npt.NDArray[np.uint8] | None:
        """An RGB picture of the arena, its objects and the robot (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; nothing drawn")
            return None
        return render_frame(
            self.arena, None if self.robot is None else self.robot.pose(), self.robot
        )

    def close(self) -> None:
        """Release the simulator."""
        if self.robot is not None:
            self.robot.close()
            self.robot = None


def _sim_options() -> tuple[str, ...]:
    """The keyword options of :class:`robot.sim.KheperaSim` that ``sim=`` may set."""
    import inspect

    from robot.sim import KheperaSim

    params = inspect.signature(KheperaSim.__init__).parameters.values()
    return tuple(p.name for p in params if p.kind is p.KEYWORD_ONLY and p.name != "seed")


def _inside(px: npt.NDArray[np.float64], py: npt.NDArray[np.float64], poly: Any) -> Any:
    """Even-odd point-in-polygon test on arrays of points."""
    inside = np.zeros(px.shape, dtype=bool)
    pts = [tuple(map(float, p)) for p in poly]
    for (x1, y1), (x2, y2) in zip(pts, pts[1:] + pts[:1], strict=True):
        crosses = (y1 > py) != (y2 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = x1 + (py - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (px < xs)
    return inside


def render_frame(
    arena: Any, pose: tuple[float, float, float] | None, sim: Any = None, *, scale: float = 1.0
) -> npt.NDArray[np.uint8]:
    """A numpy raster of ``arena`` with the robot at ``pose``: ``scale`` pixels per mm.

    Examples
    --------
    >>> frame = render_frame(experiment_arena("I"), (100.0, 75.0, 0.0))
    >>> frame.shape, frame.dtype.name
    ((170, 220, 3), 'uint8')
    """
    x0, y0, x1, y1 = arena.bounds()
    margin = 10.0
    width = math.ceil((x1 - x0 + 2 * margin) * scale)
    height = math.ceil((y1 - y0 + 2 * margin) * scale)
    cols = np.arange(width) + 0.5
    rows = np.arange(height) + 0.5
    px = x0 - margin + cols[None, :] / scale
    py = y1 + margin - rows[:, None] / scale  # image rows go down, y goes up
    px, py = np.broadcast_to(px, (height, width)), np.broadcast_to(py, (height, width))
    img = np.empty((height, width, 3), dtype=np.uint8)
    img[...] = _BACKGROUND
    img[_inside(px, py, arena.boundary)] = _FLOOR
    half = 1.5 / scale
    for a, b in arena.segments():
        ax, ay = a
        ex, ey = b[0] - ax, b[1] - ay
        length2 = ex * ex + ey * ey or 1.0
        t = np.clip(((px - ax) * ex + (py - ay) * ey) / length2, 0.0, 1.0)
        img[np.hypot(px - ax - t * ex, py - ay - t * ey) <= half] = _WALL
    outlines = sim.object_outlines() if sim is not None else ()
    for outline in outlines:
        img[_inside(px, py, outline)] = _OBJECT
    if pose is not None:
        x, y, heading = pose
        img[np.hypot(px - x, py - y) <= BODY_RADIUS_MM] = _ROBOT
        tip = np.array([math.cos(heading), math.sin(heading)])
        along = (px - x) * tip[0] + (py - y) * tip[1]
        across = np.abs(-(px - x) * tip[1] + (py - y) * tip[0])
        img[(along >= 0) & (along <= BODY_RADIUS_MM * 0.9) & (across <= 3.0 / scale)] = _HEADING
    return img


if ENV_ID not in gymnasium.envs.registry:
    gymnasium.register(id=ENV_ID, entry_point="robot.gym:KheperaEnv", max_episode_steps=1000)
