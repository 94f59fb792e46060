"""The robot package's exceptions, under the project's root :class:`ReversibilityError`.

Every error the simulator, the arenas, the serial driver or the experiment
raises is a :class:`RobotError`, so a caller catches all of them with one
``except`` clause, and all the library raises with ``except ReversibilityError``.
"""

from __future__ import annotations

from lts.errors import ReversibilityError

__all__ = [
    "ArenaError",
    "EngineError",
    "ProtocolError",
    "ProtocolTimeout",
    "RobotError",
    "SimulationError",
    "SimulationTypeError",
    "SweepError",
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
    line from the firmware, and on a reply that did not come in time.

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
    """No complete reply from the robot within the driver's timeout.

    A :class:`ProtocolError` (the exchange failed) and a :class:`TimeoutError`;
    ``received`` holds whatever part of a reply did come.

    Examples
    --------
    >>> err = ProtocolTimeout("no reply to 'H' within 0.5 s", received=b"h,1")
    >>> isinstance(err, ProtocolError), isinstance(err, TimeoutError)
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


class SimulationTypeError(SimulationError, TypeError):
    """A simulator command or option of the wrong type (a string for a speed, a float seed).

    Examples
    --------
    >>> issubclass(SimulationTypeError, TypeError), issubclass(SimulationTypeError, SimulationError)
    (True, True)
    """
