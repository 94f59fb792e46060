"""The serial driver against the firmware emulator, over a pseudo-terminal and the URL handler.

Each test that takes the ``link`` fixture runs twice: once with the emulator
served on a real pseudo-terminal (:func:`robot.emulator.serve_pty`), once
through the pyserial URL ``khepera-sim://`` (SPEC §6; issue criterion 1).
The fault soak runs through the URL handler, which has no wire delays, so
its 10⁴ commands take seconds (criterion 2). The 300-action runs compare the
motion routine through the emulator with the same run on the simulator
(criterion 3).
"""

from __future__ import annotations

import contextlib
import faulthandler
import math
import os
import re
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import serial

from robot import protocol as kp
from robot.emulator import Faults, Firmware, PtyServer, SimBackend, serve_pty
from robot.errors import LinkError, PortError, ProtocolError, ProtocolTimeout, RobotError
from robot.experiment import experiment_arena
from robot.interface import ACTIONS_2D
from robot.khepera import KheperaSerial, MotionStatus, open_robot
from robot.khepera import driver as kd
from robot.routine import motion_routine
from robot.sim import TIME_STEP_S, TIMEOUT_FACTOR, TIMEOUT_MARGIN_S, KheperaSim

#: Reply timeout over a pseudo-terminal in tests: replies come in well under
#: a millisecond, but a loaded machine may hold the emulator's thread back.
PTY_TIMEOUT = 5.0


@dataclass
class Link:
    """A driver and the emulator behind it."""

    kind: str
    kh: KheperaSerial
    fw: Firmware

    @property
    def sim(self) -> KheperaSim:
        backend = self.fw.backend
        assert isinstance(backend, SimBackend)
        return backend.sim


def _pty_link(arena: str, **driver: object) -> Iterator[Link]:
    fw = Firmware(SimBackend(KheperaSim(experiment_arena(arena), seed=0, noise=0.0)))
    with (
        serve_pty(fw) as path,
        KheperaSerial(path, timing="polls", timeout=PTY_TIMEOUT, **driver) as kh,  # type: ignore[arg-type]
    ):
        yield Link("pty", kh, fw)


def _url_link(arena: str, **driver: object) -> Iterator[Link]:
    with open_robot(f"khepera-sim://?arena={arena}&seed=0&noise=0", **driver) as kh:
        assert isinstance(kh, KheperaSerial)
        yield Link("url", kh, kh.port.firmware)


@pytest.fixture(params=["pty", "url"])
def link(request: pytest.FixtureRequest) -> Iterator[Link]:
    make = _pty_link if request.param == "pty" else _url_link
    yield from make("I")


def _raw(port: serial.SerialBase, data: bytes) -> bytes:
    """Send raw bytes, return one reply line (bounded by the port's timeout)."""
    port.reset_input_buffer()
    port.write(data)
    line = b""
    for _ in range(100):
        chunk = port.read(1)
        if not chunk:
            break
        line += chunk
        if line.endswith(b"\r\n"):
            break
    return line


# --- every command of SPEC §6, on both links (criterion 1) ------------------------------


class TestCommands:
    def test_B_reads_the_versions(self, link: Link) -> None:
        assert link.kh.bios() == ("5.02", "5")
        assert link.kh.version == ("5.02", "5")

    def test_C_sets_targets_and_K_reports_until_on_target(self, link: Link) -> None:
        link.kh.set_targets(120, 40)
        assert link.sim.targets() == (120.0, 40.0)
        first = link.kh.status()
        assert first.left_mode == first.right_mode == kp.MODE_POSITION
        assert not first.on_target
        for _ in range(500):
            if link.kh.status().on_target:
                break
        assert link.kh.status().on_target
        assert link.kh.wheels() == (120, 40) == link.sim.wheels()

    def test_D_sets_speeds_and_E_reads_them(self, link: Link) -> None:
        link.kh.set_speeds(5, -5)
        assert link.sim.mode == "speed"
        for _ in range(30):  # 0.3 s of robot time: up to speed
            status = link.kh.status()
        assert status.left_mode == kp.MODE_SPEED and not status.on_target
        assert link.kh.speeds() == (5, -5)
        assert link.sim.wheels()[0] > 0 > link.sim.wheels()[1]
        link.kh.stop()
        assert link.kh.status().on_target  # at rest in speed mode

    def test_E_reads_zero_at_rest(self, link: Link) -> None:
        assert link.kh.speeds() == (0, 0)

    def test_G_sets_and_H_reads_the_counters(self, link: Link) -> None:
        link.kh.set_counters(-5, 70000)
        assert link.sim.wheels() == (-5, 70000)
        assert link.kh.wheels() == (-5, 70000)
        link.kh.reset_counters()
        assert link.kh.wheels() == (0, 0)

    def test_K_at_rest(self, link: Link) -> None:
        assert link.kh.status() == MotionStatus(1, kp.MODE_POSITION, 0, 1, kp.MODE_POSITION, 0)

    def test_L_switches_the_leds(self, link: Link) -> None:
        link.kh.set_led(0, 1)
        assert link.fw.leds == (1, 0)
        link.kh.set_led(0, 2)
        link.kh.set_led(1, 2)
        assert link.fw.leds == (0, 1)

    def test_N_reads_the_proximity_sensors(self, link: Link) -> None:
        link.sim.set_pose(55, 100, np.pi)  # facing the left wall of arena I, 20 mm away
        link.kh.set_counters(0, 0)
        values = link.kh.proximity()
        assert values == link.sim.proximity()
        assert len(values) == 8 and values[2] > 400

    def test_O_reads_the_ambient_sensors(self, link: Link) -> None:
        assert link.kh.ambient() == (500,) * 8

    def test_bad_arguments_get_a_protocol_error_line(self, link: Link) -> None:
        assert _raw(link.kh.port, b"D,999,0\r") == kp.PROTOCOL_ERROR
        assert _raw(link.kh.port, b"H,1\r") == kp.PROTOCOL_ERROR
        assert link.sim.mode == "position"

    def test_an_unknown_command_gets_an_error_line(self, link: Link) -> None:
        assert _raw(link.kh.port, b"X,1\r") == kp.UNKNOWN_COMMAND

    def test_LF_ends_a_command_too(self, link: Link) -> None:
        assert _raw(link.kh.port, b"H\n") == b"h,0,0\r\n"

    def test_an_error_line_raises_protocol_error_with_the_bytes(self, link: Link) -> None:
        link.fw.faults = Faults(unknown=frozenset("O"))
        with pytest.raises(ProtocolError, match="error line") as info:
            link.kh.ambient()
        assert info.value.received == kp.UNKNOWN_COMMAND
        assert link.kh.wheels() == (0, 0)  # the line still works


class TestMove:
    def test_free_move_reaches_its_target(self, link: Link) -> None:
        result = link.kh.move(300, 300)
        assert not result.stalled
        assert result.wheels == (300, 300) == link.sim.wheels()
        assert 0 < result.duration <= link.kh.command_timeout(300, 300)

    def test_a_wall_stalls_the_move_stops_the_motors_and_sets_the_counters(self) -> None:
        for make in (_pty_link, _url_link):
            for link in make("II"):
                results = [link.kh.move(300, 300) for _ in range(3)]
                assert [r.stalled for r in results] == [False, True, True]
                assert link.kh.wheels() == (900, 900) == link.sim.wheels()
                assert link.fw.status().left_mode == kp.MODE_SPEED  # stopped by D,0,0
                assert link.sim.speeds() == pytest.approx((0, 0), abs=50)
                # the stall's timeout, counted in polls of one time step each
                n = int(np.ceil(link.kh.command_timeout(300, 300) / TIME_STEP_S - 1e-9))
                assert results[2].duration == pytest.approx(n * TIME_STEP_S)

    def test_wall_timing_uses_the_clock(self) -> None:
        # One poll stands for a second of robot time, enough for the move; the
        # wall-clock timeout is generous, so a busy machine cannot turn it into a stall.
        fw = Firmware(SimBackend(KheperaSim("I", seed=0)), poll_dt=1.0)
        with (
            serve_pty(fw) as path,
            KheperaSerial(
                path, timing="wall", timeout=PTY_TIMEOUT, command_timeout=lambda m1, m2: 30.0
            ) as kh,
        ):
            result = kh.move(100, 100)
            assert not result.stalled and result.wheels == (100, 100)
            assert result.duration > 0

    def test_move_takes_integers(self, link: Link) -> None:
        with pytest.raises(kp.CommandError, match="m2 must be an integer"):
            link.kh.move(100, 1.5)  # type: ignore[arg-type]

    def test_timeouts_are_the_simulators(self) -> None:
        assert (kd.TIMEOUT_FACTOR, kd.TIMEOUT_MARGIN_S) == (TIMEOUT_FACTOR, TIMEOUT_MARGIN_S)
        assert kd.POLL_PERIOD_S == TIME_STEP_S
        sim = KheperaSim()
        for m in [(100, 100), (300, 300), (100, -100), (-300, -300), (0, 5)]:
            assert kd._default_command_timeout(*m) == pytest.approx(sim.command_timeout(*m))


# --- retries: only what is safe to repeat ------------------------------------------------


class TestRetries:
    @staticmethod
    def _deaf(**options: object) -> KheperaSerial:
        """A driver whose every reply arrives garbled."""
        url = "khepera-sim://?arena=I&direction=reply&garble=1&fault_seed=1"
        return KheperaSerial(url, timing="polls", check_version=False, **options)  # type: ignore[arg-type]

    def test_a_read_is_retried_then_raises(self) -> None:
        with self._deaf(retries=2) as kh:
            with pytest.raises(ProtocolError) as info:
                kh.wheels()
            assert info.value.received  # the garbled bytes are kept
            assert kh.port.firmware.stats.executed == {"H": 3}
            assert kh.stats.retries == 2 and kh.stats.resyncs == 3 and kh.stats.raised == 1

    def test_a_motion_command_is_never_repeated_but_a_stop_is(self) -> None:
        with self._deaf(retries=2) as kh:
            with pytest.raises(ProtocolError):
                kh.set_targets(100, 100)
            assert kh.port.firmware.stats.executed == {"C": 1}
            with pytest.raises(ProtocolError):
                kh.set_speeds(3, 3)
            assert kh.port.firmware.stats.executed["D"] == 1
            with pytest.raises(ProtocolError):
                kh.stop()
            assert kh.port.firmware.stats.executed["D"] == 1 + 3

    def test_a_failed_target_command_in_move_stops_the_motors(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        with KheperaSerial("khepera-sim://?arena=I", timing="polls", retries=1) as kh:
            fw = kh.port.firmware
            execute = fw.execute

            def garble_c(line: bytes) -> bytes:  # obeys C, but its reply comes out wrong
                reply = execute(line)
                return b"c?\r\n" if line.startswith(b"C") else reply

            monkeypatch.setattr(fw, "execute", garble_c)
            with pytest.raises(ProtocolError, match="'C'") as info:
                kh.move(100, 100)
            assert info.value.received == b"c?\r\n"
            assert fw.stats.executed["C"] == 1 and fw.stats.executed["D"] == 1
            assert fw.status().left_mode == kp.MODE_SPEED  # stopped

    def test_a_reply_later_than_the_timeout_raises_protocol_timeout(self) -> None:
        url = "khepera-sim://?arena=I&delay=1&delay_s=5.0"
        with KheperaSerial(url, check_version=False, timeout=0.1, retries=1) as kh:
            with pytest.raises(ProtocolTimeout):
                kh.wheels()
            assert kh.stats.failures == {"timeout": 2}

    def test_a_delayed_reply_within_the_timeout_is_fine(self) -> None:
        url = "khepera-sim://?arena=I&delay=1&delay_s=0.02"
        with KheperaSerial(url, timeout=5.0) as kh:  # the reply comes after 0.02 s
            assert kh.wheels() == (0, 0)
            assert kh.stats.failures == {}

    def test_confirm_needs_two_equal_replies(self) -> None:
        with open_robot("khepera-sim://?arena=I&noise=3&hold=0", confirm=True, retries=2) as kh:
            assert isinstance(kh, KheperaSerial)
            with pytest.raises(ProtocolError, match="agreed"):
                kh.proximity()  # fresh noise at every read never agrees
            assert kh.stats.disagreements > 0
            assert kh.wheels() == (0, 0)


# --- the fault soak (criterion 2) --------------------------------------------------------


def _soak(
    *, confirm: bool | int, n_commands: int, seed: int, faults: str = "garble=0.01"
) -> dict[str, int]:
    """Drive ``n_commands`` commands through a faulty line (by default 1% of bytes
    garbled both ways).

    Every value the driver returns is compared with the emulator's ground
    truth. Returns the counts.
    """
    url = f"khepera-sim://?arena=I&seed=0&noise=0&{faults}&fault_seed={seed}"
    rng = np.random.default_rng(seed)
    counts = {"calls": 0, "ok": 0, "wrong": 0, "protocol_error": 0, "timeout": 0}
    kh = KheperaSerial(url, timing="polls", confirm=confirm, retries=3, check_version=False)
    fw: Firmware = kh.port.firmware
    sim = fw.backend.sim  # type: ignore[attr-defined]
    ops = ["B", "E", "H", "K", "N", "O", "G", "move"]
    weights = np.array([1, 1, 3, 2, 2, 1, 2, 0.3])
    with kh:
        while kh.stats.commands < n_commands:
            op = ops[int(rng.choice(len(ops), p=weights / weights.sum()))]
            counts["calls"] += 1
            try:
                if op == "B":
                    good = kh.bios() == ("5.02", "5")
                elif op == "E":
                    good = kh.speeds() == fw.backend.speeds()
                elif op == "H":
                    good = kh.wheels() == sim.wheels()
                elif op == "K":
                    status = kh.status()
                    good = status == fw.status()  # K only steps a moving robot
                elif op == "N":
                    good = kh.proximity() == sim.proximity()
                elif op == "O":
                    good = kh.ambient() == (500,) * 8
                elif op == "G":
                    values = tuple(int(v) for v in rng.integers(-(10**6), 10**6, size=2))
                    kh.set_counters(*values)
                    good = sim.wheels() == values
                else:
                    result = kh.move(*ACTIONS_2D[int(rng.integers(6))])
                    good = result.wheels == sim.wheels()
            except ProtocolTimeout:
                counts["timeout"] += 1
                continue
            except ProtocolError:
                counts["protocol_error"] += 1
                continue
            counts["ok" if good else "wrong"] += 1
        stats = kh.stats
        counts |= {
            "commands": stats.commands,
            "exchanges": stats.exchanges,
            "failed_exchanges": sum(stats.failures.values()),
            "resyncs": stats.resyncs,
            "retries": stats.retries,
            "raised": stats.raised,
            "garbled": fw.stats.garbled_in + fw.stats.garbled_out,
            "dropped": fw.stats.dropped_in + fw.stats.dropped_out,
            "delayed": fw.stats.delayed,
        }
    return counts


@pytest.fixture
def no_hang() -> Iterator[None]:
    """A last guard: should a soak ever hang, dump the stacks and end the run.

    Not a timing assertion: the limit is far beyond any run's length; it only
    turns a hang into a failure with tracebacks instead of a stuck job.
    """
    faulthandler.dump_traceback_later(600, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


@pytest.mark.usefixtures("no_hang")
class TestFaultSoak:
    def test_ten_thousand_commands_at_one_percent_corruption(self) -> None:
        counts = _soak(confirm=True, n_commands=10_000, seed=8)
        assert counts["commands"] >= 10_000
        # no wrong value accepted
        assert counts["wrong"] == 0
        # every call either returned a right value or raised ProtocolError
        assert counts["ok"] + counts["protocol_error"] + counts["timeout"] == counts["calls"]
        assert counts["raised"] == counts["protocol_error"] + counts["timeout"]
        # the line was really corrupted, and what failed was resynchronised
        assert counts["garbled"] > 0.005 * 20 * counts["exchanges"]
        assert counts["failed_exchanges"] > 100
        assert counts["resyncs"] == counts["failed_exchanges"]
        # most failures were mended by a safe retry; what was not, raised
        assert counts["retries"] > 10 * counts["raised"]
        assert counts["ok"] > 0.95 * counts["calls"]

    def test_dropped_bytes_and_delayed_replies(self) -> None:
        # A lost digit repeats more easily than a garbled one: three replies must agree.
        counts = _soak(
            confirm=3, n_commands=3_000, seed=3, faults="drop=0.01&delay=0.01&delay_s=0.02"
        )
        assert counts["wrong"] == 0
        assert counts["dropped"] > 0 and counts["delayed"] > 0
        assert counts["ok"] + counts["protocol_error"] + counts["timeout"] == counts["calls"]
        assert counts["raised"] == counts["protocol_error"] + counts["timeout"]
        assert counts["resyncs"] == counts["failed_exchanges"] > 0
        assert counts["ok"] > 0.95 * counts["calls"]

    def test_without_confirmation_corrupted_digits_slip_through(self) -> None:
        # Why ``confirm`` exists: syntax alone cannot catch a digit garbled into a digit.
        counts = _soak(confirm=False, n_commands=3_000, seed=8)
        assert counts["wrong"] > 0
        assert (
            counts["ok"] + counts["wrong"] + counts["protocol_error"] + counts["timeout"]
            == counts["calls"]
        )


# --- the motion routine through the emulator (criterion 3) -----------------------------


class TestMotionRoutine:
    @pytest.mark.parametrize("arena", ["I", "II"])
    def test_300_actions_through_the_url_match_the_simulator(self, arena: str) -> None:
        direct = motion_routine(
            KheperaSim(experiment_arena(arena), seed=0), actions=ACTIONS_2D, steps=300, seed=1
        )
        # Fresh sensor noise at every read cannot be confirmed by a second read
        # (nor read twice without changing the noise draws): one read per state.
        with open_robot(f"khepera-sim://?arena={arena}&seed=0&hold=0", confirm=False) as kh:
            emulated = motion_routine(kh, actions=ACTIONS_2D, steps=300, seed=1)
        assert len(emulated.rows) == 300
        assert [r.stall for r in emulated.rows] == [r.stall for r in direct.rows]
        # with fresh sensor noise at every read, the whole log is the same
        assert [r.after for r in emulated.rows] == [r.after for r in direct.rows]
        if arena == "II":
            assert direct.stalls > 10  # the comparison has stalls to compare

    def test_300_actions_over_a_pseudo_terminal_match_the_simulator(self) -> None:
        direct = motion_routine(KheperaSim("II", seed=0), actions=ACTIONS_2D, steps=300, seed=2)
        with (
            serve_pty(KheperaSim("II", seed=0), hold_readings=False) as path,
            open_robot(path, timing="polls", timeout=PTY_TIMEOUT, confirm=False) as kh,
        ):
            emulated = motion_routine(kh, actions=ACTIONS_2D, steps=300, seed=2)
        assert [r.stall for r in emulated.rows] == [r.stall for r in direct.rows]
        assert direct.stalls > 10


# --- other ports and URLs --------------------------------------------------------------


class TestPorts:
    def test_spy_url_logs_the_traffic(self, tmp_path: Path) -> None:
        log = tmp_path / "spy.txt"
        fw = Firmware(SimBackend(KheperaSim("I", seed=0)))
        with (
            serve_pty(fw) as path,
            # Unconfirmed, so that each call is one exchange to compare with the log.
            KheperaSerial(f"spy://{path}?file={log}", timeout=PTY_TIMEOUT, confirm=False) as kh,
        ):
            assert kh.wheels() == (0, 0)
        sent, received = bytearray(), bytearray()
        for line in log.read_text().splitlines():  # a hexdump, one line per chunk
            parts = line.split()
            if len(parts) > 3 and parts[1] in ("TX", "RX"):
                chunk = bytes(int(h, 16) for h in parts[3:19] if re.fullmatch("[0-9A-F]{2}", h))
                (sent if parts[1] == "TX" else received).extend(chunk)
        assert sent == b"B\rH\r"
        assert received == b"b,5.02,5\r\nh,0,0\r\n"

    def test_socket_url(self) -> None:
        fw = Firmware(SimBackend(KheperaSim("I", seed=0)))
        server = socket.create_server(("127.0.0.1", 0))
        server.settimeout(5)
        stop = threading.Event()

        def bridge() -> None:
            conn, _ = server.accept()
            conn.settimeout(0.05)
            with conn:
                while not stop.is_set():
                    try:
                        data = conn.recv(4096)
                    except TimeoutError:
                        continue
                    if not data:
                        return
                    for reply in fw.feed(data):
                        conn.sendall(reply.data)

        thread = threading.Thread(target=bridge, daemon=True)
        thread.start()
        port = server.getsockname()[1]
        try:
            with KheperaSerial(
                f"socket://127.0.0.1:{port}", timing="polls", timeout=PTY_TIMEOUT
            ) as kh:
                assert kh.move(100, -100).wheels == (100, -100)
        finally:
            stop.set()
            thread.join(timeout=5)
            server.close()
        assert not thread.is_alive()

    def test_a_wrong_baud_rate_is_a_protocol_error(self) -> None:
        with serve_pty(KheperaSim("I", seed=0), baudrate=9600) as path:
            with pytest.raises(ProtocolError):
                KheperaSerial(path, baudrate=19200, timeout=0.05, retries=0)
            with KheperaSerial(path, baudrate=9600, timeout=PTY_TIMEOUT) as kh:  # the right speed
                assert kh.version == ("5.02", "5")

    def test_open_robot_times_by_the_clock_on_a_device(self) -> None:
        with (
            serve_pty(KheperaSim("I", seed=0)) as path,
            open_robot(path, timeout=PTY_TIMEOUT) as kh,
        ):
            assert isinstance(kh, KheperaSerial) and kh.timing == "wall"
        with open_robot("khepera-sim://") as kh:
            assert isinstance(kh, KheperaSerial) and kh.timing == "polls"

    def test_bad_options(self) -> None:
        with pytest.raises(kp.CommandError, match="timing"):
            KheperaSerial("khepera-sim://", timing="fast")  # type: ignore[arg-type]
        with pytest.raises(kp.CommandError, match="retries"):
            KheperaSerial("khepera-sim://", retries=-1)
        with pytest.raises(kp.CommandError, match="confirm"):
            KheperaSerial("khepera-sim://", confirm=0)
        with pytest.raises(kp.CommandError, match="timeout"):
            KheperaSerial("khepera-sim://", timeout=None)  # type: ignore[arg-type]
        with pytest.raises(serial.SerialException, match="unknown option"):
            KheperaSerial("khepera-sim://?speed=3")

    def test_errors_are_robot_errors(self) -> None:
        assert issubclass(ProtocolTimeout, ProtocolError)
        assert issubclass(ProtocolError, RobotError)
        assert issubclass(kp.CommandError, RobotError)


# --- the defaults accept nothing unconfirmed (issue 15) --------------------------------


def _rewrite(
    monkeypatch: pytest.MonkeyPatch,
    fw: Firmware,
    *,
    commands: dict[bytes, bytes] | None = None,
    replies: dict[bytes, bytes] | None = None,
) -> None:
    """Corrupt each given command line (obeyed as rewritten) or reply, once."""
    commands, replies = dict(commands or {}), dict(replies or {})
    execute = fw.execute

    def corrupted(line: bytes) -> bytes:
        line = commands.pop(line, line)
        reply = execute(line)
        return replies.pop(reply, reply)

    monkeypatch.setattr(fw, "execute", corrupted)


def _at_rest(fw: Firmware) -> bool:
    return (
        fw.status().left_mode == kp.MODE_SPEED
        and fw._set_speeds == (0, 0)
        and (fw.backend.speeds() == (0, 0))
    )


@pytest.fixture
def kh() -> Iterator[KheperaSerial]:
    with KheperaSerial("khepera-sim://?arena=I&noise=0", timing="polls") as driver:
        yield driver


class TestVerifiedSettings:
    def test_the_defaults_confirm(self, kh: KheperaSerial) -> None:
        assert kh.confirm and kh.agree == 2

    def test_a_stop_garbled_into_another_speed_is_sent_again(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        kh.set_speeds(5, 5)
        for _ in range(10):
            kh.status()
        _rewrite(monkeypatch, fw, commands={b"D,0,0": b"D,8,0"})  # obeyed, answered "d"
        kh.stop()
        assert _at_rest(fw)
        assert kh.stats.stop_resends == 1

    def test_stop_waits_until_the_wheels_rest(self, kh: KheperaSerial) -> None:
        fw = kh.port.firmware
        kh.set_speeds(40, -40)
        for _ in range(10):
            kh.status()
        assert fw.backend.speeds() == (40, -40)
        kh.stop()
        assert _at_rest(fw)

    def test_a_stop_that_never_brings_the_wheels_to_rest_raises(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        monkeypatch.setattr(fw.backend, "speeds", lambda: (3, 0))  # a wheel that keeps turning
        with pytest.raises(ProtocolError, match="rest"):
            kh.stop()

    def test_a_corrupted_set_counters_is_sent_again(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        _rewrite(monkeypatch, fw, commands={b"G,3376,2961": b"G,337,2961"})
        kh.set_counters(3376, 2961)
        assert fw.backend.wheels() == (3376, 2961)
        assert kh.stats.counter_resends == 1

    def test_counters_that_never_read_back_raise(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        monkeypatch.setattr(fw.backend, "set_counters", lambda left, right: None)  # ignores G
        with pytest.raises(ProtocolError, match="never read back"):
            kh.set_counters(10, 20)
        assert fw.stats.executed["G"] == kh.retries + 1

    def test_a_stall_leaves_the_robot_stopped_even_when_its_stop_is_garbled(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        with KheperaSerial("khepera-sim://?arena=II&noise=0", timing="polls") as kh:
            fw = kh.port.firmware
            assert not kh.move(300, 300).stalled
            _rewrite(monkeypatch, fw, commands={b"D,0,0": b"D,5,0"})
            result = kh.move(300, 300)
            assert result.stalled and result.wheels == (600, 600) == fw.backend.wheels()
            assert _at_rest(fw)

    def test_a_rejected_target_command_is_sent_again(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        execute = fw.execute
        rejected = []

        def reject_first_c(line: bytes) -> bytes:
            if line.startswith(b"C") and not rejected:
                rejected.append(line)
                return kp.PROTOCOL_ERROR  # not obeyed
            return execute(line)

        monkeypatch.setattr(fw, "execute", reject_first_c)
        result = kh.move(100, 100)
        assert rejected == [b"C,100,100"]
        assert not result.stalled and result.wheels == (100, 100) == fw.backend.wheels()
        assert fw.stats.executed["C"] == 1

    def test_a_target_corrupted_on_the_line_is_corrected(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        _rewrite(monkeypatch, fw, commands={b"C,100,100": b"C,190,100"})  # obeyed, answered "c"
        result = kh.move(100, 100)
        assert not result.stalled and result.wheels == (100, 100) == fw.backend.wheels()
        assert kh.stats.target_resends == 1 and fw.stats.executed["C"] == 2

    def test_a_target_always_corrupted_raises_and_stops(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        execute = fw.execute
        monkeypatch.setattr(fw, "execute", lambda line: execute(line.replace(b"C,100", b"C,190")))
        with pytest.raises(ProtocolError, match="holds the target"):
            kh.move(100, 100)
        assert fw.stats.executed["C"] == kh.retries + 1
        assert _at_rest(fw)

    def test_a_robot_at_rest_at_another_target_raises(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        # Reaching the wrong target before the early checks see it: a raise, not a value.
        fw = kh.port.firmware
        monkeypatch.setattr(kd, "VERIFY_POLLS", 0)
        _rewrite(monkeypatch, fw, commands={b"C,100,100": b"C,110,100"})
        with pytest.raises(ProtocolError, match="corrupted"):
            kh.move(100, 100)
        assert _at_rest(fw)


class TestConfirmedReadings:
    def test_a_lost_digit_in_the_counters_is_not_accepted(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        fw.backend.set_counters(-3980, 7)
        _rewrite(monkeypatch, fw, replies={b"h,-3980,7\r\n": b"h,-398,7\r\n"})
        assert kh.wheels() == (-3980, 7)
        assert kh.stats.disagreements == 1

    def test_a_lost_digit_in_a_sensor_is_not_accepted(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        values = (113, 20, 30, 40, 50, 60, 70, 80)
        monkeypatch.setattr(fw, "_do_N", lambda: values)
        good = kp.format_reply("n", *values)
        _rewrite(monkeypatch, fw, replies={good: good.replace(b"113", b"13")})
        assert kh.proximity() == values

    def test_without_confirmation_the_lost_digit_is_accepted(
        self, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        # The contrast: what confirm=False (the old default) returns.
        with KheperaSerial("khepera-sim://?noise=0", timing="polls", confirm=False) as kh:
            fw = kh.port.firmware
            fw.backend.set_counters(-3980, 7)
            _rewrite(monkeypatch, fw, replies={b"h,-3980,7\r\n": b"h,-398,7\r\n"})
            assert kh.wheels() == (-398, 7)

    def test_a_known_value_needs_one_reply(self, kh: KheperaSerial) -> None:
        fw = kh.port.firmware
        kh.set_counters(12, 34)
        before = fw.stats.executed["H"]
        assert kh.wheels() == (12, 34)
        assert fw.stats.executed["H"] == before + 1

    def test_an_expected_value_once_contradicted_needs_a_consensus(
        self, kh: KheperaSerial, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        fw = kh.port.firmware
        kh.set_counters(0, 0)  # the driver now expects (0, 0)
        fw.backend.set_counters(3, 0)  # the robot holds other counters
        execute = fw.execute
        replies = iter([None, b"h,0,0\r\n"])  # the second H reply garbled into the expected

        def garble_second(line: bytes) -> bytes:
            reply = execute(line)
            return (next(replies, None) or reply) if line == b"H" else reply

        monkeypatch.setattr(fw, "execute", garble_second)
        assert kh.wheels() == (3, 0)

    def test_an_unknown_value_needs_two_agreeing_replies(self, kh: KheperaSerial) -> None:
        fw = kh.port.firmware
        fw.backend.set_counters(5, 6)
        assert kh.wheels() == (5, 6)
        assert fw.stats.executed["H"] == 2

    def test_a_line_that_shows_corruption_asks_for_more_replies(self) -> None:
        url = "khepera-sim://?noise=0&garble=0.02&fault_seed=5"
        with KheperaSerial(url, timing="polls", check_version=False) as kh:
            assert kh._votes_needed("N") == 2  # nothing seen yet
            for _ in range(30):
                with contextlib.suppress(ProtocolError):
                    kh.proximity()
            assert kh.stats.failures
            assert 2 < kh._votes_needed("N") <= kd.MAX_VOTES


def _defaults_soak(faults: str, *, n_commands: int, seed: int) -> dict[str, int]:
    """Moves, stops of a turning robot, counters and sensors through a faulty line,
    with the driver's defaults; every value compared with the emulator's truth."""
    url = f"khepera-sim://?arena=II&seed=0&noise=0&{faults}&fault_seed={seed}"
    rng = np.random.default_rng(seed)
    counts = {"calls": 0, "ok": 0, "wrong": 0, "turning": 0, "raised": 0}
    with KheperaSerial(url, timing="polls", check_version=False) as kh:
        fw: Firmware = kh.port.firmware
        sim = fw.backend.sim  # type: ignore[attr-defined]
        while kh.stats.commands < n_commands:
            op = int(rng.integers(6))
            counts["calls"] += 1
            try:
                if op == 0:
                    good = kh.wheels() == sim.wheels()
                elif op == 1:
                    good = kh.proximity() == sim.proximity()
                elif op == 2:
                    values = (int(rng.integers(-5000, 5000)), int(rng.integers(-5000, 5000)))
                    kh.set_counters(*values)
                    good = sim.wheels() == values
                elif op == 3:
                    result = kh.move(*ACTIONS_2D[int(rng.integers(6))])
                    good = result.wheels == sim.wheels()
                    if result.stalled and not _at_rest(fw):
                        counts["turning"] += 1
                elif op == 4:
                    good = kh.speeds() == fw.backend.speeds()
                else:
                    with contextlib.suppress(ProtocolError):
                        kh.set_speeds(int(rng.integers(1, 30)), int(rng.integers(-30, 30)))
                        for _ in range(5):
                            kh.status()
                    kh.stop()
                    good = _at_rest(fw)
                    counts["turning"] += not good
            except ProtocolError:
                counts["raised"] += 1
                continue
            counts["ok" if good else "wrong"] += 1
        counts["dropped"] = fw.stats.dropped_in + fw.stats.dropped_out
        counts["garbled"] = fw.stats.garbled_in + fw.stats.garbled_out
    return counts


@pytest.mark.usefixtures("no_hang")
class TestDefaultsSoak:
    @pytest.mark.parametrize(
        ("faults", "seed"),
        [
            ("garble=0.01&drop=0.01", 1),
            ("garble=0.05", 2),
            ("drop=0.05", 3),
        ],
    )
    def test_no_wrong_value_and_no_turning_robot(self, faults: str, seed: int) -> None:
        counts = _defaults_soak(faults, n_commands=2_000, seed=seed)
        assert counts["wrong"] == 0
        assert counts["turning"] == 0
        assert counts["ok"] + counts["raised"] == counts["calls"]
        assert counts["ok"] > counts["calls"] // 2  # the line still does its work
        assert counts["garbled"] + counts["dropped"] > 0


# --- the line fails: every failure a ProtocolError, its cause chained (issue 15, item 7) ---


class TestBrokenLines:
    def test_a_peer_that_hangs_up_is_a_link_error(self) -> None:
        server = PtyServer(Firmware(SimBackend(KheperaSim("I", seed=0))))
        server.start()
        try:
            with KheperaSerial(server.path, timeout=PTY_TIMEOUT) as kh:
                assert kh.wheels() == (0, 0)
                server.hang_up()
                with pytest.raises(LinkError) as info:
                    kh.wheels()
                assert isinstance(info.value.__cause__, OSError)  # EIO, or pyserial's wrapper
                assert kh.stats.raised == 1
        finally:
            server.close()

    def test_a_peer_that_stops_reading_is_a_protocol_timeout(self) -> None:
        server = PtyServer(Firmware(SimBackend(KheperaSim("I", seed=0))))
        server.start()
        try:
            with KheperaSerial(server.path, timeout=0.2, retries=1) as kh:
                server.pause_reading()
                # Fill the terminal's buffers until writes stay refused (the
                # kernel moves bytes between its buffers for a while after a refusal).
                filled, refused = 0, 0
                while refused < 5 and filled < 10**8:
                    try:
                        filled += os.write(kh.port.fd, b"," * 4096)
                        refused = 0
                    except BlockingIOError:
                        refused += 1
                        time.sleep(0.05)
                assert filled > 0
                with pytest.raises(ProtocolTimeout) as info:
                    kh.set_led(0, 1)
                assert isinstance(info.value.__cause__, serial.SerialTimeoutException)
                assert "stopped reading" in str(info.value)
        finally:
            server.close()

    def test_a_closed_port_is_a_link_error(self) -> None:
        kh = KheperaSerial("khepera-sim://", timing="polls")
        kh.close()
        with pytest.raises(LinkError) as info:
            kh.wheels()
        assert isinstance(info.value.__cause__, serial.SerialException)


class TestOpening:
    @pytest.mark.parametrize("url", ["bogus://x", "/dev/no-such-khepera", "socket://"])
    def test_a_port_that_does_not_open_is_a_port_error(self, url: str) -> None:
        with pytest.raises(PortError, match="cannot open") as info:
            open_robot(url)
        assert isinstance(info.value, ProtocolError) and isinstance(info.value, ValueError)
        assert info.value.__cause__ is not None

    @pytest.mark.parametrize(
        ("options", "error"),
        [
            ({"timeout": float("inf")}, ValueError),
            ({"timeout": float("nan")}, ValueError),
            ({"timeout": True}, TypeError),
            ({"poll_period": -1.0}, ValueError),
            ({"retries": 2.0}, TypeError),
            ({"retries": 10**6}, ValueError),
            ({"confirm": "yes"}, TypeError),
            ({"confirm": 99}, ValueError),
            ({"baudrate": "9600"}, TypeError),
            ({"baudrate": 0}, ValueError),
            ({"command_timeout": 3.0}, TypeError),
        ],
    )
    def test_bad_options_are_command_errors(self, options: dict, error: type) -> None:
        with pytest.raises(kp.CommandError) as info:
            KheperaSerial("khepera-sim://", **options)
        assert isinstance(info.value, error) and isinstance(info.value, RobotError)

    def test_an_unknown_serial_option_is_a_port_error(self) -> None:
        with pytest.raises(PortError, match="no_such_option"):
            KheperaSerial("khepera-sim://", no_such_option=1)

    def test_bad_arguments_are_command_errors(self, kh: KheperaSerial) -> None:
        for call, error in [
            (lambda: KheperaSerial(None), TypeError),  # type: ignore[arg-type]
            (lambda: open_robot(3), TypeError),  # type: ignore[arg-type]
            (lambda: kh.move("100", 0), TypeError),  # type: ignore[arg-type]
            (lambda: kh.move(2**31, 0), ValueError),
            (lambda: kh.set_counters(0.5, 0), TypeError),  # type: ignore[arg-type]
            (lambda: kh.set_speeds(128, 0), ValueError),
            (lambda: kh.set_led(3, 1), ValueError),
        ]:
            with pytest.raises(kp.CommandError) as info:
                call()
            assert isinstance(info.value, error)
        assert kh.wheels() == (0, 0)  # nothing was sent that moved it

    def test_a_bad_command_timeout_is_a_command_error(self) -> None:
        with (
            KheperaSerial("khepera-sim://", command_timeout=lambda m1, m2: math.nan) as kh,
            pytest.raises(kp.CommandError, match="command_timeout"),
        ):
            kh.move(10, 10)
