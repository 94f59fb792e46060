"""A physical simulator of the Khepera II in pymunk (SPEC §5.2, paper §III).

Responsibility: the physical world — the robot's body, the walls and the
movable objects in a pymunk space, stepped in time — and the
:class:`~robot.interface.Robot` interface on top of it. The parts it is
composed of have their own modules: the wheel controller
(:mod:`robot.wheels`), the infrared sensor model (:mod:`robot.infrared`) and
the faults (:mod:`robot.faults`).

The paper's result is physical: after the robot pushes an object or stalls
against a wall, its return leaves the proximity readings changed. So the
simulator is a rigid-body world, not a grid with a collision flag:

* The robot is a dynamic disc. Its wheels drive it through two
  force-limited constraints to a kinematic *control body* (the pattern of
  pymunk's top-down "tank" example): a pivot joint carries the wheels'
  traction (at most :data:`~robot.constants.MOTOR_FORCE`) and a gear joint
  their torque. A static wall therefore stops the robot and its motors stall;
  a light box, held by floor friction of its own, slides when pushed.
* Each wheel has the firmware's position controller: a trapezoidal profile
  with a speed limit and an acceleration, towards a target counter.
* The wheel counters integrate the wheels' actual travel, computed from the
  body's motion. A blocked robot's wheels do not turn, so its counters stay
  short of the target, the command times out, and then — as the paper's
  wheel routine does — it reports success, sets the counters to the target
  and records the stall (``MoveResult.stalled``), the collision ground truth.
* The eight infrared sensors cast rays against everything but the robot and
  read the response table :data:`~robot.constants.IR_TABLE` with an ambient
  floor and seeded Gaussian noise.

All randomness (sensor noise, random faults) comes from one
``np.random.default_rng(seed)``; pymunk is deterministic for the same
sequence of operations, so the same seed gives the same run.

Examples
--------
>>> sim = KheperaSim("I", seed=1)
>>> r = sim.move(300, 300)
>>> r.stalled, r.wheels, round(r.duration, 2), r.contact
(False, (300, 300), 0.65, False)
>>> sim.move(-300, -300).wheels
(0, 0)
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
import pymunk

from robot.arenas import Arena, Movable, Pose, get_arena
from robot.constants import (
    BODY_RADIUS_MM,
    GRAVITY_MM_S2,
    IR_NOISE_SD,
    MOTOR_FORCE,
    POSITION_ACCEL_PULSES_S2,
    PULSE_MM,
    ROBOT_MASS_G,
    SPEED_LIMIT_PULSES_S,
    SPEED_UNIT_PULSES_S,
    TIMEOUT_FACTOR,
    TIMEOUT_MARGIN_S,
    WHEEL_BASE_MM,
    profile_time,
)
from robot.errors import SimulationError, SimulationTypeError
from robot.faults import NoiseBurst, SimFaults, StuckWheels
from robot.infrared import IR_INSET_MM, InfraredSensors
from robot.interface import MoveResult, Robot
from robot.wheels import AT_REST_PULSES_S, TARGET_TOLERANCE_PULSES, WheelController

__all__ = [
    "AT_REST_PULSES_S",
    "IR_INSET_MM",
    "MAX_MOVE_PULSES",
    "MAX_STEP_S",
    "TARGET_TOLERANCE_PULSES",
    "TIMEOUT_FACTOR",
    "TIMEOUT_MARGIN_S",
    "TIME_STEP_S",
    "KheperaSim",
    "NoiseBurst",
    "SimFaults",
    "StuckWheels",
]

#: Physics time step, seconds: 10 ms, the firmware's control period (its speed
#: unit is pulses per 10 ms). At the speed limit the robot moves 1.6 mm per step,
#: far less than its radius, so contacts never tunnel.
TIME_STEP_S = 0.01
#: Constraint solver iterations per step (pymunk's default).
SOLVER_ITERATIONS = 10
#: Coefficients of friction of the robot's shell, the walls and the movable
#: objects (our choice; Chipmunk multiplies the two of a contact: shell on wall 0.3).
SHELL_FRICTION = 0.3
WALL_FRICTION = 1.0
OBJECT_FRICTION = 0.5
#: A movable object that moved more than this during a command was pushed, mm.
PUSH_MM = 0.5
#: The time steps the simulator accepts, seconds: finer steps cost without
#: changing the answer, coarser ones let contacts tunnel.
DT_RANGE_S = (1e-4, 0.05)
#: The longest :meth:`KheperaSim.step` in one call, seconds of simulated time.
MAX_STEP_S = 600.0
#: The largest relative move in one :meth:`KheperaSim.move`, pulses (8 m, more
#: than any arena holds; the wheel routine then runs at most about 80 simulated seconds).
MAX_MOVE_PULSES = 100_000
#: The firmware's ranges: wheel counters and targets (32-bit), speeds (``D``,
#: 127 units of a pulse per 10 ms), pulses/s.
COUNTER_RANGE = (-(2**31), 2**31 - 1)
MAX_SPEED_PULSES_S = 127 * SPEED_UNIT_PULSES_S
_ROBOT_CATEGORY = 0b1
_ROBOT_COLLISION_TYPE = 1


def _disc_overlaps(x: float, y: float, radius: float, outline: np.ndarray) -> bool:
    """Whether the disc at ``(x, y)`` overlaps the convex polygon ``outline``."""
    a, b = outline, np.roll(outline, -1, axis=0)
    e = b - a
    p = np.array([x, y]) - a
    t = np.clip(np.einsum("ij,ij->i", p, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
    nearest = np.hypot(*(p - t[:, None] * e).T).min()
    cross = e[:, 0] * p[:, 1] - e[:, 1] * p[:, 0]
    inside = bool((cross >= 0).all() or (cross <= 0).all())
    return inside or bool(nearest < radius)


class KheperaSim(Robot):
    """The simulated Khepera II in an arena: the :class:`~robot.interface.Robot` of pymunk.

    Parameters
    ----------
    arena : str or Arena
        A name in :data:`robot.arenas.ARENAS` (``"I"``, ``"II"``, ``"box"``) or an arena.
    seed : int or None
        Seed of the one random generator behind sensor noise and random faults.
    noise : float
        Standard deviation of the Gaussian noise on each proximity reading, in
        reading units; ``0`` gives noiseless readings.
    faults : SimFaults or None
        Stuck wheels and noise bursts to inject.
    dt : float
        Physics time step, seconds.
    speed_limit, accel : float
        The position controller's speed limit (pulses/s) and acceleration (pulses/s²).
    motor_force : float
        The drive's force limit (g·mm/s²); the torque limit follows from the wheel base.
    timeout_factor, timeout_margin : float
        A command that has not reached its target after
        ``timeout_factor * profile_time + timeout_margin`` seconds has stalled.
    record : bool
        Keep the pose after every command in :attr:`trajectory`.

    Raises
    ------
    ArenaError
        For an unknown arena name.
    SimulationError
        For an option out of range.

    Examples
    --------
    >>> with KheperaSim("II", seed=0, noise=0.0) as sim:
    ...     sim.state()
    (0, 0, 334, 360, 143, 143, 360, 334, 358, 358)
    """

    def __init__(
        self,
        arena: str | Arena = "I",
        *,
        seed: int | None = 0,
        noise: float = IR_NOISE_SD,
        faults: SimFaults | None = None,
        dt: float = TIME_STEP_S,
        speed_limit: float = SPEED_LIMIT_PULSES_S,
        accel: float = POSITION_ACCEL_PULSES_S2,
        motor_force: float = MOTOR_FORCE,
        timeout_factor: float = TIMEOUT_FACTOR,
        timeout_margin: float = TIMEOUT_MARGIN_S,
        record: bool = True,
    ) -> None:
        seed = _check_seed(seed)
        for name, value in (
            ("dt", dt),
            ("speed_limit", speed_limit),
            ("accel", accel),
            ("motor_force", motor_force),
            ("timeout_factor", timeout_factor),
        ):
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise SimulationError(f"{name} must be a positive number, got {value!r}")
        if not DT_RANGE_S[0] <= dt <= DT_RANGE_S[1]:
            raise SimulationError(
                f"dt must lie in {DT_RANGE_S[0]:g}..{DT_RANGE_S[1]:g} seconds, got {dt!r}"
            )
        if isinstance(noise, bool) or not isinstance(noise, int | float):
            raise SimulationTypeError(f"noise must be a number, got {noise!r}")
        if faults is not None and not isinstance(faults, SimFaults):
            raise SimulationTypeError(f"faults must be SimFaults or None, got {faults!r}")
        if not (math.isfinite(noise) and noise >= 0):
            raise SimulationError(f"noise must be a number >= 0, got {noise!r}")
        if not (math.isfinite(timeout_margin) and timeout_margin >= 0):
            raise SimulationError(f"timeout_margin must be >= 0, got {timeout_margin!r}")
        self.arena: Arena = get_arena(arena)
        self.seed = seed
        self.noise = float(noise)
        self.faults = faults if faults is not None else SimFaults()
        self.dt = float(dt)
        self.speed_limit = float(speed_limit)
        self.accel = float(accel)
        self.motor_force = float(motor_force)
        self.timeout_factor = float(timeout_factor)
        self.timeout_margin = float(timeout_margin)
        self.record = record
        self._rng = np.random.default_rng(seed)
        #: Simulated seconds since the start.
        self.time = 0.0
        self._pending = 0.0
        self._wheels = WheelController(speed_limit=self.speed_limit, accel=self.accel, dt=self.dt)
        self._cmd = [0.0, 0.0]
        self._speed = (0.0, 0.0)
        self._spin = 0.0
        self._commands = 0
        self._stuck = (False, False)
        self._random_stuck_until = 0
        self._touching = False
        self._closed = False
        self._build_space()
        self._trajectory: list[Pose] = [self.pose()] if record else []

    # --- construction ---------------------------------------------------------------
    def _build_space(self) -> None:
        space = pymunk.Space()
        space.iterations = SOLVER_ITERATIONS
        self._space = space
        static = space.static_body
        segs = self.arena.segments()
        for a, b in segs:
            wall = pymunk.Segment(static, a, b, 0.0)
            wall.friction = WALL_FRICTION
            wall.elasticity = 0.0
            space.add(wall)
        self._ir = InfraredSensors(segs)

        x, y, heading = self.arena.start
        body = pymunk.Body()
        body.position = (x, y)
        body.angle = heading
        shell = pymunk.Circle(body, BODY_RADIUS_MM)
        shell.mass = ROBOT_MASS_G
        shell.friction = SHELL_FRICTION
        shell.elasticity = 0.0
        shell.filter = pymunk.ShapeFilter(categories=_ROBOT_CATEGORY)
        shell.collision_type = _ROBOT_COLLISION_TYPE
        control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        control.position = (x, y)
        control.angle = heading
        space.add(body, shell, control)
        # The wheels' traction and torque: velocity constraints only (max_bias 0),
        # force-limited, so the robot follows the wheels until something resists.
        traction = pymunk.PivotJoint(control, body, (0, 0), (0, 0))
        traction.max_bias = 0.0
        traction.max_force = self.motor_force
        torque = pymunk.GearJoint(control, body, 0.0, 1.0)
        torque.max_bias = 0.0
        torque.max_force = self.motor_force * WHEEL_BASE_MM / 2
        space.add(traction, torque)
        self._body, self._control = body, control

        self._movables: list[pymunk.Body] = []
        self._movable_verts: list[np.ndarray] = []
        for m in self.arena.movables:
            self._movables.append(self._add_movable(m))
            self._movable_verts.append(np.array(m.vertices, dtype=float))
        # Each object's edges in its own frame, for the ray caster.
        self._movable_edges = [np.roll(v, -1, axis=0) - v for v in self._movable_verts]
        self._rays_filter = pymunk.ShapeFilter(
            mask=pymunk.ShapeFilter.ALL_MASKS() ^ _ROBOT_CATEGORY
        )

        def touched(arbiter: Any, space: Any, data: Any) -> None:
            self._touching = True

        space.on_collision(_ROBOT_COLLISION_TYPE, None, pre_solve=touched)

    def _add_movable(self, m: Movable) -> pymunk.Body:
        space = self._space
        body = pymunk.Body()
        shape = pymunk.Poly(body, m.vertices)
        shape.mass = m.mass
        shape.friction = OBJECT_FRICTION
        shape.elasticity = 0.0
        body.position = m.position
        body.angle = m.angle
        space.add(body, shape)
        # Floor friction as in the tank example: velocity constraints to the
        # static body whose force is limited to mu * m * g (Coulomb friction),
        # and whose torque is that force at the radius of gyration.
        cog = body.center_of_gravity
        slide = pymunk.PivotJoint(space.static_body, body, body.local_to_world(cog), cog)
        slide.max_bias = 0.0
        slide.max_force = m.friction * m.mass * GRAVITY_MM_S2
        spin = pymunk.GearJoint(space.static_body, body, 0.0, 1.0)
        spin.max_bias = 0.0
        spin.max_force = slide.max_force * math.sqrt(body.moment / m.mass)
        space.add(slide, spin)
        return body

    # --- the firmware-level controls (used by the serial emulator) ------------------
    def set_targets(self, left: float, right: float) -> None:
        """Start a position move: drive each wheel's counter to an absolute target (``C,l,r``).

        Each call is one position command; fault spans count them.

        Examples
        --------
        >>> sim = KheperaSim(noise=0)
        >>> sim.set_targets(100, 100); sim.on_target()
        False
        >>> sim.step(1.0)
        100
        >>> sim.on_target(), sim.wheels()
        (True, (100, 100))
        """
        self._check_open()
        left, right = _in_range("target", left, right, COUNTER_RANGE, "pulses")
        self._wheels.set_targets(left, right)
        k = self._commands
        self._commands += 1
        self._stuck, self._random_stuck_until = self.faults.draw_stuck(
            k, self._rng, self._random_stuck_until
        )

    def set_speeds(self, left: float, right: float) -> None:
        """Run each wheel at a speed in pulses/s, leaving position control (``D,l,r``).

        The firmware's speed unit is one pulse per 10 ms: divide by
        :data:`~robot.constants.SPEED_UNIT_PULSES_S` to get it.

        Examples
        --------
        >>> sim = KheperaSim(noise=0)
        >>> sim.set_speeds(1000, 1000); sim.step(0.5)
        50
        >>> sim.wheels()  # 500 pulses, less the step the velocity takes to apply
        (488, 488)
        """
        self._check_open()
        limit = (-MAX_SPEED_PULSES_S, MAX_SPEED_PULSES_S)
        left, right = _in_range("speed", left, right, limit, "pulses/s")
        self._wheels.set_speeds(left, right)

    def stop(self) -> None:
        """Stop both wheels (speed mode, zero speed).

        Examples
        --------
        >>> sim = KheperaSim(noise=0)
        >>> sim.set_speeds(500, 500); _ = sim.step(0.2); sim.stop(); _ = sim.step(0.2)
        >>> sim.speeds()
        (0.0, 0.0)
        """
        self.set_speeds(0.0, 0.0)

    def set_counters(self, left: float, right: float) -> None:
        """Set the wheel counters (``G,l,r``); position control then holds the wheels there.

        Examples
        --------
        >>> sim = KheperaSim(noise=0)
        >>> sim.set_counters(-5, 7); sim.wheels()
        (-5, 7)
        """
        self._check_open()
        left, right = _in_range("counter", left, right, COUNTER_RANGE, "pulses")
        self._wheels.set_counters(left, right)

    def targets(self) -> tuple[float, float]:
        """The position controller's targets ``(left, right)``, pulses.

        Examples
        --------
        >>> KheperaSim().targets()
        (0.0, 0.0)
        """
        target = self._wheels.target
        return (target[0], target[1])

    @property
    def mode(self) -> Literal["position", "speed"]:
        """``"position"`` after :meth:`set_targets`, ``"speed"`` after :meth:`set_speeds`.

        Examples
        --------
        >>> sim = KheperaSim()
        >>> sim.mode, (sim.set_speeds(10, 10), sim.mode)[1]
        ('position', 'speed')
        """
        return self._wheels.mode

    def speeds(self) -> tuple[float, float]:
        """The wheels' speeds ``(left, right)`` in pulses/s, as the encoders see them.

        Examples
        --------
        >>> KheperaSim().speeds()
        (0.0, 0.0)
        """
        left, right = self._wheel_speeds()
        return (left + 0.0, right + 0.0)  # + 0.0 turns -0.0 into 0.0

    def on_target(self) -> bool:
        """Whether a position move has reached its target and the wheels are at rest.

        Always ``False`` in speed mode.

        Examples
        --------
        >>> sim = KheperaSim()
        >>> sim.on_target()
        True
        >>> sim.set_targets(50, 50); sim.on_target()
        False
        """
        return self._wheels.on_target(self._wheel_speeds())

    def step(self, seconds: float) -> int:
        """Advance the physics by ``seconds``, in whole time steps; returns how many ran.

        A remainder shorter than a step is carried over to the next call, so
        an emulator can call this with the wall-clock time that passed.

        Examples
        --------
        >>> KheperaSim().step(0.105)
        10
        """
        self._check_open()
        if isinstance(seconds, bool) or not isinstance(seconds, int | float | np.number):
            raise SimulationTypeError(f"seconds must be a number, got {seconds!r}")
        if not 0 <= seconds <= MAX_STEP_S:
            raise SimulationError(
                f"seconds must be a number in 0..{MAX_STEP_S:g} (one call), got {seconds!r}"
            )
        self._pending += seconds
        n = int(self._pending / self.dt + 1e-9)
        self._pending = max(0.0, self._pending - n * self.dt)
        for _ in range(n):
            self._tick()
        return n

    def command_timeout(self, m1: float, m2: float) -> float:
        """Seconds the wheel routine waits for a relative move ``(m1, m2)`` before a stall.

        ``timeout_factor`` times the trapezoidal profile's duration for the longer
        wheel travel, plus ``timeout_margin``.

        Examples
        --------
        >>> round(KheperaSim().command_timeout(300, 300), 2)
        1.14
        """
        d = max(abs(m1), abs(m2))
        duration = profile_time(d, speed=self.speed_limit, accel=self.accel)
        return self.timeout_factor * duration + self.timeout_margin

    # --- the Robot interface --------------------------------------------------------
    def move(self, m1: int, m2: int) -> MoveResult:
        """Move the wheels by ``(m1, m2)`` pulses; on a timeout, report a stall (paper §III).

        The routine sets targets relative to the counters, steps the physics
        until the wheels are on target, or until :meth:`command_timeout`; on a
        timeout it sets the counters to the targets, as if the command had
        completed, and reports ``stalled=True``.

        Raises
        ------
        SimulationError
            When ``m1`` or ``m2`` is not an integer.

        Examples
        --------
        >>> sim = KheperaSim("II", noise=0)
        >>> [sim.move(300, 300).stalled for _ in range(3)]
        [False, True, True]
        >>> sim.wheels()
        (900, 900)
        """
        for name, m in (("m1", m1), ("m2", m2)):
            if isinstance(m, bool) or not isinstance(m, int | np.integer):
                raise SimulationTypeError(f"{name} must be an integer number of pulses, got {m!r}")
            if abs(m) > MAX_MOVE_PULSES:
                raise SimulationError(
                    f"{name} must lie in -{MAX_MOVE_PULSES}..{MAX_MOVE_PULSES} pulses, got {m}"
                )
        self._check_open()
        start_time = self.time
        before = [b.position for b in self._movables]
        self._touching = False
        left, right = self.wheels()
        target = (left + int(m1), right + int(m2))
        self.set_targets(*target)
        n_max = math.ceil(self.command_timeout(m1, m2) / self.dt - 1e-9)
        stalled = True
        for _ in range(n_max):
            self._tick()
            if self.on_target():
                stalled = False
                break
        if stalled:
            self.set_counters(*target)
        pushed = any(
            (b.position - p).length > PUSH_MM for b, p in zip(self._movables, before, strict=True)
        )
        pose = self.pose()
        if self.record:
            self._trajectory.append(pose)
        return MoveResult(
            stalled=stalled,
            wheels=self.wheels(),
            duration=self.time - start_time,
            contact=self._touching,
            pushed=pushed,
            pose=pose,
        )

    def reset_counters(self) -> None:
        """Set both wheel counters to zero (SPEC §5.3).

        Examples
        --------
        >>> sim = KheperaSim()
        >>> _ = sim.move(100, -100); sim.reset_counters(); sim.wheels()
        (0, 0)
        """
        self.set_counters(0, 0)

    def wheels(self) -> tuple[int, int]:
        """The wheel counters ``(w1, w2)``, whole pulses.

        Examples
        --------
        >>> sim = KheperaSim()
        >>> sim.move(-100, -100).wheels == sim.wheels() == (-100, -100)
        True
        """
        return self._wheels.wheels()

    def proximity(self, *, noiseless: bool = False) -> tuple[int, ...]:
        """The eight proximity readings, 0–1023, with fresh seeded noise at each call.

        Parameters
        ----------
        noiseless : bool
            Leave the noise out (and the random generator untouched): what the
            sensors would read if they were perfect.

        Examples
        --------
        >>> sim = KheperaSim("I", noise=0.0)
        >>> sim.set_pose(35 + 20, 100, math.pi)  # facing the left wall, 20 mm away
        >>> sim.proximity()[2:4]  # the front pair, about 21 mm from the wall
        (429, 429)
        """
        if not isinstance(noiseless, bool):
            raise SimulationTypeError(f"noiseless must be a bool, got {noiseless!r}")
        sd = self.faults.noise_sd(max(self._commands - 1, 0), self.noise)
        return self._ir.readings(self.ray_distances(), sd=sd, rng=self._rng, noiseless=noiseless)

    def close(self) -> None:
        """Release the physics space; later commands raise :class:`SimulationError`.

        Examples
        --------
        >>> sim = KheperaSim()
        >>> sim.close()
        >>> sim.step(0.1)
        Traceback (most recent call last):
        ...
        robot.errors.SimulationError: the simulator is closed
        """
        self._closed = True

    # --- ground truth and inspection ------------------------------------------------
    def pose(self) -> Pose:
        """The robot's true pose ``(x, y, heading)``: mm, mm, radians.

        Examples
        --------
        >>> KheperaSim("I").pose()
        (150.0, 100.0, 0.0)
        """
        p = self._body.position
        return (float(p.x), float(p.y), float(self._body.angle))

    def set_pose(self, x: float, y: float, heading: float) -> None:
        """Put the robot at rest at ``(x, y)`` facing ``heading``, counters unchanged.

        Raises
        ------
        SimulationError
            When the robot's body would overlap a wall there.

        Examples
        --------
        >>> sim = KheperaSim("I")
        >>> sim.set_pose(50, 50, 1.0); sim.pose()
        (50.0, 50.0, 1.0)
        """
        self._check_open()
        fits = self.arena.contains((x, y), margin=BODY_RADIUS_MM - 1e-6)
        if not fits:
            raise SimulationError(
                f"the robot (radius {BODY_RADIUS_MM} mm) does not fit at ({x!r}, {y!r}) "
                f"in arena {self.arena.name!r}"
            )
        for k, outline in enumerate(self.object_outlines()):
            if _disc_overlaps(float(x), float(y), BODY_RADIUS_MM - 1e-6, outline):
                raise SimulationError(
                    f"the robot (radius {BODY_RADIUS_MM} mm) at ({x!r}, {y!r}) would overlap "
                    f"movable object {k} of arena {self.arena.name!r}"
                )
        for b in (self._body, self._control):
            b.position = (float(x), float(y))
            b.angle = float(heading)
            b.velocity = (0.0, 0.0)
            b.angular_velocity = 0.0
        self._cmd = [0.0, 0.0]
        self._speed = (0.0, 0.0)
        self._spin = 0.0
        self._space.reindex_shapes_for_body(self._body)

    def objects(self) -> tuple[Pose, ...]:
        """The movable objects' poses ``(x, y, angle)``, in the arena's order.

        Examples
        --------
        >>> KheperaSim("box").objects()
        ((255.0, 150.0, 0.0),)
        """
        return tuple(
            (float(b.position.x), float(b.position.y), float(b.angle)) for b in self._movables
        )

    def object_outlines(self) -> tuple[np.ndarray, ...]:
        """Each movable object's outline in arena coordinates, an ``(n, 2)`` array.

        Examples
        --------
        >>> KheperaSim("box").object_outlines()[0].tolist()
        [[235.0, 130.0], [275.0, 130.0], [275.0, 170.0], [235.0, 170.0]]
        """
        out = []
        for body, verts in zip(self._movables, self._movable_verts, strict=True):
            c, s = math.cos(body.angle), math.sin(body.angle)
            rot = np.array([[c, s], [-s, c]])
            out.append(verts @ rot + np.array([body.position.x, body.position.y]))
        return tuple(out)

    @property
    def trajectory(self) -> np.ndarray:
        """The poses at the start and after every command, an ``(n, 3)`` array (when recording).

        Examples
        --------
        >>> sim = KheperaSim()
        >>> _ = sim.move(300, 300)
        >>> sim.trajectory.round(1).tolist()
        [[150.0, 100.0, 0.0], [174.0, 100.0, 0.0]]
        """
        return np.array(self._trajectory, dtype=float).reshape(-1, 3)

    @property
    def commands(self) -> int:
        """How many position commands have run (the index fault spans refer to).

        Examples
        --------
        >>> sim = KheperaSim()
        >>> _ = sim.move(100, 100); _ = sim.move(-100, -100); sim.commands
        2
        """
        return self._commands

    def sensor_rays(self) -> tuple[np.ndarray, np.ndarray]:
        """Where each sensor sits and which way it looks: two ``(8, 2)`` arrays, arena frame.

        Examples
        --------
        >>> origins, dirs = KheperaSim("I").sensor_rays()
        >>> origins.shape, np.round(dirs[6], 6).tolist()
        ((8, 2), [-1.0, 0.0])
        """
        rot, centre = self._frame()
        return self._ir.rays(rot, centre)

    def ray_distances(self, *, method: Literal["arrays", "pymunk"] = "arrays") -> np.ndarray:
        """Distance from each sensor to the first thing it sees, mm; ``inf`` beyond range.

        Each ray passes through its sensor on the body's edge and starts
        :data:`IR_INSET_MM` behind it, inside the body, so that a sensor pressed
        against a wall still sees it; distances are measured from the sensor
        (zero when it touches).

        Parameters
        ----------
        method : {"arrays", "pymunk"}
            ``"arrays"`` intersects the eight rays with every wall and object
            edge at once in numpy (the default); ``"pymunk"`` asks
            ``Space.segment_query_first`` ray by ray, filtered to exclude the
            robot: the reference the tests hold the first to.

        Examples
        --------
        >>> sim = KheperaSim("I")
        >>> sim.set_pose(100, 100, 0.0)  # the top wall is 100 mm away, the right one 200
        >>> d = sim.ray_distances()  # sensor 1 looks up, sensor 4 ahead
        >>> float(d[0].round(3)), bool(np.isinf(d[3]))
        (67.549, True)
        """
        rot, centre = self._frame()
        movables = list(zip(self._movables, self._movable_verts, self._movable_edges, strict=True))

        def query(start: tuple[float, float], end: tuple[float, float]) -> float | None:
            hit = self._space.segment_query_first(start, end, 0.0, self._rays_filter)
            return None if hit is None else float(hit.alpha)

        return self._ir.distances(rot, centre, movables, method=method, query=query)

    # --- internals ------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise SimulationError("the simulator is closed")

    def _frame(self) -> tuple[np.ndarray, np.ndarray]:
        """The body's rotation (for row vectors: ``local @ rot``) and its centre."""
        body = self._body
        th = body.angle
        c, s = math.cos(th), math.sin(th)
        p = body.position
        return np.array([[c, s], [-s, c]]), np.array([p.x, p.y])

    def _wheel_speeds(self) -> tuple[float, float]:
        """The encoders' speeds, pulses/s: cached, since only a step or a pose changes them."""
        return self._speed

    def _measure_speeds(self) -> None:
        body = self._body
        v = body.velocity
        th = body.angle
        forward = v.x * math.cos(th) + v.y * math.sin(th)
        spin = body.angular_velocity * WHEEL_BASE_MM / 2
        self._spin = body.angular_velocity
        self._speed = ((forward - spin) / PULSE_MM, (forward + spin) / PULSE_MM)

    def _tick(self) -> None:
        body = self._body
        p0 = body.position
        th0 = body.angle
        ml, mr = self._speed
        cl, cr = self._wheels.command((ml, mr))
        if self._stuck[0]:
            cl = 0.0
        if self._stuck[1]:
            cr = 0.0
        self._cmd = [cl, cr]
        v = (cl + cr) / 2 * PULSE_MM
        omega = (cr - cl) * PULSE_MM / WHEEL_BASE_MM
        # Aim along the heading the body will have midway through its next move.
        h = th0 + self._spin * self.dt + omega * self.dt / 2
        control = self._control
        control.velocity = (v * math.cos(h), v * math.sin(h))
        control.angular_velocity = omega
        self._space.step(self.dt)
        self.time += self.dt
        p1 = body.position
        th1 = body.angle
        hm = (th0 + th1) / 2
        forward = (p1.x - p0.x) * math.cos(hm) + (p1.y - p0.y) * math.sin(hm)
        turn = (th1 - th0) * WHEEL_BASE_MM / 2
        self._wheels.advance(forward, turn)
        self._measure_speeds()


def _check_seed(seed: Any) -> int | None:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise SimulationTypeError(f"seed must be a non-negative integer or None, got {seed!r}")
    if seed < 0:
        raise SimulationError(f"seed must be a non-negative integer or None, got {seed}")
    return int(seed)


def _in_range(
    what: str, left: Any, right: Any, bounds: tuple[float, float], unit: str
) -> tuple[float, float]:
    """``(left, right)`` as floats, or an error: finite, within the firmware's ``bounds``."""
    out = []
    for side, value in (("left", left), ("right", right)):
        if isinstance(value, bool) or not isinstance(value, int | float | np.number):
            raise SimulationTypeError(f"the {side} {what} must be a number, got {value!r}")
        v = float(value)
        if not bounds[0] <= v <= bounds[1]:  # NaN fails too
            raise SimulationError(
                f"the {side} {what} must be a finite number in {bounds[0]:g}..{bounds[1]:g} "
                f"{unit}, got {value!r}"
            )
        out.append(v)
    return out[0], out[1]
