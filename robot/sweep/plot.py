"""The sensitivity plot: each metric against each swept parameter, with 95 % intervals.

Responsibility: drawing ``sensitivity.png`` from the recorded runs.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from lts._files import save_figure
from lts._validate import require_path
from robot.errors import SweepError
from robot.sweep.config import SweepConfig
from robot.sweep.results import cell, read_results
from robot.sweep.runs import check_config
from robot.sweep.summary import CI_LEVEL, mean_ci, values_by_point

__all__ = ["plot_sensitivity"]

#: A sensitivity panel draws one line per combination of the other swept
#: parameters up to this many; beyond it, it pools them (a main-effects plot).
MAX_LINES = 6
#: A positive numeric parameter whose values span this ratio or more is drawn
#: on a log axis, since such grids are usually geometric (δ = 25, 75, 150, 400).
LOG_RATIO = 10.0


def is_number(value: Any) -> bool:
    """Whether a grid value is drawn on a numeric axis (an int or float, not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def plot_sensitivity(
    config: SweepConfig,
    results: str | os.PathLike[str] | Iterable[Mapping[str, str]],
    path: str | os.PathLike[str],
    *,
    metrics: Sequence[str] | None = None,
) -> Path | None:
    """Plot each metric against each swept parameter, with 95 % intervals.

    One panel per metric (rows) and swept parameter (columns). A panel draws
    one line per combination of the other swept parameters when there are at
    most :data:`MAX_LINES` of them, and otherwise pools them (the parameter's
    main effect). A positive numeric parameter spanning a factor of
    :data:`LOG_RATIO` or more gets a log axis. Written as a PNG with
    matplotlib's Agg renderer.

    Parameters
    ----------
    config : SweepConfig
    results : path or iterable of rows
        A ``results.csv`` or the rows of :func:`read_results`.
    path : path
        The PNG to write.
    metrics : sequence of str, optional
        The metrics to plot; all of the config's by default.

    Returns
    -------
    Path or None
        The PNG written, or ``None`` when nothing is swept.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from robot.sweep import expand
    >>> config = SweepConfig(grid={"d": [1, 2]}, seeds=[0, 1], metrics=["m"])
    >>> rows = [{"key": r.key, "status": "ok", "m": str(r.seed)} for r in expand(config)]
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     png = plot_sensitivity(config, rows, pathlib.Path(tmp, "s.png"))
    ...     png.read_bytes()[:4]
    b'\\x89PNG'
    """
    from matplotlib.figure import Figure

    check_config(config)
    require_path(path, "plot path")
    names = list(config.grid)
    if not names:
        return None
    metrics = list(config.metrics if metrics is None else metrics)
    for metric in metrics:
        if metric not in config.metrics:
            raise SweepError(f"metrics: {metric!r} is not collected by this sweep")
    rows = read_results(results) if isinstance(results, (str, os.PathLike)) else list(results)
    ok, _ = values_by_point(config, rows)
    fig = Figure(figsize=(3.6 * len(names), 2.8 * len(metrics)), layout="constrained")
    axes = fig.subplots(len(metrics), len(names), squeeze=False)
    for j, name in enumerate(names):
        values = config.grid[name]
        numeric = all(is_number(v) for v in values)
        xs = [float(v) if numeric else float(i) for i, v in enumerate(values)]
        others = [n for n in names if n != name]
        combos = list(itertools.product(*(config.grid[n] for n in others)))
        pooled = len(combos) > MAX_LINES
        groups: list[tuple[str, tuple[Any, ...] | None]] = (
            [("pooled over " + ", ".join(others), None)]
            if pooled
            else [
                (", ".join(f"{n}={cell(v)}" for n, v in zip(others, c, strict=True)), c)
                for c in combos
            ]
        )
        for i, metric in enumerate(metrics):
            ax = axes[i][j]
            for label, combo in groups:
                means, lows, highs = [], [], []
                for value in values:
                    samples = [
                        float(row[metric])
                        for point, point_rows in ok.items()
                        if dict(point)[name] == value
                        and (
                            combo is None
                            or all(dict(point)[n] == c for n, c in zip(others, combo, strict=True))
                        )
                        for row in point_rows
                    ]
                    mean, low, high = mean_ci(samples)
                    means.append(mean)
                    lows.append(mean - low if not math.isnan(low) else 0.0)
                    highs.append(high - mean if not math.isnan(high) else 0.0)
                ax.errorbar(
                    xs, means, yerr=[lows, highs], marker="o", capsize=3, label=label or None
                )
            if numeric and min(xs) > 0 and max(xs) >= LOG_RATIO * min(xs):
                ax.set_xscale("log")
                ax.minorticks_off()
            ax.set_xticks(xs, [cell(v) for v in values])
            ax.set_xlabel(name)
            ax.set_ylabel(metric)
            if len(groups) > 1 or pooled:
                ax.legend(fontsize="x-small")
    fig.suptitle(f"sensitivity: mean and {CI_LEVEL:.0%} CI over {len(config.seeds)} seeds")
    path = Path(path)
    save_figure(fig, path, dpi=80)
    return path
