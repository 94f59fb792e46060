"""Learning reversibilities from experience, and checking theory against observation.

Implements the reversibility learner of the paper's §III.b (SPEC §5.4) and
the theory-against-observation report of SPEC §5.5:

* :class:`ReversibilityLearner` stores, for every tested forward action, the
  state it started from and how far the supposed reverse brought the robot
  back (``d(s_i, s_{i+2})``), and predicts for a new ``(s, a)`` from the
  nearest stored state with the same action.
* :class:`NearestIndex` is the online nearest-neighbour index both the
  learner and the robot's Q-learning baseline use: exact, on arrays, correct
  while memories are added one at a time.
* :func:`empirical_world` turns observed transitions into a world;
  :func:`compare` checks a model against it.

This module knows nothing of robots: states are numeric tuples, actions any
hashable values.

References
----------
Kruusmaa, Gavshin, Eppendahl, "Don't Do Things You Can't Undo: Reversibility
Models for Generating Safe Behaviours", §III.b and §IV.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import networkx as nx
import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

import lts
from lts._validate import require_hashable, require_number, require_seed
from lts.metrics import Manhattan, Metric, WeightedManhattan, discrete, manhattan
from reversibility.errors import (
    ModelTypeError,
    OptionTypeError,
    check_metric,
    check_option,
    check_tolerance,
)
from reversibility.holding import STRENGTHS, Reversibility, forward_outcomes
from reversibility.model import ModelBase

__all__ = [
    "NO_DISTANCE",
    "Comparison",
    "NearestIndex",
    "Prediction",
    "ReversibilityLearner",
    "RuleReport",
    "compare",
    "empirical_world",
]

#: The distance reported when there is no memory to measure from: the one
#: sentinel of every learner (:class:`Prediction`, :meth:`NearestIndex.nearest`).
NO_DISTANCE = math.inf

#: Below this many memories added since the last rebuild of the KD-tree, the
#: new ones are scanned by brute force; beyond it, and beyond a 64th of the
#: tree, the tree is rebuilt. A rebuild costs ``O(n log n)`` and happens at
#: most every ``n/64`` additions, so additions cost ``O(log n)`` amortised and
#: a query scans at most ``max(64, n/64)`` rows besides the tree. (With 10^5
#: robot-like memories and one addition per three predictions, a 16th gave
#: 5,100 predictions/s, a 64th 10,100/s, a 128th 10,500/s, a 256th 9,300/s:
#: the scan of recent memories, not the tree, dominated.)
_MIN_BUFFER = 64
_BUFFER_FRACTION = 64
#: Neighbours asked of the tree at once; more ties than this fall back to a
#: ball query, so that ties always go to the earliest memory.
_TIE_PROBE = 2
#: Integer coordinates below this are exact in float64 with room for the tie-breaking
#: coordinate (see :meth:`NearestIndex._rebuild`).
_EXACT = 2.0**40
#: Points per leaf of the KD-tree: scipy's default, which measured best (within
#: noise) among 8–64 on both kinds of state of benchmarks/bench_learner.py.
_LEAFSIZE = 16
_NO_COLUMNS = np.zeros(0, dtype=np.intp)


class NearestIndex:
    """An exact online nearest-neighbour index on numeric vectors.

    Points are added one at a time and numbered ``0, 1, 2, …`` in the order
    they came. :meth:`nearest` returns the closest point, ties going to the
    **earliest** one, so results do not depend on how the index is built.

    The Manhattan metric (and :class:`lts.metrics.WeightedManhattan`, by
    scaling the coordinates) uses a :class:`scipy.spatial.cKDTree` with
    ``p=1`` over the older points, rebuilt as the index grows, plus a
    brute-force scan of the points added since the last rebuild; any other
    metric scans all points with ``metric.batch``.

    Parameters
    ----------
    metric : lts.metrics.Metric
        The distance; default :data:`lts.metrics.manhattan`.
    brute_force : bool
        Never build a tree: scan everything (the reference the tests and the
        benchmark compare against).

    Notes
    -----
    A query with ``max_distance`` only searches the tree within that distance
    (scipy's ``distance_upper_bound``): the learners never need a farther
    neighbour. For integer points the tree leaves out the coordinates on which
    all its points agree (the robot's wheel counters at a test's start): they
    add the same amount to every distance, which is added back exactly.

    Examples
    --------
    >>> index = NearestIndex()
    >>> [index.add(p) for p in [(0, 0), (3, 0), (0, 3)]]
    [0, 1, 2]
    >>> index.nearest((2, 2))
    (1, 3.0)
    >>> index.nearest((9, 9), max_distance=5.0)
    (-1, inf)
    """

    def __init__(self, *, metric: Metric = manhattan, brute_force: bool = False) -> None:
        self.metric = _require_metric(metric)
        _require_bool("brute_force", brute_force)
        self._scale: npt.NDArray[np.float64] | None = None
        if isinstance(metric, WeightedManhattan):
            self._scale = np.asarray(metric.weights, dtype=float)
        self._kd = isinstance(metric, Manhattan | WeightedManhattan) and not brute_force
        self._data = np.empty((0, 0))
        self._n = 0
        self._tree: Any = None
        self._tau: float | None = None
        self._query = np.zeros(0)
        self._in_tree = 0
        # Integer trees only: the coordinates the tree holds, and the values of
        # the others (on which all its points agree).
        self._cols = _NO_COLUMNS
        self._const: list[tuple[int, float]] = []

    def __len__(self) -> int:
        return self._n

    @property
    def dim(self) -> int | None:
        """The length of the stored vectors, ``None`` while the index is empty."""
        return self._data.shape[1] if self._n else None

    def _vector(self, x: Any) -> tuple[npt.NDArray[np.float64], bool]:
        """``x`` as a float64 vector (scaled), and whether it is known to be integral."""
        a = x if isinstance(x, np.ndarray) else None
        try:
            if a is None:
                a = np.asarray(x)
            if a.dtype.kind not in "biuf":
                raise TypeError(a.dtype)
            integral = a.dtype.kind in "biu" and self._scale is None
            v = a if a.dtype == np.float64 else a.astype(np.float64)
        except (TypeError, ValueError) as err:
            raise lts.LtsTypeError(f"state {x!r} is not a numeric tuple") from err
        if v.ndim != 1:
            raise lts.LtsError(f"state {x!r} is not a flat numeric tuple")
        if self._n and len(v) != self._data.shape[1]:
            raise lts.LtsError(
                f"state {x!r} has {len(v)} coordinates, the stored states have "
                f"{self._data.shape[1]}"
            )
        if self._scale is not None:
            if len(v) != len(self._scale):
                raise lts.LtsError(
                    f"state {x!r} has {len(v)} coordinates, the metric {len(self._scale)} weights"
                )
            v = v * self._scale
        return v, integral

    def add(self, x: Any) -> int:
        """Store the point ``x``; returns its number.

        Parameters
        ----------
        x : sequence of float
            The state to store, a flat numeric tuple of the index's dimension.

        Returns
        -------
        int
            Its position in the index (the order of :meth:`add` calls).

        """
        v, _ = self._vector(x)
        if self._n == 0:
            self._data = np.empty((16, len(v)))
        elif self._n == len(self._data):
            grown = np.empty((2 * len(self._data), self._data.shape[1]))
            grown[: self._n] = self._data[: self._n]
            self._data = grown
        self._data[self._n] = v
        self._n += 1
        return self._n - 1

    def _rebuild(self) -> None:
        data = self._data[: self._n]
        # Integer points (the robot's states) get one more coordinate, j·τ with
        # τ = 1/(2n): distances become d + j·τ, and as integer distances differ by
        # at least 1 the nearest is then the earliest of the tied ones, so one
        # k=1 query settles ties. Other points keep the probe-and-ball path.
        integral = bool(np.all(data == np.rint(data))) and float(np.abs(data).max()) < _EXACT
        self._tau = 0.5 / self._n if integral else None
        if self._tau is not None:
            # A coordinate shared by all points adds |q_c - c| to every distance,
            # an integer for an integer query: leave it out of the tree (fewer
            # coordinates per distance, ~15-25 % faster queries) and add it back.
            varies = (data != data[0]).any(axis=0)
            self._cols = np.flatnonzero(varies)
            self._const = [(int(c), float(data[0, c])) for c in np.flatnonzero(~varies)]
            data = np.column_stack([data[:, self._cols], np.arange(self._n) * self._tau])
        else:
            data = data.copy()
        # Sliding-midpoint splits (balanced_tree=False) answer nearest-neighbour
        # queries on the robot's clustered states about twice as fast as median
        # splits, and as fast on uniform states (benchmarks/bench_learner.py).
        self._tree = cKDTree(data, leafsize=_LEAFSIZE, balanced_tree=False, copy_data=False)
        self._query = np.zeros(data.shape[1])  # the query, with its tie coordinate 0
        self._in_tree = self._n

    def _tree_nearest_integral(
        self, v: npt.NDArray[np.float64], max_distance: float
    ) -> tuple[int, float]:
        # In Python: for the few shared coordinates cheaper than four numpy calls.
        offset = 0.0
        if self._const:
            w = v.tolist()
            offset = float(sum([abs(w[c] - k) for c, k in self._const]))
        if math.isfinite(max_distance):
            # Integer distances d ≤ max_distance are those with
            # d - offset + j·τ < floor(max_distance) - offset + 1/2 (cKDTree's bound is strict).
            room = math.floor(max_distance) - offset
            if room < 0:
                return -1, NO_DISTANCE
            bound = room + 0.5
        else:
            bound = math.inf
        q = self._query
        q[:-1] = v[self._cols]
        dist, i = self._tree.query(q, k=1, p=1, distance_upper_bound=bound, workers=1)
        if dist == math.inf:
            return -1, NO_DISTANCE
        i = int(i)
        # d + i·τ with d an integer and i·τ < 1/2: rounding recovers d exactly.
        tau = self._tau if self._tau is not None else 0.0  # set whenever this path runs
        return i, float(round(float(dist) - i * tau)) + offset

    def _scan(
        self, v: npt.NDArray[np.float64], lo: int, hi: int | None = None
    ) -> tuple[int, float]:
        rows = self._data[lo : self._n if hi is None else hi]
        if self._kd:
            dist = np.abs(rows - v).sum(axis=1)
        else:
            dist = np.asarray(self.metric.batch(rows, np.broadcast_to(v, rows.shape)), dtype=float)
        i = int(np.argmin(dist))
        return lo + i, float(dist[i])

    def _tree_nearest(self, v: npt.NDArray[np.float64], bound: float) -> tuple[int, float]:
        k = min(_TIE_PROBE, self._in_tree)
        dist, idx = self._tree.query(v, k=k, p=1, distance_upper_bound=bound, workers=1)
        dist, idx = np.atleast_1d(dist), np.atleast_1d(idx)
        best = float(dist[0])
        if not math.isfinite(best):
            return -1, NO_DISTANCE
        tied = idx[dist == best]
        if len(tied) == k and k < self._in_tree:  # maybe more ties than we asked for
            tied = np.asarray(self._tree.query_ball_point(v, r=best, p=1), dtype=int)
        return int(tied.min()), best

    def nearest(self, x: Any, *, max_distance: float = math.inf) -> tuple[int, float]:
        """The number of the nearest stored point and its distance.

        Parameters
        ----------
        x : sequence of float
            The query.
        max_distance : float
            Points farther than this do not count (closed ball).

        Returns
        -------
        (int, float)
            ``(-1, inf)`` when no stored point lies within ``max_distance``.
        """
        if type(max_distance) is not float:  # the learners pass a float: no check per query
            require_number(max_distance, "max_distance")
        if self._n == 0:
            return -1, NO_DISTANCE
        v, integral = self._vector(x)
        if not self._kd:
            i, d = self._scan(v, 0)
            return (i, d) if d <= max_distance else (-1, NO_DISTANCE)
        buffered = self._n - self._in_tree
        if buffered > _MIN_BUFFER and buffered * _BUFFER_FRACTION > self._in_tree:
            self._rebuild()
        best_i, best_d = -1, NO_DISTANCE
        if self._in_tree and self._tau is not None:
            if integral or (v == np.rint(v)).all():
                best_i, best_d = self._tree_nearest_integral(v, max_distance)
            else:  # a fractional query of an integer tree: scan (exact, slower)
                best_i, best_d = self._scan(v, 0, self._in_tree)
        elif self._in_tree:
            bound = (
                math.nextafter(max_distance, math.inf) if math.isfinite(max_distance) else math.inf
            )
            best_i, best_d = self._tree_nearest(v, bound)
        if self._in_tree < self._n:
            i, d = self._scan(v, self._in_tree)
            if d < best_d:  # on a tie the tree's point is the earlier one
                best_i, best_d = i, d
        if best_d > max_distance:
            return -1, NO_DISTANCE
        return best_i, best_d


class Prediction(NamedTuple):
    """One prediction of a learner, with why it was made.

    ``irreversible`` is ``True`` when the learner predicts that the action
    cannot be undone (in the robot experiment: a collision, a stall);
    ``random`` says the learner had nothing within ``δ`` and guessed;
    ``distance`` is the distance to the memory used (:data:`NO_DISTANCE`,
    ``inf``, when none) and
    ``memory`` its number among the memories of the same action (``-1``
    when none).

    Examples
    --------
    >>> Prediction(irreversible=True, random=False, distance=3.0, memory=0).irreversible
    True
    """

    irreversible: bool
    random: bool
    distance: float
    memory: int


class ReversibilityLearner:
    """The paper's reversibility learner: nearest neighbour among tested pairs.

    For each tested forward action ``a_i`` the learner stores ``(s_i, a_i,
    d(s_i, s_{i+2}))``: where it started and how far the supposed reverse
    left it from there. To predict for ``(s, a)`` it takes the stored
    ``(s_k, a)`` with the same action nearest to ``s``; if there is none, or
    ``d(s_k, s) > δ``, it predicts at random; otherwise it predicts
    *irreversible* unless ``d(s_k, s_{k+2}) ≤ ε`` (SPEC §5.4).

    Parameters
    ----------
    metric : lts.metrics.Metric
        The distance on states; the paper's is :data:`lts.metrics.manhattan`.
    delta : float
        How near a stored state must be to be used (closed ball).
    eps : float
        How close to its start a return must land to count as a reversal
        (closed ball; the paper writes ``d < ε``, we follow SPEC §2.2's
        closed balls).
    seed : int or numpy.random.Generator
        Source of the random predictions.

    Notes
    -----
    Because the Manhattan metric is invariant under permuting coordinates
    and under ``d ↦ 1023 − d`` on any coordinate, so are the predictions
    (the paper's insensitivity to sensor permutations and inversions).
    Prediction costs one KD-tree query (``O(log n)`` expected) plus a scan of
    recent memories; see :class:`NearestIndex`.

    Examples
    --------
    >>> learner = ReversibilityLearner(delta=10, eps=5, seed=0)
    >>> learner.observe((0, 0, 100), (100, 100), (0, 0, 102))  # came back
    >>> learner.observe((0, 0, 900), (100, 100), (0, 0, 300))  # pushed: did not
    >>> learner.predict((0, 0, 104), (100, 100)), learner.predict((0, 0, 895), (100, 100))
    (False, True)
    >>> learner.explain((0, 0, 500), (100, 100)).random
    True
    """

    def __init__(
        self,
        *,
        metric: Metric = manhattan,
        delta: float,
        eps: float,
        seed: int | np.random.Generator | None = 0,
        brute_force: bool = False,
    ) -> None:
        self.metric = _require_metric(metric)
        self.delta = check_tolerance("delta", delta)
        self.eps = check_tolerance("eps", eps)
        self._rng = np.random.default_rng(require_seed(seed))
        self._brute = _require_bool("brute_force", brute_force)
        self._index: dict[Hashable, NearestIndex] = {}
        self._returns: dict[Hashable, list[float]] = {}

    def __len__(self) -> int:
        """The number of stored memories, over all actions."""
        return sum(len(v) for v in self._returns.values())

    def memories(self, action: Hashable) -> int:
        """How many memories the learner holds for ``action``.

        Parameters
        ----------
        action : hashable
            The action.

        Returns
        -------
        int
            How many return distances the learner holds for ``action``.

        """
        return len(self._returns.get(require_hashable(action, "action"), ()))

    def observe(self, s: Sequence[float], a: Hashable, s_return: Sequence[float]) -> None:
        """Store the test of ``a`` from ``s``: the reverse brought the robot to ``s_return``.

        Parameters
        ----------
        s : sequence of float
            Where the action was taken.
        a : hashable
            The action.
        s_return : sequence of float
            Where its reverse brought the robot back to.

        """
        self.remember(s, a, self.metric(s, s_return))

    def remember(self, s: Sequence[float], a: Hashable, return_distance: float) -> None:
        """Store ``(s, a)`` with its return distance ``d(s, s_return)`` directly.

        Parameters
        ----------
        s : sequence of float
            Where the action was taken.
        a : hashable
            The action.
        return_distance : float
            ``d(s, s_return)``: how far the reverse landed from ``s`` (``inf`` for never).

        """
        distance = require_number(return_distance, "return distance")
        if math.isnan(distance):
            raise lts.LtsError(f"return distance {return_distance!r} is NaN, expected a distance")
        index = self._index.get(require_hashable(a, "action"))
        if index is None:
            index = self._index[a] = NearestIndex(metric=self.metric, brute_force=self._brute)
            self._returns[a] = []
        index.add(s)
        self._returns[a].append(distance)

    def explain(self, s: Sequence[float], a: Hashable) -> Prediction:
        """The prediction for ``(s, a)`` with the memory it came from.

        Parameters
        ----------
        s : sequence of float
            The state.
        a : hashable
            The action.

        Returns
        -------
        Prediction
            The prediction with the memory it comes from.

        """
        try:
            index = self._index.get(a)
        except TypeError:
            raise lts.LtsTypeError(
                f"action {a!r} is not hashable; states and actions must be"
            ) from None
        i, d = (-1, NO_DISTANCE) if index is None else index.nearest(s, max_distance=self.delta)
        if i < 0:
            return Prediction(bool(self._rng.random() < 0.5), True, NO_DISTANCE, -1)
        return Prediction(self._returns[a][i] > self.eps, False, d, i)

    def predict(self, s: Sequence[float], a: Hashable) -> bool:
        """Whether ``(s, a)`` is predicted irreversible (a collision, on the robot).

        Parameters
        ----------
        s : sequence of float
            The state.
        a : hashable
            The action.

        Returns
        -------
        bool
            Whether ``a`` at ``s`` is predicted irreversible.

        """
        return self.explain(s, a).irreversible

    def __repr__(self) -> str:
        return (
            f"ReversibilityLearner(metric={self.metric!r}, delta={self.delta}, "
            f"eps={self.eps}, memories={len(self)})"
        )


def _require_metric(metric: Any) -> Metric:
    if metric is None:
        raise OptionTypeError("metric=None: the learners need a metric d(x, y) on vectors")
    return check_metric("metric", metric)


def _require_bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise OptionTypeError(f"{name}={value!r} must be True or False")
    return value


def _quantizer(quantize: float | Callable[[Any], Any] | None) -> Callable[[Any], Any]:
    if quantize is None:
        return lambda s: s
    if callable(quantize):
        return quantize
    q = check_tolerance("quantize", quantize)
    if q == 0:
        return lambda s: s
    if not math.isfinite(q):
        raise lts.LtsError("quantize must be finite: an infinite grid merges every state")

    step: float = int(q) if q.is_integer() else q  # integer grids keep integer states

    def snap(s: Any) -> tuple[Any, ...]:
        return tuple(round(float(x) / step) * step for x in s)

    return snap


def empirical_world(
    records: Iterable[tuple[Any, Hashable, Any]],
    *,
    quantize: float | Callable[[Any], Any] | None,
) -> nx.MultiDiGraph:
    """The world of observed transitions, with states quantized so repeated visits merge.

    Parameters
    ----------
    records : iterable of (s, a, t)
        Observed transitions: the state before, the action, the state after.
    quantize : float or callable or None
        A grid step ``q`` (every coordinate is rounded to a multiple of
        ``q``), a function applied to every state, or ``None`` (``0``) to keep
        the states as they are.

    Returns
    -------
    networkx.MultiDiGraph
        The world; every edge carries ``count``, how often it was observed.

    Examples
    --------
    >>> G = empirical_world([((0, 0, 12), "a", (1, 1, 7)), ((0, 0, 9), "a", (1, 1, 6))],
    ...                     quantize=10)
    >>> sorted(lts.transitions(G)), G[(0, 0, 10)][(0, 0, 10)]["a"]["count"]
    ([((0, 0, 10), 'a', (0, 0, 10))], 2)
    """
    snap = _quantizer(quantize)
    if not isinstance(records, Iterable):
        raise lts.LtsTypeError(
            f"records={records!r} must be an iterable of (state, action, state), "
            f"got {type(records).__name__}"
        )
    G = nx.MultiDiGraph()
    for i, item in enumerate(records):
        try:
            s, a, t = item
        except (TypeError, ValueError) as err:
            raise lts.LtsError(f"record #{i} is {item!r}, expected (state, action, state)") from err
        u, v = snap(s), snap(t)
        require_hashable(u, f"state of record #{i}")
        require_hashable(a, f"action of record #{i}")
        require_hashable(v, f"state of record #{i}")
        if G.has_edge(u, v, key=a):
            G[u][v][a]["count"] += 1
        else:
            G.add_edge(u, v, key=a, count=1)
    return G


@dataclass
class RuleReport:
    """How one rule (or one action with its reverse) fared in a world.

    Attributes
    ----------
    action, reverse : hashable
        The forward action and the expected reverse.
    tested : int
        Candidates whose reverse was observed from a counted forward outcome.
    held : int
        Of those, how many held.
    untested : int
        Candidates with no observed reverse: the world says nothing about them.
    failures : list of Reversibility
        The candidates that failed: where theory and observation disagree.
    """

    action: Hashable
    reverse: Hashable
    tested: int = 0
    held: int = 0
    untested: int = 0
    failures: list[Reversibility] = field(default_factory=list)

    @property
    def rate(self) -> float:
        """The fraction of tested candidates that held; ``nan`` when none was tested.

        Examples
        --------
        >>> RuleReport("a", "b", tested=4, held=3).rate, RuleReport("a", "b").rate
        (0.75, nan)
        """
        return self.held / self.tested if self.tested else math.nan


@dataclass
class Comparison:
    """A model checked against an empirical world, rule by rule.

    Attributes
    ----------
    rules : list of RuleReport
        One report per ``(action, reverse)``, sorted by ``repr``.
    """

    rules: list[RuleReport]

    @property
    def failures(self) -> list[Reversibility]:
        """Every candidate that failed, over all rules."""
        return [r for rule in self.rules for r in rule.failures]

    @property
    def tested(self) -> int:
        """Tested candidates over all rules."""
        return sum(r.tested for r in self.rules)

    @property
    def held(self) -> int:
        """Held candidates over all rules."""
        return sum(r.held for r in self.rules)

    def to_markdown(self) -> str:
        """A Markdown table: per rule, tested, held, the rate and untested candidates.

        Returns
        -------
        str
            A Markdown table, one row per rule.

        Examples
        --------
        >>> print(Comparison([RuleReport("a", "b", tested=4, held=3, untested=1)]).to_markdown())
        | action | reverse | tested | held | rate | untested |
        | --- | --- | ---: | ---: | ---: | ---: |
        | 'a' | 'b' | 4 | 3 | 0.750 | 1 |
        """
        lines = [
            "| action | reverse | tested | held | rate | untested |",
            "| --- | --- | ---: | ---: | ---: | ---: |",
        ]
        for r in self.rules:
            rate = "n/a" if not r.tested else f"{r.rate:.3f}"
            lines.append(
                f"| {r.action!r} | {r.reverse!r} | {r.tested} | {r.held} | {rate} | {r.untested} |"
            )
        return "\n".join(lines)


def compare(
    model: ModelBase,
    world: nx.MultiDiGraph,
    *,
    hold: str = "strong",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = math.inf,
) -> Comparison:
    """Check a theoretical model against an observed world, per rule.

    Every candidate of the model in the world (one per matching observed
    transition and reverse, :meth:`ModelBase.candidates`) is *tested* when
    the reverse was observed from at least one counted forward outcome, and
    otherwise *untested*. An empirical world is partial: a forward outcome
    from which the reverse was never tried says nothing, so holding is
    judged on the observed returns only — strongly, every observed return
    lands within ``ε`` of the source; weakly, one does. (On a complete
    world this is SPEC §2.3's holding, except that an outcome where the
    reverse is not enabled is skipped rather than counted as a failure.)

    Parameters
    ----------
    model : ModelBase
        The theory: a :class:`ReversibilityModel` or a refined model.
    world : networkx.MultiDiGraph
        The observation, e.g. from :func:`empirical_world`.
    hold : {"strong", "weak"}
        Which holding.
    metric : lts.metrics.Metric, optional
        Default the discrete metric.
    eps, eps_prime : float
        The tolerances of SPEC §2.3; ``eps_prime=inf`` by default, as in the
        paper's experiments ("we pretend the world is deterministic by
        ignoring s'").

    Returns
    -------
    Comparison

    Examples
    --------
    >>> from lts.metrics import manhattan
    >>> from reversibility.model import ReversibilityModel
    >>> R = ReversibilityModel(rules=[("fwd", "back")])
    >>> W = lts.from_transitions([((0, 5), "fwd", (1, 3)), ((1, 3), "back", (0, 5)),
    ...                           ((0, 9), "fwd", (1, 9)), ((1, 9), "back", (0, 20)),
    ...                           ((0, 7), "fwd", (1, 1))])
    >>> c = compare(R, W, metric=manhattan, eps=2)
    >>> [(r.tested, r.held, r.untested) for r in c.rules], c.failures
    ([(2, 1, 1)], [Reversibility(source=(0, 9), action='fwd', target=(1, 9), reverse='back')])
    """
    if not isinstance(model, ModelBase):
        raise ModelTypeError(
            f"model={model!r} is {type(model).__name__}, expected a ReversibilityModel "
            "or another ModelBase"
        )
    lts.check_world(world)
    check_option("hold", hold, STRENGTHS)
    check_metric("metric", metric)
    d = discrete if metric is None else metric
    e = check_tolerance("eps", eps)
    reports: dict[tuple[Hashable, Hashable], RuleReport] = {}
    for r in model.candidates(world):
        key = (r.action, r.reverse)
        report = reports.get(key)
        if report is None:
            report = reports[key] = RuleReport(r.action, r.reverse)
        X = forward_outcomes(world, r, metric=d, eps_prime=eps_prime)
        returns = [y for x in X for y in lts.post(world, x, r.reverse)]
        if not returns:
            report.untested += 1
            continue
        report.tested += 1
        close = [d(y, r.source) <= e for y in returns]
        if all(close) if hold == "strong" else any(close):
            report.held += 1
        else:
            report.failures.append(r)
    return Comparison(sorted(reports.values(), key=lambda rep: repr((rep.action, rep.reverse))))
