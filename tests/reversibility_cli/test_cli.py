"""Tests of the ``reversibility`` command line (reversibility_cli): check, errors, exit codes."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from reversibility_cli import (
    EXIT_ERROR,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    build_parser,
    main,
)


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


# --------------------------------------------------------------------------- the one error handler


def _all_parsers() -> list[tuple[str, argparse.ArgumentParser]]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return [("reversibility", parser), *sub.choices.items()]


class TestCommandLine:
    def test_version(self, capsys: pytest.CaptureFixture[str]) -> None:
        with pytest.raises(SystemExit) as exc:
            main(["--version"])
        assert exc.value.code == EXIT_OK
        assert capsys.readouterr().out.startswith("reversibility ")

    def test_every_option_names_its_default(self) -> None:
        for name, parser in _all_parsers():
            for action in parser._actions:
                if not action.option_strings or action.dest in ("help", "version"):
                    continue
                assert "default" in (action.help or ""), f"{name} {action.option_strings}"

    def test_the_exit_codes_are_documented(self) -> None:
        import reversibility_cli

        assert "130" in (reversibility_cli.__doc__ or "") and EXIT_INTERRUPTED == 130
        assert "130 interrupted" in (build_parser().epilog or "")

    def test_every_exit_code_is_in_the_epilog_and_on_the_installation_page(self) -> None:
        from reversibility_cli import EXIT_IRREVERSIBLE

        page = (Path(__file__).parents[2] / "docs" / "installation.md").read_text()
        epilog = build_parser().epilog or ""
        codes = (EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_IRREVERSIBLE, EXIT_INTERRUPTED)
        assert codes == (0, 1, 2, 3, 130)
        for code in codes:
            assert f"| {code} |" in page, code
            assert f"{code} " in epilog, code
        assert "3 check --fail-on-irreversible" in epilog

    @pytest.mark.parametrize(
        ("raised", "code", "said"),
        [
            (KeyboardInterrupt(), EXIT_INTERRUPTED, "reversibility check: interrupted"),
            (MemoryError(), EXIT_ERROR, "error: out of memory"),
            (PermissionError(13, "Permission denied", "x.aut"), EXIT_ERROR, "Permission denied"),
        ],
    )
    def test_failures_of_a_handler_are_one_line(
        self,
        monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str],
        raised: BaseException,
        code: int,
        said: str,
    ) -> None:
        from reversibility_cli import check

        def handler(args: argparse.Namespace) -> int:
            raise raised

        monkeypatch.setattr(check, "_check", handler)
        assert main(["check"]) == code
        err = capsys.readouterr().err
        assert said in err and "Traceback" not in err
        assert len(err.strip().splitlines()) == 1

    def test_strong_cyclic_says_it_needs_strategies(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert main(["check", "--hold", "strong-cyclic"]) == EXIT_ERROR
        assert "--hold strong-cyclic needs --reverses strategies" in capsys.readouterr().err
        assert main(["check", "--hold", "strong-cyclic", "--reverses", "strategies"]) == EXIT_OK

    def test_messages_name_flags_not_parameters(self, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["check", "--max-length", "3"]) == EXIT_ERROR
        err = capsys.readouterr().err
        assert "--max-length" in err and "max_length" not in err

    @pytest.mark.parametrize("argv", [["check", "--show", "-1"], ["run", "--seed", "-1"],
                                      ["sweep", "x.toml", "--show", "-1"]])  # fmt: skip
    def test_negative_counts_are_usage_errors(
        self, argv: list[str], capsys: pytest.CaptureFixture[str]
    ) -> None:
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == EXIT_USAGE
        assert "expected a number >= 0" in capsys.readouterr().err or "seed" in argv[1]

    @pytest.mark.parametrize(
        ("argv", "said"),
        [
            (["run", "--robot", "bogus://x", "--steps", "3"], "protocol 'bogus' not known"),
            (["sweep", "{toml}", "--scheduler", "bogus"], "cannot reach the Dask scheduler"),
            (["sweep", "{toml}", "--out", "/proc/x"], "cannot write the results"),
            (["sweep", "{toml}", "--out", "{file}"], "cannot write the results"),
            (["reproduce", "--quick", "--out", "{file}"], "cannot write the reproduction"),
            (["plot", "{log}", "--out", "{tmp}/nodir/x.png"], "cannot write the figure"),
            (["plot", "{log}", "--out", "{tmp}/x.weird"], "known formats"),
            (["plot", "{walk}"], "holds no learning run"),
        ],
    )
    def test_bad_paths_and_addresses_are_errors_not_tracebacks(
        self,
        tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str],
        argv: list[str],
        said: str,
    ) -> None:
        monkeypatch.chdir(tmp_path)  # the sweep's relative out is a folder of the current one
        toml = tmp_path / "s.toml"
        toml.write_text('[sweep]\nseeds = 1\nmetrics = ["m"]\nout = "o"\nrun = "math:hypot"\n')
        (tmp_path / "file").write_text("a file, not a folder\n")
        log, walk = _logs(tmp_path)
        names = {"toml": toml, "file": tmp_path / "file", "tmp": tmp_path, "log": log, "walk": walk}
        argv = [a.format(**names) for a in argv]
        if argv[0] == "run":
            argv += ["--out", str(tmp_path), "--no-progress"]
        assert main(argv) == EXIT_ERROR
        err = capsys.readouterr().err
        assert said in err and "Traceback" not in err
        assert err.startswith(f"reversibility {argv[0]}: error: ")

    def test_plot_out_without_suffix_writes_and_says_png(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        log, _ = _logs(tmp_path)
        assert main(["plot", str(log), "--out", str(tmp_path / "noext")]) == EXIT_OK
        assert f"written to {tmp_path / 'noext.png'}" in capsys.readouterr().out
        assert (tmp_path / "noext.png").read_bytes()[:4] == b"\x89PNG"


def _logs(folder: Path) -> tuple[Path, Path]:
    """A learning run's log and a censoring walk's log, small."""
    from robot.experiment import run_experiment

    result = run_experiment(
        {"arena": "II", "steps": 120, "censor_steps": 10, "log": str(folder / "logs")}, seed=0
    )
    run, walk = (Path(p) for p in result.logs[:2])
    return run, walk


def test_no_lower_package_names_the_robot_package() -> None:
    """lts ← reversibility ← refinement ← robot: the arrows point one way (SPEC §3)."""
    import re

    root = Path(__file__).resolve().parents[2]
    pattern = re.compile(r"import robot|from robot|\brobot\.[a-z_]|['\"]robot['\"]|:mod:`robot")
    found = [
        f"{path.relative_to(root)}:{n}"
        for package in ("lts", "reversibility", "refinement")
        for path in sorted((root / package).rglob("*.py"))
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert found == []
