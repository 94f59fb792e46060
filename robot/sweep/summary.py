"""A sweep's summary: mean and Student-t confidence interval per grid point and metric.

Responsibility: the statistics of the recorded runs and ``summary.csv``.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lts._files import replacing
from robot.errors import SweepError, SweepTypeError
from robot.sweep.config import SweepConfig
from robot.sweep.results import cell, latest_rows, read_results
from robot.sweep.runs import check_config, expand

__all__ = ["CI_LEVEL", "SummaryRow", "mean_ci", "summarize"]

#: Confidence level of the summary's intervals.
CI_LEVEL = 0.95


def mean_ci(values: Sequence[float], *, level: float = CI_LEVEL) -> tuple[float, float, float]:
    """The mean and its Student-t confidence interval, ignoring NaN values.

    Parameters
    ----------
    values : sequence of float
    level : float
        The confidence level, 0.95 by default.

    Returns
    -------
    (mean, low, high)
        NaN where undefined: the mean of no values, the interval of one.

    Examples
    --------
    >>> [round(x, 3) for x in mean_ci([1.0, 2.0, 3.0])]
    [2.0, -0.484, 4.484]
    >>> mean_ci([5.0])
    (5.0, nan, nan)
    """
    from scipy import stats

    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        raise SweepTypeError(f"values must be a sequence of numbers, got {type(values).__name__}")
    values = list(values)
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        raise SweepTypeError(f"values must be numbers, got {values!r}")
    if not isinstance(level, int | float) or isinstance(level, bool):
        raise SweepTypeError(f"level must be a number, got {level!r}")
    if not 0 < level < 1:
        raise SweepError(f"level must be a confidence level in (0, 1), got {level!r}")
    finite = [float(v) for v in values if not math.isnan(float(v))]
    n = len(finite)
    if n == 0:
        return math.nan, math.nan, math.nan
    mean = math.fsum(finite) / n
    if n == 1:
        return mean, math.nan, math.nan
    sd = math.sqrt(math.fsum((v - mean) ** 2 for v in finite) / (n - 1))
    half = float(stats.t.ppf((1 + level) / 2, n - 1)) * sd / math.sqrt(n)
    return mean, mean - half, mean + half


@dataclass(frozen=True)
class SummaryRow:
    """One metric at one grid point, over the seeds that succeeded.

    Attributes
    ----------
    point : tuple of (str, object)
    metric : str
    n : int
        Successful runs with a number (not NaN) for the metric.
    failed : int
        Runs of this point whose latest record is an error.
    mean, std, ci_low, ci_high : float
        NaN where undefined (no runs; the spread of one run).

    Examples
    --------
    >>> config = SweepConfig(grid={"d": [1]}, seeds=[0], metrics=["m"])
    >>> rows = [{"key": expand(config)[0].key, "status": "ok", "m": "0.5"}]
    >>> summarize(config, rows)
    [SummaryRow(point=(('d', 1),), metric='m', n=1, failed=0, mean=0.5, std=nan, \
ci_low=nan, ci_high=nan)]
    """

    point: tuple[tuple[str, Any], ...]
    metric: str
    n: int
    failed: int
    mean: float
    std: float
    ci_low: float
    ci_high: float


def values_by_point(
    config: SweepConfig, results: str | os.PathLike[str] | Iterable[Mapping[str, str]]
) -> tuple[dict[tuple[tuple[str, Any], ...], list[Mapping[str, str]]], dict[Any, int]]:
    check_config(config)
    if isinstance(results, bytes) or not isinstance(results, str | os.PathLike | Iterable):
        raise SweepTypeError(f"results must be a path or rows, got {type(results).__name__}")
    rows = read_results(results) if isinstance(results, (str, os.PathLike)) else results
    latest = latest_rows(rows)
    ok: dict[tuple[tuple[str, Any], ...], list[Mapping[str, str]]] = {}
    failed: dict[Any, int] = {}
    for item in expand(config):
        ok.setdefault(item.point, [])
        failed.setdefault(item.point, 0)
        row = latest.get(item.key)
        if row is None:
            continue
        if row["status"] == "ok":
            ok[item.point].append(row)
        else:
            failed[item.point] += 1
    return ok, failed


def summarize(
    config: SweepConfig, results: str | os.PathLike[str] | Iterable[Mapping[str, str]]
) -> list[SummaryRow]:
    """Mean and 95 % confidence interval of every metric at every grid point.

    Only the runs of ``config`` count: rows of other sweeps in the same file,
    and earlier attempts of a retried run, are left out.

    Parameters
    ----------
    config : SweepConfig
    results : path or iterable of rows
        A ``results.csv`` or the rows of :func:`read_results`.

    Examples
    --------
    >>> config = SweepConfig(grid={"d": [1]}, seeds=[0, 1], metrics=["m"])
    >>> rows = [{"key": r.key, "status": "ok", "m": str(r.seed)} for r in expand(config)]
    >>> row = summarize(config, rows)[0]
    >>> row.point, row.n, row.mean, round(row.ci_high, 3)
    ((('d', 1),), 2, 0.5, 6.853)
    """
    ok, failed = values_by_point(config, results)
    summary = []
    for point, rows in ok.items():
        for metric in config.metrics:
            values = [float(row[metric]) for row in rows]
            mean, low, high = mean_ci(values)
            finite = [v for v in values if not math.isnan(v)]
            n = len(finite)
            std = (
                math.sqrt(math.fsum((v - mean) ** 2 for v in finite) / (n - 1))
                if n > 1
                else math.nan
            )
            summary.append(SummaryRow(point, metric, n, failed[point], mean, std, low, high))
    return summary


def write_summary(config: SweepConfig, summary: Sequence[SummaryRow], path: Path) -> None:
    columns = ["metric", "n", "failed", "mean", "std", "ci_low", "ci_high"]
    with replacing(path, newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow([*config.grid, *columns])
        for row in summary:
            writer.writerow(
                [
                    *(cell(value) for _, value in row.point),
                    row.metric,
                    row.n,
                    row.failed,
                    *(repr(x) for x in (row.mean, row.std, row.ci_low, row.ci_high)),
                ]
            )
