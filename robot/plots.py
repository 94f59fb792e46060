"""Figures of the experiment, in the style of the paper's Figs. 2–5 (matplotlib, Agg).

* :func:`learning_figure` — both learners' prediction rate per 100 actions,
  the mean over seeds as a line and the spread (min to max) as a band;
* :func:`collisions_figure` — collisions per 100 actions with and without
  censoring, per arena;
* :func:`log_figure` — the prediction rates of one saved log.

matplotlib is imported inside the functions with the non-interactive Agg
backend, so importing this module is cheap and no display is needed.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from lts._files import save_figure
from lts._validate import require_path
from lts.errors import LtsTypeError
from robot.evaluation import WINDOW, score_rows
from robot.logs import LogRow

__all__ = ["collisions_figure", "learning_figure", "log_figure"]

#: Colours and labels of the two learners, kept the same in every figure.
STYLE = {
    "reversibility": ("tab:blue", "reversibility model"),
    "q": ("tab:orange", "Q-learning"),
}
#: Figure size in inches and resolution: small PNGs for the documentation.
FIGSIZE = (6.4, 3.4)
DPI = 100


def _sequence(values: Any, what: str) -> None:
    if isinstance(values, str | bytes) or not isinstance(values, Sequence):
        raise LtsTypeError(f"{what} must be a sequence, got {type(values).__name__}")


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def learning_figure(
    curves: Mapping[str, Sequence[Sequence[float]]],
    path: str | os.PathLike[str],
    *,
    title: str = "",
    ylabel: str = "correct predictions per 100 actions",
    spans: Sequence[tuple[float, float]] = (),
) -> None:
    """Plot per-window prediction rates of the learners, mean and spread over seeds.

    Parameters
    ----------
    curves : mapping
        ``{learner: [curve per seed]}``, each curve a sequence of per-window
        rates in ``[0, 1]`` (``nan`` for a window without predictions).
    path : path
        Where to write the PNG.
    spans : sequence of (start, stop)
        Action spans to shade (e.g. where the wheels were stuck).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "fig.png"
    >>> learning_figure({"reversibility": [[0.5, 0.9], [0.6, 1.0]], "q": [[0.4, 0.8]]}, path)
    >>> path.read_bytes()[:4] == b"\\x89PNG"
    True
    """
    if not isinstance(curves, Mapping):
        raise LtsTypeError(f"curves must map learners to curves, got {type(curves).__name__}")
    require_path(path, "figure path")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=FIGSIZE)
    for learner, per_seed in curves.items():
        if not per_seed:
            continue
        n = min(len(c) for c in per_seed)
        if n == 0:
            continue
        a = np.asarray([list(c)[:n] for c in per_seed], dtype=float) * 100
        x = (np.arange(n) + 1) * WINDOW
        colour, label = STYLE.get(learner, (None, learner))
        with np.errstate(all="ignore"):
            mean = np.nanmean(a, axis=0) if np.isfinite(a).any() else np.full(n, np.nan)
            lo, hi = np.nanmin(a, axis=0), np.nanmax(a, axis=0)
        ax.plot(x, mean, color=colour, label=f"{label} (mean)")
        if len(per_seed) > 1:
            ax.fill_between(x, lo, hi, color=colour, alpha=0.2, linewidth=0)
    ax.axhline(80, color="grey", linewidth=0.6, linestyle=":")
    for start, stop in spans:
        ax.axvspan(start, stop, color="grey", alpha=0.15, linewidth=0)
    ax.set_ylim(0, 102)
    ax.set_xlabel("actions")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)


def collisions_figure(entries: Sequence[Mapping[str, Any]], path: str | os.PathLike[str]) -> None:
    """Bars of collisions per 100 actions, censored against uncensored, per arena.

    ``entries`` are the ``censoring`` entries of ``summary.json`` (with
    ``per_seed`` lists for the spread).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "c.png"
    >>> collisions_figure([{"arena": "I", "actions": "1d", "collisions_per_100":
    ...     {"censored": 0.1004, "uncensored": 9.0},  # rounded apart from per_seed
    ...     "per_seed": {"censored": [0.1, 0.1], "uncensored": [8.0, 10.0]}}], path)
    >>> path.exists()
    True
    """
    _sequence(entries, "entries")
    require_path(path, "figure path")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=FIGSIZE)
    width = 0.38
    for i, e in enumerate(entries):
        for j, (kind, colour) in enumerate((("uncensored", "tab:red"), ("censored", "tab:green"))):
            v = e["collisions_per_100"][kind]
            per = e.get("per_seed", {}).get(kind, [])
            err = None
            if len(per) > 1 and v is not None:
                # per-seed values and the mean are rounded apart: clamp at zero
                err = [[max(0.0, v - min(per))], [max(0.0, max(per) - v)]]
            ax.bar(
                i + (j - 0.5) * width,
                v if v is not None else 0.0,
                width,
                color=colour,
                yerr=err,
                capsize=3,
                label=kind if i == 0 else None,
            )
    ax.set_xticks(range(len(entries)))
    ax.set_xticklabels([f"arena {e['arena']}, {e['actions']}" for e in entries])
    ax.set_ylabel("collisions per 100 actions")
    ax.set_title("Random motion with and without censoring")
    if entries:
        ax.legend(fontsize="small")
    fig.tight_layout()
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)


def log_figure(rows: Sequence[LogRow], path: str | os.PathLike[str], *, title: str = "") -> None:
    """Both learners' prediction rates from one log, on forward and on all actions.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> rows = [LogRow(i, "forward", (100, 100), (0,) * 10, (0,) * 10, False,
    ...                pred_rev=False, pred_q=i % 2 == 0) for i in range(200)]
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "log.png"
    >>> log_figure(rows, path)
    >>> path.exists()
    True
    """
    _sequence(rows, "rows")
    require_path(path, "figure path")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=FIGSIZE)
    for learner in STYLE:
        colour, label = STYLE[learner]
        for forward_only, style in ((True, "-"), (False, "--")):
            scores = score_rows(rows, learner=learner, forward_only=forward_only)
            if not scores:
                continue
            x = [w.end for w in scores]
            y = [100 * w.accuracy for w in scores]
            scope = "forward actions" if forward_only else "all actions"
            ax.plot(x, y, style, color=colour, label=f"{label}, {scope}")
    ax.set_ylim(0, 102)
    ax.set_xlabel("actions")
    ax.set_ylabel("correct predictions per 100 actions")
    if title:
        ax.set_title(title)
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
