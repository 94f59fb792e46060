"""Tests of robot.logs: rows written whole and flushed, read back, killed runs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from robot.logs import COLUMNS, LogError, LogRow, LogWriter, read_log

ROW = LogRow(
    step=0,
    phase="forward",
    action=(100, 100),
    before=(0, 0, *range(8)),
    after=(100, 100, *range(10, 18)),
    stall=True,
    contact=True,
    pred_rev=False,
    pred_q=None,
    rand_rev=True,
)


class TestRoundTrip:
    def test_rows_read_back_equal(self, tmp_path: Path) -> None:
        rows = [ROW, LogRow(1, "reverse", (-100, -100), ROW.after, ROW.before, False)]
        with LogWriter(tmp_path / "a" / "run.csv") as log:
            for r in rows:
                log.write(r)
        assert read_log(tmp_path / "a" / "run.csv") == rows

    def test_each_row_is_on_disk_before_write_returns(self, tmp_path: Path) -> None:
        log = LogWriter(tmp_path / "run.csv")
        log.write(ROW)
        assert read_log(tmp_path / "run.csv") == [ROW]  # without closing the writer
        log.close()

    def test_a_state_of_the_wrong_length_is_refused(self, tmp_path: Path) -> None:
        with LogWriter(tmp_path / "run.csv") as log, pytest.raises(LogError, match="10 values"):
            log.write(LogRow(0, "forward", (1, 1), (0, 0), (0, 0), False))


class TestBadLogs:
    def test_a_missing_file_is_named(self, tmp_path: Path) -> None:
        with pytest.raises(LogError, match="cannot read log"):
            read_log(tmp_path / "nope.csv")

    def test_not_a_log(self, tmp_path: Path) -> None:
        (tmp_path / "x.csv").write_text("a,b\n1,2\n")
        with pytest.raises(LogError, match="not an experiment log"):
            read_log(tmp_path / "x.csv")

    def test_a_truncated_row_is_named_with_its_line(self, tmp_path: Path) -> None:
        path = tmp_path / "run.csv"
        with LogWriter(path) as log:
            log.write(ROW)
            log.write(ROW)
        data = path.read_bytes()
        path.write_bytes(data[:-15])
        with pytest.raises(LogError, match="line 3"):
            read_log(path)

    def test_a_bad_value_is_named(self, tmp_path: Path) -> None:
        path = tmp_path / "run.csv"
        fields = ROW.fields()
        fields[COLUMNS.index("stall")] = "maybe"
        path.write_text(",".join(COLUMNS) + "\n" + ",".join(fields) + "\n")
        with pytest.raises(LogError, match="line 2: column 'stall'"):
            read_log(path)


# A run of the motion routine on a slow fake robot, killed from outside.
_SCRIPT = textwrap.dedent(
    """
    import sys, time
    from robot.routine import motion_routine
    from robot.interface import MoveResult, Robot
    from robot.logs import LogWriter

    class Slow(Robot):
        def __init__(self):
            self.x, self.w = 0, [0, 0]
        def move(self, m1, m2):
            time.sleep(0.002)
            x = min(max(self.x + m1, -400), 400)
            stalled, self.x = x != self.x + m1, x
            self.w = [self.w[0] + m1, self.w[1] + m2]
            return MoveResult(stalled, tuple(self.w), 0.1)
        def reset_counters(self):
            self.w = [0, 0]
        def wheels(self):
            return tuple(self.w)
        def proximity(self):
            return (max(0, self.x), max(0, -self.x), *(7,) * 6)

    log = LogWriter(sys.argv[1])
    motion_routine(Slow(), steps=10**6, seed=0, log=log, check_model=False)
    """
)


@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL is POSIX")
def test_a_run_killed_mid_way_leaves_only_complete_rows(tmp_path: Path) -> None:
    path = tmp_path / "run.csv"
    proc = subprocess.Popen([sys.executable, "-c", _SCRIPT, str(path)])
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if path.exists() and path.read_bytes().count(b"\n") > 300:
                break
            time.sleep(0.05)
        else:
            pytest.fail("the run wrote fewer than 300 rows in 60 s")
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    rows = read_log(path)  # raises on any incomplete or malformed row
    assert len(rows) >= 300
    assert [r.step for r in rows] == list(range(len(rows)))
    assert all(len(r.before) == len(r.after) == 10 for r in rows)
