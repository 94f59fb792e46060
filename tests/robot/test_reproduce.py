"""Tests of :mod:`robot.reproduce`'s folder: what a resume keeps, drops and says.

The runs themselves are replaced by the outcomes of one reference
reproduction of a tiny plan (read back from its ``runs.jsonl``) and the
figures by blank ones, so that each test spends its time on the folder.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest

import robot.plots
import robot.reproduce
from reversibility_cli import main as cli
from robot.reproduce import RUNS_FILE, RunOutcome, reproduce
from tests.robot import crashes
from tests.robot.crashes import PLAN, without_timing

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An uninterrupted reproduction of the tiny plan."""
    folder = tmp_path_factory.mktemp("reference") / "out"
    reproduce(folder, plan=PLAN, jobs=1, progress=False)
    return folder


def outcomes_of(folder: Path) -> dict[str, RunOutcome]:
    lines = (folder / RUNS_FILE).read_text().splitlines()
    found = (RunOutcome.from_json(json.loads(line)["outcome"]) for line in lines)
    return {outcome.run.key: outcome for outcome in found}


@pytest.fixture
def replayed(reference: Path, monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """``reversibility reproduce --quick`` replays the reference; the keys it ran."""
    outcomes = outcomes_of(reference)
    ran: list[str] = []

    def run_one(run: Any, log_dir: str) -> RunOutcome:
        ran.append(run.key)
        return outcomes[run.key]

    monkeypatch.setattr(robot.reproduce, "run_one", run_one)
    monkeypatch.setattr(robot.reproduce, "QUICK", PLAN)
    monkeypatch.setattr(robot.plots, "learning_figure", crashes._blank_figure)
    monkeypatch.setattr(robot.plots, "collisions_figure", crashes._blank_figure)
    return ran


def command(out: Path) -> list[str]:
    return ["reproduce", "--quick", "--jobs", "1", "--no-progress", "--out", str(out)]


def summary_of(folder: Path) -> dict[str, Any]:
    return without_timing(json.loads((folder / "summary.json").read_text()))


class TestWhatItSays:
    """Item 15: a fresh folder does not speak of runs recorded before."""

    def test_a_fresh_folder_says_how_many_runs_it_ran(
        self, tmp_path: Path, replayed: list[str], capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert cli(command(tmp_path / "out")) == 0
        first = capsys.readouterr().out.splitlines()[0]
        assert first.endswith(f"({len(PLAN.runs())} runs now)"), first
        assert "recorded before" not in first

    def test_a_resumed_folder_says_both_counts(
        self,
        tmp_path: Path,
        reference: Path,
        replayed: list[str],
        capsys: pytest.CaptureFixture[str],
    ) -> None:
        out = tmp_path / "out"
        out.mkdir()
        lines = (reference / RUNS_FILE).read_text().splitlines(keepends=True)
        (out / RUNS_FILE).write_text("".join(lines[:3]))
        assert cli(command(out)) == 0
        first = capsys.readouterr().out.splitlines()[0]
        total = len(PLAN.runs())
        assert first.endswith(f"({total} runs: 3 recorded before, {total - 3} ran now)"), first
        assert summary_of(out) == summary_of(reference)


def not_records(reference: Path) -> dict[str, str]:
    """Lines of ``runs.jsonl`` that are valid JSON but not a run record."""
    good = json.loads((reference / RUNS_FILE).read_text().splitlines()[1])
    outcome = good["outcome"]

    def record(**changes: Any) -> str:
        return json.dumps({"plan": PLAN.name, "outcome": {**outcome, **changes}})

    return {
        "no outcome": json.dumps({"plan": PLAN.name}),
        "a list": "[1, 2]",
        "null": "null",
        "a string": '"tiny"',
        "a number": "3",
        "outcome null": json.dumps({"plan": PLAN.name, "outcome": None}),
        "plan a number": json.dumps({"plan": 3, "outcome": outcome}),
        "an extra key": json.dumps({**good, "more": 1}),
        "seed a str": record(run={**outcome["run"], "seed": str(outcome["run"]["seed"])}),
        "seed a bool": record(run={**outcome["run"], "seed": True}),
        "run a list": record(run=[1]),
        "no kind": record(run={k: v for k, v in outcome["run"].items() if k != "kind"}),
        "config a list": record(run={**outcome["run"], "config": []}),
        "arena a number": record(run={**outcome["run"], "config": {"arena": 5}}),
        "unknown setting": record(run={**outcome["run"], "config": {"bogus": 1}}),
        "kind unknown": record(run={**outcome["run"], "kind": "bogus"}),
        "curves a number": record(curves=5),
        "a curve of str": record(curves={"q/forward/accuracy": ["x"]}),
        "stalls a str": record(stalls_per_100="0"),
        "stalls null": record(stalls_per_100=None),
        "forced negative": record(forced=-1),
        "logs a str": record(logs="run.csv"),
        "unknown field": record(bogus=1),
    }


class TestLinesThatAreNotRecords:
    """Item 8: valid JSON that is not a record is dropped like a corrupt line."""

    def test_each_is_dropped_and_its_run_done_again(
        self,
        tmp_path: Path,
        reference: Path,
        replayed: list[str],
        caplog: pytest.LogCaptureFixture,
    ) -> None:
        lines = (reference / RUNS_FILE).read_text().splitlines(keepends=True)
        second = RunOutcome.from_json(json.loads(lines[1])["outcome"]).run.key
        for name, bad in not_records(reference).items():
            out = tmp_path / name.replace(" ", "-")
            out.mkdir()
            (out / RUNS_FILE).write_text("".join([lines[0], bad + "\n", *lines[2:]]))
            replayed.clear()
            caplog.clear()
            assert cli(command(out)) == 0, name
            assert replayed == [second], name
            warnings = [r for r in caplog.records if r.name == "robot.reproduce"]
            assert len(warnings) == 1, (name, caplog.text)
            assert "dropped line 2 (" in warnings[0].getMessage(), name
            assert summary_of(out) == summary_of(reference), name
            assert set(outcomes_of(out)) == set(outcomes_of(reference)), name

    def test_a_record_of_another_plan_is_still_refused(
        self,
        tmp_path: Path,
        reference: Path,
        replayed: list[str],
        capsys: pytest.CaptureFixture[str],
    ) -> None:
        out = tmp_path / "out"
        out.mkdir()
        doc = json.loads((reference / RUNS_FILE).read_text().splitlines()[0])
        (out / RUNS_FILE).write_text(json.dumps({**doc, "plan": "full"}) + "\n")
        assert cli(command(out)) == 1
        err = capsys.readouterr().err
        assert "holds a reproduction of plan 'full', not 'tiny'" in err
        assert (out / RUNS_FILE).read_text() == json.dumps({**doc, "plan": "full"}) + "\n"

    def test_the_command_says_so_in_one_line_on_stderr(
        self, tmp_path: Path, reference: Path
    ) -> None:
        out = tmp_path / "out"
        out.mkdir()
        lines = (reference / RUNS_FILE).read_text().splitlines(keepends=True)
        (out / RUNS_FILE).write_text("".join(["null\n", "[1, 2]\n", *lines[2:], lines[1][:30]]))
        script = textwrap.dedent(
            f"""
            import json, sys
            import robot.plots, robot.reproduce
            from reversibility_cli import main
            from robot.reproduce import RunOutcome
            from tests.robot import crashes
            lines = open({str(reference / RUNS_FILE)!r}).read().splitlines()
            found = [RunOutcome.from_json(json.loads(line)["outcome"]) for line in lines]
            outcomes = {{o.run.key: o for o in found}}
            robot.reproduce.run_one = lambda run, log_dir: outcomes[run.key]
            robot.reproduce.QUICK = crashes.PLAN
            robot.plots.learning_figure = robot.plots.collisions_figure = crashes._blank_figure
            sys.exit(main({command(out)!r}))
            """
        )
        done = subprocess.run(
            [sys.executable, "-c", script],
            cwd=REPO,
            env={**os.environ, "MPLBACKEND": "Agg"},
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert done.returncode == 0, done.stderr
        err = done.stderr.splitlines()
        assert len(err) == 1, done.stderr
        assert "line 1 (" in err[0] and "line 2 (" in err[0], err[0]
        assert f"line {len(lines) + 1} (cut short)" in err[0], err[0]
        assert "their runs are done again" in err[0]
        total = len(PLAN.runs())
        assert f"({total} runs: {total - 2} recorded before, 2 ran now)" in done.stdout


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the harness forks a child per attempt")
def test_a_kill_or_a_full_disk_at_any_moment_of_a_resume_loses_no_finished_run(
    tmp_path: Path,
) -> None:
    """Criterion 2: SIGKILL before every event of a resume, a torn write, ENOSPC.

    :mod:`tests.robot.crashes` does the attempts and the checks (see there).
    """
    done = subprocess.run(
        [sys.executable, "-m", "tests.robot.crashes", str(tmp_path)],
        cwd=REPO,
        env={**os.environ, "MPLBACKEND": "Agg"},
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout)
    assert report["problems"] == []
    events = report["events"]
    faults = [a["fault"] for a in report["attempts"]]
    # The resume drops a line cut short, so runs.jsonl is written again, then appended to.
    assert "replace runs.jsonl" in events and "write runs.jsonl" in events
    assert "replace summary.json" in events and events[-1] == "unlink INCOMPLETE"
    for mode in ("kill", "torn", "enospc"):
        assert any(f.startswith(mode) and "runs.jsonl" in f for f in faults), mode
    killed = {f.split(" (")[0] for f in faults if f.startswith("kill")}
    assert len(killed) >= len(set(events)), "a kill before each kind of event"
    assert report["states"] >= 10, "the faults left the folder in many states, each resumed"
