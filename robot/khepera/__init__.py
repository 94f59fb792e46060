"""The Khepera II on a serial line: the driver (SPEC §6, paper §III).

The protocol it speaks is :mod:`robot.protocol`, shared with the firmware
emulator (:mod:`robot.emulator`). :class:`KheperaSerial` implements
:class:`~robot.interface.Robot` over pyserial, so the experiment runs on a
real robot by changing one argument (:func:`open_robot`, ``reversibility run
--robot URL``). Importing this package imports pyserial, not the simulator.
"""

from robot.khepera.driver import KheperaSerial, LinkStats, open_robot
from robot.protocol import (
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
