"""Scoring the learners' collision predictions per window of actions (paper §IV, SPEC §5.4).

Each prediction is scored against the recorded stall. Per window of 100
consecutive actions of the run we report the accuracy and the **balanced
accuracy** — the mean of the true-positive and true-negative rates — because
collisions can be rare and a learner that always guesses "no collision" must
not look good. Windows count every action of the run; the forward-only
scores use the predictions made on the forward actions inside each window
(about a third of them), as the headline figures do.

Balanced accuracy over a window that holds only one class (no collision at
all, say) is the recall of that class: the mean over the classes present.
A window without predictions scores ``nan``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from lts._validate import require_count
from lts.errors import LtsError, LtsTypeError
from reversibility.errors import check_option
from robot.logs import LogRow

__all__ = [
    "LEARNERS",
    "WINDOW",
    "WindowScore",
    "accuracy_at",
    "balanced_accuracy",
    "per_100",
    "score_rows",
    "windowed_scores",
]

#: Actions per window: the paper's "average correctness of predictions for
#: each successive 100 actions" (§IV).
WINDOW = 100
#: The learners whose predictions a log carries, by column.
LEARNERS = {"reversibility": "pred_rev", "q": "pred_q"}
#: Phases of the learning run (the censoring phases are scored separately).
LEARNING_PHASES = ("forward", "reverse", "random")


def _column(values: Any, what: str, dtype: type) -> npt.NDArray[Any]:
    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        raise LtsTypeError(f"{what} must be a sequence, got {type(values).__name__}")
    arr = np.asarray(list(values))
    if arr.ndim != 1 and arr.size:
        raise LtsError(f"{what} must be 1-D, got shape {arr.shape}")
    return arr.astype(dtype) if arr.size else np.empty(0, dtype=dtype)


def _same_length(*columns: npt.NDArray[Any]) -> None:
    if len({len(c) for c in columns}) > 1:
        raise LtsError(f"the columns differ in length: {[len(c) for c in columns]}")


@dataclass(frozen=True)
class WindowScore:
    """The scores of one window of actions ``[start, end)``.

    Attributes
    ----------
    end : int
        Actions of the run up to the end of the window (100, 200, …).
    n : int
        Predictions scored in the window.
    accuracy, balanced_accuracy : float
        ``nan`` when ``n == 0``.
    collisions : int
        Stalls among the scored actions.
    """

    end: int
    n: int
    accuracy: float
    balanced_accuracy: float
    collisions: int


def balanced_accuracy(predicted: npt.ArrayLike, actual: npt.ArrayLike) -> float:
    """The mean recall over the classes present; ``nan`` with no predictions.

    Examples
    --------
    >>> balanced_accuracy([True, False, False, False], [True, False, False, True])
    0.75
    >>> balanced_accuracy([False, False], [False, False])  # one class: its recall
    1.0
    """
    p, y = _column(predicted, "predicted", bool), _column(actual, "actual", bool)
    _same_length(p, y)
    recalls = [float(np.mean(p[y == c] == c)) for c in (True, False) if np.any(y == c)]
    return float(np.mean(recalls)) if recalls else math.nan


def windowed_scores(
    steps: npt.ArrayLike,
    predicted: npt.ArrayLike,
    actual: npt.ArrayLike,
    *,
    n_steps: int,
    window: int = WINDOW,
) -> list[WindowScore]:
    """Accuracy and balanced accuracy per window of ``window`` consecutive actions.

    Parameters
    ----------
    steps : array of int
        The action number (0-based) of each prediction.
    predicted, actual : arrays of bool
        The predictions (collision predicted) and the truth (stall).
    n_steps : int
        Actions in the run; only whole windows are scored.
    window : int
        Actions per window.

    Examples
    --------
    >>> s = windowed_scores([0, 1, 2, 3], [True, False, True, False],
    ...                     [True, False, False, False], n_steps=4, window=2)
    >>> [(w.end, w.accuracy, w.balanced_accuracy) for w in s]
    [(2, 1.0, 1.0), (4, 0.5, 0.5)]
    """
    st = _column(steps, "steps", int)
    p, y = _column(predicted, "predicted", bool), _column(actual, "actual", bool)
    _same_length(st, p, y)
    n_steps = require_count(n_steps, "n_steps")
    window = require_count(window, "window", minimum=1)
    out = []
    which = st // window
    for w in range(n_steps // window):
        sel = which == w
        n = int(sel.sum())
        acc = float(np.mean(p[sel] == y[sel])) if n else math.nan
        bal = balanced_accuracy(p[sel], y[sel])
        out.append(WindowScore((w + 1) * window, n, acc, bal, int(y[sel].sum())))
    return out


def score_rows(
    rows: Sequence[LogRow],
    *,
    learner: str = "reversibility",
    forward_only: bool = True,
    window: int = WINDOW,
) -> list[WindowScore]:
    """Windowed scores of one learner from a run's log rows (learning phases only).

    Examples
    --------
    >>> rows = [LogRow(i, ("forward", "reverse", "random")[i % 3], (100, 100), (0,) * 10,
    ...                (0,) * 10, stall=i == 0, pred_rev=i == 0, pred_q=False)
    ...         for i in range(6)]
    >>> [w.accuracy for w in score_rows(rows, window=3)]
    [1.0, 1.0]
    >>> [w.balanced_accuracy for w in score_rows(rows, learner="q", forward_only=False, window=6)]
    [0.5]
    """
    check_option("learner", learner, LEARNERS)
    if isinstance(rows, str | bytes) or not isinstance(rows, Iterable):
        raise LtsTypeError(f"rows must be a sequence of LogRow, got {type(rows).__name__}")
    rows = list(rows)
    if not all(isinstance(r, LogRow) for r in rows):
        raise LtsTypeError("rows must be LogRow records")
    require_count(window, "window", minimum=1)
    column = LEARNERS[learner]
    phases = ("forward",) if forward_only else LEARNING_PHASES
    learning = [r for r in rows if r.phase in LEARNING_PHASES]
    chosen = [r for r in learning if r.phase in phases and getattr(r, column) is not None]
    n_steps = max((r.step for r in learning), default=-1) + 1
    return windowed_scores(
        [r.step for r in chosen],
        [bool(getattr(r, column)) for r in chosen],
        [r.stall for r in chosen],
        n_steps=n_steps,
        window=window,
    )


def accuracy_at(
    scores: Iterable[WindowScore], step: int | str, *, balanced: bool = False
) -> float | None:
    """The score of the window that ends at ``step`` (``"last"``: the last window).

    ``None`` when the run has no such window.

    Examples
    --------
    >>> s = [WindowScore(100, 30, 0.5, 0.5, 3), WindowScore(200, 30, 0.9, 0.8, 2)]
    >>> accuracy_at(s, 200), accuracy_at(s, "last", balanced=True), accuracy_at(s, 300)
    (0.9, 0.8, None)
    """
    if isinstance(scores, str | bytes) or not isinstance(scores, Iterable):
        raise LtsTypeError(f"scores must be a sequence of WindowScore, got {type(scores).__name__}")
    if step != "last":
        if isinstance(step, str):
            raise LtsError(f"step must be a number of actions or 'last', got {step!r}")
        require_count(step, "step")
    found = list(scores)
    chosen = found[-1:] if step == "last" else [w for w in found if w.end == int(step)]
    if not chosen:
        return None
    return chosen[0].balanced_accuracy if balanced else chosen[0].accuracy


def per_100(count: int, actions: int) -> float:
    """Events per 100 actions (stalls, collisions, suppressed actions); ``nan`` with no actions.

    The one definition of every "per 100" rate of the experiment, the
    reproduction and the sweeps.

    Examples
    --------
    >>> per_100(3, 60), per_100(0, 0)
    (5.0, nan)
    """
    count, actions = require_count(count, "count"), require_count(actions, "actions")
    return 100.0 * count / actions if actions else math.nan
