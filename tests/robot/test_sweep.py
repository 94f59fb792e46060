"""Tests of :mod:`robot.sweep`: grid, run identity, executors, resuming, summary, CLI."""

from __future__ import annotations

import csv
import importlib
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from scipy import stats

from reversibility_cli import main
from robot import sweep
from robot.sweep import (
    SweepConfig,
    SweepError,
    expand,
    load_config,
    mean_ci,
    read_results,
    run_key,
    run_sweep,
    summarize,
)
from tests.support import require

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "docs" / "examples" / "sweep-delta-eps.toml"

# Run functions for the machinery tests. They live in a module written to a
# folder on sys.path (and on PYTHONPATH for subprocesses), so that spawned
# worker processes and Dask workers import them by name as they would
# robot.experiment.run_config.
PROBE = textwrap.dedent(
    '''
    """Deterministic run functions for the sweep tests."""
    import json
    import os
    import time


    def _mark(params, seed):
        # One line per execution, so a test can count what actually ran.
        path = os.environ.get("SWEEP_PROBE_MARKER")
        if path:
            with open(path, "a") as f:
                f.write(json.dumps({"params": params, "seed": seed}, sort_keys=True) + "\\n")


    def metrics(params, *, seed):
        _mark(params, seed)
        x = params["delta"] * 0.01 + params.get("eps", 0) * 0.1
        jitter = ((seed * 2654435761) % 1000) / 1000  # a fixed function of the seed
        return {"score": x + jitter, "half": x / 2, "ignored": "text"}


    def sometimes_fails(params, *, seed):
        if params["delta"] == 2 and seed == 1:
            raise RuntimeError("the arena\\ncollapsed")
        return metrics(params, seed=seed)


    def slow(params, *, seed):
        result = metrics(params, seed=seed)
        time.sleep(float(os.environ.get("SWEEP_PROBE_SLEEP", "0")))
        return result
    '''
)


@pytest.fixture(scope="module")
def probe(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    folder = tmp_path_factory.mktemp("probe")
    (folder / "sweep_probe.py").write_text(PROBE)
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(folder))
        mp.setenv("PYTHONPATH", os.pathsep.join([str(folder), os.environ.get("PYTHONPATH", "")]))
        mp.delenv("SWEEP_PROBE_MARKER", raising=False)
        module = importlib.import_module("sweep_probe")
        module.folder = folder
        yield module
        sys.modules.pop("sweep_probe", None)


@pytest.fixture(scope="class")
def cluster(probe: Any) -> Iterator[Any]:
    """A Dask LocalCluster on loopback, two single-threaded worker processes."""
    distributed = require("distributed", reason="the cluster extra")
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as local:
        yield local


def small_config(**changes: Any) -> SweepConfig:
    options: dict[str, Any] = {
        "grid": {"delta": [1, 2], "eps": [0, 1]},
        "seeds": [0, 1, 2],
        "metrics": ["score", "half"],
        "base": {"arena": "I"},
    }
    options.update(changes)
    return SweepConfig(**options)


def by_key(path: Path) -> dict[str, dict[str, str]]:
    """The latest row of every run, without the wall-clock column."""
    rows = {row["key"]: row for row in read_results(path)}
    for row in rows.values():
        del row["elapsed_s"]
    return rows


def marked_keys(path: Path) -> list[str]:
    if not path.exists():
        return []
    lines = path.read_text().splitlines()
    return [run_key(entry["params"], entry["seed"]) for entry in map(json.loads, lines)]


# --------------------------------------------------------------------------- config


class TestConfig:
    def test_example_file_sweeps_delta_and_eps(self) -> None:
        config = load_config(EXAMPLE)
        assert list(config.grid) == ["delta", "eps"]
        assert config.out is not None and config.out.parent == EXAMPLE.parent.resolve()
        assert config.size == config.points * len(config.seeds) == len(expand(config))

    def test_seed_count_means_zero_to_n(self) -> None:
        config = SweepConfig.from_mapping({"sweep": {"seeds": 3, "metrics": ["m"]}})
        assert config.seeds == (0, 1, 2)
        assert [run.point for run in expand(config)] == [(), (), ()]

    def test_out_is_relative_to_the_file(self, tmp_path: Path) -> None:
        path = tmp_path / "sub" / "s.toml"
        path.parent.mkdir()
        path.write_text('[sweep]\nseeds = 1\nmetrics = ["m"]\nout = "here"\n')
        assert load_config(path).out == tmp_path.resolve() / "sub" / "here"

    @pytest.mark.parametrize(
        ("data", "message"),
        [
            ({"sweep": {"seeds": 1, "metrics": ["m"]}, "grids": {}}, "grids: unknown table"),
            ({"grid": {"d": [1]}}, "sweep: missing table"),
            ({"sweep": {"metrics": ["m"]}}, "sweep.seeds: missing"),
            ({"sweep": {"seeds": 1, "metrics": ["m"], "seed": 2}}, "sweep.seed: unknown key"),
            ({"sweep": {"seeds": [1, 1], "metrics": ["m"]}}, "seed 1 is listed more than once"),
            ({"sweep": {"seeds": 0, "metrics": ["m"]}}, "sweep.seeds: a count"),
            ({"sweep": {"seeds": [True], "metrics": ["m"]}}, "sweep.seeds: seeds are"),
            ({"sweep": {"seeds": 1, "metrics": []}}, "sweep.metrics: name at least one"),
            ({"sweep": {"seeds": 1, "metrics": "m"}}, "sweep.metrics: expected a list"),
            (
                {"sweep": {"seeds": 1, "metrics": ["m"]}, "grid": {"delta": []}},
                "grid.delta: expected a non-empty list",
            ),
            (
                {"sweep": {"seeds": 1, "metrics": ["m"]}, "grid": {"delta": [1, 1]}},
                "grid.delta: a value is listed more than once",
            ),
            (
                {"sweep": {"seeds": 1, "metrics": ["m"]}, "base": {"d": 1}, "grid": {"d": [1]}},
                "grid.d: 'd' is both fixed",
            ),
            (
                {"sweep": {"seeds": 1, "metrics": ["m"]}, "base": {"status": 1}},
                "base: 'status' is a reserved column",
            ),
            (
                {"sweep": {"seeds": 1, "metrics": ["d"]}, "grid": {"d": [1]}},
                "sweep.metrics: 'd' is also the name of a parameter",
            ),
            ({"sweep": {"seeds": 1, "metrics": ["m"], "workers": 0}}, "sweep.workers"),
        ],
    )
    def test_bad_config_names_the_key(self, data: dict[str, Any], message: str) -> None:
        with pytest.raises(SweepError, match=message):
            SweepConfig.from_mapping(data)

    def test_bad_toml_names_the_file(self, tmp_path: Path) -> None:
        path = tmp_path / "bad.toml"
        path.write_text("[sweep\n")
        with pytest.raises(SweepError, match=r"bad\.toml.*not valid TOML"):
            load_config(path)
        with pytest.raises(SweepError, match="cannot read sweep config"):
            load_config(tmp_path / "missing.toml")


class TestRunKey:
    def test_key_is_pinned(self) -> None:
        # Resuming depends on keys staying the same across versions and machines.
        assert run_key({"delta": 50, "eps": 10}, 0) == "399440714f6d8bc9"

    def test_every_fixed_and_swept_parameter_and_the_seed_count(self) -> None:
        keys = {run.key for run in expand(small_config())}
        assert len(keys) == small_config().size
        other_base = {run.key for run in expand(small_config(base={"arena": "II"}))}
        assert keys.isdisjoint(other_base)


class TestMeanCI:
    def test_matches_scipy_t_interval(self) -> None:
        values = [0.2, 0.5, 0.4, 0.9, 0.1]
        mean, low, high = mean_ci(values)
        m = sum(values) / len(values)
        expected = stats.t.interval(0.95, len(values) - 1, loc=m, scale=stats.sem(values))
        assert mean == pytest.approx(m)
        assert (low, high) == pytest.approx(expected)

    def test_nan_values_are_left_out(self) -> None:
        assert mean_ci([1.0, math.nan, 3.0]) == pytest.approx(mean_ci([1.0, 3.0]))
        assert all(math.isnan(x) for x in mean_ci([]))


# --------------------------------------------------------------------------- running


class TestExecutors:
    def test_processes_and_dask_local_cluster_give_identical_results(
        self, tmp_path: Path, probe: Any, cluster: Any
    ) -> None:
        config = small_config()
        local = run_sweep(
            config, out=tmp_path / "local", run=probe.sometimes_fails, workers=2, plot=False
        )
        dask = run_sweep(
            config,
            out=tmp_path / "dask",
            run=probe.sometimes_fails,
            scheduler=cluster.scheduler_address,
            plot=False,
        )
        assert (local.total, local.ran, dask.ran) == (12, 12, 12)
        rows = by_key(local.results)
        assert rows == by_key(dask.results)
        assert (tmp_path / "local" / "summary.csv").read_bytes() == (
            tmp_path / "dask" / "summary.csv"
        ).read_bytes()
        # The rows are the run function's own numbers, and one run failed on both.
        for run in expand(config):
            row = rows[run.key]
            if run.params["delta"] == 2 and run.seed == 1:
                assert row["status"] == "error"
                assert row["error"] == "RuntimeError: the arena collapsed"
                assert row["score"] == ""
            else:
                expected = probe.metrics(dict(run.params), seed=run.seed)
                assert row["status"] == "ok"
                assert float(row["score"]) == expected["score"]
                assert float(row["half"]) == expected["half"]
        assert local.failed == dask.failed == 2  # delta=2 at seed 1, for eps 0 and 1

    def test_the_experiment_gives_identical_results_on_processes_and_dask(
        self, tmp_path: Path, cluster: Any
    ) -> None:
        # The default run function, robot.experiment.run_config, on a tiny grid.
        config = SweepConfig(
            grid={"delta": [50.0, 150.0], "arena": ["I", "II"]},
            seeds=[0, 1],
            metrics=["stalls", "stalls_per_100", "rev_all_accuracy_last", "accuracy_300"],
            base={"steps": 60},
        )
        local = run_sweep(config, out=tmp_path / "local", workers=2, plot=False)
        dask = run_sweep(
            config, out=tmp_path / "dask", scheduler=cluster.scheduler_address, plot=False
        )
        rows = by_key(local.results)
        assert rows == by_key(dask.results)
        assert (local.ran, dask.ran, local.failed) == (8, 8, 0)
        assert {row["accuracy_300"] for row in rows.values()} == {"nan"}  # too short: None
        assert len({row["stalls"] for row in rows.values()}) > 1  # seeds and arenas differ

    def test_synchronous_matches_processes(self, tmp_path: Path, probe: Any) -> None:
        config = small_config(seeds=[4, 5])
        a = run_sweep(config, out=tmp_path / "a", run=probe.metrics, workers=2, plot=False)
        b = run_sweep(
            config, out=tmp_path / "b", run="sweep_probe:metrics", scheduler="synchronous"
        )
        assert by_key(a.results) == by_key(b.results)
        assert b.plot is not None and b.plot.read_bytes()[:4] == b"\x89PNG"

    def test_unpicklable_run_function_is_refused_for_processes(self, tmp_path: Path) -> None:
        with pytest.raises(SweepError, match="cannot be sent to worker processes"):
            run_sweep(small_config(), out=tmp_path, run=lambda p, *, seed: {}, plot=False)

    def test_run_function_name_that_does_not_import(self, tmp_path: Path) -> None:
        with pytest.raises(SweepError, match=r"sweep\.run: cannot import 'no_such_module'"):
            run_sweep(small_config(), out=tmp_path, run="no_such_module:f")
        with pytest.raises(SweepError, match="has no function 'nothing'"):
            run_sweep(small_config(), out=tmp_path, run="math:nothing")

    def test_missing_metric_is_a_failed_run(self, tmp_path: Path, probe: Any) -> None:
        config = small_config(metrics=["score", "absent"], seeds=[0])
        result = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert result.failed == result.total == 4
        errors = {row["error"] for row in read_results(result.results)}
        assert errors == {
            "KeyError: \"the run returned no metric 'absent'; it returned "
            "['half', 'ignored', 'score']\""
        }
        assert all(row.n == 0 and math.isnan(row.mean) for row in result.rows)


class TestWithoutDask:
    # After TestExecutors, whose cluster is closed by then: this hides the module.
    def test_without_dask_the_scheduler_says_how_to_install(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
    ) -> None:
        monkeypatch.setitem(sys.modules, "distributed", None)  # import fails
        with pytest.raises(SweepError, match=r"python -m pip install -e '\.\[cluster\]'"):
            run_sweep(small_config(), out=tmp_path, run="math:hypot", scheduler="local-cluster")
        assert not (tmp_path / "results.csv").exists()
        config = tmp_path / "s.toml"
        config.write_text('[sweep]\nseeds = 1\nmetrics = ["m"]\nout = "o"\n')
        monkeypatch.chdir(tmp_path)  # a relative out is a folder of the current directory
        assert main(["sweep", str(config), "--scheduler", "tcp://127.0.0.1:1"]) == 1
        assert "python -m pip install -e '.[cluster]'" in capsys.readouterr().err


# --------------------------------------------------------------------------- resuming


class TestResume:
    @pytest.mark.parametrize(
        "value", ["a\u2028b", "a\x0cb", "a\x1eb", "a\x85b", "a\rb", "a\r\nb", 'q"u,o\nte']
    )
    def test_strings_that_break_lines_survive_and_resume(
        self, tmp_path: Path, probe: Any, value: str
    ) -> None:
        config = small_config(grid={"delta": [1, 2], "label": [value, "plain"]})
        first = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert (first.ran, first.failed) == (config.size, 0)
        rows = read_results(tmp_path / "results.csv")
        assert len(rows) == config.size
        assert {row["label"] for row in rows} == {value, "plain"}
        again = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert (again.ran, again.skipped) == (0, config.size)  # nothing runs twice

    def test_a_row_cut_inside_a_quoted_value_is_run_again(self, tmp_path: Path, probe: Any) -> None:
        config = small_config(grid={"delta": [1, 2], "label": ["two\nlines"]})
        run_sweep(config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False)
        results = tmp_path / "results.csv"
        text = results.read_bytes()
        cut = text.rindex(b"two\nlines") + len(b"two\n")  # inside the last row's quoted value
        results.write_bytes(text[:cut])
        assert len(read_results(results)) == config.size - 1
        result = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert result.ran == 1
        assert read_results(results)[:-1] == read_results(results)[: config.size - 1]
        assert len(read_results(results)) == config.size

    def test_failed_runs_are_kept_and_retried_only_on_request(
        self, tmp_path: Path, probe: Any
    ) -> None:
        config = small_config()
        first = run_sweep(
            config, out=tmp_path, run=probe.sometimes_fails, scheduler="synchronous", plot=False
        )
        assert (first.ran, first.failed) == (12, 2)
        again = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert (again.ran, again.skipped, again.failed) == (0, 12, 2)
        retried = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", retry_failed=True
        )
        assert (retried.ran, retried.failed) == (2, 0)
        rows = read_results(tmp_path / "results.csv")
        assert len(rows) == 14  # the two failures stay in the file, superseded
        assert all(row.n == 3 for row in retried.rows)

    def test_a_changed_grid_runs_only_the_new_points(self, tmp_path: Path, probe: Any) -> None:
        run_sweep(
            small_config(), out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        wider = small_config(grid={"delta": [1, 2, 3], "eps": [0, 1]})
        result = run_sweep(
            wider, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert (result.ran, result.skipped) == (6, 12)
        summary = summarize(small_config(), tmp_path / "results.csv")
        assert len(summary) == 4 * 2  # rows of other sweeps in the file are left out

    def test_results_of_another_sweep_are_refused(self, tmp_path: Path, probe: Any) -> None:
        run_sweep(
            small_config(), out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        with pytest.raises(SweepError, match="has the columns"):
            run_sweep(
                small_config(metrics=["score"]),
                out=tmp_path,
                run=probe.metrics,
                scheduler="synchronous",
            )

    def test_two_sweeps_cannot_write_one_folder(self, tmp_path: Path, probe: Any) -> None:
        config = small_config(seeds=[0])
        header = sweep.results.header(config)
        with (
            sweep.results.ResultsFile(tmp_path / "results.csv", header),
            pytest.raises(SweepError, match="another sweep is writing to"),
        ):
            run_sweep(config, out=tmp_path, run=probe.metrics, scheduler="synchronous")

    def test_a_row_cut_short_is_run_again(self, tmp_path: Path, probe: Any) -> None:
        config = small_config(seeds=[0])
        run_sweep(config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False)
        results = tmp_path / "results.csv"
        text = results.read_text()
        results.write_text(text[: len(text) - 10])  # the last row loses its end
        result = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert result.ran == 1
        assert len(read_results(results)) == 4
        assert sorted(by_key(results)) == sorted(run.key for run in expand(config))

    def test_a_full_disk_loses_no_recorded_row(
        self, tmp_path: Path, probe: Any, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        # Item 1 of issue 27 for results.csv: the repair of a row cut short is
        # written to a temporary file that replaces the old one, and a row is
        # appended whole or not at all, so ENOSPC at either keeps every row.
        import errno

        config = small_config(seeds=[0])
        run_sweep(config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False)
        results = tmp_path / "results.csv"
        text = results.read_text()
        results.write_text(text[: len(text) - 10])  # the last row loses its end
        kept = text[: text.rindex("\n", 0, len(text) - 1) + 1]
        real_fsync, real_write = os.fsync, os.write

        def full(*args: Any) -> Any:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        monkeypatch.setattr(os, "fsync", full)  # the repair: the temporary file cannot be synced
        with pytest.raises(SweepError, match="No space left on device"):
            run_sweep(config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False)
        assert results.read_text() == text[: len(text) - 10]
        assert sorted(p.name for p in tmp_path.iterdir()) == ["results.csv", "summary.csv"]
        monkeypatch.setattr(os, "fsync", real_fsync)
        monkeypatch.setattr(os, "write", full)  # the repair goes through, the new row does not
        with pytest.raises(SweepError, match="No space left on device"):
            run_sweep(config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False)
        assert results.read_text() == kept
        monkeypatch.setattr(os, "write", real_write)
        result = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        assert result.ran == 1
        assert sorted(by_key(results)) == sorted(run.key for run in expand(config))

    def test_killed_sweep_resumes_with_only_the_missing_runs(
        self, tmp_path: Path, probe: Any
    ) -> None:
        config = tmp_path / "sweep.toml"
        config.write_text(
            textwrap.dedent(
                """
                [sweep]
                seeds = 2
                metrics = ["score", "half"]
                out = "out"
                run = "sweep_probe:slow"
                [base]
                arena = "I"
                [grid]
                delta = [1, 2, 3]
                eps = [0, 1]
                """
            )
        )
        results = tmp_path / "out" / "results.csv"
        command = [
            sys.executable,
            "-m",
            "reversibility_cli",
            "sweep",
            str(config),
            "--workers",
            "1",
        ]
        env = dict(os.environ, SWEEP_PROBE_SLEEP="0.3", MPLBACKEND="Agg")
        first_marker, second_marker = tmp_path / "first.txt", tmp_path / "second.txt"

        process = subprocess.Popen(
            command,
            env=dict(env, SWEEP_PROBE_MARKER=str(first_marker)),
            cwd=tmp_path,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            start_new_session=True,  # its own process group: the kill takes the workers too
        )
        try:
            deadline = time.monotonic() + 120
            while len(read_results(results)) < 4:
                assert process.poll() is None, process.stderr.read().decode()  # type: ignore[union-attr]
                assert time.monotonic() < deadline, "the sweep wrote no rows"
                time.sleep(0.05)
        finally:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            process.stderr.close()  # type: ignore[union-attr]
        before = read_results(results)
        done = {row["key"] for row in before}
        all_keys = {run.key for run in expand(load_config(config))}
        assert 4 <= len(done) < len(all_keys) == 12, "the kill came too late to test resuming"
        assert done <= set(marked_keys(first_marker))

        finished = subprocess.run(
            command,
            env=dict(env, SWEEP_PROBE_MARKER=str(second_marker), SWEEP_PROBE_SLEEP="0"),
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert finished.returncode == 0, finished.stderr
        rerun = marked_keys(second_marker)
        assert sorted(rerun) == sorted(all_keys - done)  # each missing run once, nothing else
        after = read_results(results)
        assert after[: len(before)] == before  # rows already written are left alone
        assert len(after) == 12
        assert sorted(row["key"] for row in after) == sorted(all_keys)
        assert f"12 runs; {len(done)} recorded before, {12 - len(done)} ran now" in finished.stdout
        with (tmp_path / "out" / "summary.csv").open() as f:
            summary = list(csv.DictReader(f))
        assert len(summary) == 6 * 2 and {row["n"] for row in summary} == {"2"}
        assert (tmp_path / "out" / "sensitivity.png").read_bytes()[:4] == b"\x89PNG"


# --------------------------------------------------------------------------- summary and CLI


class TestSummaryAndPlot:
    def test_summary_is_mean_and_t_interval_per_point(self, tmp_path: Path, probe: Any) -> None:
        config = small_config()
        result = run_sweep(
            config, out=tmp_path, run=probe.metrics, scheduler="synchronous", plot=False
        )
        row = next(r for r in result.rows if dict(r.point) == {"delta": 2, "eps": 1})
        assert row.metric == "score"
        values = [probe.metrics({"delta": 2, "eps": 1}, seed=s)["score"] for s in (0, 1, 2)]
        low, high = stats.t.interval(0.95, 2, loc=sum(values) / 3, scale=stats.sem(values))
        assert (row.n, row.failed) == (3, 0)
        assert (row.mean, row.ci_low, row.ci_high) == pytest.approx((sum(values) / 3, low, high))
        with (tmp_path / "summary.csv").open() as f:
            lines = list(csv.DictReader(f))
        assert list(lines[0]) == [
            "delta",
            "eps",
            "metric",
            "n",
            "failed",
            "mean",
            "std",
            "ci_low",
            "ci_high",
        ]
        assert len(lines) == config.points * len(config.metrics)

    def test_plot_takes_categorical_parameters(self, tmp_path: Path, probe: Any) -> None:
        config = small_config(grid={"delta": [1, 2], "arena": ["I", "II"]}, base={})
        result = run_sweep(config, out=tmp_path, run=probe.metrics, scheduler="synchronous")
        assert result.plot == tmp_path / "sensitivity.png"
        assert result.plot.read_bytes()[:4] == b"\x89PNG"
        with pytest.raises(SweepError, match="'nope' is not collected"):
            sweep.plot_sensitivity(config, result.results, tmp_path / "x.png", metrics=["nope"])

    def test_cli_reports_failures_with_exit_code_1(
        self, tmp_path: Path, probe: Any, capsys: pytest.CaptureFixture[str]
    ) -> None:
        config = tmp_path / "s.toml"
        config.write_text(
            '[sweep]\nseeds = 2\nmetrics = ["score"]\nrun = "sweep_probe:sometimes_fails"\n'
            "[grid]\ndelta = [1, 2]\n"
        )
        code = main(
            ["sweep", str(config), "--out", str(tmp_path / "o"), "--scheduler", "synchronous"]
        )
        out, err = capsys.readouterr()
        assert code == 1
        assert "4 runs; 0 recorded before, 4 ran now, 1 failed" in out
        assert "delta=1: score = " in out
        assert "1 runs failed" in err and "--retry-failed" in err

    @pytest.mark.parametrize("out", ['out = "o"\n', ""])
    def test_cli_writes_under_the_current_folder_not_the_configs(
        self,
        tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str],
        out: str,
    ) -> None:
        source, here = tmp_path / "source", tmp_path / "here"
        source.mkdir()
        here.mkdir()
        config = source / "s.toml"
        config.write_text(f'[sweep]\nseeds = 1\nmetrics = ["m"]\n{out}run = "math:hypot"\n')
        monkeypatch.chdir(here)
        assert main(["sweep", str(config), "--scheduler", "synchronous", "--no-plot"]) == 1
        capsys.readouterr()
        folder = here / ("o" if out else "sweep-s")
        assert (folder / "results.csv").exists()
        assert list(source.iterdir()) == [config]
