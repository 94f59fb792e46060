"""A firmware emulator of the Khepera II, backed by the simulator (SPEC §6).

The emulator answers the serial protocol of :mod:`robot.protocol` as
the robot's firmware would, driving a :class:`~robot.sim.KheperaSim` (or any
:class:`FirmwareBackend`), so the serial driver can be tested end to end
without the robot. It is served two ways:

* on a pseudo-terminal, :func:`serve_pty`, a context manager yielding the
  device path;
* as a pyserial URL, ``khepera-sim://?arena=I&seed=0``, which the driver
  opens itself (:func:`open_url`); ``serial.serial_for_url`` opens it inside
  :func:`registered`. Importing :mod:`robot` registers nothing with pyserial.

Faults (:class:`Faults`): dropped and garbled bytes at a rate in either
direction, delayed replies, commands the firmware does not know; on a
pseudo-terminal also a peer that stops reading or hangs up
(:meth:`PtyServer.pause_reading`, :meth:`PtyServer.hang_up`). Importing this package does
not import the simulator (nor pymunk); that happens when a URL is opened or a
pseudo-terminal served over a simulator.
"""

from robot.emulator.firmware import (
    Faults,
    Firmware,
    FirmwareBackend,
    FirmwareStats,
    Reply,
    SimBackend,
)
from robot.emulator.terminal import PtyServer, serve_pty
from robot.emulator.url import SCHEME, firmware_from_url, is_emulator_url, open_url, registered

__all__ = [
    "SCHEME",
    "Faults",
    "Firmware",
    "FirmwareBackend",
    "FirmwareStats",
    "PtyServer",
    "Reply",
    "SimBackend",
    "firmware_from_url",
    "is_emulator_url",
    "open_url",
    "registered",
    "serve_pty",
]
