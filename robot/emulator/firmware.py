"""The Khepera II firmware's command interpreter, with fault injection (SPEC §6).

:class:`Firmware` turns the bytes a driver sends into the bytes the robot
would answer. It keeps no robot of its own: it drives a *backend*, any object
with the methods of :class:`FirmwareBackend` — :class:`robot.sim.KheperaSim`
through :class:`SimBackend` — so the emulator cannot drift from the
simulator the experiments run on.

Time. The firmware's motion controller runs in simulated time, which
advances only when the driver polls the motion status (``K``): each poll
stands for ``poll_dt`` simulated seconds, and the backend is stepped by that
much (in its own time steps, stopping early once both wheels are on target,
as the simulator's own ``move`` does). Nothing else moves the robot, so a run
depends on the commands sent and not on how fast the machine is, and the same
seeds give the same run through the emulator as on the simulator directly.
With ``realtime=True`` simulated time follows the wall clock instead, for a
driver that times its moves in seconds as it would on the robot.

Faults. :class:`Faults` injects, from a seeded generator, dropped and
garbled bytes in either direction, delayed replies, and commands this
firmware does not know.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from lts._validate import require_seed
from robot import protocol as kp
from robot.constants import SPEED_UNIT_PULSES_S

if TYPE_CHECKING:
    from robot.sim import KheperaSim

__all__ = ["Faults", "Firmware", "FirmwareBackend", "FirmwareStats", "Reply", "SimBackend"]

logger = logging.getLogger(__name__)

#: The versions the emulator reports to ``B`` (a Khepera II BIOS of the
#: paper's time answers ``b,5.02,5``-like lines; the exact numbers are ours).
BIOS_VERSION = "5.02"
PROTOCOL_VERSION = "5"
#: Longest command line the firmware buffers; a longer one is thrown away
#: and answered with a protocol error (the real firmware's buffer is small too).
MAX_LINE = 64
#: With ``realtime``, at most this much simulated time is caught up at once
#: (a driver silent for minutes must not cost minutes of physics).
MAX_CATCH_UP_S = 5.0
#: The ambient-light reading the emulator reports: the simulator models no
#: light sources, so every sensor reads the same dark level (our choice).
AMBIENT_DARK = 500


@runtime_checkable
class FirmwareBackend(Protocol):
    """What the firmware needs from the robot it runs on.

    Positions are absolute wheel counters in encoder pulses; speeds are in
    pulses per 10 ms, the unit of the ``D`` command.
    """

    def set_targets(self, left: int, right: int) -> None:
        """Move each wheel to an absolute counter value (position mode)."""

    def set_speeds(self, left: int, right: int) -> None:
        """Run the wheels at constant speeds (speed mode); ``(0, 0)`` stops them."""

    def step(self, dt: float) -> None:
        """Advance the robot's time by ``dt`` seconds."""

    def on_target(self) -> bool:
        """Whether both wheels have reached their targets and rest (position mode)."""

    def speeds(self) -> tuple[int, int]:
        """The measured wheel speeds, in pulses per 10 ms."""

    def set_counters(self, left: int, right: int) -> None:
        """Set the wheel counters to absolute values, without moving."""

    def wheels(self) -> tuple[int, int]:
        """The wheel counters."""

    def proximity(self) -> tuple[int, ...]:
        """The eight proximity readings, 0..1023."""

    #: The backend's own time step, in seconds.
    dt: float


@dataclass(frozen=True)
class Faults:
    """Faults the emulator injects, each from the firmware's seeded generator.

    Attributes
    ----------
    drop : float
        Probability that a byte is lost, independently per byte.
    garble : float
        Probability that a byte arrives as another byte (uniformly among the
        255 others), independently per byte.
    to_robot, from_robot : bool
        Which directions ``drop`` and ``garble`` apply to: the commands the
        robot receives, the replies it sends.
    delay : float
        Probability that a reply is held back by ``delay_s`` seconds.
    delay_s : float
        How long a delayed reply is held back (wall-clock seconds).
    unknown : frozenset of str
        Command letters this firmware does not know: it answers them with an
        unknown-command error line, as an older BIOS would.

    Examples
    --------
    >>> Faults(garble=0.01).clean, Faults().clean
    (False, True)
    """

    drop: float = 0.0
    garble: float = 0.0
    to_robot: bool = True
    from_robot: bool = True
    delay: float = 0.0
    delay_s: float = 0.05
    unknown: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        for name in ("drop", "garble", "delay", "delay_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise kp.CommandTypeError(f"fault option {name} must be a number, got {value!r}")
        for name in ("drop", "garble", "delay"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise kp.CommandError(f"fault rate {name} must lie in [0, 1], got {value}")
        if not 0 <= self.delay_s < float("inf"):
            raise kp.CommandError(f"delay_s must be finite and >= 0, got {self.delay_s}")
        object.__setattr__(self, "unknown", frozenset(self.unknown))

    @property
    def clean(self) -> bool:
        """No fault is configured."""
        return not (self.drop or self.garble or self.delay or self.unknown)


@dataclass
class FirmwareStats:
    """Counts of what the firmware received, did and injected.

    Examples
    --------
    >>> FirmwareStats().executed
    {}
    """

    #: Commands executed, by letter.
    executed: dict[str, int] = field(default_factory=dict)
    #: Lines answered with an error line (bad arguments, unknown, too long).
    errors: int = 0
    #: Bytes dropped and garbled, in the commands and in the replies.
    dropped_in: int = 0
    garbled_in: int = 0
    dropped_out: int = 0
    garbled_out: int = 0
    #: Replies held back.
    delayed: int = 0
    #: Simulated seconds the motion controller has run.
    time: float = 0.0


@dataclass(frozen=True)
class Reply:
    """Bytes the firmware sends, and how long (wall-clock seconds) to hold them back.

    Examples
    --------
    >>> Firmware(_Toy(), faults=Faults(delay=1.0, delay_s=0.2)).feed(b"H\\r")
    [Reply(data=b'h,0,0\\r\\n', delay=0.2)]
    """

    data: bytes
    delay: float = 0.0


class Firmware:
    """The firmware's command interpreter over a backend, with fault injection.

    Parameters
    ----------
    backend : FirmwareBackend
        The robot the commands act on (:class:`SimBackend` wraps the simulator).
    faults : Faults, optional
        What to inject; none by default.
    seed : int
        Seed of the generator that draws the faults.
    poll_dt : float, optional
        Simulated seconds one ``K`` poll stands for; the backend's time step
        by default (one physics step per poll, so a timeout counted in polls
        is exactly the simulator's).
    hold_readings : bool
        Keep the proximity readings until the robot moves, so two ``N``
        without motion between them agree (the real firmware samples its
        sensors periodically). ``False`` samples the backend at every ``N``,
        drawing fresh noise each time, exactly as the simulator's own
        ``proximity()`` does.
    realtime : bool
        Let simulated time follow ``clock`` instead: before every command the
        backend runs for the time that passed since the last one, so a
        driver that times its moves by the wall clock (a separate process,
        ``reversibility emulator``) sees a robot moving at its real speed.
        Runs then depend on timing; tests use the default.
    clock : callable
        Seconds, for ``realtime`` (``time.monotonic``; tests pass their own).

    Examples
    --------
    >>> fw = Firmware(_Toy())
    >>> [r.data for r in fw.feed(b"G,5,7\\rH\\r")]
    [b'g\\r\\n', b'h,5,7\\r\\n']
    >>> [r.data for r in fw.feed(b"X\\rD,999,0\\n")]
    [b'z,Unknown command\\r\\n', b'z,Protocol error\\r\\n']
    """

    def __init__(
        self,
        backend: FirmwareBackend,
        *,
        faults: Faults | None = None,
        seed: int = 0,
        poll_dt: float | None = None,
        hold_readings: bool = True,
        realtime: bool = False,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not isinstance(backend, FirmwareBackend):
            raise kp.CommandTypeError(
                f"backend must be a FirmwareBackend, got {type(backend).__name__}"
            )
        if faults is not None and not isinstance(faults, Faults):
            raise kp.CommandTypeError(f"faults must be Faults or None, got {faults!r}")
        self.backend = backend
        self.faults = faults if faults is not None else Faults()
        self.poll_dt = float(poll_dt if poll_dt is not None else backend.dt)
        if not self.poll_dt > 0:
            raise kp.CommandError(f"poll_dt must be positive, got {self.poll_dt}")
        self.hold_readings = hold_readings
        self.realtime = realtime
        self._clock = clock
        self._last = clock()
        self._carry = 0.0
        self.stats = FirmwareStats()
        #: Held while a chunk of input is processed; hold it to read the
        #: backend from another thread while a server runs.
        self.lock = threading.RLock()
        self._rng = np.random.default_rng(require_seed(seed))
        self._line = bytearray()
        self._overflow = False
        self._mode = kp.MODE_POSITION  # as the simulator starts: holding its counters
        self._targets = backend.wheels()
        self._set_speeds = (0, 0)
        self._leds = [0, 0]
        # Proximity readings are sampled once per state of the robot: reading
        # twice without motion returns the same values (as the firmware's
        # periodic sampling does between two samples).
        self._proximity: tuple[int, ...] | None = None

    def close(self) -> None:
        """Close the backend, if it has anything to close."""
        close = getattr(self.backend, "close", None)
        if close is not None:
            close()

    @property
    def leds(self) -> tuple[int, int]:
        """The two LEDs, ``1`` for on.

        Examples
        --------
        >>> fw = Firmware(_Toy())
        >>> _ = fw.feed(b"L,0,1\\r"); fw.leds
        (1, 0)
        """
        return self._leds[0], self._leds[1]

    def feed(self, data: bytes) -> list[Reply]:
        """Take bytes from the line; return the replies to every command they complete.

        Lines end in ``CR`` or ``LF``; empty lines are ignored, so ``CR LF``
        ends one command. Faults apply to the bytes coming in, then to each reply.

        Examples
        --------
        >>> fw = Firmware(_Toy())
        >>> fw.feed(b"G,1"), fw.feed(b",2\\r\\n")
        ([], [Reply(data=b'g\\r\\n', delay=0.0)])
        """
        if not isinstance(data, bytes | bytearray):
            raise kp.CommandTypeError(f"feed takes bytes, got {type(data).__name__}")
        with self.lock:
            data = self._corrupt(data, inbound=True)
            replies = []
            for byte in data:
                if byte in (0x0D, 0x0A):
                    line, overflow = bytes(self._line), self._overflow
                    self._line.clear()
                    self._overflow = False
                    if overflow:
                        self.stats.errors += 1
                        replies.append(self._send(kp.PROTOCOL_ERROR))
                    elif line:
                        replies.append(self._send(self.execute(line)))
                elif len(self._line) < MAX_LINE:
                    self._line.append(byte)
                else:
                    self._overflow = True
            return replies

    def execute(self, line: bytes) -> bytes:
        """The reply to one command line (without terminator), before faults.

        Examples
        --------
        >>> fw = Firmware(_Toy())
        >>> fw.execute(b"H"), fw.execute(b"H,1"), fw.execute(b"?")
        (b'h,0,0\\r\\n', b'z,Protocol error\\r\\n', b'z,Unknown command\\r\\n')
        """
        if not isinstance(line, bytes | bytearray):
            raise kp.CommandTypeError(f"execute takes bytes, got {type(line).__name__}")
        try:
            letter, args = kp.parse_command(line)
        except kp.CommandError as err:
            self.stats.errors += 1
            logger.debug("rejecting %r: %s", line, err)
            return kp.UNKNOWN_COMMAND if str(err).startswith("unknown") else kp.PROTOCOL_ERROR
        if letter in self.faults.unknown:
            self.stats.errors += 1
            return kp.UNKNOWN_COMMAND
        if self.realtime:
            self._advance()
        self.stats.executed[letter] = self.stats.executed.get(letter, 0) + 1
        reply = getattr(self, f"_do_{letter}")(*args)
        return kp.format_reply(letter.lower(), *reply)

    # --- the commands ------------------------------------------------------------------

    def _do_B(self) -> tuple[str, ...]:
        return BIOS_VERSION, PROTOCOL_VERSION

    def _do_C(self, left: int, right: int) -> tuple[int, ...]:
        self.backend.set_targets(left, right)
        self._targets = (left, right)
        self._mode = kp.MODE_POSITION
        return ()

    def _do_D(self, left: int, right: int) -> tuple[int, ...]:
        self.backend.set_speeds(left, right)
        self._set_speeds = (left, right)
        self._mode = kp.MODE_SPEED
        return ()

    def _do_E(self) -> tuple[int, ...]:
        return self.backend.speeds()

    def _do_G(self, left: int, right: int) -> tuple[int, ...]:
        self.backend.set_counters(left, right)
        if self._mode == kp.MODE_POSITION:
            self._targets = (left, right)  # the controller holds the wheels where they are
        return ()

    def _do_H(self) -> tuple[int, ...]:
        return self.backend.wheels()

    def _do_K(self) -> tuple[int, ...]:
        if not self.realtime:
            self._advance()
        return tuple(self.status())

    def status(self) -> kp.MotionStatus:
        """The motion controller's status as ``K`` reports it, without advancing time.

        Examples
        --------
        >>> Firmware(_Toy()).status()
        MotionStatus(left_on_target=1, left_mode=1, left_error=0, right_on_target=1, ...)
        """
        on = self._on_target()
        wheels = self.backend.wheels()
        speeds = self.backend.speeds()
        fields: list[int] = []
        for i in range(2):
            if self._mode == kp.MODE_POSITION:
                error = self._targets[i] - wheels[i]
            else:
                error = self._set_speeds[i] - speeds[i]
            fields += [int(on[i]), self._mode, error]
        return kp.MotionStatus(*fields)

    def _do_L(self, led: int, action: int) -> tuple[int, ...]:
        self._leds[led] = 1 - self._leds[led] if action == 2 else action
        return ()

    def _do_N(self) -> tuple[int, ...]:
        if self._proximity is None or not self.hold_readings:
            self._proximity = tuple(self.backend.proximity())
        return self._proximity

    def _do_O(self) -> tuple[int, ...]:
        return (AMBIENT_DARK,) * 8

    # --- time and faults -----------------------------------------------------------------

    def _on_target(self) -> tuple[bool, bool]:
        if self._mode == kp.MODE_POSITION:
            on = self.backend.on_target()
            return on, on
        # In speed mode a wheel is on target when it is meant to be at rest.
        return self._set_speeds[0] == 0, self._set_speeds[1] == 0

    def _advance(self) -> None:
        """Run the motion controller: one poll's worth of time, or the wall time since last.

        A position move steps until both wheels are on target and no further;
        a stopped robot steps until its wheels are at rest; a robot at rest is
        not stepped (nothing moves it, as on the simulator between two of its moves).
        """
        dt = self.backend.dt
        if self.realtime:
            now = self._clock()
            self._carry += min(now - self._last, MAX_CATCH_UP_S)
            self._last = now
        if self._mode == kp.MODE_POSITION:
            if self.backend.on_target():
                self._carry = 0.0
                return
        elif self._set_speeds == (0, 0) and self.backend.speeds() == (0, 0):
            # Stopped and at rest. A robot told to stop while it turns still
            # runs until its wheels come to rest, so a driver can see the stop work.
            self._carry = 0.0
            return
        if self.realtime:
            n = int(self._carry / dt + 1e-9)
            self._carry -= n * dt
        else:
            n = max(1, round(self.poll_dt / dt))
        for _ in range(n):
            self.backend.step(dt)
            self.stats.time += dt
            self._proximity = None
            if self._mode == kp.MODE_POSITION and self.backend.on_target():
                break

    def _corrupt(self, data: bytes, *, inbound: bool) -> bytes:
        faults = self.faults
        if not data or not (faults.to_robot if inbound else faults.from_robot):
            return data
        if not (faults.drop or faults.garble):
            return data
        buf = np.frombuffer(data, dtype=np.uint8).copy()
        garbled = self._rng.random(buf.size) < faults.garble
        buf[garbled] ^= self._rng.integers(1, 256, size=int(garbled.sum()), dtype=np.uint8)
        kept = self._rng.random(buf.size) >= faults.drop
        n_garbled, n_dropped = int(garbled.sum()), int(buf.size - kept.sum())
        if inbound:
            self.stats.garbled_in += n_garbled
            self.stats.dropped_in += n_dropped
        else:
            self.stats.garbled_out += n_garbled
            self.stats.dropped_out += n_dropped
        return buf[kept].tobytes()

    def _send(self, data: bytes) -> Reply:
        data = self._corrupt(data, inbound=False)
        delay = 0.0
        if self.faults.delay and self._rng.random() < self.faults.delay:
            delay = self.faults.delay_s
            self.stats.delayed += 1
        return Reply(data, delay)


class SimBackend:
    """Adapts :class:`robot.sim.KheperaSim` to :class:`FirmwareBackend`.

    The simulator already has the firmware-level controls; this adapter only
    converts speeds between the simulator's pulses per second and the
    firmware's unit, pulses per 10 ms (:data:`robot.constants.SPEED_UNIT_PULSES_S`).

    Parameters
    ----------
    sim : KheperaSim
        The simulator; the adapter calls only its public methods.

    Examples
    --------
    >>> from robot.sim import KheperaSim
    >>> backend = SimBackend(KheperaSim(noise=0))
    >>> backend.set_speeds(5, 5); backend.step(0.5); backend.speeds()
    (5, 5)
    """

    def __init__(self, sim: KheperaSim) -> None:
        from robot.sim import KheperaSim

        if not isinstance(sim, KheperaSim):
            raise kp.CommandTypeError(f"SimBackend drives a KheperaSim, got {type(sim).__name__}")
        self.sim = sim
        self.dt = sim.dt

    def set_targets(self, left: int, right: int) -> None:
        self.sim.set_targets(left, right)

    def set_speeds(self, left: int, right: int) -> None:
        self.sim.set_speeds(left * SPEED_UNIT_PULSES_S, right * SPEED_UNIT_PULSES_S)

    def step(self, dt: float) -> None:
        self.sim.step(dt)

    def on_target(self) -> bool:
        return bool(self.sim.on_target())

    def speeds(self) -> tuple[int, int]:
        left, right = self.sim.speeds()
        return round(left / SPEED_UNIT_PULSES_S), round(right / SPEED_UNIT_PULSES_S)

    def set_counters(self, left: int, right: int) -> None:
        self.sim.set_counters(left, right)

    def wheels(self) -> tuple[int, int]:
        return self.sim.wheels()

    def proximity(self) -> tuple[int, ...]:
        return self.sim.proximity()

    def close(self) -> None:
        self.sim.close()


class _Toy:
    """A backend without physics, for the doctests: wheels jump to their targets."""

    dt = 0.01

    def __init__(self) -> None:
        self._wheels = [0, 0]
        self._targets = [0, 0]
        self._speeds = [0, 0]

    def set_targets(self, left: int, right: int) -> None:
        self._targets = [left, right]

    def set_speeds(self, left: int, right: int) -> None:
        self._speeds = [left, right]

    def step(self, dt: float) -> None:
        self._wheels = list(self._targets)

    def on_target(self) -> bool:
        return self._wheels == self._targets

    def speeds(self) -> tuple[int, int]:
        return self._speeds[0], self._speeds[1]

    def set_counters(self, left: int, right: int) -> None:
        self._wheels = [left, right]
        self._targets = [left, right]

    def wheels(self) -> tuple[int, int]:
        return self._wheels[0], self._wheels[1]

    def proximity(self) -> tuple[int, ...]:
        return (0,) * 8
