"""The robot package's exceptions, under the project's root :class:`ReversibilityError`.

Every error the simulator, the arenas, the serial driver or the experiment
raises is a :class:`RobotError`, so a caller catches all of them with one
``except`` clause, and all the library raises with ``except ReversibilityError``.
"""

from __future__ import annotations

from serial import SerialException

from lts.errors import ReversibilityError

__all__ = [
    "ArenaError",
    "ArenaTypeError",
    "CommandRejected",
    "EngineError",
    "ExperimentError",
    "ExperimentTypeError",
    "LinkError",
    "PortError",
    "ProtocolError",
    "ProtocolTimeout",
    "RobotError",
    "SimulationError",
    "SimulationTypeError",
    "SweepError",
    "SweepTypeError",
]


class RobotError(ReversibilityError):
    """Root of the robot package's exceptions.

    Examples
    --------
    >>> issubclass(RobotError, ReversibilityError)
    True
    """


class ArenaError(RobotError, ValueError):
    """An arena that does not exist or is not well formed.

    Subclasses :class:`ValueError` too: an unknown arena name or a wall with
    fewer than two points is a bad argument.

    Examples
    --------
    >>> try:
    ...     raise ArenaError("unknown arena 'X'; known arenas: 'I', 'II'")
    ... except ValueError as err:
    ...     print(err)
    unknown arena 'X'; known arenas: 'I', 'II'
    """


class SimulationError(RobotError, ValueError):
    """A simulator command or option outside what the simulated robot accepts.

    Examples
    --------
    >>> isinstance(SimulationError("time step must be positive, got -1"), RobotError)
    True
    """


class ProtocolError(RobotError):
    """A reply from the robot that does not follow the serial protocol (SPEC §6).

    Raised on a reply the driver cannot parse strictly (wrong letter, wrong
    number of fields, a value out of range, a missing ``CR LF``), on an error
    line from the firmware, on a reply that did not come in time, on replies
    that never agreed, on a setting the robot never read back, and (as
    :class:`LinkError`) when the line itself fails. Every failure of the
    serial driver is one, so ``except ProtocolError`` catches them all.

    Parameters
    ----------
    message : str
        What was expected and what came.
    received : bytes
        The bytes received, exactly as they came (empty when nothing came).

    Examples
    --------
    >>> err = ProtocolError("expected 'h' with 2 fields", received=b"h,12\\r\\n")
    >>> err.received
    b'h,12\\r\\n'
    >>> str(err)
    "expected 'h' with 2 fields; received b'h,12\\\\r\\\\n'"
    """

    def __init__(self, message: str, *, received: bytes = b"") -> None:
        self.message = message
        self.received = bytes(received)
        super().__init__(f"{message}; received {self.received!r}")


class ProtocolTimeout(ProtocolError, TimeoutError):
    """No complete reply from the robot within the driver's timeout, or a command not taken.

    A :class:`ProtocolError` (the exchange failed) and a :class:`TimeoutError`;
    ``received`` holds whatever part of a reply did come. Also raised, with
    pyserial's ``SerialTimeoutException`` chained, when a write does not
    complete within the timeout (a peer that stopped reading).

    Examples
    --------
    >>> err = ProtocolTimeout("no reply to 'H' within 0.5 s", received=b"h,1")
    >>> isinstance(err, ProtocolError), isinstance(err, TimeoutError)
    (True, True)
    """


class CommandRejected(ProtocolError):
    """The robot answered a command with an error line (``z,...``): it did not obey it.

    A command the firmware rejected was not executed, so sending it again is
    sending it for the first time: the driver retries even a motion command
    after this error.

    Examples
    --------
    >>> err = CommandRejected("the robot answered 'C' with an error line",
    ...                       received=b"z,Protocol error\\r\\n")
    >>> isinstance(err, ProtocolError), err.received
    (True, b'z,Protocol error\\r\\n')
    """


class LinkError(ProtocolError):
    """The serial line itself failed: the peer hung up, the port went away.

    Raised where pyserial or the operating system raise (``SerialException``,
    ``OSError`` such as ``[Errno 5] Input/output error`` when the other end of
    a terminal closes); the original exception is chained as ``__cause__``.
    Retrying does not mend a broken line, so the driver raises it at once.

    Examples
    --------
    >>> try:
    ...     try:
    ...         raise OSError(5, "Input/output error")
    ...     except OSError as cause:
    ...         raise LinkError("the line failed reading the reply to 'H'") from cause
    ... except ProtocolError as err:
    ...     print(type(err.__cause__).__name__, err.__cause__.errno)
    OSError 5
    """


class PortError(LinkError, SerialException, ValueError):
    """A port or URL that cannot be opened: no such device, an unknown scheme, a bad option.

    Also a :class:`ValueError` (the port argument names nothing that can be
    opened) and pyserial's ``SerialException``, which code written against
    pyserial catches; the original exception is chained as ``__cause__``.

    Examples
    --------
    >>> err = PortError("cannot open 'bogus://x': no handler for the scheme 'bogus'")
    >>> isinstance(err, ProtocolError), isinstance(err, ValueError)
    (True, True)
    """


class EngineError(RobotError, ValueError):
    """A batch of runs that cannot be run: a bad scheduler, a dead worker (:mod:`robot.engine`).

    Examples
    --------
    >>> issubclass(EngineError, ValueError)
    True
    """


class SweepError(EngineError):
    """A sweep that is not well described, or that cannot be run (:mod:`robot.sweep`).

    Examples
    --------
    >>> from lts.errors import ReversibilityError
    >>> issubclass(SweepError, ReversibilityError)
    True
    """


class ExperimentError(RobotError, ValueError):
    """A configuration of the experiment that cannot run (:mod:`robot.experiment`).

    Examples
    --------
    >>> str(ExperimentError("steps must be a positive integer, got -5"))
    'steps must be a positive integer, got -5'
    """


class ExperimentTypeError(ExperimentError, TypeError):
    """A configuration of the experiment of the wrong type: not a mapping, a list for ``sim``.

    Examples
    --------
    >>> issubclass(ExperimentTypeError, TypeError), issubclass(ExperimentTypeError, ExperimentError)
    (True, True)
    """


class SimulationTypeError(SimulationError, TypeError):
    """A simulator command or option of the wrong type (a string for a speed, a float seed).

    Examples
    --------
    >>> issubclass(SimulationTypeError, TypeError), issubclass(SimulationTypeError, SimulationError)
    (True, True)
    """


class ArenaTypeError(ArenaError, TypeError):
    """An arena argument of the wrong type: a number for a name, a string for a size.

    Examples
    --------
    >>> issubclass(ArenaTypeError, TypeError), issubclass(ArenaTypeError, ArenaError)
    (True, True)
    """


class SweepTypeError(SweepError, TypeError):
    """A sweep argument of the wrong type: ``None`` for a config, a number for a path.

    Examples
    --------
    >>> issubclass(SweepTypeError, TypeError), issubclass(SweepTypeError, SweepError)
    (True, True)
    """
