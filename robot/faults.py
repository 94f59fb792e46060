"""Faults injected into the simulated Khepera II: stuck wheels and noisy sensors (paper §IV).

Responsibility: describe the faults (fixed spans, random spans, noise bursts)
and say, command by command, which wheels stick and how noisy the sensors
are; :class:`~robot.sim.KheperaSim` applies them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from robot.errors import SimulationError, SimulationTypeError


def _span(start: Any, stop: Any, what: str) -> None:
    for name, value in (("start", start), ("stop", stop)):
        if not isinstance(value, int) or isinstance(value, bool):
            raise SimulationTypeError(f"{what} {name} must be an integer, got {value!r}")
    if not 0 <= start <= stop:
        raise SimulationError(f"{what} needs 0 <= start <= stop, got start={start}, stop={stop}")


__all__ = ["NoiseBurst", "SimFaults", "StuckWheels", "WheelSet"]

WheelSet = Literal["both", "left", "right"]


@dataclass(frozen=True)
class StuckWheels:
    """Wheels stuck for a span of commands (the paper's uneven floor, §IV).

    While stuck, a wheel cannot turn: a position command times out, the
    counters are set to the target as always, but the robot has not moved,
    so the return is perfect.

    Parameters
    ----------
    start, stop : int
        The span of position commands, ``start <= k < stop``, counted from 0
        (one per :meth:`~robot.sim.KheperaSim.move`, or per
        :meth:`~robot.sim.KheperaSim.set_targets`).
    wheels : {"both", "left", "right"}
        Which wheels stick.

    Examples
    --------
    >>> StuckWheels(1400, 1700)
    StuckWheels(start=1400, stop=1700, wheels='both')
    """

    start: int
    stop: int
    wheels: WheelSet = "both"

    def __post_init__(self) -> None:
        _span(self.start, self.stop, "a stuck span")
        if self.wheels not in ("both", "left", "right"):
            raise SimulationError(f"wheels must be 'both', 'left' or 'right', got {self.wheels!r}")


@dataclass(frozen=True)
class NoiseBurst:
    """A span of position commands during which the sensor noise is ``sd``.

    Examples
    --------
    >>> NoiseBurst(100, 200, sd=30.0).sd
    30.0
    """

    start: int
    stop: int
    sd: float

    def __post_init__(self) -> None:
        _span(self.start, self.stop, "a noise burst")
        if not isinstance(self.sd, int | float) or isinstance(self.sd, bool):
            raise SimulationTypeError(f"a noise level must be a number, got {self.sd!r}")
        if not self.sd >= 0:
            raise SimulationError(f"a noise level must be >= 0, got {self.sd!r}")


@dataclass(frozen=True)
class SimFaults:
    """Faults to inject into the simulator: stuck wheels and noisy sensors, on spans or at random.

    (Named ``Faults`` before; the emulator's serial-line faults have that name.)

    Parameters
    ----------
    stuck : tuple of StuckWheels
        Fixed spans of commands with stuck wheels.
    stuck_rate : float
        Probability, at each position command not already in a random span,
        that both wheels stick from then on for a random span (drawn from the
        simulator's seeded generator).
    stuck_length : tuple of int
        ``(shortest, longest)`` random span, in commands.
    noise : tuple of NoiseBurst
        Spans of commands with a different sensor noise level.

    Examples
    --------
    >>> SimFaults(stuck=(StuckWheels(10, 20),)).active_stuck(15)
    (True, True)
    >>> SimFaults().active_stuck(15)
    (False, False)
    """

    stuck: tuple[StuckWheels, ...] = ()
    stuck_rate: float = 0.0
    stuck_length: tuple[int, int] = (100, 300)
    noise: tuple[NoiseBurst, ...] = ()

    def __post_init__(self) -> None:
        for name, items, kind in (
            ("stuck", self.stuck, StuckWheels),
            ("noise", self.noise, NoiseBurst),
        ):
            if not isinstance(items, tuple | list) or not all(isinstance(x, kind) for x in items):
                raise SimulationTypeError(
                    f"{name} must be a tuple of {kind.__name__}, got {items!r}"
                )
        if not isinstance(self.stuck_rate, int | float) or isinstance(self.stuck_rate, bool):
            raise SimulationTypeError(f"stuck_rate must be a number, got {self.stuck_rate!r}")
        if not 0.0 <= self.stuck_rate <= 1.0:
            raise SimulationError(f"stuck_rate must be in [0, 1], got {self.stuck_rate!r}")
        lo, hi = self.stuck_length
        if not 1 <= lo <= hi:
            raise SimulationError(
                f"stuck_length must be (shortest, longest) with 1 <= shortest <= longest, "
                f"got {self.stuck_length!r}"
            )

    def active_stuck(self, command: int) -> tuple[bool, bool]:
        """Which wheels ``(left, right)`` the fixed spans stick at ``command``.

        Examples
        --------
        >>> SimFaults(stuck=(StuckWheels(0, 5, "left"), StuckWheels(3, 4, "right"))).active_stuck(3)
        (True, True)
        """
        left = right = False
        for span in self.stuck:
            if span.start <= command < span.stop:
                left = left or span.wheels != "right"
                right = right or span.wheels != "left"
        return (left, right)

    def noise_sd(self, command: int, default: float) -> float:
        """The sensor noise level at ``command``: the last burst covering it, or ``default``.

        Examples
        --------
        >>> SimFaults(noise=(NoiseBurst(0, 5, 20.0),)).noise_sd(3, 3.0)
        20.0
        """
        sd = default
        for burst in self.noise:
            if burst.start <= command < burst.stop:
                sd = burst.sd
        return sd

    def draw_stuck(
        self, command: int, rng: Any, random_until: int
    ) -> tuple[tuple[bool, bool], int]:
        """Which wheels ``(left, right)`` stick at ``command``, fixed spans and random ones.

        ``random_until`` is the end of the random span in progress (``0``: none);
        a new random span may start, drawn from ``rng``. Returns the wheels and
        the random span's new end.

        Examples
        --------
        >>> import numpy as np
        >>> faults = SimFaults(stuck_rate=1.0, stuck_length=(5, 5))
        >>> faults.draw_stuck(3, np.random.default_rng(0), 0)
        ((True, True), 8)
        """
        left, right = self.active_stuck(command)
        if self.stuck_rate > 0:
            if command >= random_until and rng.random() < self.stuck_rate:
                lo, hi = self.stuck_length
                random_until = command + int(rng.integers(lo, hi + 1))
            if command < random_until:
                left = right = True
        return (left, right), random_until
