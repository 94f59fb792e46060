"""Tests of :mod:`robot.engine`: process hygiene of ``reproduce`` and ``sweep``.

Each test starts a small job as a subprocess in its own session, kills or
interrupts the parent alone, and checks that no process of the session
remains, that finished runs are kept, and that a rerun does only the rest.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import pytest

from robot.engine import Progress, execute
from robot.errors import EngineError
from robot.reproduce import Plan, reproduce
from tests.support import require

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="reads the process table from /proc"
)

#: How long the processes of a job may outlive its parent (the acceptance bound).
GRACE_S = 10.0

TINY = Plan("tiny", seeds=3, steps={"1d": 300}, arenas=("II",), censor_learning_steps=150,
            censor_steps=60, censor_actions=("1d",))  # fmt: skip
REPRODUCE = textwrap.dedent(
    """
    import sys
    import robot.reproduce
    from reversibility_cli import main
    robot.reproduce.QUICK = robot.reproduce.Plan(
        "tiny", seeds=3, steps={"1d": 300}, arenas=("II",), censor_learning_steps=150,
        censor_steps=60, censor_actions=("1d",))
    sys.exit(main(["reproduce", "--quick", "--jobs", "2", "--out", sys.argv[1]]))
    """
)
PROBE = textwrap.dedent(
    """
    import json, os, time

    def slow(params, *, seed):
        with open(os.environ["PROBE_MARKER"], "a") as f:
            f.write(json.dumps([params["d"], seed]) + "\\n")
        time.sleep(float(os.environ.get("PROBE_SLEEP", "0")))
        return {"m": params["d"] + seed}
    """
)


def session(sid: int) -> list[int]:
    """The pids of the live processes of session ``sid`` (zombies are dead)."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path("/proc", entry, "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        state, session_id = fields[0], int(fields[3])
        if session_id == sid and state != "Z":
            found.append(int(entry))
    return found


def wait_until_gone(sid: int) -> list[int]:
    deadline = time.monotonic() + GRACE_S
    while (left := session(sid)) and time.monotonic() < deadline:
        time.sleep(0.1)
    return left


def wait_for_lines(path: Path, n: int, process: subprocess.Popen[bytes]) -> None:
    deadline = time.monotonic() + 180
    while not path.exists() or len(path.read_text().splitlines()) < n:
        assert process.poll() is None, "the job ended before it could be stopped"
        assert time.monotonic() < deadline, f"{path} did not get {n} lines"
        time.sleep(0.05)


def start(command: list[str], **kwargs: object) -> subprocess.Popen[bytes]:
    env = dict(os.environ, MPLBACKEND="Agg", **kwargs.pop("env", {}))  # type: ignore[arg-type]
    return subprocess.Popen(
        command,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own session: the test finds every process of the job
        **kwargs,  # type: ignore[call-overload]
    )


def cleanup(process: subprocess.Popen[bytes]) -> None:
    for pid in session(process.pid):
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    process.wait()
    if process.stderr is not None:
        process.stderr.close()


def without_timing(summary: dict[str, object]) -> dict[str, object]:
    return {k: v for k, v in summary.items() if k not in ("seconds", "ran")}


class TestReproduce:
    def test_sigkill_of_the_parent_leaves_no_process_and_the_rerun_resumes(
        self, tmp_path: Path
    ) -> None:
        out = tmp_path / "out"
        runs = out / "runs.jsonl"
        process = start([sys.executable, "-c", REPRODUCE, str(out)])
        try:
            wait_for_lines(runs, 1, process)
            os.kill(process.pid, signal.SIGKILL)  # the parent alone
            process.wait()
            assert wait_until_gone(process.pid) == []
        finally:
            cleanup(process)
        done = len(runs.read_text().splitlines())
        total = len(TINY.runs())
        assert 1 <= done < total, "the kill came too late to test resuming"
        assert (out / "INCOMPLETE").exists() and not (out / "summary.json").exists()

        resumed = reproduce(out, plan=TINY, jobs=1, progress=False)
        assert resumed["ran"] == total - done
        assert not (out / "INCOMPLETE").exists()
        fresh = reproduce(tmp_path / "fresh", plan=TINY, jobs=1, progress=False)
        assert without_timing(resumed) == without_timing(fresh)
        on_disk = json.loads((out / "summary.json").read_text())
        assert without_timing(on_disk) == without_timing(fresh)

    def test_sigint_exits_130_with_one_line_and_keeps_the_finished_runs(
        self, tmp_path: Path
    ) -> None:
        out = tmp_path / "out"
        runs = out / "runs.jsonl"
        process = start([sys.executable, "-c", REPRODUCE, str(out)])
        try:
            wait_for_lines(runs, 1, process)
            os.kill(process.pid, signal.SIGINT)  # the parent alone, as `kill -INT` does
            _, err = process.communicate(timeout=60)
            assert wait_until_gone(process.pid) == []
        finally:
            cleanup(process)
        lines = [line for line in err.decode().splitlines() if line.strip()]
        assert process.returncode == 130
        assert "Traceback" not in err.decode()
        assert [line for line in lines if "interrupted" in line] == lines[-1:]
        assert "run the same command again to resume" in lines[-1]
        done = len(runs.read_text().splitlines())
        assert done >= 1
        resumed = reproduce(out, plan=TINY, jobs=1, progress=False)
        assert resumed["ran"] == len(TINY.runs()) - done


class TestSweep:
    def test_sigkill_of_the_parent_leaves_no_process(self, tmp_path: Path) -> None:
        (tmp_path / "hygiene_probe.py").write_text(PROBE)
        config = tmp_path / "sweep.toml"
        config.write_text(
            '[sweep]\nseeds = 3\nmetrics = ["m"]\nout = "out"\nrun = "hygiene_probe:slow"\n'
            "[grid]\nd = [1, 2, 3, 4]\n"
        )
        marker = tmp_path / "marker.txt"
        env = {
            "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]),
            "PROBE_MARKER": str(marker),
            "PROBE_SLEEP": "0.5",
        }
        command = [sys.executable, "-m", "reversibility_cli", "sweep", str(config)]
        process = start([*command, "--workers", "2", "--no-plot"], env=env, cwd=tmp_path)
        results = tmp_path / "out" / "results.csv"
        try:
            wait_for_lines(results, 3, process)  # the header and two runs
            os.kill(process.pid, signal.SIGKILL)
            process.wait()
            assert wait_until_gone(process.pid) == []
        finally:
            cleanup(process)
        recorded = len(results.read_text().splitlines()) - 1
        assert 2 <= recorded < 12
        executed = len(marker.read_text().splitlines())

        finished = subprocess.run(
            [*command, "--no-plot", "--no-progress"],
            env={**os.environ, **env, "PROBE_SLEEP": "0"},
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert finished.returncode == 0, finished.stderr
        assert f"12 runs; {recorded} recorded before, {12 - recorded} ran now" in finished.stdout
        # Nothing ran after the kill: the rerun executed exactly the missing runs.
        assert len(marker.read_text().splitlines()) == executed + 12 - recorded

    def test_sigint_exits_130_and_the_rerun_resumes(self, tmp_path: Path) -> None:
        (tmp_path / "hygiene_probe.py").write_text(PROBE)
        config = tmp_path / "sweep.toml"
        config.write_text(
            '[sweep]\nseeds = 3\nmetrics = ["m"]\nout = "out"\nrun = "hygiene_probe:slow"\n'
            "[grid]\nd = [1, 2, 3, 4]\n"
        )
        env = {
            "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]),
            "PROBE_MARKER": str(tmp_path / "marker.txt"),
            "PROBE_SLEEP": "0.5",
        }
        command = [sys.executable, "-m", "reversibility_cli", "sweep", str(config), "--no-plot"]
        process = start([*command, "--workers", "2"], env=env, cwd=tmp_path)
        results = tmp_path / "out" / "results.csv"
        try:
            wait_for_lines(results, 3, process)
            os.kill(process.pid, signal.SIGINT)
            _, err = process.communicate(timeout=60)
            assert wait_until_gone(process.pid) == []
        finally:
            cleanup(process)
        text = err.decode()
        assert process.returncode == 130 and "Traceback" not in text
        assert text.strip().splitlines()[-1].startswith("reversibility sweep: interrupted")
        recorded = len(results.read_text().splitlines()) - 1
        finished = subprocess.run(
            [*command, "--no-progress"],
            env={**os.environ, **env, "PROBE_SLEEP": "0"},
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert finished.returncode == 0, finished.stderr
        assert f"{recorded} recorded before, {12 - recorded} ran now" in finished.stdout


class TestEngine:
    def test_a_failed_run_propagates_in_every_executor(self) -> None:
        for scheduler in ("synchronous", None):
            with pytest.raises(ZeroDivisionError):
                execute(divmod, [("a", (1, 0))], lambda *_: None, scheduler=scheduler, workers=1)

    def test_an_unpicklable_function_is_refused_for_processes(self) -> None:
        with pytest.raises(EngineError, match="cannot be sent to worker processes"):
            execute(lambda x: x, [("a", (1,))], lambda *_: None)

    def test_progress_without_a_terminal_prints_a_line_per_run(self) -> None:
        import io

        out = io.StringIO()
        with Progress(3, desc="job", stream=out) as progress:
            for name in "abc":
                progress.done(name)
        lines = out.getvalue().splitlines()
        assert [line.split(" (")[0] for line in lines] == [
            f"job: {k}/3 runs done" for k in (1, 2, 3)
        ]
        assert lines[1].startswith("job: 2/3 runs done (b; ")


class TestInterruptOnALocalCluster:
    """Item 13: Ctrl-C on ``--scheduler local-cluster`` exits 130 with one line, no Dask noise."""

    def interrupt(
        self, command: list[str], results: Path, n: int, *, group: bool, **kwargs: Any
    ) -> str:
        process = start(command, **kwargs)
        try:
            wait_for_lines(results, n, process)
            if group:  # as Ctrl-C on a terminal: every process of the group, workers too
                os.killpg(process.pid, signal.SIGINT)
            else:  # the parent alone, as `kill -INT` does
                os.kill(process.pid, signal.SIGINT)
            _, err = process.communicate(timeout=90)
            assert wait_until_gone(process.pid) == []
        finally:
            cleanup(process)
        assert process.returncode == 130, err.decode()
        return err.decode()

    @pytest.mark.parametrize("group", [True, False], ids=["ctrl-c", "kill-int"])
    def test_sweep(self, tmp_path: Path, group: bool) -> None:
        require("distributed", reason="the cluster extra")
        (tmp_path / "hygiene_probe.py").write_text(PROBE)
        config = tmp_path / "sweep.toml"
        config.write_text(
            '[sweep]\nseeds = 3\nmetrics = ["m"]\nout = "out"\nrun = "hygiene_probe:slow"\n'
            "[grid]\nd = [1, 2, 3, 4]\n"
        )
        env = {
            "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]),
            "PROBE_MARKER": str(tmp_path / "marker.txt"),
            "PROBE_SLEEP": "1",
        }
        command = [sys.executable, "-m", "reversibility_cli", "sweep", str(config), "--no-plot"]
        command += ["--no-progress", "--scheduler", "local-cluster", "--workers", "2"]
        results = tmp_path / "out" / "results.csv"
        err = self.interrupt(command, results, 2, group=group, env=env, cwd=tmp_path)
        lines = [line for line in err.splitlines() if line.strip()]
        assert len(lines) == 1, err
        assert lines[0].startswith("reversibility sweep: interrupted"), err

    def test_reproduce(self, tmp_path: Path) -> None:
        require("distributed", reason="the cluster extra")
        out = tmp_path / "out"
        script = REPRODUCE.replace('"--jobs", "2"', '"--jobs", "2", "--no-progress", '
                                   '"--scheduler", "local-cluster"')  # fmt: skip
        assert "local-cluster" in script
        command = [sys.executable, "-c", script, str(out)]
        err = self.interrupt(command, out / "runs.jsonl", 1, group=True)
        lines = [line for line in err.splitlines() if line.strip()]
        assert len(lines) == 1, err
        assert lines[0].startswith("reversibility reproduce: interrupted"), err
        assert "run the same command again to resume" in lines[0]
