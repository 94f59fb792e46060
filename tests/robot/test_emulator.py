"""The firmware emulator: the command interpreter, its faults, the pseudo-terminal and the URL."""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import pytest
import serial

from robot import protocol as kp
from robot.emulator import (
    Faults,
    Firmware,
    PtyServer,
    SimBackend,
    firmware_from_url,
    open_url,
    registered,
    serve_pty,
)
from robot.sim import KheperaSim


def _firmware(arena: str = "I", **options: object) -> Firmware:
    noise = options.pop("noise", 0.0)
    return Firmware(SimBackend(KheperaSim(arena, seed=0, noise=noise)), **options)  # type: ignore[arg-type]


def _replies(fw: Firmware, data: bytes) -> list[bytes]:
    return [r.data for r in fw.feed(data)]


class TestInterpreter:
    def test_replies_to_every_command(self) -> None:
        fw = _firmware()
        out = _replies(fw, b"B\rC,10,10\rD,0,0\rE\rG,1,2\rH\rK\rL,0,1\rN\rO\r")
        assert [line[:1] for line in out] == [bytes([c]) for c in b"bcdeghklno"]
        assert all(line.endswith(b"\r\n") for line in out)
        assert fw.stats.executed == dict.fromkeys("BCDEGHKLNO", 1)

    def test_bytes_may_come_in_pieces(self) -> None:
        fw = _firmware()
        assert _replies(fw, b"G,1") == []
        assert _replies(fw, b"2,3\r") == [b"g\r\n"]
        assert _replies(fw, b"H\r\n") == [b"h,12,3\r\n"]  # CR LF ends one command

    def test_errors(self) -> None:
        fw = _firmware()
        assert _replies(fw, b"Q\rC,1\rc,1,1\r\xff\r") == [
            kp.UNKNOWN_COMMAND,
            kp.PROTOCOL_ERROR,
            kp.UNKNOWN_COMMAND,
            kp.UNKNOWN_COMMAND,
        ]
        assert fw.stats.errors == 4 and fw.stats.executed == {}

    def test_an_overlong_line_is_thrown_away(self) -> None:
        fw = _firmware()
        assert _replies(fw, b"H" * 200 + b"\rH\r") == [kp.PROTOCOL_ERROR, b"h,0,0\r\n"]

    def test_resync_bytes_make_a_partial_command_an_error(self) -> None:
        fw = _firmware()
        assert _replies(fw, b"C,100,10") == []  # its CR was lost
        assert _replies(fw, b",\r") == [kp.PROTOCOL_ERROR]  # what the driver sends
        assert fw.stats.executed == {}
        assert _replies(fw, b",\r") == [kp.UNKNOWN_COMMAND]  # an empty buffer answers too

    def test_time_advances_only_with_status_polls_of_a_moving_robot(self) -> None:
        fw = _firmware()
        sim = fw.backend.sim  # type: ignore[attr-defined]
        _replies(fw, b"K\rH\rN\r")
        assert sim.time == 0.0  # at rest: nothing moves
        _replies(fw, b"C,300,300\rH\rH\r")
        assert sim.time == 0.0
        _replies(fw, b"K\r")
        assert sim.time == pytest.approx(sim.dt)  # one poll, one time step
        polls = 1
        for _ in range(500):
            polls += 1
            if _replies(fw, b"K\r")[0][:4] == b"k,1,":
                break
        assert sim.wheels() == (300, 300)
        assert sim.time == pytest.approx(polls * sim.dt) == pytest.approx(fw.stats.time)
        _replies(fw, b"K\rK\r")
        assert sim.time == pytest.approx(polls * sim.dt)  # on target: at rest again

    def test_realtime_follows_the_clock(self) -> None:
        now = [0.0]
        fw = _firmware(realtime=True, clock=lambda: now[0])
        sim = fw.backend.sim  # type: ignore[attr-defined]
        now[0] = 10.0
        _replies(fw, b"H\rC,300,300\r")  # at rest: the ten seconds pass unseen
        assert sim.time == 0.0
        now[0] += 0.2
        _replies(fw, b"H\r")  # any command catches up, not only K
        assert sim.time == pytest.approx(0.2)
        assert 0 < sim.wheels()[0] < 300
        now[0] += 0.005
        _replies(fw, b"H\r")
        assert sim.time == pytest.approx(0.2)  # less than a time step: carried over
        now[0] += 3.0
        assert _replies(fw, b"K\r")[0].startswith(b"k,1,1,0,1,1,0")
        assert sim.wheels() == (300, 300)
        assert sim.time < 1.0  # stepped only until on target

    def test_a_stopped_robot_runs_until_its_wheels_rest(self) -> None:
        fw = _firmware()
        sim = fw.backend.sim  # type: ignore[attr-defined]
        _replies(fw, b"D,10,10\r" + b"K\r" * 5)
        assert _replies(fw, b"E\r") == [b"e,10,10\r\n"]
        _replies(fw, b"D,0,0\r")
        assert _replies(fw, b"E\r") == [b"e,10,10\r\n"]  # no time has passed yet
        t = sim.time
        _replies(fw, b"K\r")
        assert sim.time > t  # still turning: the poll runs the robot on
        for _ in range(100):
            if _replies(fw, b"K\rE\r")[1] == b"e,0,0\r\n":
                break
        assert _replies(fw, b"E\r") == [b"e,0,0\r\n"]
        t = sim.time
        _replies(fw, b"K\rK\r")
        assert sim.time == t  # at rest: nothing moves

    def test_a_longer_poll_period(self) -> None:
        fw = _firmware(poll_dt=0.1)
        _replies(fw, b"D,10,10\rK\r")
        assert fw.backend.sim.time == pytest.approx(0.1)  # type: ignore[attr-defined]
        with pytest.raises(kp.CommandError, match="poll_dt"):
            _firmware(poll_dt=0.0)

    def test_speeds_are_in_pulses_per_ten_milliseconds(self) -> None:
        fw = _firmware()
        _replies(fw, b"D,5,-3\r")
        assert fw.backend.sim.mode == "speed"  # type: ignore[attr-defined]
        for _ in range(30):
            _replies(fw, b"K\r")
        assert _replies(fw, b"E\r") == [b"e,5,-3\r\n"]

    def test_held_readings(self) -> None:
        held = _firmware(noise=5.0)
        assert _replies(held, b"N\r") == _replies(held, b"N\r")
        fresh = _firmware(noise=5.0, hold_readings=False)
        assert _replies(fresh, b"N\r") != _replies(fresh, b"N\r")
        first = _replies(held, b"N\r")
        _replies(held, b"C,100,100\rK\r")  # the robot moved: a new sample
        assert _replies(held, b"N\r") != first

    def test_the_leds(self) -> None:
        fw = _firmware()
        _replies(fw, b"L,1,1\rL,0,2\rL,0,2\rL,0,2\r")
        assert fw.leds == (1, 1)


class TestFaults:
    def test_rates_are_checked(self) -> None:
        with pytest.raises(kp.CommandError, match="drop"):
            Faults(drop=1.5)
        with pytest.raises(kp.CommandError, match="delay_s"):
            Faults(delay_s=-1)
        with pytest.raises(kp.CommandError, match="delay_s"):
            Faults(delay_s=float("inf"))  # a reply held back for ever
        with pytest.raises(kp.CommandTypeError, match="garble"):
            Faults(garble="0.1")  # type: ignore[arg-type]
        with pytest.raises(kp.CommandError, match="drop"):
            Faults(drop=float("nan"))

    def test_garbled_and_dropped_bytes_at_their_rates(self) -> None:
        fw = _firmware(faults=Faults(drop=0.05, garble=0.05, to_robot=False), seed=3)
        n = 0
        for _ in range(400):
            n += len(b"N\r") and len(kp.format_reply("n", *fw.backend.proximity()))
            fw.feed(b"N\r")
        stats = fw.stats
        assert stats.executed == {"N": 400}  # commands arrive intact
        assert stats.dropped_in == stats.garbled_in == 0
        assert 0.03 * n < stats.dropped_out < 0.07 * n
        assert 0.03 * n < stats.garbled_out < 0.07 * n

    def test_faults_to_the_robot(self) -> None:
        fw = _firmware(faults=Faults(garble=0.2, from_robot=False), seed=1)
        replies = [r.data for _ in range(200) for r in fw.feed(b"H\r")]
        assert fw.stats.garbled_in > 0 and fw.stats.garbled_out == 0
        # replies are never garbled: right answers to what arrived, or error lines
        assert all(r.isascii() and r.endswith(b"\r\n") and r.count(b"\r") == 1 for r in replies)
        assert {b"h,0,0\r\n", kp.UNKNOWN_COMMAND} <= set(replies)

    def test_the_same_seed_gives_the_same_faults(self) -> None:
        def run(seed: int) -> list[bytes]:
            fw = _firmware(faults=Faults(garble=0.1, drop=0.1, delay=0.5), seed=seed)
            return [r.data + str(r.delay).encode() for _ in range(50) for r in fw.feed(b"N\rH\r")]

        assert run(4) == run(4)
        assert run(4) != run(5)

    def test_delays(self) -> None:
        fw = _firmware(faults=Faults(delay=1.0, delay_s=0.25))
        assert [r.delay for r in fw.feed(b"H\rE\r")] == [0.25, 0.25]
        assert fw.stats.delayed == 2

    def test_unknown_commands(self) -> None:
        fw = _firmware(faults=Faults(unknown=frozenset("NO")))
        assert _replies(fw, b"N\rO\rH\r") == [kp.UNKNOWN_COMMAND, kp.UNKNOWN_COMMAND, b"h,0,0\r\n"]


class TestPseudoTerminal:
    def test_serves_a_real_terminal_and_stops_its_thread(self) -> None:
        before = {t.name for t in threading.enumerate()}
        with serve_pty(KheperaSim("I", seed=0)) as path:
            assert os.path.exists(path)
            names = {t.name for t in threading.enumerate()} - before
            assert any(n.startswith("khepera-pty") for n in names)
            assert all(t.daemon for t in threading.enumerate() if t.name.startswith("khepera-pty"))
            with serial.Serial(path, 9600, stopbits=2, timeout=1) as port:
                port.write(b"G,4,5\rH\r")
                assert port.readline() == b"g\r\n"
                assert port.readline() == b"h,4,5\r\n"
        assert not any(t.name.startswith("khepera-pty") for t in threading.enumerate())

    def test_a_client_may_close_and_reopen(self) -> None:
        with serve_pty(KheperaSim("I", seed=0)) as path:
            for _ in range(2):
                with serial.Serial(path, 9600, stopbits=2, timeout=1) as port:
                    port.write(b"B\r")
                    assert port.readline() == b"b,5.02,5\r\n"

    def test_wire_delay_keeps_the_replies_right(self) -> None:
        with (
            serve_pty(KheperaSim("I", seed=0), wire_delay=True, baudrate=115200) as path,
            serial.Serial(path, 115200, stopbits=2, timeout=1) as port,
        ):
            port.write(b"H\r")
            assert port.readline() == b"h,0,0\r\n"

    def test_wrong_line_settings_garble_the_replies(self) -> None:
        with (
            serve_pty(KheperaSim("I", seed=0)) as path,
            serial.Serial(path, 9600, stopbits=1, timeout=0.2) as port,
        ):
            port.write(b"B\r")
            assert port.read(100)[:10] != b"b,5.02,5\r\n"

    def test_a_peer_that_hangs_up(self) -> None:
        server = PtyServer(_firmware())
        server.start()
        try:
            with serial.Serial(server.path, 9600, stopbits=2, timeout=1) as port:
                port.write(b"H\r")
                assert port.readline() == b"h,0,0\r\n"
                server.hang_up()
                with pytest.raises(OSError):  # EIO, or pyserial's SerialException for it
                    port.write(b"H\r")
                    port.read(10)
        finally:
            server.close()

    def test_a_peer_that_pauses_reading(self) -> None:
        server = PtyServer(_firmware())
        server.start()
        try:
            with serial.Serial(server.path, 9600, stopbits=2, timeout=0.2) as port:
                server.pause_reading()
                port.write(b"H\r")
                assert port.read(10) == b""  # not read, not answered
                server.resume_reading()
                port.timeout = 5
                assert port.readline() == b"h,0,0\r\n"  # read once reading resumes
        finally:
            server.close()

    def test_needs_a_robot(self) -> None:
        with pytest.raises(kp.CommandError, match="serve_pty needs"), serve_pty(object()):
            pass  # pragma: no cover

    def test_an_unknown_baud_rate(self) -> None:
        with pytest.raises(kp.CommandError, match="baud rate"):
            PtyServer(_firmware(), baudrate=12345)


class TestURL:
    @pytest.mark.parametrize("name", ["I", "II", "box"])
    def test_an_arena_name_is_the_experiments_arena(self, name: str) -> None:
        # One name, one arena: the URL's arena I is `reversibility run --arena I`'s.
        from robot.experiment import experiment_arena, make_robot

        sim = firmware_from_url(f"khepera-sim://?arena={name}").backend.sim  # type: ignore[attr-defined]
        with make_robot(name) as run_robot:
            assert sim.arena == experiment_arena(name) == run_robot.arena  # type: ignore[attr-defined]
        if name == "I":
            assert sim.arena.bounds() == (0.0, 0.0, 200.0, 150.0)

    def test_options(self) -> None:
        fw = firmware_from_url(
            "khepera-sim://?arena=II&seed=4&noise=0&drop=0.1&garble=0.2&direction=reply"
            "&delay=0.3&delay_s=0.01&unknown=no&fault_seed=9&hold=0"
        )
        f = fw.faults
        assert (f.drop, f.garble, f.delay, f.delay_s) == (0.1, 0.2, 0.3, 0.01)
        assert (f.to_robot, f.from_robot, f.unknown) == (False, True, frozenset("NO"))
        assert not fw.hold_readings
        sim = fw.backend.sim  # type: ignore[attr-defined]
        assert (sim.arena.name, sim.seed, sim.noise) == ("II", 4, 0.0)

    @pytest.mark.parametrize(
        ("url", "match"),
        [
            ("khepera-sim://?speed=1", "unknown option"),
            ("khepera-sim://?seed=x", "bad option"),
            ("khepera-sim://?direction=up", "bad option"),
            ("khepera-sim://?garble=2", "garble"),
            ("loop://", "expected a URL"),
        ],
    )
    def test_bad_urls(self, url: str, match: str) -> None:
        with pytest.raises((serial.SerialException, kp.CommandError), match=match):
            firmware_from_url(url)

    def test_serial_for_url_inside_registered(self) -> None:
        before = list(serial.protocol_handler_packages)
        with (
            registered(),
            serial.serial_for_url("khepera-sim://?arena=I&seed=0", timeout=0.1) as port,
        ):
            assert "robot.emulator" in serial.protocol_handler_packages
            port.write(b"H\r")
            assert port.read(100) == b"h,0,0\r\n"
            assert port.read(1) == b""  # nothing more will come: returns at once
            assert port.firmware is not None
        assert port.firmware is None
        assert serial.protocol_handler_packages == before

    def test_registered_nests_and_keeps_a_registration_it_did_not_make(self) -> None:
        before = list(serial.protocol_handler_packages)
        with registered():
            with registered():
                pass
            assert serial.protocol_handler_packages.count("robot.emulator") == 1
        assert serial.protocol_handler_packages == before
        serial.protocol_handler_packages.append("robot.emulator")  # the user's own
        try:
            with registered():
                pass
            assert serial.protocol_handler_packages == [*before, "robot.emulator"]
        finally:
            serial.protocol_handler_packages.remove("robot.emulator")

    def test_open_url_needs_the_emulator_scheme(self) -> None:
        with open_url("khepera-sim://?seed=1", timeout=0.1) as port:
            port.write(b"B\r")
            assert port.read(100) == b"b,5.02,5\r\n"
        with pytest.raises(serial.SerialException, match="expected a URL"):
            open_url("loop://")

    def test_import_robot_leaves_pyserial_alone_and_loads_no_pymunk(self) -> None:
        # Issue 14, criterion 5: importing changes no global of another library.
        code = (
            "import sys, serial\n"
            "before = list(serial.protocol_handler_packages)\n"
            "import robot, robot.khepera, robot.emulator, robot.errors\n"
            "assert serial.protocol_handler_packages == before, serial.protocol_handler_packages\n"
            "assert 'pymunk' not in sys.modules, 'pymunk imported'\n"
            "try:\n"
            "    serial.serial_for_url('khepera-sim://', do_not_open=True)\n"
            "except ValueError:\n"
            "    pass\n"
            "else:\n"
            "    raise AssertionError('khepera-sim:// is registered with pyserial')\n"
            "from robot.khepera import KheperaSerial\n"
            "with KheperaSerial('khepera-sim://?arena=I') as kh:\n"
            "    print(kh.version)\n"
            "assert 'pymunk' in sys.modules\n"
            "assert serial.protocol_handler_packages == before\n"
        )
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
        )
        assert out.stdout.strip() == repr(("5.02", "5"))


class TestCommandLine:
    def test_serves_another_process_until_terminated(self) -> None:
        from robot.khepera import KheperaSerial

        command = ["emulator", "--arena", "II", "--polls", "--seconds", "60"]
        proc = subprocess.Popen(
            [sys.executable, "-m", "reversibility_cli", *command],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        try:
            assert proc.stdout is not None
            path = proc.stdout.readline().strip()
            assert path.startswith("/dev/")
            with KheperaSerial(path, timing="polls", timeout=5.0) as kh:
                assert kh.version == ("5.02", "5")
                assert [kh.move(300, 300).stalled for _ in range(2)] == [False, True]
            proc.terminate()
            assert proc.wait(timeout=30) == 0
        finally:
            if proc.poll() is None:  # pragma: no cover - only when the test failed
                proc.kill()
                proc.wait(timeout=30)
