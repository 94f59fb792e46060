"""Tests of the ``reversibility`` command line's formal part (reversibility_cli)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from reversibility_cli import EXIT_ERROR, EXIT_OK, EXIT_USAGE, main


class TestCheck:
    def test_default_example(self, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["check"]) == EXIT_OK
        out = capsys.readouterr().out
        assert "example door: 3 states, 3 transitions, 3 enabled pairs" in out
        assert "irreversible: state 'closed', action 'break'" in out

    def test_weak_pairs_change_the_answer(self, capsys: pytest.CaptureFixture[str]) -> None:
        main(["check", "--example", "slippery-ledge"])
        strong = capsys.readouterr().out
        main(["check", "--example", "slippery-ledge", "--pair", "weak"])
        weak = capsys.readouterr().out
        assert "action 'step'" in strong
        assert "action 'step'" not in weak

    def test_unknown_example_is_a_usage_error(self, capsys: pytest.CaptureFixture[str]) -> None:
        with pytest.raises(SystemExit) as exc:
            main(["check", "--example", "nope"])
        assert exc.value.code == EXIT_USAGE
        assert "invalid choice" in capsys.readouterr().err

    def test_missing_file_is_an_error_not_a_traceback(
        self, tmp_path: object, capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert main(["check", "/nonexistent/world.aut"]) == EXIT_ERROR
        err = capsys.readouterr().err
        assert "reversibility check: error:" in err
        assert "/nonexistent/world.aut" in err

    def test_check_does_not_import_the_robot_stack(self) -> None:
        code = (
            "import sys; from reversibility_cli import main; main(['check']); "
            "bad = [m for m in ('pymunk', 'serial', 'matplotlib') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)"
        )
        result = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
        )
        assert result.returncode == 0, result.stdout + result.stderr
