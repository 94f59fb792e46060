"""Running a sweep: every missing run on the run engine, then the summary and the plot.

Responsibility: :func:`run_sweep`, which ties the config, the results file,
the engine (:mod:`robot.engine`), the summary and the plot together.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robot.engine import SYNCHRONOUS, Progress, execute, import_distributed
from robot.errors import SweepError
from robot.sweep.config import (
    PLOT_FILE,
    RESULTS_FILE,
    SUMMARY_FILE,
    SweepConfig,
    load_config,
)
from robot.sweep.plot import plot_sensitivity
from robot.sweep.results import ResultsFile, header, latest_rows, read_results
from robot.sweep.runs import SweepRun, execute_run, expand, one_line, resolve_run
from robot.sweep.summary import SummaryRow, summarize, write_summary

__all__ = ["SweepResult", "run_sweep"]

logger = logging.getLogger("robot.sweep")


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did and where it wrote.

    Attributes
    ----------
    out : Path
        The output folder.
    results, summary : Path
        ``results.csv`` (one row per run) and ``summary.csv``.
    plot : Path or None
        ``sensitivity.png``, or ``None`` when not drawn.
    total : int
        Runs in the sweep.
    skipped : int
        Runs already recorded before this call (done, or failed and not retried).
    ran : int
        Runs executed by this call.
    failed : int
        Runs whose latest record is an error, now.
    rows : tuple of SummaryRow

    Examples
    --------
    >>> import tempfile
    >>> config = SweepConfig(grid={}, seeds=[0, 1], metrics=["m"])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     result = run_sweep(
    ...         config, out=tmp, run=lambda p, *, seed: {"m": seed}, scheduler="synchronous"
    ...     )
    >>> result.total, result.ran, result.failed, result.plot, result.results.name
    (2, 2, 0, None, 'results.csv')
    """

    out: Path
    results: Path
    summary: Path
    plot: Path | None
    total: int
    skipped: int
    ran: int
    failed: int
    rows: tuple[SummaryRow, ...]


def run_sweep(
    config: SweepConfig | Mapping[str, Any] | str | os.PathLike[str],
    *,
    out: str | os.PathLike[str] | None = None,
    run: Callable[..., Any] | str | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    retry_failed: bool = False,
    plot: bool = True,
    progress: bool = False,
) -> SweepResult:
    """Run every missing run of a sweep, then write its summary and plot.

    Each result is appended to ``OUT/results.csv`` as soon as it arrives, so
    a sweep that is killed resumes where it stopped: a run whose key is
    already recorded is skipped. A run that raises is recorded with its error
    (``status = error``) and the sweep goes on; such runs are run again only
    with ``retry_failed=True``.

    Parameters
    ----------
    config : SweepConfig, mapping or path
        The sweep, or a TOML file or parsed tables for :func:`load_config`.
    out : path, optional
        The output folder; overrides the config's ``out``.
    run : callable or str, optional
        ``run(params, *, seed) -> mapping`` of metric names to numbers,
        deterministic for a seed; or its name as ``"module:function"``. A
        metric that is ``None`` (undefined) is recorded as NaN.
        Overrides the config's ``run``; the default is :data:`DEFAULT_RUN`.
        For processes and Dask it must be importable by the workers.
    scheduler : None, str or distributed.Client
        ``None``: local processes (:class:`~concurrent.futures.ProcessPoolExecutor`);
        ``"synchronous"``: this process, one run after another;
        ``"local-cluster"``: a Dask ``LocalCluster`` started for the sweep;
        any other string: the address of a Dask scheduler
        (``"tcp://host:8786"``); or a ``distributed.Client`` (left open).
    workers : int, optional
        Runs at a time (local processes, local cluster); default: the
        config's ``workers``, else the number of CPUs.
    retry_failed : bool
        Run again the runs recorded as failed.
    plot : bool
        Draw ``sensitivity.png``.
    progress : bool
        Show a progress bar on stderr (when it is a terminal).

    Returns
    -------
    SweepResult

    Raises
    ------
    SweepError
        A bad config, no output folder, results of another sweep in the
        folder, Dask asked for but not installed, an unreachable scheduler,
        an output folder that cannot be written (a full disk: every row
        written before is kept whole).

    Examples
    --------
    >>> import tempfile
    >>> def run(params, *, seed):
    ...     return {"score": params["delta"] / 10 + seed}
    >>> config = SweepConfig(grid={"delta": [10, 20]}, seeds=[0, 1], metrics=["score"])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     first = run_sweep(config, out=tmp, run=run, scheduler="synchronous", plot=False)
    ...     again = run_sweep(config, out=tmp, run=run, scheduler="synchronous", plot=False)
    >>> first.ran, again.ran, again.skipped
    (4, 0, 4)
    >>> [(dict(r.point), r.mean) for r in first.rows]
    [({'delta': 10}, 1.5), ({'delta': 20}, 2.5)]
    """
    if not isinstance(config, SweepConfig):
        config = load_config(config)
    folder = Path(out) if out is not None else config.out
    if folder is None:
        raise SweepError("sweep.out: no output folder; set it in [sweep] or pass out=")
    if workers is not None and (
        not isinstance(workers, int) or isinstance(workers, bool) or workers < 1
    ):
        raise SweepError(f"workers: expected a positive integer, got {workers!r}")
    dask = scheduler is not None and scheduler != SYNCHRONOUS
    if dask:
        import_distributed(error=SweepError)  # before any work: say how to install it
    function = resolve_run(run, config)
    runs = expand(config)
    results = folder / RESULTS_FILE
    latest = latest_rows(read_results(results))
    pending = [
        item
        for item in runs
        if item.key not in latest or (retry_failed and latest[item.key]["status"] != "ok")
    ]
    skipped = len(runs) - len(pending)
    n_workers = workers or config.workers
    logger.info("sweep: %d runs, %d recorded, %d to run", len(runs), skipped, len(pending))

    try:
        sink = ResultsFile(results, header(config))
    except OSError as err:
        raise SweepError(f"cannot write the results into {str(folder)!r}: {_reason(err)}") from err
    with sink, Progress(len(pending), desc="sweep", enabled=progress) as bar:

        def on_result(item: SweepRun, record: Mapping[str, Any]) -> None:
            sink.write(item, record)
            if record["status"] != "ok":
                logger.warning("run %s (seed %d) failed: %s", item.key, item.seed, record["error"])
            bar.done(f"seed {item.seed}, " + (", ".join(f"{k}={v}" for k, v in item.point) or "-"))

        def on_failure(item: SweepRun, err: BaseException) -> dict[str, Any]:
            # The run itself never raises (see execute_run): this is the cluster's
            # failure, e.g. a killed worker or a worker that cannot import the
            # run function. Recorded; retried on request.
            return {"status": "error", "error": one_line(err), "elapsed_s": 0.0}

        try:
            execute(
                execute_run,
                [(item, (function, item.params, item.seed, config.metrics)) for item in pending],
                on_result,
                scheduler=scheduler,
                workers=n_workers,
                on_failure=on_failure if dask else None,
                error=SweepError,
            )
        except OSError as err:  # a row that cannot be written: the rows before it are whole
            raise SweepError(
                f"cannot write the results into {str(folder)!r}: {_reason(err)}; the rows "
                f"written so far are kept in {RESULTS_FILE}, run the same command again to "
                "resume"
            ) from err

    rows = read_results(results)
    summary = summarize(config, rows)
    try:
        write_summary(config, summary, folder / SUMMARY_FILE)
        figure = plot_sensitivity(config, rows, folder / PLOT_FILE) if plot else None
    except OSError as err:
        raise SweepError(f"cannot write the summary into {str(folder)!r}: {_reason(err)}") from err
    latest = latest_rows(rows)
    failed = sum(1 for item in runs if latest.get(item.key, {}).get("status") == "error")
    return SweepResult(
        out=folder,
        results=results,
        summary=folder / SUMMARY_FILE,
        plot=figure,
        total=len(runs),
        skipped=skipped,
        ran=len(pending),
        failed=failed,
        rows=tuple(summary),
    )


def _reason(err: OSError) -> str:
    return err.strerror or str(err)
