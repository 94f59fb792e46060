"""The Khepera II's wheel control, as its firmware runs it: counters, targets, speeds.

Responsibility: the two wheels' counters and the position controller (a
trapezoidal profile with a speed limit and an acceleration, towards a target
counter) or the speed mode; it says what speed each wheel is commanded at
each time step and counts the travel the physics reports. It knows nothing
of walls or sensors.
"""

from __future__ import annotations

import math
import numbers
from typing import Literal

import numpy as np

from lts._validate import require_finite
from robot.constants import PULSE_MM
from robot.errors import SimulationError, SimulationTypeError


def _pair(left: object, right: object, what: str) -> list[float]:
    """Two finite numbers, or a :class:`SimulationError` (a wrong type: also a TypeError)."""
    out = []
    for side, value in (("left", left), ("right", right)):
        if not isinstance(value, numbers.Real) or isinstance(value, bool | np.bool_):
            raise SimulationTypeError(f"the {side} {what} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise SimulationError(f"the {side} {what} must be finite, got {value!r}")
        out.append(float(value))
    return out


def _measured(measured: object) -> tuple[float, float]:
    if not isinstance(measured, tuple | list) or len(measured) != 2:
        raise SimulationTypeError(f"measured must be (left, right) speeds, got {measured!r}")
    left, right = _pair(measured[0], measured[1], "measured speed")
    return (left, right)


__all__ = ["AT_REST_PULSES_S", "TARGET_TOLERANCE_PULSES", "WheelController"]

#: A wheel is on target when its counter is within this many pulses of the
#: target (the simulated controller's tolerance; the serial driver's own,
#: looser one is ``robot.khepera.driver.ON_TARGET_PULSES``) ...
TARGET_TOLERANCE_PULSES = 0.5
#: ... and it turns slower than this (pulses/s): it is at rest.
AT_REST_PULSES_S = 1.0


class WheelController:
    """Both wheels' counters and controller.

    Parameters
    ----------
    speed_limit, accel : float
        The position profile's speed limit (pulses/s) and acceleration (pulses/s²).
    dt : float
        The control period, seconds.

    Examples
    --------
    >>> wheels = WheelController(speed_limit=1000.0, accel=2000.0, dt=0.01)
    >>> wheels.set_targets(100, 100)
    >>> wheels.command((0.0, 0.0))  # from rest: one step of acceleration
    (20.0, 20.0)
    >>> wheels.on_target((0.0, 0.0)), wheels.mode
    (False, 'position')
    """

    def __init__(self, *, speed_limit: float, accel: float, dt: float) -> None:
        for name, value in (("speed_limit", speed_limit), ("accel", accel), ("dt", dt)):
            if not require_finite(value, name) > 0:
                raise SimulationError(f"{name} must be a finite number > 0, got {value!r}")
        self.speed_limit, self.accel, self.dt = speed_limit, accel, dt
        self.count = [0.0, 0.0]
        self.target = [0.0, 0.0]
        self.speed = [0.0, 0.0]
        self.mode: Literal["position", "speed"] = "position"

    def set_targets(self, left: float, right: float) -> None:
        """Position mode, towards absolute target counters."""
        self.mode = "position"
        self.target = _pair(left, right, "target")

    def set_speeds(self, left: float, right: float) -> None:
        """Speed mode, each wheel at a speed in pulses/s."""
        self.mode = "speed"
        self.speed = _pair(left, right, "speed")

    def set_counters(self, left: float, right: float) -> None:
        """Set the counters; in position mode the controller then holds the wheels there."""
        self.count = _pair(left, right, "counter")
        if self.mode == "position":
            self.target = [float(left), float(right)]

    def wheels(self) -> tuple[int, int]:
        """The counters, whole pulses."""
        return (round(self.count[0]), round(self.count[1]))

    def on_target(self, measured: tuple[float, float]) -> bool:
        """Whether a position move is on target with the wheels (at ``measured`` speeds) at rest."""
        sl, sr = _measured(measured)
        if self.mode != "position":
            return False
        tol = TARGET_TOLERANCE_PULSES
        return (
            abs(self.target[0] - self.count[0]) <= tol
            and abs(self.target[1] - self.count[1]) <= tol
            and abs(sl) <= AT_REST_PULSES_S
            and abs(sr) <= AT_REST_PULSES_S
        )

    def command(self, measured: tuple[float, float]) -> tuple[float, float]:
        """The speeds ``(left, right)`` to command for the next step, pulses/s."""
        measured = _measured(measured)
        if self.mode == "position":
            return (self._profile(0, measured[0]), self._profile(1, measured[1]))
        return (self.speed[0], self.speed[1])

    def advance(self, forward_mm: float, turn_mm: float) -> None:
        """Count a step's travel: the body's forward motion and each wheel's share of its turn."""
        forward_mm, turn_mm = _pair(forward_mm, turn_mm, "travel")
        self.count[0] += (forward_mm - turn_mm) / PULSE_MM
        self.count[1] += (forward_mm + turn_mm) / PULSE_MM

    def _profile(self, wheel: int, measured: float) -> float:
        """The position controller of one wheel: the next commanded speed, pulses/s."""
        dt = self.dt
        # Chipmunk moves a body with its current velocity before it solves the
        # constraints, so the counter after this step is already decided: plan
        # from where the wheel will be.
        error = self.target[wheel] - (self.count[wheel] + measured * dt)
        # The profile accelerates from the wheel's measured speed, so a wheel that
        # was blocked starts its next move from rest.
        want = math.copysign(min(self.speed_limit, math.sqrt(2.0 * self.accel * abs(error))), error)
        dv = self.accel * dt
        cmd = min(max(want, measured - dv), measured + dv)
        if abs(error) <= abs(cmd) * dt or abs(error) <= 1e-9:
            cmd = error / dt
        return cmd
