"""The Khepera II over a serial line: :class:`KheperaSerial`, a :class:`~robot.interface.Robot`.

The driver speaks the protocol of :mod:`robot.protocol` through
pyserial's ``serial_for_url``, so a device path (``/dev/ttyUSB0``), a
pseudo-terminal, ``spy://`` (to log the traffic) and ``socket://`` work; the
project's emulator URL ``khepera-sim://`` is opened by the driver itself
(:func:`robot.emulator.open_url`), without registering anything with pyserial.

A wheel command follows the paper's routine (§III): read the counters, set
the targets, poll the motion status until both wheels are on target or a
timeout derived from the distance and the speed profile; on a timeout stop
the motors, set the counters to the targets and report ``stalled=True``.

Nothing unconfirmed is accepted (the defaults, ``confirm=True``). A line that
loses or garbles bytes can turn a reply into another well-formed reply — a
digit lost from ``113`` reads ``13``, a garbled ``D,0,0`` arrives as
``D,8,0`` and is obeyed — so syntax alone cannot be trusted:

* every setting that moves or stops the robot is verified by reading the
  robot's state back: after ``D,0,0`` the status (``K``) and the speeds
  (``E``) until both wheels rest at set speed zero, sending the stop again if
  the robot holds another speed; after ``G`` the counters (``H``) until they
  read as set; early in a move, the target the robot holds (the counters
  plus the status's position errors), sending the target again if it was
  corrupted on its way; a move ends only when the status says on target
  *and* the counters equal the target less the status's position error —
  two replies in different digits that a corruption cannot make agree;
* a reading with no value to check it against is accepted by consensus of
  several replies, field by field: a field's value needs more agreeing
  replies than disagreeing ones, by a margin that grows with the corruption
  the line has shown lately, and the longest value seen for the field
  (bytes are lost, never added, so a value shorter than another seen has
  lost a digit or its minus sign);
* a reading that equals what the driver knows the robot must hold (the
  counters just set or just moved to) is accepted from one reply: no
  corruption of another value can produce exactly it.

Failures. Every read and every write has a timeout, every retry loop a bound;
what is not mended within them raises :class:`~robot.errors.ProtocolError`:
:class:`~robot.errors.ProtocolTimeout` for a reply that did not come or a
write the peer did not take, :class:`~robot.errors.LinkError` (at once, not
retried) for a line that failed, with pyserial's or the operating system's
exception chained, :class:`~robot.errors.PortError` for a port that does not
open. After a failed exchange the driver resynchronises — it sends ``",\\r"``,
which makes the firmware reject whatever partial command it holds rather than
complete it, and flushes its input — and then repeats the command only if
that is safe (:meth:`~robot.protocol.CommandSpec.safe_to_repeat`).
"""

from __future__ import annotations

import functools
import logging
import math
import time
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Concatenate, Literal, ParamSpec, TypeVar

import serial

from robot import protocol as kp

# The stall timeout is the simulator's (robot.constants holds it for both), so
# a run means the same on both.
from robot.constants import (
    POSITION_ACCEL_PULSES_S2,
    SPEED_LIMIT_PULSES_S,
    TIMEOUT_FACTOR,
    TIMEOUT_MARGIN_S,
    profile_time,
)
from robot.errors import CommandRejected, LinkError, PortError, ProtocolError, ProtocolTimeout
from robot.interface import MoveResult, Robot

try:  # pyserial's POSIX port lets termios.error (not an OSError) out of a flush on a dead line
    from termios import error as _TermiosError
except ImportError:  # pragma: no cover - not POSIX

    class _TermiosError(Exception):  # type: ignore[no-redef]
        """Stands in for termios.error where there is no termios."""


__all__ = [
    "MAX_VOTES",
    "POLL_PERIOD_S",
    "READ_RISK",
    "RESYNC",
    "STOP_TIMEOUT_S",
    "TIMEOUT_FACTOR",
    "TIMEOUT_MARGIN_S",
    "KheperaSerial",
    "LinkStats",
    "open_robot",
]

logger = logging.getLogger(__name__)

#: Robot time one status poll stands for with ``timing="polls"``: the
#: firmware's 10 ms control period, which is also the simulator's time step.
POLL_PERIOD_S = 0.01
#: Sent to resynchronise: the comma makes any partial command the firmware
#: holds malformed, so it is rejected (one ``z`` line) instead of completed.
RESYNC = b",\r"
#: Counters within this many pulses of the targets count as on target when
#: the driver checks a status reply that says so.
ON_TARGET_PULSES = 5
#: Robot seconds the wheels may take to come to rest after a stop before
#: :meth:`KheperaSerial.stop` gives up.
STOP_TIMEOUT_S = 2.0
#: Status polls early in a move that also read the counters, to check the
#: target the robot holds (a corrupted ``C`` is corrected before it goes far).
VERIFY_POLLS = 5
#: Consecutive status-and-speed readings at rest that confirm a stop.
STILL_READINGS = 2
#: The chance of accepting a wrong reading the consensus aims below, per read.
READ_RISK = 1e-6
#: Most agreeing replies a field needs, however bad the line.
MAX_VOTES = 6
#: Exchanges the line-quality estimate looks back over.
QUALITY_WINDOW = 256
#: How many corrupted bytes one failed exchange may stand for: corruption
#: that leaves a well-formed reply (a lost digit) is not seen as a failure,
#: so the failures seen undercount the corrupted bytes (by about this much
#: for the proximity reply, where most bytes are digits).
HIDDEN_FACTOR = 3.0
#: Longest reply line accepted before its terminator; longer is noise.
MAX_REPLY = 256

T = TypeVar("T")
P = ParamSpec("P")
Timing = Literal["wall", "polls"]
Value = tuple[int, ...] | tuple[str, ...]


def _public(
    method: Callable[Concatenate[KheperaSerial, P], T],
) -> Callable[Concatenate[KheperaSerial, P], T]:
    """Count a public command that raises, once however deep its inner commands."""

    @functools.wraps(method)
    def call(self: KheperaSerial, *args: P.args, **kwargs: P.kwargs) -> T:
        self._depth += 1
        try:
            return method(self, *args, **kwargs)
        except ProtocolError:
            if self._depth == 1:
                self.stats.raised += 1
            raise
        finally:
            self._depth -= 1

    return call


@dataclass
class LinkStats:
    """What the driver did on the line, for logs and tests.

    Examples
    --------
    >>> LinkStats().exchanges
    0
    """

    #: Commands asked for (one per call, however many exchanges it took).
    commands: int = 0
    #: Command/reply exchanges, retries and confirmations included.
    exchanges: int = 0
    #: Exchanges that failed, by kind: ``"timeout"`` or ``"malformed"``.
    failures: dict[str, int] = field(default_factory=dict)
    #: Exchanges repeated after a failed one.
    retries: int = 0
    #: Resynchronisations after a failure.
    resyncs: int = 0
    #: Replies to a confirmed read that disagreed with an earlier one.
    disagreements: int = 0
    #: Status replies saying "on target" that the counters contradicted.
    false_targets: int = 0
    #: Stop commands sent again because the robot did not read back as stopped.
    stop_resends: int = 0
    #: ``G`` commands sent again because the counters did not read back as set.
    counter_resends: int = 0
    #: ``C`` commands sent again because the robot held another target.
    target_resends: int = 0
    #: Calls of the driver's commands that raised after all allowed attempts.
    raised: int = 0


class KheperaSerial(Robot):
    """A Khepera II on a serial port or pyserial URL.

    Parameters
    ----------
    port_or_url : str
        A device (``/dev/ttyUSB0``, ``COM3``, a pseudo-terminal) or a URL
        that ``serial.serial_for_url`` accepts (``spy://``, ``socket://``),
        or the emulator's ``khepera-sim://``.
    baudrate : int
        Line speed; the Khepera II's default is 9600. Framing is 8N2.
    timeout : float
        Seconds a reply may take to complete (at most twice this when bytes
        trickle in), and a write to be taken; the same bound applies to the
        resynchronisation.
    retries : int
        Further attempts, in a row, after a failed exchange of a command that
        is safe to repeat.
    confirm : bool or int
        ``True`` (the default): accept nothing unconfirmed, as the module
        documentation describes; a reading needs at least two agreeing
        replies, more on a line that has shown corruption. An integer ``n >=
        2``: at least ``n``. ``False`` (or ``1``): accept a reading from one
        strictly parsed reply — for a line known to be clean; corrupted digits
        then slip through. Settings that move or stop the robot are verified
        whatever ``confirm`` says. Readings that change between reads (a
        robot set moving with :meth:`set_targets` or :meth:`set_speeds`,
        fresh sensor noise) cannot be confirmed by repetition: while the
        driver has set the robot moving they are single samples, otherwise
        they raise after the retries.
    timing : {"wall", "polls"}
        How a wheel command's timeout is measured: ``"wall"`` in seconds of
        real time (a real robot); ``"polls"`` in status polls, each standing
        for ``poll_period`` seconds of robot time (the emulator, whose
        simulation advances by that much per poll, so runs are deterministic).
    poll_period : float
        Robot seconds per status poll with ``timing="polls"``.
    command_timeout : callable, optional
        ``(m1, m2) -> seconds`` a relative move may take before it counts as
        a stall; default ``TIMEOUT_FACTOR * profile_time + TIMEOUT_MARGIN_S``
        with the firmware's default speed limit and acceleration.
    check_version : bool
        Ask for the versions (``B``) on opening, which checks the line.
    serial_options
        Passed on to ``serial.serial_for_url``.

    Raises
    ------
    PortError
        When the port does not open (no such device, an unknown URL scheme,
        a bad URL option).
    ProtocolError
        When ``check_version`` finds no robot answering.
    CommandError
        For a bad option (:class:`~robot.protocol.CommandTypeError`,
        also a ``TypeError``, for one of the wrong type).

    Examples
    --------
    >>> with KheperaSerial("khepera-sim://?arena=I&seed=0", timing="polls") as kh:
    ...     kh.version, kh.move(300, 300).stalled, kh.wheels()
    (('5.02', '5'), False, (300, 300))
    """

    def __init__(
        self,
        port_or_url: str,
        *,
        baudrate: int = kp.BAUDRATE,
        timeout: float = 0.5,
        retries: int = 5,
        confirm: bool | int = True,
        timing: Timing = "wall",
        poll_period: float = POLL_PERIOD_S,
        command_timeout: Callable[[int, int], float] | None = None,
        check_version: bool = True,
        **serial_options: Any,
    ) -> None:
        if not isinstance(port_or_url, str):
            raise kp.CommandTypeError(
                f"port_or_url must be a device path or URL string, got {port_or_url!r}"
            )
        if timing not in ("wall", "polls"):
            raise kp.CommandError(f"timing must be 'wall' or 'polls', got {timing!r}")
        self.timeout = _positive_seconds("timeout", timeout)
        self.poll_period = _positive_seconds("poll_period", poll_period)
        if isinstance(retries, bool) or not isinstance(retries, int):
            raise kp.CommandTypeError(f"retries must be a non-negative integer, got {retries!r}")
        if not 0 <= retries <= 100:
            raise kp.CommandError(f"retries must lie in 0..100, got {retries}")
        self.retries = retries
        if isinstance(confirm, bool):
            confirm = 2 if confirm else 1
        elif not isinstance(confirm, int):
            raise kp.CommandTypeError(
                f"confirm must be a bool or a positive integer, got {confirm!r}"
            )
        if not 1 <= confirm <= MAX_VOTES:
            raise kp.CommandError(f"confirm must lie in 1..{MAX_VOTES}, got {confirm}")
        #: Agreeing replies a reading needs at least (1: no confirmation).
        self.agree = confirm
        self.confirm = confirm > 1
        if isinstance(baudrate, bool) or not isinstance(baudrate, int):
            raise kp.CommandTypeError(f"baudrate must be an integer, got {baudrate!r}")
        if baudrate <= 0:
            raise kp.CommandError(f"baudrate must be positive, got {baudrate}")
        if command_timeout is not None and not callable(command_timeout):
            raise kp.CommandTypeError(
                f"command_timeout must be a callable (m1, m2) -> seconds, got {command_timeout!r}"
            )
        self.timing: Timing = timing
        self._command_timeout = command_timeout or _default_command_timeout
        self.stats = LinkStats()
        self._depth = 0
        self._buffer = bytearray()
        # (bytes on the line, failed) of the last exchanges: the line's quality.
        self._quality: deque[tuple[int, bool]] = deque(maxlen=QUALITY_WINDOW)
        # The counters the robot must hold, when the driver knows them exactly.
        self._expected: tuple[int, int] | None = None
        # Set moving by set_targets or set_speeds: readings are samples.
        self._moving = False
        self.port = _open_port(
            port_or_url,
            baudrate=baudrate,
            bytesize=serial.EIGHTBITS,
            parity=serial.PARITY_NONE,
            stopbits=serial.STOPBITS_TWO,
            timeout=self.timeout,
            write_timeout=self.timeout,
            **serial_options,
        )
        self.version: tuple[str, str] | None = None
        try:
            if check_version:
                self.version = self.bios()
                logger.info("Khepera on %s: BIOS %s, protocol %s", port_or_url, *self.version)
        except BaseException:
            self.port.close()
            raise

    # --- the commands of SPEC §6 ----------------------------------------------------------

    @_public
    def bios(self) -> tuple[str, str]:
        """The BIOS and protocol versions (``B``).

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.bios()
        ('5.02', '5')
        """
        self.stats.commands += 1
        value = self._read("B", kp.parse_version_reply)
        return str(value[0]), str(value[1])

    @_public
    def set_targets(self, left: int, right: int) -> None:
        """Move the wheels to absolute counter values (``C``): one exchange, never repeated.

        The low-level command: :meth:`move` verifies where the robot comes to
        rest; this does not (while the robot moves its target cannot be read
        back exactly). Readings taken while it moves are single samples.

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://", timing="polls") as kh:
        ...     kh.set_targets(50, 50)
        ...     kh.status().left_mode == kp.MODE_POSITION
        True
        """
        data = kp.encode_command("C", left, right)
        self.stats.commands += 1
        self._expected = None
        self._moving = True
        self._one("C", data, _parser("C"), repeat=False)

    @_public
    def set_speeds(self, left: int, right: int) -> None:
        """Run the wheels at speeds in pulses per 10 ms (``D``); ``(0, 0)`` is :meth:`stop`.

        A non-zero speed is one exchange, never repeated, and not verified
        (the speeds read back only once the wheels are up to speed, if ever);
        readings taken while the robot moves are single samples.

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.set_speeds(4, 4)
        ...     for _ in range(20):
        ...         _ = kh.status()  # each poll runs the emulator for 10 ms
        ...     kh.speeds()
        (4, 4)
        """
        data = kp.encode_command("D", left, right)
        if (left, right) == (0, 0):
            self.stop()
            return
        self.stats.commands += 1
        self._expected = None
        self._moving = True
        self._one("D", data, _parser("D"), repeat=False)

    @_public
    def stop(self) -> None:
        """Stop both wheels (``D,0,0``) and return only once the robot reads back at rest.

        After the stop the driver reads the status (``K``) and the speeds
        (``E``): both wheels must be in speed mode with a set speed of zero
        (the status's speed error plus the measured speed) and a measured
        speed of zero, twice in a row. A robot that holds another set speed
        (the stop arrived corrupted, ``D,8,0``) is sent the stop again.

        Raises
        ------
        ProtocolError
            When the robot does not read back at rest within
            :data:`STOP_TIMEOUT_S` of robot time or ``retries + 1`` stop
            commands.

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.set_speeds(9, -9)
        ...     _ = [kh.status() for _ in range(10)]
        ...     kh.stop()
        ...     kh.speeds(), kh.status().left_mode == kp.MODE_SPEED
        ((0, 0), True)
        """
        self.stats.commands += 1
        self._expected = None
        self._moving = False
        stop = kp.encode_command("D", 0, 0)
        limit = _PollBudget(self, STOP_TIMEOUT_S)
        sends = 0
        send = True
        still = 0
        suspect: tuple[object, ...] | None = None
        while True:
            if send:
                if sends > self.retries:
                    self._give_up(f"the robot did not read back as stopped after {sends} stops")
                if sends:
                    self.stats.stop_resends += 1
                # D,0,0 is safe to repeat: it can only leave the robot stopped.
                self._one("D", stop, _parser("D"), repeat=True)
                sends += 1
                send, still, suspect = False, 0, None
            if limit.spent():
                self._give_up(f"the wheels did not come to rest within {STOP_TIMEOUT_S} s")
            status = kp.MotionStatus(*self._sample("K"))
            speeds = self._sample("E")
            modes = (status.left_mode, status.right_mode)
            errors = (status.left_error, status.right_error)
            held = tuple(e + v for e, v in zip(errors, speeds, strict=True))  # the set speeds
            if modes != (kp.MODE_SPEED, kp.MODE_SPEED) or held != (0, 0):
                # Another mode or set speed; twice the same from two pairs of
                # replies is the robot's, not the line's: stop it again.
                seen = (modes, held)
                send = seen == suspect
                suspect, still = seen, 0
                continue
            suspect = None
            if tuple(speeds) == (0, 0):
                still += 1
                if still >= STILL_READINGS:
                    return
            else:
                still = 0

    @_public
    def speeds(self) -> tuple[int, int]:
        """The wheel speeds in pulses per 10 ms (``E``).

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.speeds()
        (0, 0)
        """
        self.stats.commands += 1
        left, right = self._read("E")
        return int(left), int(right)

    @_public
    def set_counters(self, left: int, right: int) -> None:
        """Set the wheel counters to absolute values (``G``), verified by reading them back.

        ``G`` is safe to repeat (it sets absolute values and moves nothing):
        it is sent again, up to ``retries`` times, while the counters (``H``)
        do not read back as set — a corrupted command may have set others.

        Raises
        ------
        ProtocolError
            When the counters never read back as set.

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.set_counters(-20, 35)
        ...     kh.wheels()
        (-20, 35)
        """
        data = kp.encode_command("G", left, right)
        self.stats.commands += 1
        want = (left, right)
        self._expected = None
        for attempt in range(self.retries + 1):
            if attempt:
                self.stats.counter_resends += 1
            self._one("G", data, _parser("G"), repeat=True)
            try:
                got = self._read("H", expect=want)
            except LinkError:
                raise
            except ProtocolError as err:  # the counters did not read back at all: send G again
                logger.info("counters did not read back after %r: %s", data, err)
                continue
            if got == want:
                self._expected = want
                return
            logger.info("counters read back as %s, not %s (attempt %d)", got, want, attempt + 1)
        self._give_up(f"the counters never read back as {want} after {self.retries + 1} G commands")

    @_public
    def wheels(self) -> tuple[int, int]:
        """The wheel counters ``(w1, w2)`` (``H``).

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.wheels()
        (0, 0)
        """
        self.stats.commands += 1
        left, right = self._read("H", expect=self._expected)
        return int(left), int(right)

    @_public
    def status(self) -> kp.MotionStatus:
        """The motion controller's status (``K``).

        Confirmed like the other readings at rest; while the driver has set
        the robot moving (:meth:`set_targets`, :meth:`set_speeds`) every poll
        is a new state, so it is a single sample. The polls inside
        :meth:`move` and :meth:`stop` are checked against ``H`` and ``E``.

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.status()
        MotionStatus(left_on_target=1, left_mode=1, left_error=0, right_on_target=1, ...)
        """
        self.stats.commands += 1
        return kp.MotionStatus(*(int(v) for v in self._read("K")))

    @_public
    def set_led(self, led: int, action: int) -> None:
        """Switch LED ``led`` (0 or 1) off (0), on (1) or over (2) (``L``).

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.set_led(1, 1)
        ...     kh.port.firmware.leds
        (0, 1)
        """
        data = kp.encode_command("L", led, action)
        self.stats.commands += 1
        self._one("L", data, _parser("L"), repeat=kp.COMMANDS["L"].safe_to_repeat((led, action)))

    @_public
    def proximity(self) -> tuple[int, ...]:
        """The eight proximity readings, 0–1023, higher is closer (``N``).

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://?arena=II&noise=0") as kh:
        ...     values = kh.proximity()
        ...     len(values), values == kh.port.firmware.backend.sim.proximity()
        (8, True)
        """
        self.stats.commands += 1
        return tuple(int(v) for v in self._read("N"))

    @_public
    def ambient(self) -> tuple[int, ...]:
        """The eight ambient light readings (``O``).

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     kh.ambient()
        (500, 500, 500, 500, 500, 500, 500, 500)
        """
        self.stats.commands += 1
        return tuple(int(v) for v in self._read("O"))

    # --- the Robot interface ---------------------------------------------------------------

    def command_timeout(self, m1: int, m2: int) -> float:
        """Robot seconds a relative move ``(m1, m2)`` may take before it is a stall.

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://") as kh:
        ...     round(kh.command_timeout(300, 300), 3), round(kh.command_timeout(100, -100), 3)
        (1.139, 0.7)
        """
        seconds = self._command_timeout(m1, m2)
        if not isinstance(seconds, int | float) or not math.isfinite(seconds) or seconds < 0:
            raise kp.CommandError(
                f"command_timeout({m1}, {m2}) must be seconds >= 0, got {seconds!r}"
            )
        return float(seconds)

    @_public
    def move(self, m1: int, m2: int) -> MoveResult:
        """Move the wheels by ``(m1, m2)`` pulses; on a timeout, report a stall (paper §III).

        The move ends when a status poll says both wheels are on target and
        the counters read the target less the status's position errors; on
        the timeout the motors are stopped (verified, :meth:`stop`) and the
        counters set to the target (verified, :meth:`set_counters`).

        Raises
        ------
        ProtocolError
            When an exchange fails beyond what a safe retry can mend, or the
            robot comes to rest at a target other than the one sent (the
            target command was corrupted). Once the target command has been
            sent, the driver first tries to stop the motors, since the robot
            may be moving; the target command is not sent again.
        CommandError
            For displacements that are not integers or would take a counter
            out of its 32-bit range.

        Examples
        --------
        In arena II a wall stops the robot on its second long step:

        >>> with KheperaSerial("khepera-sim://?arena=II", timing="polls") as kh:
        ...     [kh.move(300, 300) for _ in range(2)][-1]
        MoveResult(stalled=True, wheels=(600, 600), duration=1.14..., contact=False, ...)
        """
        for name, m in (("m1", m1), ("m2", m2)):
            if isinstance(m, bool) or not isinstance(m, int):
                raise kp.CommandTypeError(f"{name} must be an integer number of pulses, got {m!r}")
        start = time.monotonic()
        self._moving = False
        left, right = self.wheels()
        target = (left + m1, right + m2)
        data = kp.encode_command("C", *target)  # refuses a target out of range before moving
        limit = self.command_timeout(m1, m2)
        self.stats.commands += 1
        self._expected = None
        try:
            self._one("C", data, _parser("C"), repeat=False)
            reached, wheels, polls, last = self._wait_on_target(target, limit, start)
        except ProtocolError:
            self._stop_after_failure()  # giving up, leave the robot stopped
            raise
        if not reached:
            logger.info("move %s timed out after %d polls: a stall", (m1, m2), polls)
            try:
                self._check_target(target, last)
            except ProtocolError:
                self._stop_after_failure()
                raise
            self.stop()
            self.set_counters(*target)
            wheels = target
        self._expected = wheels
        # Robot time: what the polls stood for, or what the wall clock saw.
        duration = polls * self.poll_period if self.timing == "polls" else time.monotonic() - start
        return MoveResult(stalled=not reached, wheels=wheels, duration=duration)

    @_public
    def reset_counters(self) -> None:
        """Set both wheel counters to zero (SPEC §5.3), verified.

        Examples
        --------
        >>> with KheperaSerial("khepera-sim://", timing="polls") as kh:
        ...     _ = kh.move(100, -100)
        ...     kh.reset_counters()
        ...     kh.wheels()
        (0, 0)
        """
        self.set_counters(0, 0)

    def close(self) -> None:
        """Close the port."""
        try:
            self.port.close()
        except (serial.SerialException, OSError, _TermiosError) as err:
            raise LinkError(f"closing the port failed: {err}") from err

    def __enter__(self) -> KheperaSerial:
        return self

    # --- motion ---------------------------------------------------------------------------

    def _wait_on_target(
        self, target: tuple[int, int], limit: float, start: float
    ) -> tuple[bool, tuple[int, int], int, kp.MotionStatus | None]:
        """Poll ``K`` until on target, confirmed by ``H``, or the timeout; and the last status.

        On target the counters must equal the target less the status's
        position errors; a corrupted reply cannot make the two agree. Two
        pairs of replies agreeing on another target mean the robot holds
        one: the target command was corrupted on its way. Early in the move
        (the first :data:`VERIFY_POLLS` polls) that sends the target again;
        at rest it raises.
        """
        polls_only = self.timing == "polls"
        budget = math.ceil(limit / self.poll_period - 1e-9)
        deadline = start + limit
        polls = 0
        elsewhere: tuple[int, int] | None = None
        status: kp.MotionStatus | None = None
        checks, resends = VERIFY_POLLS, 0
        aimed: tuple[int, int] | None = None
        while polls < budget if polls_only else time.monotonic() < deadline:
            polls += 1
            status = kp.MotionStatus(*self._sample("K"))
            errors = (status.left_error, status.right_error)
            if checks and (status.left_mode, status.right_mode) == (kp.MODE_POSITION,) * 2:
                # Early in the move: the target the robot holds is its counters
                # plus the position errors (H steps nothing, so the pair is one state).
                left, right = self._sample("H")
                aim = (int(left) + errors[0], int(right) + errors[1])
                if aim == target:
                    checks = 0
                elif aim == aimed:
                    # Two pairs agree on another target: the C arrived corrupted
                    # and was obeyed. Sending the right absolute target corrects
                    # the course; it is not a blind repeat of a failed exchange.
                    if resends >= self.retries:
                        self._give_up(
                            f"the robot holds the target {aim}, not {target}, after "
                            f"{resends + 1} target commands"
                        )
                    resends += 1
                    self.stats.target_resends += 1
                    logger.info("the robot holds the target %s, not %s: sent again", aim, target)
                    self._one("C", kp.encode_command("C", *target), _parser("C"), repeat=False)
                    checks, aimed = VERIFY_POLLS, None
                    continue
                else:
                    aimed = aim
                    checks -= 1
            if not (
                status.on_target
                and (status.left_mode, status.right_mode) == (kp.MODE_POSITION, kp.MODE_POSITION)
                and all(abs(e) <= ON_TARGET_PULSES for e in errors)
            ):
                continue
            left, right = self._sample("H")
            wheels = (int(left), int(right))
            if wheels == (target[0] - errors[0], target[1] - errors[1]):
                return True, wheels, polls, status
            held = (wheels[0] + errors[0], wheels[1] + errors[1])
            if held == elsewhere:
                self._give_up(
                    f"the robot came to rest at {wheels}, holding the target {held}, not "
                    f"{target}: the target command was corrupted on the line"
                )
            # A corrupted reply, or the robot holds another target: look again.
            elsewhere = held
            self.stats.false_targets += 1
            logger.info("on target per the status, but counters %s for target %s", wheels, target)
        return False, target, polls, status

    def _check_target(self, target: tuple[int, int], status: kp.MotionStatus | None) -> None:
        """Raise if the robot holds a target other than ``target`` (a corrupted ``C``).

        The status's position errors plus the counters are the target the
        robot holds. A stalled robot does not move between the two replies,
        so they agree with the target sent, unless ``C`` arrived corrupted —
        and then two pairs of replies agree on the other target. Pairs that
        agree on nothing (a robot still moving) cannot tell; the stall stands.
        The first pair takes the last poll's ``status``: a further poll would
        run the robot on (the emulator steps its simulation at each).
        """
        seen: set[tuple[int, int]] = set()
        for _ in range(3):
            if status is None:
                status = kp.MotionStatus(*self._sample("K"))
            left, right = self._sample("H")
            modes, errors = (
                (status.left_mode, status.right_mode),
                (status.left_error, status.right_error),
            )
            status = None
            if modes != (kp.MODE_POSITION, kp.MODE_POSITION):
                continue
            held = (int(left) + errors[0], int(right) + errors[1])
            if held == target:
                return
            if held in seen:
                self._give_up(
                    f"the robot holds the target {held}, not {target}: "
                    "the target command was corrupted on the line"
                )
            seen.add(held)

    def _stop_after_failure(self) -> None:
        try:
            self.stop()
        except ProtocolError as err:
            logger.error("could not stop the motors after a failed command: %s", err)

    # --- readings -------------------------------------------------------------------------

    def _read(
        self,
        letter: str,
        parse: Callable[[bytes], Value] | None = None,
        *,
        expect: tuple[int, ...] | None = None,
    ) -> Value:
        """A confirmed reading (reads only): by ``expect`` or by consensus, field by field."""
        parse = parse or _parser(letter)
        data = kp.encode_command(letter)
        if self._moving or self.agree == 1:
            return self._one(letter, data, parse, repeat=True)
        votes: list[Counter[Any]] | None = None
        longest: list[int] = []
        exchanges = failed = 0
        while True:
            need = self._votes_needed(letter)
            if exchanges >= 2 * need + 2 * self.retries:
                self._give_up(
                    f"fewer than {need} of {exchanges} replies to {letter!r} agreed field by "
                    f"field: {[dict(v) for v in votes or []]}"
                )
            exchanges += 1
            value = self._attempt(data, parse, repeat=True, failed=failed)
            if isinstance(value, ProtocolError):
                failed += 1
                if failed > self.retries:
                    logger.warning("giving up on %r after %d failed exchanges", data, failed)
                    raise value
                continue
            failed = 0
            if expect is not None and value == expect and votes is None:
                # What the robot must hold, in the first good reply: a corruption
                # of another value yields exactly it only by a specific garble
                # (chance about q/255). Once a reply has said otherwise, the
                # expected value is one vote among the others.
                return value
            if votes is None:
                votes = [Counter() for _ in value]
                longest = [0] * len(value)
            accepted = []
            disagree = False
            for i, v in enumerate(value):
                disagree |= bool(votes[i]) and v not in votes[i]
                votes[i][v] += 1
                longest[i] = max(longest[i], len(str(v)))
                # Bytes are lost, never added: only the longest values are candidates.
                rivals = [(n, w) for w, n in votes[i].items() if len(str(w)) == longest[i]]
                best_n, best = max(rivals, key=lambda r: r[0])
                others = sum(votes[i].values()) - best_n
                if best_n - (sum(n for n, _ in rivals) - best_n) >= need and others < best_n:
                    accepted.append(best)
            if disagree:
                self.stats.disagreements += 1
                self._quality.append((0, True))  # evidence of corruption, or of a changing value
            if len(accepted) == len(value):
                return tuple(accepted)

    def _votes_needed(self, letter: str) -> int:
        """Agreeing replies per field, from the corruption the line has shown lately.

        With a per-byte corruption ``q``, a reply that hides a lost digit has
        a chance of about ``2 q`` per field (a digit in a run of two); ``k``
        such replies agreeing before the right one is seen once has about
        ``(2 q) ** k``: ``k`` is the least that keeps the chance for all
        fields below :data:`READ_RISK`.
        """
        failures = sum(1 for _, bad in self._quality if bad)
        if not failures:
            return self.agree
        sent = sum(n for n, _ in self._quality) or 1
        q = min(0.25, HIDDEN_FACTOR * failures / sent)
        fields = len(kp.COMMANDS[letter].fields or ((0, 0),) * 2)
        k = math.ceil(math.log(READ_RISK / fields) / math.log(2 * q))
        return max(self.agree, min(MAX_VOTES, k))

    def _sample(self, letter: str) -> tuple[int, ...]:
        """One strictly parsed reply to a read, retried after failed exchanges only."""
        return self._one(letter, kp.encode_command(letter), _parser(letter), repeat=True)

    # --- the line -------------------------------------------------------------------------

    def _one(self, letter: str, data: bytes, parse: Callable[[bytes], T], *, repeat: bool) -> T:
        """One good reply to ``data``; after a failed exchange, retried only if ``repeat``."""
        failed = 0
        while True:
            value = self._attempt(data, parse, repeat=repeat, failed=failed)
            if not isinstance(value, ProtocolError):
                return value
            failed += 1
            # A rejected command was not obeyed: sending it again is sending it once.
            if not (repeat or isinstance(value, CommandRejected)) or failed > self.retries:
                logger.warning("giving up on %r after %d failed exchanges", data, failed)
                raise value

    def _attempt(
        self, data: bytes, parse: Callable[[bytes], T], *, repeat: bool, failed: int
    ) -> T | ProtocolError:
        """One exchange: the parsed reply, or the error (after resynchronising)."""
        if failed:
            self.stats.retries += 1
        try:
            raw = self._exchange(data)
            value = parse(raw)
        except LinkError:
            raise  # a broken line: retrying does not mend it
        except ProtocolError as err:
            kind = "timeout" if isinstance(err, ProtocolTimeout) else "malformed"
            self.stats.failures[kind] = self.stats.failures.get(kind, 0) + 1
            self._quality.append((len(data) + len(err.received), True))
            # Routine on a noisy line; what a retry cannot mend is a warning later.
            logger.info("%r failed (attempt %d): %s", data, failed + 1, err)
            self._resync()
            return err
        self._quality.append((len(data) + len(raw), False))
        return value

    def _give_up(self, message: str) -> None:
        logger.warning("%s", message)
        raise ProtocolError(message)

    def _exchange(self, data: bytes) -> bytes:
        if self._buffer or self._io("checking the input", lambda: self.port.in_waiting):
            logger.debug("discarding stale input %r", bytes(self._buffer))
            self._buffer.clear()
            self._io("flushing the input", self.port.reset_input_buffer)
        self.stats.exchanges += 1
        self._io(f"sending {data!r}", lambda: self.port.write(data))
        return self._read_line(data)

    def _read_line(self, sent: bytes) -> bytes:
        """One line up to ``CR LF``, within the timeout (twice it when bytes trickle in)."""
        deadline = time.monotonic() + self.timeout
        buf = self._buffer
        while True:
            end = buf.find(kp.EOL)
            if end >= 0:
                line = bytes(buf[: end + len(kp.EOL)])
                del buf[: end + len(kp.EOL)]
                return line
            if len(buf) > MAX_REPLY:
                received = bytes(buf)
                buf.clear()
                raise ProtocolError(f"a reply to {sent!r} longer than {MAX_REPLY} bytes",
                                    received=received)  # fmt: skip
            chunk = self._io(
                f"reading the reply to {sent!r}",
                lambda: self.port.read(max(1, self.port.in_waiting)),
            )
            if not chunk or time.monotonic() > deadline:
                buf += chunk
                received = bytes(buf)
                buf.clear()
                raise ProtocolTimeout(
                    f"no complete reply to {sent!r} within {self.timeout} s", received=received
                )
            buf += chunk

    def _io(self, what: str, call: Callable[[], T]) -> T:
        """``call()`` on the port, its failures as the project's errors, the cause chained."""
        try:
            return call()
        except serial.SerialTimeoutException as err:
            raise ProtocolTimeout(
                f"the robot did not take the bytes within {self.timeout} s {what}: "
                "the peer stopped reading"
            ) from err
        except (serial.SerialException, OSError, _TermiosError) as err:
            raise LinkError(f"the serial line failed {what}: {err}") from err

    def _resync(self) -> None:
        """Make the firmware drop any partial command, and drop what is in flight."""
        self.stats.resyncs += 1
        self._buffer.clear()
        self._io("flushing the input", self.port.reset_input_buffer)
        try:
            self._io("resynchronising", lambda: self.port.write(RESYNC))
            self._read_line(RESYNC)
        except LinkError:
            raise
        except ProtocolError:  # an empty buffer may bring no answer; a peer may not read
            pass
        self._buffer.clear()
        self._io("flushing the input", self.port.reset_input_buffer)


class _PollBudget:
    """Robot time for a loop of status polls: in polls, or by the wall clock."""

    def __init__(self, kh: KheperaSerial, seconds: float) -> None:
        self._polls_only = kh.timing == "polls"
        self._left = math.ceil(seconds / kh.poll_period)
        self._deadline = time.monotonic() + seconds

    def spent(self) -> bool:
        if self._polls_only:
            self._left -= 1
            return self._left < 0
        return time.monotonic() > self._deadline


def _parser(letter: str) -> Callable[[bytes], tuple[int, ...]]:
    return lambda raw: kp.parse_reply(letter, raw)


def _positive_seconds(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise kp.CommandTypeError(f"{name} must be a number of seconds, got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise kp.CommandError(f"{name} must be positive and finite, got {value!r}")
    return float(value)


def _open_port(url: str, **settings: Any) -> serial.SerialBase:
    """The open port at ``url``: the emulator's own, or what pyserial opens."""
    try:
        from robot.emulator.url import is_emulator_url, open_url

        if is_emulator_url(url):
            return open_url(url, **settings)
        return serial.serial_for_url(url, **settings)
    except TypeError as err:  # an option pyserial does not know
        raise kp.CommandTypeError(f"cannot open {url!r}: {err}") from err
    except (ValueError, serial.SerialException, OSError) as err:
        # ValueError: an unknown URL scheme or a bad setting; SerialException:
        # no such device, a bad URL option; OSError: the device refused.
        raise PortError(f"cannot open {url!r}: {err}") from err


def _default_command_timeout(m1: int, m2: int) -> float:
    duration = profile_time(
        max(abs(m1), abs(m2)), speed=SPEED_LIMIT_PULSES_S, accel=POSITION_ACCEL_PULSES_S2
    )
    return TIMEOUT_FACTOR * duration + TIMEOUT_MARGIN_S


def open_robot(url_or_port: str, **options: Any) -> Robot:
    """The robot at a serial port or URL, as a :class:`~robot.interface.Robot`.

    What ``reversibility run --robot URL`` calls. For the emulator's URL
    (``khepera-sim://``) the timeout is counted in status polls
    (``timing="polls"``), so the run is the simulator's run; elsewhere in
    seconds.

    Parameters
    ----------
    url_or_port : str
        A device path or a pyserial URL.
    **options
        Keyword options of :class:`KheperaSerial`.

    Raises
    ------
    PortError
        When the port does not open.

    Examples
    --------
    >>> with open_robot("khepera-sim://?arena=II&seed=0") as kh:
    ...     [kh.move(300, 300).stalled for _ in range(3)]
    [False, True, True]
    """
    if not isinstance(url_or_port, str):
        raise kp.CommandTypeError(f"url_or_port must be a string, got {url_or_port!r}")
    from robot.emulator.url import is_emulator_url

    if is_emulator_url(url_or_port):
        options.setdefault("timing", "polls")
    return KheperaSerial(url_or_port, **options)
