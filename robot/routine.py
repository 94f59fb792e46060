"""The paper's motion routine, both learners' run, and censoring (paper §III–IV).

The robot is given the wheel-world model ``R`` of SPEC §2.5 (three rules,
``a1 ↔ a3``, ``a2 ↔ a4``, ``a5 ↔ a6``) and refines it along the projection
``(w1, w2, d1, …, d8) ↦ (w1, w2)`` (:func:`refined_model`). The motion
routine (:func:`motion_routine`, SPEC §5.4) then repeats: reset the wheel
counters, record ``s_i``, execute the forward action of a random rule of
``R``, record ``s_{i+1}``, execute its reverse, record ``s_{i+2}``, execute a
random action of the action set. Before every action both learners predict
whether it will collide; after it they learn: the
:class:`~reversibility.empirical.ReversibilityLearner` from each completed
test ``(s_i, a_i, s_{i+2})``, the :class:`~robot.qlearning.QLearner` from
every action's reward. Every action is logged as it happens
(:class:`~robot.logs.LogWriter`).

After learning, :func:`censored_walk` moves the robot at random but
suppresses the actions the learned model predicts irreversible, against the
same walk uncensored — the behaviour the paper is about. While censoring, an
action the model knows nothing about (no memory within ``δ``) counts as
unknown, not as a coin toss (:func:`cautious`): the walk prefers the actions
known to be reversible.

Responsibility: the paper's model, the motion routine (the learners' run)
and censoring. One whole configuration of the experiment — its frozen
:class:`~robot.experiment.RunConfig`, its run
(:func:`~robot.experiment.run_experiment`) and its typed metrics
(:func:`~robot.experiment.run_config`, the unit of work of parameter
sweeps) — is :mod:`robot.experiment`'s.

The experiment only talks to the :class:`~robot.interface.Robot` interface,
so it runs unchanged in the simulator and on a serial robot.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lts._validate import require_finite, require_seed
from lts.errors import LtsTypeError
from lts.metrics import manhattan
from reversibility.empirical import ReversibilityLearner
from reversibility.holding import Reversibility
from reversibility.model import ModelBase, ReversibilityModel, Shift
from robot.errors import ExperimentError
from robot.evaluation import per_100
from robot.interface import A1, A2, A3, A4, A5, A6, ACTIONS_1D, ACTIONS_2D, Action, Robot
from robot.logs import LogRow, LogWriter
from robot.qlearning import QLearner, reward

__all__ = [
    "ACTION_SETS",
    "DEFAULT_DELTA",
    "DEFAULT_EPS",
    "LearningRun",
    "WalkResult",
    "cautious",
    "censored_walk",
    "motion_routine",
    "paper_model",
    "refined_model",
]

#: The action sets by name (paper §III.A).
ACTION_SETS: dict[str, tuple[Action, ...]] = {"1d": ACTIONS_1D, "2d": ACTIONS_2D}
#: The paper's initial model: forward action, reverse (paper §III.A, SPEC §2.5).
PAPER_RULES: tuple[tuple[Action, Action], ...] = ((A1, A3), (A2, A4), (A5, A6))
#: Calibrated in the simulator; see docs/reproduction.md ("Calibration").
DEFAULT_DELTA = 600.0
DEFAULT_EPS = 60.0
#: Indices of the wheel counters in a state ``(w1, w2, d1, …, d8)``: the projection
#: that forgets the proximity sensors (paper §II, SPEC §2.6).
WHEEL_INDICES = (0, 1)


def _check_robot(robot: Any) -> None:
    if not isinstance(robot, Robot):
        raise LtsTypeError(f"robot must be a Robot (KheperaSim, KheperaSerial), got {robot!r}")


def _actions(actions: Any) -> tuple[Action, ...]:
    """The actions as a tuple of wheel commands ``(m1, m2)``, at least one."""
    if isinstance(actions, str | bytes) or not isinstance(actions, Sequence):
        raise LtsTypeError(f"actions must be a sequence of (m1, m2), got {type(actions).__name__}")
    acts = tuple(actions)
    for a in acts:
        if not isinstance(a, tuple) or len(a) != 2:
            raise ExperimentError(f"an action is a pair (m1, m2) of wheel pulses, got {a!r}")
        if not all(isinstance(m, int) and not isinstance(m, bool) for m in a):
            raise LtsTypeError(f"an action's wheel pulses are integers, got {a!r}")
    if not acts:
        raise ExperimentError("actions: name at least one wheel command")
    return acts


def paper_model(
    actions: Sequence[Action] = ACTIONS_2D, *, symmetric: bool = False
) -> ReversibilityModel:
    """The initial wheel-world model of the paper, restricted to an action set.

    Parameters
    ----------
    actions : sequence of actions
        The action set; a rule is kept when its forward action and its
        reverse are both in it (1D keeps ``a1`` and ``a2``; 2D adds ``a5``).
    symmetric : bool
        Add a rule for every action of the set with its negation as reverse
        (``a3 ↔ a1`` too): the model §II of the paper describes ("``ā =
        (−m1, −m2)`` when ``a = (m1, m2)``"), of which §III uses three rules.

    Examples
    --------
    >>> [(r.action, r.reverse) for r in paper_model(ACTIONS_1D).rules]
    [((100, 100), (-100, -100)), ((300, 300), (-300, -300))]
    >>> len(paper_model(ACTIONS_2D, symmetric=True).rules)
    6
    """
    actions = _actions(actions)
    pairs = [(a, b) for a, b in PAPER_RULES if a in actions and b in actions]
    if symmetric:
        pairs += [
            (a, (-a[0], -a[1]))
            for a in actions
            if a not in {p[0] for p in pairs} and (-a[0], -a[1]) in actions
        ]
    R = ReversibilityModel()
    for a, b in pairs:
        R.add_rule(a, b, expect=Shift(a))
    return R


def refined_model(model: ReversibilityModel) -> ModelBase:
    """The model refined along the projection that forgets the proximity sensors.

    Built with :func:`refinement.projection` and :func:`refinement.refine_model`
    (SPEC §2.6): ``((s, a), (s', ā))`` is in it iff ``((p(s), a), (p(s'), ā))``
    is in ``model``, with ``p(w1, w2, d1, …, d8) = (w1, w2)``.

    Examples
    --------
    >>> Rp = refined_model(paper_model(ACTIONS_1D))
    >>> ((0, 0, 5, 5, 5, 5, 5, 5, 5, 5), (100, 100), (100, 100, *(9,) * 8), (-100, -100)) in Rp
    True
    >>> ((0, 0, *(5,) * 8), (100, 100), (300, 300, *(5,) * 8), (-100, -100)) in Rp
    False
    """
    if not isinstance(model, ModelBase):
        raise LtsTypeError(f"model must be a reversibility model, got {type(model).__name__}")
    import refinement

    projection = getattr(refinement, "projection", None)
    refine = getattr(refinement, "refine_model", None)
    if projection is None or refine is None:
        raise ExperimentError(
            "refinement.projection and refinement.refine_model are not available "
            "in this installation"
        )
    result: ModelBase = refine(model, projection(WHEEL_INDICES))
    return result


def _tests_of(model: ReversibilityModel, actions: Sequence[Action]) -> list[tuple[Action, Action]]:
    tests: list[tuple[Action, Action]] = [
        (r.action, r.reverse)  # type: ignore[misc]  # rules of actions are action pairs
        for r in model.rules
        if r.action in actions
    ]
    if not tests:
        raise ExperimentError(
            f"the model has no rule whose forward action is in the action set {list(actions)}"
        )
    return tests


@dataclass
class LearningRun:
    """The outcome of a motion routine (a learning run).

    ``rows`` holds every executed action as logged (:class:`~robot.logs.LogRow`);
    ``learner`` and ``qlearner`` are the two learners after the run;
    ``outside_model`` counts the tested reversibilities that were not in the
    refined model (a wheel command that did not end where the model expects;
    ``0`` on a robot whose wheel commands always succeed).
    """

    rows: list[LogRow]
    learner: ReversibilityLearner
    qlearner: QLearner
    outside_model: int = 0

    @property
    def stalls(self) -> int:
        """Actions that stalled."""
        return sum(r.stall for r in self.rows)

    @property
    def stalls_per_100(self) -> float:
        """Stalls per 100 executed actions (:func:`robot.evaluation.per_100`)."""
        return per_100(self.stalls, len(self.rows))


def check_steps(steps: Any, name: str = "steps", *, allow_zero: bool = False) -> int:
    if isinstance(steps, bool) or not isinstance(steps, int | np.integer):
        raise ExperimentError(f"{name} must be an integer, got {steps!r}")
    if steps < 0 or (steps == 0 and not allow_zero):
        kind = "non-negative" if allow_zero else "positive"
        raise ExperimentError(f"{name} must be a {kind} integer, got {steps}")
    return int(steps)


def motion_routine(
    robot: Robot,
    *,
    actions: Sequence[Action] = ACTIONS_1D,
    model: ReversibilityModel | None = None,
    steps: int,
    seed: int = 0,
    delta: float = DEFAULT_DELTA,
    eps: float = DEFAULT_EPS,
    learner: ReversibilityLearner | None = None,
    qlearner: QLearner | None = None,
    log: LogWriter | None = None,
    progress: Callable[[int], None] | None = None,
    check_model: bool = True,
) -> LearningRun:
    """Run the paper's motion routine for ``steps`` actions, learning as it goes.

    Parameters
    ----------
    robot : Robot
        The simulator or a real robot.
    actions : sequence of actions
        The action set (:data:`robot.interface.ACTIONS_1D` or ``ACTIONS_2D``).
    model : ReversibilityModel, optional
        The wheel-world model whose rules are tested; default
        :func:`paper_model` of ``actions``.
    steps : int
        Actions to execute (three per cycle: forward, reverse, random).
    seed : int
        Seeds the choices of rules and random actions and both learners'
        random predictions.
    delta, eps : float
        The learners' ``δ`` and ``ε`` (ignored when learners are given).
    learner, qlearner : optional
        Learners to continue training; fresh ones by default.
    log : LogWriter, optional
        Receives every row as soon as the action is done.
    progress : callable, optional
        Called with ``1`` after every action.
    check_model : bool
        Check each tested reversibility against the refined model
        (:func:`refined_model`) and count those outside it.

    Returns
    -------
    LearningRun

    Examples
    --------
    A robot in a corridor 600 pulses long that stalls at both ends:

    >>> from robot.interface import MoveResult
    >>> class Corridor(Robot):
    ...     def __init__(self): self.x, self.w = 0, [0, 0]
    ...     def move(self, m1, m2):
    ...         x = min(max(self.x + m1, -300), 300)
    ...         stalled, self.x = x != self.x + m1, x
    ...         self.w = [self.w[0] + m1, self.w[1] + m2]
    ...         return MoveResult(stalled, tuple(self.w), 0.1)
    ...     def reset_counters(self): self.w = [0, 0]
    ...     def wheels(self): return tuple(self.w)
    ...     def proximity(self): return (max(0, self.x), max(0, -self.x), *(0,) * 6)
    >>> run = motion_routine(Corridor(), steps=9, seed=1, check_model=False)
    >>> [r.phase for r in run.rows][:4], len(run.learner)
    (['forward', 'reverse', 'random', 'forward'], 3)
    """
    steps = check_steps(steps)
    _check_robot(robot)
    acts = _actions(actions)
    require_finite(delta, "delta")
    require_finite(eps, "eps")
    seed = require_seed(seed)
    R = paper_model(acts) if model is None else model
    tests = _tests_of(R, acts)
    Rp = refined_model(R) if check_model else None
    rng = np.random.default_rng(seed)
    rev_seed, q_seed = rng.integers(2**63, size=2)
    rev = learner or ReversibilityLearner(metric=manhattan, delta=delta, eps=eps, seed=rev_seed)
    q = qlearner or QLearner(delta=delta, metric=manhattan, seed=q_seed)
    rows: list[LogRow] = []
    outside = 0

    def act(
        phase: str, a: Action, before: tuple[int, ...] | None = None
    ) -> tuple[tuple[int, ...], tuple[int, ...]]:
        # One reading per recorded state: s_{i+1} ends the forward row and starts the reverse's.
        s = tuple(int(x) for x in robot.state()) if before is None else before
        pr = rev.explain(s, a)
        pq = q.explain(s, a)
        res = robot.move(*a)
        t = tuple(int(x) for x in robot.state())
        q.update(s, a, reward(a, res.stalled))
        row = LogRow(
            step=len(rows),
            phase=phase,
            action=a,
            before=s,
            after=t,
            stall=bool(res.stalled),
            contact=bool(res.contact),
            pred_rev=pr.irreversible,
            pred_q=pq.irreversible,
            rand_rev=pr.random,
            rand_q=pq.random,
        )
        rows.append(row)
        if log is not None:
            log.write(row)
        if progress is not None:
            progress(1)
        return s, t

    while len(rows) < steps:
        a, back = tests[int(rng.integers(len(tests)))]
        robot.reset_counters()  # SPEC §5.3: states are relative to each test's start
        s_i, s_i1 = act("forward", a)
        if len(rows) >= steps:
            break
        _, s_i2 = act("reverse", back, s_i1)
        rev.observe(s_i, a, s_i2)
        if Rp is not None and Reversibility(s_i, a, s_i1, back) not in Rp:
            outside += 1
        if len(rows) >= steps:
            break
        act("random", acts[int(rng.integers(len(acts)))], s_i2)
    return LearningRun(rows, rev, q, outside)


@dataclass
class WalkResult:
    """A random walk, censored or not.

    ``rows`` holds one :class:`~robot.logs.LogRow` per executed action (phase
    ``censored`` or ``uncensored``); ``suppressed`` counts the actions
    suppressed in all (each row records its own count); ``unknown`` the
    steps where no action was known to be reversible and an unknown one was
    executed; ``forced`` the steps where every action was predicted
    irreversible, so the first choice was executed anyway.
    """

    rows: list[LogRow] = field(default_factory=list)
    suppressed: int = 0
    forced: int = 0
    unknown: int = 0

    @property
    def collisions(self) -> int:
        """Actions that stalled."""
        return sum(r.stall for r in self.rows)

    @property
    def collisions_per_100(self) -> float:
        """Stalls per 100 executed actions (:func:`robot.evaluation.per_100`)."""
        return per_100(self.collisions, len(self.rows))

    @property
    def suppressed_per_100(self) -> float:
        """Suppressed actions per 100 executed actions (:func:`robot.evaluation.per_100`)."""
        return per_100(self.suppressed, len(self.rows))


def cautious(
    explain: Callable[[Sequence[int], Action], Any],
) -> Callable[[Sequence[int], Action], bool | None]:
    """A censoring predictor that says "unknown" (``None``) instead of guessing.

    ``explain(state, action)`` is a learner's ``explain``
    (:meth:`reversibility.empirical.ReversibilityLearner.explain`,
    :meth:`robot.qlearning.QLearner.explain`): where the learner had nothing
    to go on and guessed (``random``), the predictor returns ``None``;
    elsewhere the learner's prediction. The learners still guess when they
    are scored (SPEC §5.4); a robot that avoids irreversible actions should
    not stake a collision on a coin toss, so :func:`censored_walk` takes the
    actions known to be reversible first.

    Examples
    --------
    >>> learner = ReversibilityLearner(delta=10, eps=5, seed=0)
    >>> learner.observe((0, 0, 100), (100, 100), (0, 0, 102))
    >>> predict = cautious(learner.explain)
    >>> predict((0, 0, 104), (100, 100)), predict((0, 0, 500), (100, 100))
    (False, None)
    """
    if not callable(explain):
        raise LtsTypeError(f"explain must be callable, got {type(explain).__name__}")

    def predict(s: Sequence[int], a: Action) -> bool | None:
        p = explain(s, a)
        return None if p.random else bool(p.irreversible)

    return predict


def censored_walk(
    robot: Robot,
    *,
    actions: Sequence[Action],
    steps: int,
    predictor: Callable[[Sequence[int], Action], bool | None] | None,
    seed: int = 0,
    log: LogWriter | None = None,
    step0: int = 0,
    progress: Callable[[int], None] | None = None,
) -> WalkResult:
    """Random motion that suppresses the actions predicted irreversible.

    Before each action the wheel counters are reset (states are relative, as
    during learning) and the actions of the set are drawn in a random order;
    the first one the predictor calls reversible (``False``) is executed.
    When none is, the first one it calls unknown (``None``) is executed
    (counted in :attr:`WalkResult.unknown`); when every action is predicted
    irreversible the first draw is executed anyway (counted in
    :attr:`WalkResult.forced`), so censoring can never win by standing
    still. With ``predictor=None`` the first draw is always executed: the
    same walk uncensored (the same seed draws the same orders).

    Parameters
    ----------
    robot : Robot
    actions : sequence of actions
    steps : int
        Actions to execute.
    predictor : callable or None
        ``predictor(state, action) -> bool | None``: ``True`` for
        "irreversible", ``False`` for "reversible", ``None`` for "unknown";
        e.g. :func:`cautious` of a trained learner's ``explain``, or its
        ``predict`` (which guesses where it knows nothing).
    seed : int
    log : LogWriter, optional
    step0 : int
        Number of the first logged step (to continue a run's numbering).

    Examples
    --------
    >>> from robot.interface import MoveResult
    >>> class Wall(Robot):  # a wall 200 pulses ahead
    ...     def __init__(self): self.x = 0
    ...     def move(self, m1, m2):
    ...         x = min(self.x + m1, 200); stalled, self.x = x != self.x + m1, x
    ...         return MoveResult(stalled, (m1, m2), 0.1)
    ...     def reset_counters(self): pass
    ...     def wheels(self): return (0, 0)
    ...     def proximity(self): return (self.x, *(0,) * 7)
    >>> acts = [(100, 100), (-100, -100)]
    >>> blind = censored_walk(Wall(), actions=acts, steps=200, predictor=None, seed=3)
    >>> careful = censored_walk(Wall(), actions=acts, steps=200, seed=3,
    ...                         predictor=lambda s, a: a[0] > 0 and s[2] >= 200)
    >>> blind.collisions > 0, careful.collisions
    (True, 0)
    """
    steps = check_steps(steps)
    _check_robot(robot)
    acts = _actions(actions)
    if predictor is not None and not callable(predictor):
        raise LtsTypeError(f"predictor must be callable or None, got {type(predictor).__name__}")
    rng = np.random.default_rng(require_seed(seed))
    out = WalkResult()
    phase = "uncensored" if predictor is None else "censored"
    for k in range(steps):
        robot.reset_counters()
        s = tuple(int(x) for x in robot.state())
        order = [acts[i] for i in rng.permutation(len(acts))]
        chosen, suppressed = order[0], 0
        if predictor is not None:
            unknown: Action | None = None
            for a in order:
                verdict = predictor(s, a)
                if verdict is not None and not verdict:
                    chosen = a
                    break
                if verdict is None and unknown is None:
                    unknown = a
                suppressed += 1
            else:
                if unknown is not None:
                    chosen, suppressed = unknown, len(order) - 1
                    out.unknown += 1
                else:
                    chosen, suppressed = order[0], len(order)
                    out.forced += 1
        out.suppressed += suppressed if suppressed < len(order) else 0
        res = robot.move(*chosen)
        t = tuple(int(x) for x in robot.state())
        row = LogRow(
            step=step0 + k,
            phase=phase,
            action=chosen,
            before=s,
            after=t,
            stall=bool(res.stalled),
            contact=bool(res.contact),
            suppressed=suppressed,
        )
        out.rows.append(row)
        if log is not None:
            log.write(row)
        if progress is not None:
            progress(1)
    return out
