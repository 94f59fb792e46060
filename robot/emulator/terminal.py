"""The emulator on a pseudo-terminal: :func:`serve_pty` (SPEC §6).

A daemon thread holds the master side of a new pseudo-terminal, feeds what
it reads to a :class:`~robot.emulator.Firmware` and writes the replies back;
the driver opens the slave side as it would open ``/dev/ttyUSB0``. The
traffic goes through the kernel's terminal layer, so the driver's port
settings, its timeouts and its flushing are exercised as on a real line.

A pseudo-terminal has no line speed: bytes pass at once whatever the baud
rate. With ``wire_delay=True`` the server holds each reply back by the time
the command and the reply would take on a real line (bytes × 11 / baud for
8N2), which is how the benchmark measures the driver against the wire limit.
With ``check_line=True`` it also reads the settings the driver gave the
terminal and, when they differ from the robot's (baud rate, 8 data bits, no
parity, 2 stop bits), garbles its replies, as a real robot's would look.
"""

from __future__ import annotations

import contextlib
import heapq
import logging
import os
import select
import threading
import time
from collections.abc import Iterator

import numpy as np

from lts._validate import require_count
from robot import protocol as kp
from robot.emulator.firmware import Faults, Firmware, FirmwareBackend, SimBackend

__all__ = ["PtyServer", "serve_pty"]

logger = logging.getLogger(__name__)

#: How long the server thread sleeps in ``select`` at most, so that it
#: notices a close promptly even when no bytes come.
_IDLE_S = 0.05


class PtyServer:
    """The firmware served on a new pseudo-terminal by a daemon thread.

    Use :func:`serve_pty` rather than this class directly.

    Parameters
    ----------
    firmware : Firmware
        The interpreter to serve.
    baudrate : int
        The robot's line speed.
    wire_delay : bool
        Hold replies back by the line time of command and reply.
    check_line : bool
        Garble the replies when the terminal's settings differ from the robot's.

    Examples
    --------
    >>> from robot.emulator.firmware import _Toy
    >>> server = PtyServer(Firmware(_Toy()))
    >>> server.path.startswith("/dev/")
    True
    >>> server.start(); server.close()
    """

    def __init__(
        self,
        firmware: Firmware,
        *,
        baudrate: int = kp.BAUDRATE,
        wire_delay: bool = False,
        check_line: bool = True,
    ) -> None:
        if not isinstance(firmware, Firmware):
            raise kp.CommandTypeError(f"PtyServer serves a Firmware, got {type(firmware).__name__}")
        require_count(baudrate, "baudrate", minimum=1)
        self.firmware = firmware
        self.baudrate = baudrate
        self.wire_delay = wire_delay
        self.check_line = check_line
        import termios  # POSIX only: imported here, so the URL handler works without it
        import tty

        self._termios = termios
        self._speed = getattr(termios, f"B{baudrate}", None)
        if check_line and self._speed is None:
            raise kp.CommandError(f"the terminal layer has no baud rate {baudrate}")
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        #: The device path of the slave side, for the driver to open.
        self.path = os.ttyname(self._slave)
        self._wake_r, self._wake_w = os.pipe()
        self._stop = threading.Event()
        self._paused = threading.Event()
        self._idle = threading.Event()
        self._queue: list[tuple[float, int, bytes]] = []
        self._seq = 0
        self._line_free = 0.0
        self._mismatch_logged = False
        self._rng = np.random.default_rng(0)
        self._thread = threading.Thread(
            target=self._serve, name=f"khepera-pty {self.path}", daemon=True
        )
        #: An exception that ended the server thread, if any.
        self.error: BaseException | None = None

    def start(self) -> None:
        """Start the server thread."""
        self._thread.start()

    def close(self) -> None:
        """Stop the thread, wait for it, and close the terminal."""
        self._stop_thread()
        for name in ("_master", "_slave", "_wake_r", "_wake_w"):
            self._close_fd(name)

    def pause_reading(self) -> None:
        """Stop reading the line, as a peer that hangs would: the driver's writes back up.

        Once the terminal's buffer is full a write blocks, so the driver's
        write timeout fires. :meth:`resume_reading` undoes it.

        Examples
        --------
        >>> from robot.emulator.firmware import _Toy
        >>> server = PtyServer(Firmware(_Toy())); server.start()
        >>> server.pause_reading(); server.resume_reading(); server.close()
        """
        self._idle.clear()
        self._paused.set()
        self._wake()
        if self._thread.is_alive():
            self._idle.wait(timeout=5.0)  # the thread has seen the pause: it reads no more

    def resume_reading(self) -> None:
        """Read the line again after :meth:`pause_reading`."""
        self._paused.clear()
        self._wake()

    def hang_up(self) -> None:
        """Close the robot's side of the terminal, as a peer that hangs up.

        The thread stops; the driver's next read or write on the device fails
        with ``OSError: [Errno 5] Input/output error`` (or pyserial's
        ``SerialException`` wrapping it).

        Examples
        --------
        >>> from robot.emulator.firmware import _Toy
        >>> server = PtyServer(Firmware(_Toy())); server.start()
        >>> server.hang_up(); server.close()
        """
        self._stop_thread()
        self._close_fd("_slave")
        self._close_fd("_master")

    def _wake(self) -> None:
        with contextlib.suppress(OSError):
            os.write(self._wake_w, b"x")

    def _stop_thread(self) -> None:
        self._stop.set()
        self._wake()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        if self._thread.is_alive():  # pragma: no cover - the loop wakes every _IDLE_S
            logger.error("the emulator thread on %s did not stop", self.path)

    def _close_fd(self, name: str) -> None:
        fd = getattr(self, name)
        if fd >= 0:
            setattr(self, name, -1)  # never close a number twice: it may be reused
            with contextlib.suppress(OSError):
                os.close(fd)

    def _line_ok(self) -> bool:
        if not self.check_line:
            return True
        termios = self._termios
        attrs = termios.tcgetattr(self._slave)
        cflag, ospeed = attrs[2], attrs[5]
        ok = (
            ospeed == self._speed
            and cflag & termios.CSIZE == termios.CS8
            and not cflag & termios.PARENB
            and bool(cflag & termios.CSTOPB)
        )
        if not ok and not self._mismatch_logged:
            logger.warning("line settings on %s differ from the robot's 8N2 at %d baud",
                           self.path, self.baudrate)  # fmt: skip
            self._mismatch_logged = True
        return ok

    def _schedule(self, data: bytes, replies: list) -> None:
        now = time.monotonic()
        start = max(now, self._line_free)
        ok = self._line_ok()
        for reply in replies:
            out = reply.data
            if not ok:  # a receiver at the wrong speed sees other bytes
                noise = self._rng.integers(1, 256, size=len(out), dtype=np.uint8)
                out = (np.frombuffer(out, dtype=np.uint8) ^ noise).tobytes()
            due = start + reply.delay
            if self.wire_delay:
                due += kp.wire_time(len(data) + len(out), baudrate=self.baudrate)
                self._line_free = due
            self._seq += 1
            heapq.heappush(self._queue, (due, self._seq, out))

    def _flush_due(self) -> None:
        now = time.monotonic()
        while self._queue and self._queue[0][0] <= now:
            _, _, out = heapq.heappop(self._queue)
            view = memoryview(out)
            while view:
                n = os.write(self._master, view)
                view = view[n:]

    def _serve(self) -> None:
        try:
            while not self._stop.is_set():
                wait = _IDLE_S
                if self._queue:
                    wait = max(0.0, min(wait, self._queue[0][0] - time.monotonic()))
                paused = self._paused.is_set()
                if paused:
                    self._idle.set()
                watch = [self._wake_r] if paused else [self._master, self._wake_r]
                ready, _, _ = select.select(watch, [], [], wait)
                if self._wake_r in ready:
                    os.read(self._wake_r, 64)
                if self._master in ready and not self._paused.is_set():
                    try:
                        data = os.read(self._master, 4096)
                    except OSError:  # no one holds the slave side: nothing to read
                        data = b""
                    if data:
                        self._schedule(data, self.firmware.feed(data))
                self._flush_due()
        except BaseException as err:  # pragma: no cover - reported, and the thread ends
            self.error = err
            logger.exception("the emulator thread on %s failed", self.path)


@contextlib.contextmanager
def serve_pty(
    robot: object,
    *,
    faults: Faults | None = None,
    seed: int = 0,
    baudrate: int = kp.BAUDRATE,
    wire_delay: bool = False,
    check_line: bool = True,
    hold_readings: bool = True,
    realtime: bool = False,
) -> Iterator[str]:
    """Serve the emulated firmware on a new pseudo-terminal; yield its device path.

    Parameters
    ----------
    robot : KheperaSim, FirmwareBackend or Firmware
        What answers: a simulator (wrapped in :class:`SimBackend`), any
        backend, or a ready :class:`Firmware` (then ``faults``, ``seed`` and
        ``hold_readings`` are its own).
    faults : Faults, optional
        Faults to inject.
    seed : int
        Seed of the fault generator.
    baudrate : int
        The robot's line speed (for ``wire_delay`` and ``check_line``).
    wire_delay : bool
        Hold replies back by the time they would take on a real line.
    check_line : bool
        Garble replies when the driver's line settings differ from the robot's.
    hold_readings, realtime : bool
        See :class:`Firmware`.

    Yields
    ------
    str
        The device path, for ``KheperaSerial`` or ``serial.Serial``.

    Examples
    --------
    >>> import serial
    >>> from robot.sim import KheperaSim
    >>> with serve_pty(KheperaSim("I", seed=0)) as path:
    ...     with serial.Serial(path, 9600, stopbits=2, timeout=1) as port:
    ...         _ = port.write(b"B\\r")
    ...         port.readline()
    b'b,5.02,5\\r\\n'
    """
    from robot.sim import KheperaSim

    if isinstance(robot, Firmware):
        firmware = robot
    else:
        backend: FirmwareBackend
        if isinstance(robot, KheperaSim):
            backend = SimBackend(robot)
        elif isinstance(robot, FirmwareBackend):
            backend = robot
        else:
            raise kp.CommandTypeError(
                f"serve_pty needs a KheperaSim, a FirmwareBackend or a Firmware, got {robot!r}"
            )
        firmware = Firmware(
            backend, faults=faults, seed=seed, hold_readings=hold_readings, realtime=realtime
        )
    server = PtyServer(firmware, baudrate=baudrate, wire_delay=wire_delay, check_line=check_line)
    server.start()
    try:
        yield server.path
    finally:
        server.close()
