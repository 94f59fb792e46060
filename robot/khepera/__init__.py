"""The Khepera II on a serial line: the protocol and the driver (SPEC §6, paper §III).

:class:`KheperaSerial` implements :class:`~robot.interface.Robot` over
pyserial, so the experiment runs on a real robot by changing one argument
(:func:`open_robot`, ``reversibility run --robot URL``). Importing this
package imports pyserial, not the simulator.
"""

from robot.khepera.driver import KheperaSerial, LinkStats, open_robot
from robot.khepera.protocol import (
    COMMANDS,
    CommandError,
    CommandSpec,
    CommandTypeError,
    MotionStatus,
)

__all__ = [
    "COMMANDS",
    "CommandError",
    "CommandSpec",
    "CommandTypeError",
    "KheperaSerial",
    "LinkStats",
    "MotionStatus",
    "open_robot",
]
