"""The paper's reinforcement-learning baseline (paper §III.c, SPEC §5.4).

A one-step Q-learner that is rewarded for moving and punished for stalls:
discount ``γ = 0``, ``Q = 0`` initially, learning rate ``α = 0.1``, reward
``(|m1| + |m2|)/100`` without a collision and ``−5`` with one, and the
update exactly as the paper prints it, ``Q ← Q + α r`` (with ``γ = 0`` the
textbook ``Q ← Q + α (r − Q)`` would converge to the mean reward; the
printed rule sums the rewards instead, and only the sign of ``Q`` is used).
It predicts a collision when ``Q < 0``, guesses when ``Q = 0`` and predicts
none when ``Q > 0``.

The paper does not say how it tabulates continuous states. Here states are
matched the way the reversibility learner matches them: for each action, the
nearest tabulated state within ``δ`` under the same metric; when there is
none, the state becomes a new entry (with ``Q = 0``). So both learners see
states the same way.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence

import numpy as np

from lts._validate import require_finite, require_hashable, require_seed
from lts.errors import LtsError, LtsTypeError
from lts.metrics import Metric, manhattan
from reversibility.empirical import NearestIndex, Prediction
from reversibility.errors import check_tolerance

__all__ = ["ALPHA", "STALL_REWARD", "QLearner", "reward"]

#: Learning rate (paper §III.c).
ALPHA = 0.1
#: Reward of an action that stalled (paper §III.c).
STALL_REWARD = -5.0
#: Divisor of the motion reward ``(|m1| + |m2|)/100`` (paper §III.c).
REWARD_SCALE = 100.0


def reward(action: tuple[int, int], stalled: bool) -> float:
    """The paper's reward: ``(|m1| + |m2|)/100`` for a clean move, ``−5`` for a stall.

    Examples
    --------
    >>> reward((300, 300), False), reward((100, -100), False), reward((100, 100), True)
    (6.0, 2.0, -5.0)
    """
    if not isinstance(stalled, bool | np.bool_):
        raise LtsTypeError(f"stalled must be a bool, got {stalled!r}")
    if not isinstance(action, tuple) or len(action) != 2:
        raise LtsTypeError(f"action must be a pair (m1, m2), got {action!r}")
    m1, m2 = (require_finite(m, "a wheel command") for m in action)
    if stalled:
        return STALL_REWARD
    return (abs(m1) + abs(m2)) / REWARD_SCALE


class QLearner:
    """The Q-learning baseline over states matched by nearest neighbour within ``δ``.

    Parameters
    ----------
    delta : float
        States within ``δ`` of a tabulated state (same action) share its entry.
    metric : lts.metrics.Metric
        The distance on states; default Manhattan, as the reversibility learner.
    alpha : float
        The learning rate; the paper's is :data:`ALPHA`.
    seed : int or numpy.random.Generator
        Source of the random predictions when ``Q = 0``.

    Examples
    --------
    >>> q = QLearner(delta=10, seed=0)
    >>> q.update((0, 0, 900), (100, 100), reward((100, 100), True))
    >>> q.update((0, 0, 100), (100, 100), reward((100, 100), False))
    >>> q.predict((0, 0, 905), (100, 100)), q.predict((0, 0, 95), (100, 100))
    (True, False)
    >>> q.value((0, 0, 905), (100, 100))
    -0.5
    """

    def __init__(
        self,
        *,
        delta: float,
        metric: Metric = manhattan,
        alpha: float = ALPHA,
        seed: int | np.random.Generator | None = 0,
    ) -> None:
        self.delta = check_tolerance("delta", delta)
        self.alpha = check_tolerance("alpha", alpha)
        if not 0 < self.alpha <= 1:
            raise LtsError(f"alpha={alpha!r} must be a learning rate in (0, 1]")
        if not isinstance(metric, Metric):
            raise LtsTypeError(f"metric must be an lts.metrics.Metric, got {metric!r}")
        self.metric = metric
        self._rng = np.random.default_rng(require_seed(seed))
        self._index: dict[Hashable, NearestIndex] = {}
        self._q: dict[Hashable, list[float]] = {}

    def __len__(self) -> int:
        """The number of tabulated ``(state, action)`` entries."""
        return sum(len(v) for v in self._q.values())

    def _entry(self, s: Sequence[float], a: Hashable) -> int:
        require_hashable(a, "action")
        if isinstance(s, str | bytes) or not isinstance(s, Sequence | np.ndarray):
            raise LtsTypeError(f"state must be a sequence of numbers, got {s!r}")
        index = self._index.get(a)
        if index is None:
            return -1
        return index.nearest(s, max_distance=self.delta)[0]

    def value(self, s: Sequence[float], a: Hashable) -> float:
        """``Q(s, a)`` of the matching entry; ``0`` when no entry is within ``δ``."""
        i = self._entry(s, a)
        return 0.0 if i < 0 else self._q[a][i]

    def explain(self, s: Sequence[float], a: Hashable) -> Prediction:
        """The prediction for ``(s, a)``; ``irreversible`` means a collision predicted."""
        i = self._entry(s, a)
        q = 0.0 if i < 0 else self._q[a][i]
        if q == 0.0:
            return Prediction(bool(self._rng.random() < 0.5), True, math.nan, i)
        return Prediction(q < 0.0, False, math.nan, i)

    def predict(self, s: Sequence[float], a: Hashable) -> bool:
        """Whether a collision is predicted for ``(s, a)``."""
        return self.explain(s, a).irreversible

    def update(self, s: Sequence[float], a: Hashable, r: float) -> None:
        """``Q(s, a) ← Q(s, a) + α r``, creating the entry at ``s`` if none is within ``δ``."""
        r = require_finite(r, "reward")
        i = self._entry(s, a)
        if i < 0:
            index = self._index.get(a)
            if index is None:
                index = self._index[a] = NearestIndex(metric=self.metric)
                self._q[a] = []
            i = index.add(s)
            self._q[a].append(0.0)
        self._q[a][i] += self.alpha * r

    def __repr__(self) -> str:
        return f"QLearner(delta={self.delta}, alpha={self.alpha}, entries={len(self)})"
