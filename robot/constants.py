"""The Khepera II's physical constants, each with its source (SPEC §5.1, paper §III).

Units throughout the robot package: millimetres, seconds and grams, so a force
is in g·mm/s² (one micronewton) and a torque in g·mm²/s². Wheel positions and
displacements are in encoder pulses, as the firmware counts them.

Where a number is not the robot's but a modelling choice of the simulator
(the floor friction of the box, the motor force limit), the comment says so;
:doc:`/robot-model` explains the choices.

Examples
--------
>>> import math
>>> round(math.degrees(2 * 100 * PULSE_MM / WHEEL_BASE_MM), 1)  # the turn of (100, -100)
17.3
>>> IR_TABLE[0], IR_TABLE[-1]
((0.0, 1023.0), (120.0, 10.0))
"""

from __future__ import annotations

import itertools
import math

from lts._validate import require_finite, require_number
from robot.errors import SimulationError

__all__ = [
    "BODY_DIAMETER_MM",
    "BODY_RADIUS_MM",
    "GRAVITY_MM_S2",
    "IR_AMBIENT",
    "IR_FACING_DEG",
    "IR_MAX",
    "IR_NOISE_SD",
    "IR_POSITION_DEG",
    "IR_RANGE_MM",
    "IR_TABLE",
    "MOTOR_FORCE",
    "MOTOR_TORQUE",
    "N_SENSORS",
    "POSITION_ACCEL_PULSES_S2",
    "PULSE_MM",
    "ROBOT_MASS_G",
    "SPEED_LIMIT_PULSES_S",
    "SPEED_UNIT_PULSES_S",
    "WHEEL_BASE_MM",
    "ir_value",
    "profile_time",
]

# --- geometry (SPEC §5.1; K-Team, "Khepera II user manual", 2002) -------------------
#: Body diameter (SPEC §5.1: "about 7 cm", paper §III).
BODY_DIAMETER_MM = 70.0
BODY_RADIUS_MM = BODY_DIAMETER_MM / 2
#: Distance between the wheels' contact points (SPEC §5.1).
WHEEL_BASE_MM = 53.0
#: Wheel travel of one encoder pulse. Sources differ (0.08, 0.082, 1/12 mm);
#: SPEC §5.1 fixes 0.08, so 100 pulses are 8 mm and 300 pulses 24 mm.
PULSE_MM = 0.08
#: Mass of the robot with its battery: "about 80 g" (Khepera II user manual).
ROBOT_MASS_G = 80.0

# --- the firmware's position controller (Khepera user manual, command J) -------------
# The defaults 20 and 64 are our reading of the manual's speed-profile command J
# (not checked against a robot): a documented choice, and options of the simulator.
#: One unit of the firmware's speed commands (``D``, ``J``): one pulse per 10 ms.
SPEED_UNIT_PULSES_S = 100.0
#: Speed limit of the position controller: the firmware's default maximum
#: speed for position moves, 20 units = 20 pulses/10 ms = 160 mm/s (command J).
SPEED_LIMIT_PULSES_S = 20 * SPEED_UNIT_PULSES_S
#: Acceleration of the position controller: the firmware's default, 64 units of
#: (1/256 pulse)/(10 ms)², i.e. 0.25 pulse/(10 ms)² = 2500 pulses/s² (command J).
POSITION_ACCEL_PULSES_S2 = 64 / 256 * SPEED_UNIT_PULSES_S**2

# --- motor force (a modelling choice: see the robot-model page) --------------------
#: Standard gravity in mm/s², for floor friction forces (mu * m * g).
GRAVITY_MM_S2 = 9810.0
#: The force limit of the wheel drive, 0.5 N (in g·mm/s²). The paper tuned its
#: robot so that "the motors stall before the wheels slip" (paper §III); here
#: one limit stands for both, so a static wall stops the robot while a light
#: box (floor friction well below this) slides when pushed (SPEC §5.2).
MOTOR_FORCE = 0.5 * 1000.0 * 1000.0
#: The torque limit of the drive: both wheels' share of the force at half the
#: wheel base, acting in opposite directions.
MOTOR_TORQUE = MOTOR_FORCE * WHEEL_BASE_MM / 2

# --- the proximity sensors (SPEC §5.1) -------------------------------------------------
N_SENSORS = 8
#: Where the sensors sit on the body edge, degrees from the heading, CCW positive.
IR_POSITION_DEG = (68.0, 43.0, 13.0, -13.0, -43.0, -68.0, -158.0, 158.0)
#: Which way each sensor looks, degrees from the heading, CCW positive.
IR_FACING_DEG = (90.0, 45.0, 10.0, -10.0, -45.0, -90.0, 180.0, 180.0)
#: Largest reading; readings are integers 0..IR_MAX, higher is closer.
IR_MAX = 1023
#: Reading with nothing in range: the ambient floor (SPEC §5.1 "falling to an
#: ambient floor beyond about 100 mm"; the value 10 is our choice).
IR_AMBIENT = 10.0
#: Beyond this distance a sensor sees nothing and reads the ambient floor.
IR_RANGE_MM = 120.0
#: Response to a white wall, (distance from the sensor in mm, reading): SPEC
#: §5.1 from 8 to 100 mm; saturated below 8 mm; the fall to the ambient floor
#: between 100 and :data:`IR_RANGE_MM` is our choice. Strictly decreasing in
#: distance beyond 8 mm, so a reading says how near the wall is.
IR_TABLE: tuple[tuple[float, float], ...] = (
    (0.0, 1023.0),
    (8.0, 1023.0),
    (10.0, 1000.0),
    (20.0, 450.0),
    (30.0, 275.0),
    (40.0, 190.0),
    (50.0, 150.0),
    (60.0, 125.0),
    (70.0, 110.0),
    (80.0, 100.0),
    (90.0, 90.0),
    (100.0, 80.0),
    (IR_RANGE_MM, IR_AMBIENT),
)
#: Default standard deviation of the Gaussian sensor noise, in reading units
#: (our choice: a few units, as a Khepera's readings flicker at rest).
IR_NOISE_SD = 3.0


def ir_value(distance_mm: float) -> float:
    """The noiseless reading of a sensor at ``distance_mm`` from a white wall.

    Interpolates :data:`IR_TABLE` linearly; beyond :data:`IR_RANGE_MM`
    (and for ``inf``, nothing in sight) the ambient floor.

    Parameters
    ----------
    distance_mm : float
        Distance from the sensor to the surface, in mm, ``>= 0``.

    Returns
    -------
    float
        The reading before noise and rounding.

    Examples
    --------
    >>> ir_value(20.0), ir_value(25.0), ir_value(500.0)
    (450.0, 362.5, 10.0)
    """
    distance_mm = require_number(distance_mm, "distance_mm")
    if math.isnan(distance_mm) or distance_mm < 0:
        raise SimulationError(f"distance_mm must be >= 0 (inf for nothing), got {distance_mm!r}")
    if math.isinf(distance_mm) or distance_mm >= IR_RANGE_MM:
        return IR_AMBIENT
    table = IR_TABLE
    for (d0, v0), (d1, v1) in itertools.pairwise(table):
        if distance_mm <= d1:
            return v0 + (v1 - v0) * (max(distance_mm, d0) - d0) / (d1 - d0)
    return IR_AMBIENT  # pragma: no cover - the table ends at IR_RANGE_MM


#: The wheel routine waits this many times the speed profile's duration ...
TIMEOUT_FACTOR = 1.5
#: ... plus this margin, before it declares a stall (our choice: the paper
#: says only that the command times out). The simulator and the serial
#: driver both use these, so a stall means the same on both.
TIMEOUT_MARGIN_S = 0.1


def profile_time(
    distance_pulses: float,
    *,
    speed: float = SPEED_LIMIT_PULSES_S,
    accel: float = POSITION_ACCEL_PULSES_S2,
) -> float:
    """Seconds a trapezoidal speed profile needs to travel ``distance_pulses``.

    The firmware's position controller accelerates at ``accel`` up to
    ``speed`` and decelerates to stop on the target; short moves never reach
    the speed limit (a triangular profile).

    Parameters
    ----------
    distance_pulses : float
        Distance to travel, in pulses (the sign is ignored).
    speed, accel : float
        Speed limit (pulses/s) and acceleration (pulses/s²).

    Returns
    -------
    float
        Seconds from rest to rest.

    Examples
    --------
    >>> round(profile_time(100), 3), round(profile_time(300), 3)
    (0.4, 0.693)
    """
    d = abs(require_finite(distance_pulses, "distance_pulses"))
    for name, value in (("speed", speed), ("accel", accel)):
        if not require_finite(value, name) > 0:
            raise SimulationError(f"{name} must be > 0, got {value!r}")
    if d * accel <= speed * speed:
        return 2.0 * math.sqrt(d / accel)
    return d / speed + speed / accel
