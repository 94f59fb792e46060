"""The emulator as a pyserial URL: ``khepera-sim://?arena=I&seed=0`` (SPEC §6).

:func:`open_url` opens such a URL directly, and the driver
(:class:`~robot.khepera.KheperaSerial`) resolves the scheme itself, so
nothing is registered with pyserial by importing :mod:`robot`. For code that
calls ``serial.serial_for_url`` itself, :func:`registered` adds
``robot.emulator`` to ``serial.protocol_handler_packages`` for the duration
of a ``with`` block; pyserial then imports ``robot.emulator.protocol_khepera-sim``
for the scheme ``khepera-sim`` (it builds the module name as
``"protocol_" + scheme``, hyphen included, and ``importlib`` finds the file)
and opens its ``Serial``, this module's :class:`Serial`. Opening it builds a
:class:`~robot.sim.KheperaSim` (the simulator is imported only then, so
``import robot`` stays free of pymunk) and a :class:`~robot.emulator.Firmware`
over it.

The port works in-process and without wire delays: a write is interpreted at
once and its replies are ready to read (unless a delay fault holds them back).
A read that wants more bytes than will ever come returns at once with what
there is, as a real port would after its timeout, so a fault soak of
thousands of commands takes seconds.

Query options (all optional):

- ``arena``: arena name (``I``, ``II``, ``box``), default ``I``;
- ``seed``: the simulator's seed, default ``0``;
- ``noise``: the simulator's sensor noise (its default when absent);
- ``drop``, ``garble``: probability of dropping, of garbling each byte, default ``0``;
- ``direction``: where byte faults apply, ``both`` (default), ``command`` or ``reply``;
- ``delay``: probability of holding a reply back, by ``delay_s`` seconds (default 0.05);
- ``unknown``: command letters the firmware does not know, e.g. ``O``;
- ``fault_seed``: seed of the fault generator, default the simulator's seed;
- ``hold``: ``0`` samples the sensors at every ``N`` (default ``1``: held until the robot moves).
"""

from __future__ import annotations

import contextlib
import threading
import time
import urllib.parse
from collections.abc import Iterator
from typing import Any

import serial
from serial.serialutil import PortNotOpenError, SerialBase, SerialException

from lts._validate import require_count
from lts.errors import LtsTypeError
from robot.emulator.firmware import Faults, Firmware, SimBackend
from robot.errors import PortError

__all__ = [
    "PACKAGE",
    "SCHEME",
    "Serial",
    "firmware_from_url",
    "is_emulator_url",
    "open_url",
    "registered",
]

#: The URL scheme of the emulator.
SCHEME = "khepera-sim"
#: The package pyserial searches for ``protocol_khepera-sim`` (see :func:`registered`).
PACKAGE = "robot.emulator"

_registration = threading.Lock()
_registrations = 0


def is_emulator_url(url: str) -> bool:
    """Whether ``url`` names the emulator (its scheme is ``khepera-sim``, in any case).

    Examples
    --------
    >>> is_emulator_url("KHEPERA-SIM://?arena=II"), is_emulator_url("/dev/ttyUSB0")
    (True, False)
    """
    if not isinstance(url, str):
        raise LtsTypeError(f"url {url!r} is {type(url).__name__}, expected a str")
    return url.lower().startswith(SCHEME + "://")


def open_url(url: str, **options: Any) -> Serial:
    """Open the emulator at ``url`` as a pyserial port, without registering anything.

    ``options`` are pyserial's (``timeout``, ``write_timeout``, ``baudrate``...),
    as ``serial.serial_for_url`` takes them.

    Raises
    ------
    serial.SerialException
        For a URL of another scheme, an unknown option or a bad value.

    Examples
    --------
    >>> port = open_url("khepera-sim://?arena=I", timeout=0.1)
    >>> port.write(b"G,3,4\\rH\\r"); port.read(100)
    8
    b'g\\r\\nh,3,4\\r\\n'
    >>> port.close()
    """
    if not is_emulator_url(url):
        raise PortError(f"expected a URL {SCHEME}://?option=value&..., got {url!r}")
    port = Serial(None, **options)
    port.port = url
    port.open()
    return port


@contextlib.contextmanager
def registered() -> Iterator[None]:
    """Let ``serial.serial_for_url`` open ``khepera-sim://`` URLs inside a ``with`` block.

    Adds :data:`PACKAGE` to ``serial.protocol_handler_packages`` unless it is
    there, and removes it again when the last of nested blocks ends, so
    pyserial's globals are as they were afterwards.

    Examples
    --------
    >>> import serial
    >>> before = list(serial.protocol_handler_packages)
    >>> with registered(), serial.serial_for_url("khepera-sim://", timeout=0.1) as port:
    ...     _ = port.write(b"B\\r"); port.read(100)
    b'b,5.02,5\\r\\n'
    >>> serial.protocol_handler_packages == before
    True
    """
    global _registrations
    packages = serial.protocol_handler_packages
    with _registration:
        ours = _registrations > 0 or PACKAGE not in packages
        if ours:
            _registrations += 1
            if PACKAGE not in packages:
                packages.append(PACKAGE)
    try:
        yield
    finally:
        if ours:
            with _registration:
                _registrations -= 1
                if _registrations == 0 and PACKAGE in packages:
                    packages.remove(PACKAGE)


_OPTIONS = frozenset(
    {"arena", "seed", "noise", "drop", "garble", "direction", "delay", "delay_s", "unknown",
     "fault_seed", "hold"}
)  # fmt: skip


def firmware_from_url(url: str) -> Firmware:
    """A :class:`~robot.emulator.Firmware` over a new simulator, as ``url`` describes it.

    Raises
    ------
    serial.SerialException
        For another scheme, an unknown option or a value that does not parse
        (pyserial's error for a bad URL).

    Examples
    --------
    >>> fw = firmware_from_url("khepera-sim://?arena=II&seed=3&garble=0.01&unknown=O")
    >>> fw.faults.garble, sorted(fw.faults.unknown), fw.backend.sim.arena.name
    (0.01, ['O'], 'II')
    """
    if not isinstance(url, str):
        raise LtsTypeError(f"url {url!r} is {type(url).__name__}, expected a str")
    parts = urllib.parse.urlsplit(url)
    if parts.scheme.lower() != SCHEME:
        raise PortError(f"expected a URL {SCHEME}://?option=value&..., got {url!r}")
    query = urllib.parse.parse_qs(parts.query, keep_blank_values=True, strict_parsing=False)
    unknown = set(query) - _OPTIONS
    if unknown:
        raise PortError(
            f"unknown option(s) {sorted(unknown)} in {url!r}; known: {sorted(_OPTIONS)}"
        )
    opt = {k: v[-1] for k, v in query.items()}
    try:
        seed = int(opt.get("seed", "0"))
        direction = opt.get("direction", "both")
        if direction not in ("both", "command", "reply"):
            raise ValueError(f"direction must be both, command or reply, got {direction!r}")
        faults = Faults(
            drop=float(opt.get("drop", "0")),
            garble=float(opt.get("garble", "0")),
            to_robot=direction in ("both", "command"),
            from_robot=direction in ("both", "reply"),
            delay=float(opt.get("delay", "0")),
            delay_s=float(opt.get("delay_s", "0.05")),
            unknown=frozenset(opt.get("unknown", "").upper()),
        )
        sim_options: dict[str, Any] = {"seed": seed}
        if "noise" in opt:
            sim_options["noise"] = float(opt["noise"])
        fault_seed = int(opt.get("fault_seed", str(seed)))
        hold = opt.get("hold", "1") not in ("0", "false", "no")
    except ValueError as err:
        raise PortError(f"bad option in {url!r}: {err}") from err
    from robot.experiment import experiment_arena
    from robot.sim import KheperaSim  # here, not at import: pymunk only when a URL is opened

    # The experiment's arena of that name, as ``reversibility run --arena`` builds it.
    sim = KheperaSim(experiment_arena(opt.get("arena", "I")), **sim_options)
    return Firmware(SimBackend(sim), faults=faults, seed=fault_seed, hold_readings=hold)


class Serial(SerialBase):
    """A pyserial port whose other end is the emulated Khepera II.

    Attributes
    ----------
    firmware : Firmware or None
        The emulator behind the port, while it is open (ground truth for tests).

    Examples
    --------
    >>> port = open_url("khepera-sim://?arena=I", timeout=0.1)
    >>> port.write(b"G,3,4\\rH\\r"); port.read(100)
    8
    b'g\\r\\nh,3,4\\r\\n'
    >>> port.close()
    """

    BAUDRATES = SerialBase.BAUDRATES
    is_open: bool

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.firmware: Firmware | None = None
        self._rx = bytearray()
        self._pending: list[tuple[float, bytes]] = []
        super().__init__(*args, **kwargs)

    def open(self) -> None:
        if self.is_open:
            raise SerialException("port already open")
        if self._port is None:
            raise SerialException("port must be configured before it can be used")
        self.firmware = firmware_from_url(self._port)
        self._rx.clear()
        self._pending.clear()
        self.is_open = True

    def close(self) -> None:
        self.is_open = False
        if self.firmware is not None:
            self.firmware.close()
            self.firmware = None
        super().close()

    def _reconfigure_port(self, force_update: bool = False) -> None:
        """Nothing to configure: the emulated line has no speed."""

    def _release(self) -> None:
        now = time.monotonic()
        while self._pending and self._pending[0][0] <= now:
            self._rx += self._pending.pop(0)[1]

    @property
    def in_waiting(self) -> int:
        if not self.is_open:
            raise PortNotOpenError()
        self._release()
        return len(self._rx)

    def read(self, size: int = 1) -> bytes:
        size = require_count(size, "size")
        if not self.is_open:
            raise PortNotOpenError()
        timeout = self._timeout
        deadline = None if timeout is None else time.monotonic() + timeout
        self._release()
        while len(self._rx) < size and self._pending and timeout != 0:
            wait = self._pending[0][0] - time.monotonic()
            if deadline is not None:
                wait = min(wait, deadline - time.monotonic())
                if wait <= 0 and time.monotonic() >= deadline:
                    break
            time.sleep(max(0.0, wait))
            self._release()
        data = bytes(self._rx[:size])
        del self._rx[:size]
        return data

    def write(self, data: bytes) -> int:
        if not self.is_open or self.firmware is None:
            raise PortNotOpenError()
        if not isinstance(data, bytes | bytearray | memoryview):
            raise LtsTypeError(f"write takes bytes, got {type(data).__name__}")
        data = bytes(data)
        now = time.monotonic()
        for reply in self.firmware.feed(data):
            if reply.delay or self._pending:
                # Keep the order: nothing overtakes a reply held back.
                due = max(now + reply.delay, self._pending[-1][0] if self._pending else now)
                self._pending.append((due, reply.data))
            else:
                self._rx += reply.data
        return len(data)

    def reset_input_buffer(self) -> None:
        if not self.is_open:
            raise PortNotOpenError()
        self._release()
        self._rx.clear()

    def reset_output_buffer(self) -> None:
        if not self.is_open:
            raise PortNotOpenError()

    @property
    def out_waiting(self) -> int:
        return 0

    def _update_break_state(self) -> None:
        pass

    def _update_rts_state(self) -> None:
        pass

    def _update_dtr_state(self) -> None:
        pass

    @property
    def cts(self) -> bool:
        return True

    @property
    def dsr(self) -> bool:
        return True

    @property
    def ri(self) -> bool:
        return False

    @property
    def cd(self) -> bool:
        return True
