"""The Khepera II serial protocol: encoding of commands, strict parsing of replies (SPEC §6).

A command is one upper-case ASCII letter, then its integer arguments after
commas, ending in ``CR`` (the firmware accepts ``LF`` too): ``C,100,-100\\r``.
The reply is the same letter in lower case, then its fields after commas,
ending in ``CR LF``: ``c\\r\\n``, ``h,1200,-340\\r\\n``. A command with bad
arguments is answered ``z,Protocol error``; an unknown one with another error
line starting ``z,``.

The driver (:mod:`robot.khepera.driver`) and the firmware emulator
(:mod:`robot.emulator`) share this module, so the two sides cannot drift apart.
Parsing is strict: the exact letter, the exact number of fields, decimal
integers in range, the ``CR LF`` terminator; anything else raises
:class:`~robot.errors.ProtocolError` carrying the bytes received. A corrupted
digit that leaves a well-formed reply cannot be caught by syntax alone; the
driver's ``confirm`` option catches those (see :class:`~robot.khepera.KheperaSerial`).

References
----------
K-Team, *Khepera II user manual*, serial communication protocol. Kruusmaa,
Gavshin, Eppendahl, "Don't Do Things You Can't Undo", §III (the robot).
"""

from __future__ import annotations

import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple

from robot.errors import CommandRejected, ProtocolError, RobotError

__all__ = [
    "BAUDRATE",
    "BITS_PER_BYTE",
    "COMMANDS",
    "EOL",
    "ERROR_LETTER",
    "MODE_POSITION",
    "MODE_SPEED",
    "PROTOCOL_ERROR",
    "UNKNOWN_COMMAND",
    "CommandError",
    "CommandSpec",
    "CommandTypeError",
    "MotionStatus",
    "encode_command",
    "format_reply",
    "parse_command",
    "parse_reply",
    "parse_version_reply",
    "wire_time",
]

#: The Khepera II's default line speed (K-Team manual; SPEC §6).
BAUDRATE = 9600
#: 8N2 framing: one start bit, eight data bits, no parity, two stop bits.
BITS_PER_BYTE = 11
#: The reply terminator.
EOL = b"\r\n"
#: Error lines start with this letter.
ERROR_LETTER = "z"
#: The firmware's answer to a known command with bad arguments (SPEC §6).
PROTOCOL_ERROR = b"z,Protocol error\r\n"
#: The emulator's answer to a command letter it does not know.
UNKNOWN_COMMAND = b"z,Unknown command\r\n"

#: Mode field of the ``k`` reply: the wheel follows a speed (after ``D``).
MODE_SPEED = 0
#: Mode field of the ``k`` reply: the wheel moves to a target (after ``C``).
MODE_POSITION = 1

# Value ranges, inclusive. The Khepera II keeps 32-bit signed position
# counters; speeds are in pulses per 10 ms, about 1 m/s at 127 (K-Team
# manual); sensor readings are 10-bit.
_POSITION = (-(2**31), 2**31 - 1)
_SPEED = (-127, 127)
_SENSOR = (0, 1023)
_FLAG = (0, 1)
_LED = (0, 1)
_LED_ACTION = (0, 2)  # 0 off, 1 on, 2 toggle

# The version fields of the ``b`` reply, such as ``5.02``.
_VERSION = re.compile(rb"[0-9]+(\.[0-9]+)?")
# A decimal integer as the firmware prints it: no sign but minus, no leading zeros.
_INTEGER = re.compile(rb"0|-?[1-9][0-9]*")


class CommandError(RobotError, ValueError):
    """A command that the protocol does not allow: unknown letter, wrong arguments.

    Raised by :func:`encode_command` for a caller's mistake, and by
    :func:`parse_command` for a line the firmware must reject; ``received``
    holds that line (empty for a caller's mistake).

    Examples
    --------
    >>> CommandError("unknown command 'X'").received
    b''
    """

    def __init__(self, message: str, *, received: bytes = b"") -> None:
        self.received = bytes(received)
        super().__init__(message)


class CommandTypeError(CommandError, TypeError):
    """A command argument or a driver option of the wrong type (a float for pulses, ``None``).

    Also a :class:`TypeError`, as a wrong type is.

    Examples
    --------
    >>> isinstance(CommandTypeError("m1 must be an integer, got 1.5"), TypeError)
    True
    """


@dataclass(frozen=True)
class CommandSpec:
    """One command of the protocol.

    Attributes
    ----------
    letter : str
        The command letter, upper case.
    args : tuple of (int, int)
        The inclusive range of each argument.
    fields : tuple of (int, int), or None
        The inclusive range of each field of the reply; ``None`` for the two
        version strings of ``b``.
    read : bool
        The command only reads, so repeating it is harmless.
    meaning : str
        What it does, for messages and documentation.

    Examples
    --------
    >>> COMMANDS["H"].read, len(COMMANDS["H"].fields)
    (True, 2)
    """

    letter: str
    args: tuple[tuple[int, int], ...]
    fields: tuple[tuple[int, int], ...] | None
    read: bool
    meaning: str

    def safe_to_repeat(self, args: tuple[int, ...]) -> bool:
        """Whether the driver may send this command again after a failed exchange.

        Every command but the LED toggle ``L,n,2`` is idempotent: the reads
        change nothing, and ``C``, ``D``, ``G`` and ``L,n,0|1`` set absolute
        values, so obeying one twice leaves the robot as obeying it once.
        Idempotence makes the reads, ``G`` (it moves nothing), ``L`` with an
        absolute state and ``D,0,0`` (a stop can only leave the robot
        stopped) safe to repeat after a failed exchange. A motion command —
        ``C``, or ``D`` with a non-zero speed — is not repeated all the same:
        when its exchange fails the robot may be moving while the line is bad,
        and the safe response is to stop it and report the failure, not to
        send it moving again (:meth:`~robot.khepera.KheperaSerial.move` does so).

        Examples
        --------
        >>> COMMANDS["D"].safe_to_repeat((0, 0)), COMMANDS["D"].safe_to_repeat((5, 5))
        (True, False)
        >>> COMMANDS["C"].safe_to_repeat((100, 100))
        False
        """
        if not isinstance(args, tuple):
            raise CommandTypeError(f"args must be a tuple of integers, got {type(args).__name__}")
        if self.read or self.letter == "G":
            return True
        if self.letter == "D":
            return args == (0, 0)
        if self.letter == "L":
            return args[1] != 2
        return False


#: Every command of SPEC §6, by letter.
COMMANDS: Mapping[str, CommandSpec] = MappingProxyType(
    {
        "B": CommandSpec("B", (), None, True, "read the BIOS and protocol versions"),
        "C": CommandSpec("C", (_POSITION, _POSITION), (), False, "set the target positions"),
        "D": CommandSpec("D", (_SPEED, _SPEED), (), False, "set the wheel speeds"),
        "E": CommandSpec("E", (), (_SPEED, _SPEED), True, "read the wheel speeds"),
        "G": CommandSpec("G", (_POSITION, _POSITION), (), False, "set the position counters"),
        "H": CommandSpec("H", (), (_POSITION, _POSITION), True, "read the position counters"),
        "K": CommandSpec(
            "K",
            (),
            (_FLAG, _FLAG, _POSITION, _FLAG, _FLAG, _POSITION),
            True,
            "read the motion controller status",
        ),
        "L": CommandSpec("L", (_LED, _LED_ACTION), (), False, "switch an LED"),
        "N": CommandSpec("N", (), (_SENSOR,) * 8, True, "read the proximity sensors"),
        "O": CommandSpec("O", (), (_SENSOR,) * 8, True, "read the ambient light sensors"),
    }
)


class MotionStatus(NamedTuple):
    """The motion controller's status, the six fields of the ``k`` reply.

    For each wheel: whether it is on its target (``1``), its mode
    (:data:`MODE_SPEED` or :data:`MODE_POSITION`) and its error in pulses
    (target minus position in position mode, set speed minus measured speed in
    speed mode).

    Examples
    --------
    >>> status = MotionStatus(*parse_reply("K", b"k,1,1,0,0,1,-40\\r\\n"))
    >>> status.on_target, status.right_error
    (False, -40)
    """

    left_on_target: int
    left_mode: int
    left_error: int
    right_on_target: int
    right_mode: int
    right_error: int

    @property
    def on_target(self) -> bool:
        """Both wheels are on target."""
        return bool(self.left_on_target and self.right_on_target)


def wire_time(n_bytes: int, *, baudrate: int = BAUDRATE) -> float:
    """Seconds that ``n_bytes`` take on the line at ``baudrate`` with 8N2 framing.

    Examples
    --------
    >>> round(wire_time(96, baudrate=9600), 6)
    0.11
    """
    for name, value in (("n_bytes", n_bytes), ("baudrate", baudrate)):
        if not isinstance(value, numbers.Integral) or isinstance(value, bool):
            raise CommandTypeError(f"{name} must be an integer, got {value!r}")
    if n_bytes < 0 or baudrate <= 0:
        raise CommandError(f"expected n_bytes >= 0 and baudrate > 0, got {n_bytes}, {baudrate}")
    return n_bytes * BITS_PER_BYTE / baudrate


def _check_args(spec: CommandSpec, args: tuple[int, ...], received: bytes) -> None:
    if len(args) != len(spec.args):
        raise CommandError(
            f"command {spec.letter!r} ({spec.meaning}) takes {len(spec.args)} arguments, "
            f"got {len(args)}",
            received=received,
        )
    for i, (value, (lo, hi)) in enumerate(zip(args, spec.args, strict=True)):
        if not lo <= value <= hi:
            raise CommandError(
                f"argument {i + 1} of {spec.letter!r} must lie in {lo}..{hi}, got {value}",
                received=received,
            )


def encode_command(letter: str, *args: int) -> bytes:
    """The bytes of one command, ``CR`` included.

    Parameters
    ----------
    letter : str
        A command letter of :data:`COMMANDS`.
    *args : int
        Its arguments, each in its range.

    Raises
    ------
    CommandError
        For an unknown letter, a wrong number of arguments, a value out of
        range or not an integer.

    Examples
    --------
    >>> encode_command("C", 100, -100)
    b'C,100,-100\\r'
    >>> encode_command("H")
    b'H\\r'
    >>> encode_command("D", 500, 0)
    Traceback (most recent call last):
    ...
    robot.protocol.CommandError: argument 1 of 'D' must lie in -127..127, got 500
    """
    spec = _spec(letter)
    for value in args:
        if isinstance(value, bool) or not isinstance(value, int):
            raise CommandTypeError(f"arguments of {letter!r} must be integers, got {value!r}")
    _check_args(spec, args, b"")
    return ",".join([letter, *map(str, args)]).encode("ascii") + b"\r"


def _integers(
    parts: list[bytes], what: str, received: bytes, error: type[ProtocolError]
) -> tuple[int, ...]:
    values = []
    for i, part in enumerate(parts):
        if not _INTEGER.fullmatch(part):
            raise error(
                f"field {i + 1} of {what} is not a decimal integer: {part!r}", received=received
            )
        values.append(int(part))
    return tuple(values)


def parse_command(line: bytes) -> tuple[str, tuple[int, ...]]:
    """The letter and the arguments of one command line (the firmware's side).

    ``line`` is the command without its terminator. Used by the emulator to
    decide between executing the command, ``z,Protocol error`` and an
    unknown-command error line.

    Raises
    ------
    CommandError
        On a malformed line, with ``received`` set to it. The letter is
        checked last, so a caller can tell an unknown command (the message
        starts ``unknown command``) from bad arguments.

    Examples
    --------
    >>> parse_command(b"G,0,-5")
    ('G', (0, -5))
    >>> parse_command(b"G,0")
    Traceback (most recent call last):
    ...
    robot.protocol.CommandError: command 'G' (set the position counters) takes 2 ...
    """
    _check_bytes(line)
    parts = bytes(line).split(b",")
    head = parts[0]
    if len(head) != 1 or not (0x41 <= head[0] <= 0x5A):
        raise CommandError(f"unknown command {head!r}", received=line)
    letter = head.decode("ascii")
    spec = COMMANDS.get(letter)
    if spec is None:
        raise CommandError(f"unknown command {letter!r}", received=line)
    try:
        args = _integers(parts[1:], f"command {letter!r}", line, ProtocolError)
    except ProtocolError as err:
        raise CommandError(err.message, received=line) from err
    _check_args(spec, args, line)
    return letter, args


def format_reply(letter: str, *fields: int | str) -> bytes:
    """The bytes of one reply, ``CR LF`` included (the firmware's side).

    Examples
    --------
    >>> format_reply("h", 12, -3)
    b'h,12,-3\\r\\n'
    >>> format_reply("c")
    b'c\\r\\n'
    """
    if not isinstance(letter, str):
        raise CommandTypeError(f"a reply's letter is a str, got {type(letter).__name__}")
    for f in fields:
        if not isinstance(f, numbers.Integral | str) or isinstance(f, bool):
            raise CommandTypeError(f"a reply's fields are integers or str, got {f!r}")
    return ",".join([letter, *map(str, fields)]).encode("ascii") + EOL


def _spec(letter: object) -> CommandSpec:
    if not isinstance(letter, str):
        raise CommandTypeError(f"a command letter is a str, got {type(letter).__name__}")
    spec = COMMANDS.get(letter)
    if spec is None:
        raise CommandError(f"unknown command {letter!r}; known commands: {', '.join(COMMANDS)}")
    return spec


def _check_bytes(data: object) -> None:
    if not isinstance(data, bytes | bytearray):
        raise CommandTypeError(f"a line of the protocol is bytes, got {type(data).__name__}")


def _split_reply(letter: str, data: bytes) -> list[bytes]:
    if not data.endswith(EOL):
        raise ProtocolError(f"reply to {letter!r} does not end in CR LF", received=data)
    body = data[: -len(EOL)]
    if b"\r" in body or b"\n" in body:
        raise ProtocolError(f"reply to {letter!r} holds more than one line", received=data)
    parts = body.split(b",")
    if parts[0] == ERROR_LETTER.encode():
        raise CommandRejected(f"the robot answered {letter!r} with an error line", received=data)
    expected = letter.lower().encode("ascii")
    if parts[0] != expected:
        raise ProtocolError(
            f"reply to {letter!r} must start with {expected.decode()!r}, got {parts[0]!r}",
            received=data,
        )
    return parts[1:]


def parse_reply(letter: str, data: bytes) -> tuple[int, ...]:
    """The integer fields of the reply ``data`` to command ``letter``, strictly.

    Parameters
    ----------
    letter : str
        The command that was sent (upper case), any of :data:`COMMANDS` but ``B``.
    data : bytes
        The whole reply, ``CR LF`` included.

    Returns
    -------
    tuple of int
        The fields, each checked against its range; empty for a setter's
        acknowledgement.

    Raises
    ------
    ProtocolError
        On a missing terminator, an error line, another letter, a wrong number
        of fields, a field that is not a decimal integer or out of range.

    Examples
    --------
    >>> parse_reply("H", b"h,1200,-340\\r\\n")
    (1200, -340)
    >>> parse_reply("C", b"c\\r\\n")
    ()
    >>> parse_reply("N", b"n,1,2,3\\r\\n")
    Traceback (most recent call last):
    ...
    robot.errors.ProtocolError: reply to 'N' must have 8 fields, got 3; received b'n,1,2,3\\r\\n'
    """
    spec = _spec(letter)
    _check_bytes(data)
    if spec.fields is None:
        raise CommandError(f"the reply to {letter!r} holds versions; use parse_version_reply")
    parts = _split_reply(letter, data)
    if len(parts) != len(spec.fields):
        raise ProtocolError(
            f"reply to {letter!r} must have {len(spec.fields)} fields, got {len(parts)}",
            received=data,
        )
    values = _integers(parts, f"the reply to {letter!r}", data, ProtocolError)
    for i, (value, (lo, hi)) in enumerate(zip(values, spec.fields, strict=True)):
        if not lo <= value <= hi:
            raise ProtocolError(
                f"field {i + 1} of the reply to {letter!r} must lie in {lo}..{hi}, got {value}",
                received=data,
            )
    return values


def parse_version_reply(data: bytes) -> tuple[str, str]:
    """The BIOS and protocol versions of the reply to ``B``, strictly.

    Examples
    --------
    >>> parse_version_reply(b"b,5.02,5\\r\\n")
    ('5.02', '5')
    >>> parse_version_reply(b"b,5.02\\r\\n")
    Traceback (most recent call last):
    ...
    robot.errors.ProtocolError: reply to 'B' must have 2 fields, got 1; received b'b,5.02\\r\\n'
    """
    _check_bytes(data)
    parts = _split_reply("B", data)
    if len(parts) != 2:
        raise ProtocolError(f"reply to 'B' must have 2 fields, got {len(parts)}", received=data)
    for i, part in enumerate(parts):
        if not _VERSION.fullmatch(part):
            raise ProtocolError(
                f"field {i + 1} of the reply to 'B' is not a version: {part!r}", received=data
            )
    return parts[0].decode("ascii"), parts[1].decode("ascii")
