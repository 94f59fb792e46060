"""Tests of the robot's subcommands: reproduce, run, plot, their errors and exit codes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import robot.reproduce
from reversibility_cli import main
from robot.logs import read_log
from robot.reproduce import Plan, reproduce

TINY = Plan(
    "tiny",
    seeds=2,
    steps={"1d": 200, "2d": 100},
    censor_learning_steps=150,
    censor_steps=50,
    censor_actions=("1d",),
    faults=(("II", "1d", 100, 200),),
    fault_seeds=1,
)


class TestRun:
    def test_the_default_out_is_a_folder_of_the_current_directory(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
    ) -> None:
        monkeypatch.chdir(tmp_path)
        assert main(["run", "--steps", "3", "--no-progress"]) == 0
        capsys.readouterr()
        assert read_log(tmp_path / "runs" / "run-I-1d-0.csv")

    def test_a_simulated_run_writes_a_log_and_reports(self, tmp_path: Path, capsys) -> None:
        code = main(["run", "--arena", "II", "--steps", "120", "--seed", "3", "--out",
                     str(tmp_path), "--no-progress"])  # fmt: skip
        assert code == 0
        log = tmp_path / "run-II-1d-3.csv"
        rows = read_log(log)
        assert len(rows) == 120 and rows[0].phase == "forward"
        assert json.loads(log.with_suffix(".json").read_text())["seed"] == 3
        out = capsys.readouterr().out
        assert "120 actions on arena II (simulated)" in out and "reversibility:" in out

    def test_an_unknown_arena_is_an_error_with_exit_code_1(self, tmp_path: Path, capsys) -> None:
        code = main(["run", "--arena", "XIV", "--steps", "3", "--out", str(tmp_path)])
        assert code == 1
        assert "unknown arena 'XIV'" in capsys.readouterr().err

    def test_an_unwritable_output_folder_is_an_error(self, tmp_path: Path, capsys) -> None:
        (tmp_path / "file").write_text("not a folder")
        code = main(["run", "--steps", "3", "--out", str(tmp_path / "file"), "--no-progress"])
        assert code == 1
        assert "cannot write the log" in capsys.readouterr().err
        code = main(["reproduce", "--quick", "--out", str(tmp_path / "file"), "--no-progress"])
        assert code == 1
        assert "cannot write the reproduction" in capsys.readouterr().err

    @pytest.mark.parametrize("steps", ["-5", "0", "ten"])
    def test_bad_steps_are_a_usage_error(self, steps: str, capsys) -> None:
        with pytest.raises(SystemExit) as exc:
            main(["run", "--steps", steps])
        assert exc.value.code == 2
        assert "positive integer" in capsys.readouterr().err

    def test_a_run_on_the_emulated_robot_through_its_url(self, tmp_path: Path, capsys) -> None:
        url = "khepera-sim://?arena=II&seed=0"
        code = main(["run", "--robot", url, "--steps", "30", "--out", str(tmp_path),
                     "--no-progress"])  # fmt: skip
        assert code == 0
        rows = read_log(tmp_path / "run-robot-1d-0.csv")
        assert [r.phase for r in rows[:3]] == ["forward", "reverse", "random"]
        assert f"30 actions on {url}" in capsys.readouterr().out

    def test_an_unreachable_robot_is_an_error(self, tmp_path: Path, capsys) -> None:
        code = main(["run", "--robot", "socket://127.0.0.1:9", "--steps", "3",
                     "--out", str(tmp_path)])  # fmt: skip
        assert code == 1
        assert capsys.readouterr().err.startswith("reversibility run: error: cannot open the robot")


class TestPlot:
    def test_plot_of_a_log(self, tmp_path: Path) -> None:
        assert main(["run", "--steps", "200", "--out", str(tmp_path), "--no-progress"]) == 0
        assert main(["plot", str(tmp_path / "run-I-1d-0.csv")]) == 0
        assert (tmp_path / "run-I-1d-0.png").read_bytes()[:4] == b"\x89PNG"

    def test_an_unreadable_log_is_an_error(self, tmp_path: Path, capsys) -> None:
        assert main(["plot", str(tmp_path / "missing.csv")]) == 1
        assert "cannot read log" in capsys.readouterr().err
        (tmp_path / "bad.csv").write_text("not,a,log\n")
        assert main(["plot", str(tmp_path / "bad.csv")]) == 1
        assert "not an experiment log" in capsys.readouterr().err


class TestReproduce:
    def test_the_outputs_and_the_summary_shape(self, tmp_path: Path) -> None:
        summary = reproduce(tmp_path, plan=TINY, jobs=1, progress=False)
        names = {p.name for p in tmp_path.iterdir()}
        assert {"summary.json", "report.md", "collisions.png", "logs"} <= names
        assert {f"fig-{a}-{x}.png" for a in ("I", "II") for x in ("1d", "2d")} <= names
        on_disk = json.loads((tmp_path / "summary.json").read_text())
        assert on_disk == json.loads(json.dumps(summary))
        keys = {(e["arena"], e["actions"], e["learner"]) for e in on_disk["configs"]}
        assert keys == {
            (a, x, m) for a in ("I", "II") for x in ("1d", "2d") for m in ("reversibility", "q")
        }
        e = on_disk["configs"][0]
        assert (
            set(e["accuracy_at"])
            == set(e["balanced_accuracy_at"])
            == {"300", "1000", "2000", "last"}
        )
        assert set(e["all_actions"]) == {"accuracy_at", "balanced_accuracy_at"}
        assert e["accuracy_at"]["1000"] is None and e["seeds"] == 2  # runs too short for it
        assert 0 <= on_disk["configs"][0]["accuracy_at"]["last"] <= 1
        assert [c["arena"] for c in on_disk["censoring"]] == ["I", "II"]
        assert set(on_disk["censoring"][0]["collisions_per_100"]) == {"censored", "uncensored"}
        [fault] = on_disk["faults"]
        assert fault["stuck"] == [100, 200] and fault["seeds"] == 1
        # Stuck wheels stall every forward action but return perfectly: the
        # reversibility learner predicts "no collision" and is wrong (paper §IV).
        assert fault["reversibility"]["during"] < 0.5 < fault["reversibility"]["before"]
        assert (tmp_path / "fig-II-1d-stuck.png").exists()
        report = (tmp_path / "report.md").read_text()
        assert "## Censoring" in report and "Theory against observation" in report
        assert len(read_log(tmp_path / "logs" / "learn-I-1d" / "run-1.csv")) == 200

    def test_the_command_line_runs_in_two_processes(
        self, tmp_path: Path, monkeypatch, capsys
    ) -> None:
        monkeypatch.setattr(robot.reproduce, "QUICK", TINY)
        code = main(
            ["reproduce", "--quick", "--out", str(tmp_path), "--no-progress", "--jobs", "2"]
        )
        assert code == 0
        assert "reproduction (tiny) written to" in capsys.readouterr().out
        assert json.loads((tmp_path / "summary.json").read_text())["plan"] == "tiny"

    def test_runs_are_recorded_and_keyed_as_before_the_run_configuration(self) -> None:
        # runs.jsonl and the keys a rerun resumes from are those of the plain
        # dictionaries the plan built before it built RunConfig values.
        from robot.reproduce import QUICK, RunOutcome
        from robot.sweep import run_key

        old = {
            "learn": {"arena": "I", "actions": "1d", "steps": 600, "delta": 600.0, "eps": 60.0},
            "censor": {"arena": "I", "actions": "1d", "steps": 900, "censor_steps": 300,
                       "model": "symmetric", "delta": 600.0, "eps": 60.0},
        }  # fmt: skip
        for run in QUICK.runs():
            if run.config.arena == "I" and run.config.actions == "1d" and run.seed == 1:
                assert run.settings == old[run.kind]
                assert list(run.settings) == list(old[run.kind])  # the order written
                assert run.key == run_key({"kind": run.kind, **old[run.kind]}, 1)
                doc = json.loads(json.dumps(RunOutcome(run, {}, 0.0).to_json()))
                assert doc["run"] == {"kind": run.kind, "config": old[run.kind], "seed": 1}
        [fault] = [r for r in TINY.runs() if r.kind == "fault"]
        assert fault.settings["stuck"] == [[100, 200]]
        assert RunOutcome.from_json(RunOutcome(fault, {}, 0.0).to_json()).run == fault

    def test_same_plan_same_numbers(self, tmp_path: Path) -> None:
        plan = Plan("x", seeds=1, steps={"1d": 120}, arenas=("II",), censor_learning_steps=60,
                    censor_steps=30)  # fmt: skip
        a = reproduce(tmp_path / "a", plan=plan, jobs=1, progress=False)
        b = reproduce(tmp_path / "b", plan=plan, jobs=1, progress=False)
        assert a["configs"] == b["configs"] and a["censoring"] == b["censoring"]


def test_check_stays_light() -> None:
    code = (
        "import sys; from reversibility_cli import main; main(['check']); "
        "print(sorted(m for m in ('pymunk', 'matplotlib', 'robot.sim') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"
