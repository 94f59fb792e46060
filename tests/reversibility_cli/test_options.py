"""Tests of the command line's argument types and shared options (reversibility_cli.options)."""

from __future__ import annotations

import argparse

import pytest

from reversibility_cli import main
from reversibility_cli.options import (
    ArgumentValueError,
    add_command,
    add_no_progress,
    count,
    non_negative_float,
    positive_int,
    probability,
    resume_hint,
    seed,
    show_progress,
)


class TestArgumentTypes:
    def test_each_takes_what_it_names(self) -> None:
        assert positive_int("7") == 7
        assert count()("0") == 0 and count(1)("4") == 4
        assert seed("0") == 0
        assert non_negative_float("0") == 0.0 and non_negative_float("2.5") == 2.5
        assert probability("0") == 0.0 and probability("1") == 1.0

    @pytest.mark.parametrize(
        ("parse", "text", "said"),
        [
            (positive_int, "0", "expected a positive integer, got 0"),
            (positive_int, "ten", "expected a positive integer, got 'ten'"),
            (count(), "-1", "expected a number >= 0, got -1"),
            (count(1), "0", "expected a number >= 1, got 0"),
            (count(), "x", "expected a whole number, got 'x'"),
            (seed, "-3", "a seed is a number >= 0, got -3"),
            (non_negative_float, "-1", "expected a finite number >= 0, got -1.0"),
            (probability, "1.5", "expected a probability in [0, 1], got 1.5"),
        ],
    )
    def test_each_refuses_with_its_message(self, parse, text: str, said: str) -> None:
        with pytest.raises(ArgumentValueError) as info:
            parse(text)
        assert str(info.value) == said
        assert isinstance(info.value, argparse.ArgumentTypeError)

    @pytest.mark.parametrize(
        ("argv", "said"),
        [
            (["run", "--steps", "0"], "expected a positive integer, got 0"),
            (["reproduce", "--jobs", "0"], "expected a positive integer, got 0"),
            (["sweep", "s.toml", "--workers", "0"], "expected a number >= 1, got 0"),
            (["emulator", "--garble", "2"], "expected a probability in [0, 1], got 2.0"),
            (["emulator", "--seed", "-1"], "a seed is a number >= 0, got -1"),
        ],
    )
    def test_the_subcommands_share_them(
        self, argv: list[str], said: str, capsys: pytest.CaptureFixture[str]
    ) -> None:
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert said in capsys.readouterr().err


class TestSharedOptions:
    def test_no_progress_and_the_hint(self) -> None:
        parser = argparse.ArgumentParser()
        sub = parser.add_subparsers(dest="command")
        job = add_command(sub, "job", help="a job")
        add_no_progress(job)
        job.add_argument("--out", default=None)
        args = parser.parse_args(["job", "--no-progress", "--out", "here"])
        assert args.command == "job" and show_progress(args) is False
        assert resume_hint(args) == (
            "the finished runs are kept in here; run the same command again to resume"
        )
        args.out = None
        assert "kept in the output folder" in resume_hint(args)

    def test_the_two_progress_texts(self) -> None:
        runs, bar = argparse.ArgumentParser(), argparse.ArgumentParser()
        add_no_progress(runs)
        add_no_progress(bar, runs=False)
        assert "otherwise a line per finished run" in " ".join(runs.format_help().split())
        assert "per finished run" not in bar.format_help()
