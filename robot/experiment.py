"""One run of the experiment: its frozen configuration, its robot, its run, its typed metrics.

Responsibility: what one run may be configured with (:class:`RunConfig`:
the fields, their defaults and their validation, in one place); the robot it
runs on (:func:`make_robot`, in an arena of :data:`EXPERIMENT_ARENAS`);
running it (:func:`run_experiment`: the learning run, then both censoring
walks); and what it measured (:class:`RunMetrics`, from
:func:`scalar_metrics`). :func:`run_config` runs and measures: the unit of
work of parameter sweeps (:mod:`robot.sweep`) and, through
:func:`robot.reproduce.run_one`, of the reproduction. The motion routine and
censoring themselves are :mod:`robot.routine`'s.

Examples
--------
>>> config = RunConfig(arena="II", steps=120)
>>> metrics = run_config(config, seed=0)
>>> metrics.steps, metrics.stalls_per_100 == 100 * metrics.stalls / 120
(120, True)
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from lts._validate import require_seed
from robot.errors import ExperimentError, ExperimentTypeError
from robot.evaluation import accuracy_at, score_rows
from robot.interface import Robot
from robot.logs import LogWriter
from robot.routine import (
    ACTION_SETS,
    DEFAULT_DELTA,
    DEFAULT_EPS,
    LearningRun,
    WalkResult,
    cautious,
    censored_walk,
    check_steps,
    motion_routine,
    paper_model,
)

__all__ = [
    "EXPERIMENT_ARENAS",
    "REPORT_AT",
    "ExperimentResult",
    "RunConfig",
    "RunMetrics",
    "Scores",
    "WalkMetrics",
    "experiment_arena",
    "make_robot",
    "run_config",
    "run_experiment",
    "scalar_metrics",
]

#: Accuracy is reported at these action counts (the paper's 1D claim is
#: about 200–300 steps, its 2D one about 1900–2100), and over the last window.
REPORT_AT = (300, 1000, 2000)
#: The models a run may test: the paper's three rules, or a rule for every action.
MODELS = ("paper", "symmetric")
#: The learners whose predictions may censor the walk.
CENSORS = ("reversibility", "q")

#: The experiment's arenas and their sizes in mm, calibrated in the simulator so
#: that collisions are neither rare nor constant (docs/reproduction.md,
#: "Calibration"): environment I a 200 x 150 mm rectangle (about 5 stalls per
#: 100 actions in 1D), environment II an equilateral triangle of side 200 mm,
#: "only slightly larger than the robot" (paper §III.B; about 12 per 100).
#: Other names go to the simulator's own arenas (``"box"``).
EXPERIMENT_ARENAS: dict[str, tuple[str, tuple[float, ...]]] = {
    "I": ("rectangle", (200.0, 150.0)),
    "II": ("triangle", (200.0,)),
}


def experiment_arena(name: str) -> Any:
    """The arena the experiment uses for ``name``: a calibrated one, or the simulator's.

    Parameters
    ----------
    name : str
        A key of :data:`EXPERIMENT_ARENAS`, or an arena of :mod:`robot.arenas`.

    Returns
    -------
    robot.arenas.Arena

    Raises
    ------
    robot.errors.ArenaError
        On an unknown arena.

    Examples
    --------
    >>> experiment_arena("I").bounds()
    (0.0, 0.0, 200.0, 150.0)
    >>> experiment_arena("box").name
    'box'
    """
    from lts.errors import LtsTypeError
    from robot import arenas

    if not isinstance(name, str):
        raise LtsTypeError(f"arena {name!r} is {type(name).__name__}, expected a name")
    if name in EXPERIMENT_ARENAS:
        shape, size = EXPERIMENT_ARENAS[name]
        build = arenas.rectangle if shape == "rectangle" else arenas.triangle
        return build(*size, name=name)
    return arenas.get_arena(name)


def make_robot(arena: str = "I", *, seed: int = 0, **options: Any) -> Robot:
    """A simulated Khepera II in an arena of the experiment (imports the simulator lazily).

    Parameters
    ----------
    arena : str
        See :func:`experiment_arena`.
    seed : int
        The simulator's seed: the starting pose and the sensor noise.
    **options
        Keyword options of :class:`robot.sim.KheperaSim`.

    Returns
    -------
    Robot

    Raises
    ------
    robot.errors.ArenaError
        On an unknown arena.

    Examples
    --------
    >>> with make_robot("I", seed=0) as sim:
    ...     len(sim.state()), sim.arena.bounds()
    (10, (0.0, 0.0, 200.0, 150.0))
    """
    from robot.sim import KheperaSim

    options.setdefault("record", False)  # the experiment logs states, not poses
    sim: Robot = KheperaSim(experiment_arena(arena), seed=seed, **options)
    return sim


# --- the configuration ----------------------------------------------------------------


def _choice(name: str, value: Any, accepted: Sequence[str]) -> None:
    if not isinstance(value, str) or value not in accepted:
        listed = ", ".join(repr(a) for a in accepted)
        error = ExperimentError if isinstance(value, str) else ExperimentTypeError
        raise error(f"{name}={value!r} is not accepted; expected one of {listed}")


def _spans(stuck: Any) -> tuple[tuple[int, int], ...]:
    if isinstance(stuck, str | bytes) or not isinstance(stuck, Sequence):
        raise ExperimentTypeError(f"stuck must be a sequence of (start, stop) pairs, got {stuck!r}")
    spans = []
    for span in stuck:
        ok = isinstance(span, Sequence) and len(span) == 2
        ok = ok and all(isinstance(x, int) and not isinstance(x, bool) for x in span)
        if not ok or not 0 <= span[0] <= span[1]:
            raise ExperimentError(
                f"stuck must hold (start, stop) pairs with 0 <= start <= stop, got {span!r}"
            )
        spans.append((int(span[0]), int(span[1])))
    return tuple(spans)


@dataclass(frozen=True)
class RunConfig:
    """The configuration of one run of the experiment: a frozen value, validated when built.

    The defaults of the fields are the experiment's defaults. A sweep's or a
    plan's settings map onto the fields (:meth:`from_mapping`,
    :meth:`with_overrides`, both through :func:`dataclasses.replace`).

    Parameters
    ----------
    arena : str
        An arena of :data:`EXPERIMENT_ARENAS` (``"I"``, ``"II"``) or of the
        simulator (``"box"``); checked by the robot factory.
    actions : {"1d", "2d"}
        The action set (:data:`robot.routine.ACTION_SETS`).
    steps : int
        Actions of the learning run, at least 1.
    delta, eps : float
        The learners' ``δ`` and ``ε``, non-negative.
    model : {"paper", "symmetric"}
        The paper's three rules, or a rule for every action of the set with
        its negation as reverse.
    censor_steps : int
        Actions of each censoring walk; ``0``: no censoring phase.
    censor_with : {"reversibility", "q"}
        The learner whose predictions censor the walk.
    sim : mapping
        Keyword options of :class:`robot.sim.KheperaSim` (``noise``,
        ``faults``, …); kept as a copy.
    log : path or None
        A folder: the run's CSV logs (``run-<seed>.csv``, and the walks')
        are written there.
    stuck : sequence of (start, stop)
        Spans of the learning run's actions during which both wheels are
        stuck (the paper's uneven floor, §IV); kept as a tuple of pairs.

    Raises
    ------
    robot.errors.ExperimentError
        On a bad value (also a :class:`ValueError`).
    robot.errors.ExperimentTypeError
        On a value of the wrong type (also a :class:`TypeError`).

    Examples
    --------
    >>> config = RunConfig(arena="II", steps=300, stuck=[[100, 200]])
    >>> config.arena, config.steps, config.delta, config.censor_steps, config.stuck
    ('II', 300, 600.0, 0, ((100, 200),))
    >>> RunConfig(actions="3d")
    Traceback (most recent call last):
    ...
    robot.errors.ExperimentError: actions='3d' is not accepted; expected one of '1d', '2d'
    """

    arena: str = "I"
    actions: str = "1d"
    steps: int = 3000
    delta: float = DEFAULT_DELTA
    eps: float = DEFAULT_EPS
    model: str = "paper"
    censor_steps: int = 0
    censor_with: str = "reversibility"
    sim: Mapping[str, Any] = field(default_factory=dict)
    log: str | os.PathLike[str] | None = None
    stuck: Sequence[tuple[int, int]] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.arena, str):
            raise ExperimentTypeError(f"arena must be an arena's name, got {self.arena!r}")
        _choice("actions", self.actions, tuple(ACTION_SETS))
        _choice("model", self.model, MODELS)
        _choice("censor_with", self.censor_with, CENSORS)
        steps = check_steps(self.steps)
        censor_steps = check_steps(self.censor_steps, "censor_steps", allow_zero=True)
        for name in ("delta", "eps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not v >= 0:
                raise ExperimentError(f"{name} must be a non-negative number, got {v!r}")
        if not isinstance(self.sim, Mapping):
            raise ExperimentTypeError(
                f"sim must be a mapping of simulator options, got {self.sim!r}"
            )
        if self.log is not None and not isinstance(self.log, str | os.PathLike):
            raise ExperimentTypeError(f"log must be a folder or None, got {self.log!r}")
        object.__setattr__(self, "steps", steps)
        object.__setattr__(self, "censor_steps", censor_steps)
        object.__setattr__(self, "sim", dict(self.sim))
        object.__setattr__(self, "stuck", _spans(self.stuck))

    @classmethod
    def from_mapping(cls, config: Mapping[str, Any]) -> RunConfig:
        """The default configuration with the fields a mapping names (a sweep's parameters).

        Parameters
        ----------
        config : mapping
            Field names to values; a dotted name (``"sim.noise"``) sets one
            simulator option (see :meth:`with_overrides`).

        Returns
        -------
        RunConfig

        Raises
        ------
        robot.errors.ExperimentError
            On an unknown name or a bad value.

        Examples
        --------
        >>> RunConfig.from_mapping({"arena": "II", "sim.noise": 2.0}).sim
        {'noise': 2.0}
        >>> RunConfig.from_mapping({"speed": 3})
        Traceback (most recent call last):
        ...
        robot.errors.ExperimentError: unknown configuration keys ['speed']; expected some of \
['actions', 'arena', 'censor_steps', 'censor_with', 'delta', 'eps', 'log', 'model', 'sim', \
'steps', 'stuck']
        """
        return cls().with_overrides(config)

    def with_overrides(self, overrides: Mapping[str, Any]) -> RunConfig:
        """This configuration with some fields replaced (:func:`dataclasses.replace`).

        Parameters
        ----------
        overrides : mapping
            Field names to new values. A dotted name (``"sim.noise"``, as a
            sweep's ``[grid]`` writes it) sets one option inside the
            mapping field ``sim`` and keeps its others.

        Returns
        -------
        RunConfig
            A new value, validated; ``self`` is unchanged.

        Raises
        ------
        robot.errors.ExperimentError
            On an unknown name or a bad value.

        Examples
        --------
        >>> base = RunConfig(sim={"noise": 1.0, "dt": 0.01})
        >>> changed = base.with_overrides({"eps": 40, "sim.noise": 3.0})
        >>> changed.eps, changed.sim, base.sim["noise"]
        (40, {'noise': 3.0, 'dt': 0.01}, 1.0)
        """
        if not isinstance(overrides, Mapping):
            raise ExperimentTypeError(
                f"config must be a RunConfig or a mapping, got {type(overrides).__name__}"
            )
        names = {f.name for f in dataclasses.fields(self)}
        changes: dict[str, Any] = {}
        options: dict[str, Any] = {}
        unknown = []
        for key, value in overrides.items():
            head, dot, option = key.partition(".") if isinstance(key, str) else (key, "", "")
            if head not in names:
                unknown.append(key)
            elif not dot:
                changes[key] = value
            elif head != "sim" or not option:
                raise ExperimentError(f"{key}: only sim has options, as 'sim.OPTION'")
            else:
                options[option] = value
        if unknown:
            raise ExperimentError(
                f"unknown configuration keys {sorted(map(str, unknown))}; "
                f"expected some of {sorted(names)}"
            )
        if options:
            sim = changes.get("sim", self.sim)
            changes["sim"] = {**sim, **options} if isinstance(sim, Mapping) else sim
        return dataclasses.replace(self, **changes)


def _as_config(config: Any) -> RunConfig:
    if isinstance(config, RunConfig):
        return config
    if not isinstance(config, Mapping):
        raise ExperimentTypeError(
            f"config must be a RunConfig or a mapping, got {type(config).__name__}"
        )
    return RunConfig.from_mapping(config)


# --- the run ----------------------------------------------------------------------------


@dataclass(frozen=True)
class ExperimentResult:
    """Everything one run produced: the learning run, the walks, and where the logs went.

    Attributes
    ----------
    config : RunConfig
    seed : int
    run : LearningRun
    censored, uncensored : WalkResult or None
        The censoring walks, when ``config.censor_steps`` is not 0.
    logs : tuple of str
        The CSV logs written, in the order written.
    """

    config: RunConfig
    seed: int
    run: LearningRun
    censored: WalkResult | None = None
    uncensored: WalkResult | None = None
    logs: tuple[str, ...] = ()


def run_experiment(
    config: RunConfig | Mapping[str, Any],
    *,
    seed: int,
    progress: Callable[[int], None] | None = None,
    robot_factory: Callable[..., Robot] | None = None,
) -> ExperimentResult:
    """Run one configuration: the learning run, then (if configured) both walks.

    The censored and the uncensored walks each start from a fresh robot made
    with the same seed (the same starting pose) and draw the same action
    orders, so the only difference between them is the censoring.

    Parameters
    ----------
    config : RunConfig or mapping
        The configuration, or the fields to change in the default one
        (:meth:`RunConfig.from_mapping`).
    seed : int
    progress : callable, optional
        Called with ``1`` after every action.
    robot_factory : callable, optional
        ``robot_factory(arena, seed=..., **sim)``; default :func:`make_robot`.

    Returns
    -------
    ExperimentResult

    Raises
    ------
    robot.errors.ExperimentError
        On a bad configuration.
    robot.errors.ArenaError
        On an unknown arena.

    Examples
    --------
    >>> r = run_experiment({"arena": "II", "steps": 60, "censor_steps": 20}, seed=1)
    >>> len(r.run.rows), len(r.censored.rows), len(r.uncensored.rows)
    (60, 20, 20)
    """
    c = _as_config(config)
    seed = require_seed(seed)
    factory = make_robot if robot_factory is None else robot_factory
    acts = ACTION_SETS[c.actions]
    R = paper_model(acts, symmetric=c.model == "symmetric")
    folder = None if c.log is None else os.fspath(c.log)
    logs: list[str] = []

    def writer(name: str) -> LogWriter | None:
        if folder is None:
            return None
        path = os.path.join(folder, f"{name}-{seed}.csv")
        logs.append(path)
        return LogWriter(path)

    learning_sim = dict(c.sim)
    if c.stuck:  # the paper's uneven floor (§IV), in the learning run only
        from robot.faults import SimFaults, StuckWheels

        learning_sim["faults"] = SimFaults(stuck=tuple(StuckWheels(a, b) for a, b in c.stuck))
    robot = factory(c.arena, seed=seed, **learning_sim)
    log = writer("run")
    try:
        run = motion_routine(
            robot,
            actions=acts,
            model=R,
            steps=c.steps,
            seed=seed,
            delta=c.delta,
            eps=c.eps,
            log=log,
            progress=progress,
        )
    finally:
        if log is not None:
            log.close()
        robot.close()
    walks: dict[str, WalkResult] = {}
    if c.censor_steps:
        learner = run.learner if c.censor_with == "reversibility" else run.qlearner
        for name, predictor in (("censored", cautious(learner.explain)), ("uncensored", None)):
            robot = factory(c.arena, seed=seed, **c.sim)
            log = writer(name)
            try:
                walks[name] = censored_walk(
                    robot,
                    actions=acts,
                    steps=c.censor_steps,
                    predictor=predictor,
                    seed=seed + 1,
                    log=log,
                    progress=progress,
                )
            finally:
                if log is not None:
                    log.close()
                robot.close()
    return ExperimentResult(c, seed, run, logs=tuple(logs), **walks)


# --- the metrics ------------------------------------------------------------------------

#: Where a score is reported: after each count of :data:`REPORT_AT`, and the last window.
REPORT_POINTS: tuple[int | str, ...] = (*REPORT_AT, "last")


@dataclass(frozen=True)
class Scores:
    """One learner's prediction scores on one scope of actions, at the report points.

    Attributes
    ----------
    accuracy, balanced_accuracy : tuple of float or None
        At each point of :data:`REPORT_POINTS` (300, 1000, 2000 actions and
        the last window); ``None`` where the run is too short.

    Examples
    --------
    >>> s = Scores((0.5, None, None, 0.75), (0.5, None, None, 0.7))
    >>> s.at("last"), s.at(300, balanced=True), s.at(1000)
    (0.75, 0.5, None)
    """

    accuracy: tuple[float | None, ...]
    balanced_accuracy: tuple[float | None, ...]

    def at(self, point: int | str, *, balanced: bool = False) -> float | None:
        """The score at one report point (``300``, ``1000``, ``2000`` or ``"last"``).

        Parameters
        ----------
        point : int or str
            A point of :data:`REPORT_POINTS`.
        balanced : bool
            The balanced accuracy instead of the accuracy.

        Returns
        -------
        float or None

        Raises
        ------
        robot.errors.ExperimentError
            On a point that is not reported.
        """
        if isinstance(point, bool) or point not in REPORT_POINTS:
            raise ExperimentError(
                f"scores are reported at {', '.join(map(repr, REPORT_POINTS))}, got {point!r}"
            )
        values = self.balanced_accuracy if balanced else self.accuracy
        return values[REPORT_POINTS.index(point)]


@dataclass(frozen=True)
class WalkMetrics:
    """What the censoring comparison measured.

    Attributes
    ----------
    collisions_per_100_censored, collisions_per_100_uncensored : float
        Both walks' collisions per 100 actions.
    suppressed_per_100 : float
        The censored walk's suppressed actions per 100.
    forced, unknown : int
        The censored walk's forced and unknown choices
        (:class:`~robot.routine.WalkResult`).
    """

    collisions_per_100_censored: float
    collisions_per_100_uncensored: float
    suppressed_per_100: float
    forced: int
    unknown: int


#: The learners scored, with the short name of their metrics.
LEARNERS = (("reversibility", "rev"), ("q", "q"))
#: The scopes of actions scored: the forward tests alone, or every action.
SCOPES = (("forward", True), ("all", False))


@dataclass(frozen=True)
class RunMetrics(Mapping[str, float | int | None]):
    """The scalar metrics of one run: typed fields, read by name too.

    As a read-only mapping it holds the names a sweep collects
    (``sweep.metrics``, the columns of ``results.csv``):
    ``steps``, ``stalls``, ``stalls_per_100``, ``outside_model``;
    ``{rev,q}_{forward,all}_{accuracy,balanced_accuracy}_{300,1000,2000,last}``
    (the scores of each learner and scope); ``accuracy_…`` and
    ``balanced_accuracy_…`` (the reversibility learner on forward actions,
    the short names); and, with a censoring phase, the fields of
    :class:`WalkMetrics`.

    Attributes
    ----------
    steps, stalls : int
        Actions of the learning run, and how many stalled.
    stalls_per_100 : float
    outside_model : int
        Tested reversibilities outside the refined model.
    rev_forward, rev_all, q_forward, q_all : Scores
        Each learner's scores on forward actions and on all actions.
    censoring : WalkMetrics or None
        The censoring comparison, when the run had one.

    Examples
    --------
    >>> m = run_config({"arena": "II", "steps": 300}, seed=0)
    >>> m.rev_forward.at(300) == m["accuracy_300"] == m["rev_forward_accuracy_300"]
    True
    >>> m.censoring is None, "collisions_per_100_censored" in m
    (True, False)
    """

    steps: int
    stalls: int
    stalls_per_100: float
    outside_model: int
    rev_forward: Scores
    rev_all: Scores
    q_forward: Scores
    q_all: Scores
    censoring: WalkMetrics | None = None

    def scores(self, learner: str = "reversibility", scope: str = "forward") -> Scores:
        """One learner's scores on ``forward`` or ``all`` actions.

        Parameters
        ----------
        learner : {"reversibility", "q"}
        scope : {"forward", "all"}

        Returns
        -------
        Scores
        """
        short = dict(LEARNERS)
        if learner not in short or scope not in dict(SCOPES):
            raise ExperimentError(
                f"scores are of learner 'reversibility' or 'q' on scope 'forward' or 'all', "
                f"got learner={learner!r}, scope={scope!r}"
            )
        scores: Scores = getattr(self, f"{short[learner]}_{scope}")
        return scores

    def as_dict(self) -> dict[str, float | int | None]:
        """Every metric by name, as :func:`run_config` gave them before it returned this type.

        Returns
        -------
        dict
            The mapping's items, in order.
        """
        out: dict[str, float | int | None] = {
            "steps": self.steps,
            "stalls": self.stalls,
            "stalls_per_100": self.stalls_per_100,
            "outside_model": self.outside_model,
        }
        for learner, key in LEARNERS:
            for scope, _ in SCOPES:
                scores = self.scores(learner, scope)
                for i, at in enumerate(REPORT_POINTS):
                    out[f"{key}_{scope}_accuracy_{at}"] = scores.accuracy[i]
                    out[f"{key}_{scope}_balanced_accuracy_{at}"] = scores.balanced_accuracy[i]
        for i, at in enumerate(REPORT_POINTS):
            out[f"accuracy_{at}"] = self.rev_forward.accuracy[i]
            out[f"balanced_accuracy_{at}"] = self.rev_forward.balanced_accuracy[i]
        if self.censoring is not None:
            out.update(dataclasses.asdict(self.censoring))
        return out

    def __getitem__(self, name: str) -> float | int | None:
        return self.as_dict()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.as_dict())

    def __len__(self) -> int:
        return len(self.as_dict())


def _scores(run: LearningRun, learner: str, forward_only: bool) -> Scores:
    windows = score_rows(run.rows, learner=learner, forward_only=forward_only)
    found: dict[bool, list[float | None]] = {False: [], True: []}
    for at in REPORT_POINTS:
        for balanced in (False, True):
            v = accuracy_at(windows, at, balanced=balanced)
            found[balanced].append(None if v is None else float(v))
    return Scores(tuple(found[False]), tuple(found[True]))


def scalar_metrics(result: ExperimentResult) -> RunMetrics:
    """The scalar metrics of one run's result (see :class:`RunMetrics`).

    Parameters
    ----------
    result : ExperimentResult

    Returns
    -------
    RunMetrics

    Examples
    --------
    >>> m = scalar_metrics(run_experiment({"arena": "II", "steps": 120}, seed=0))
    >>> m.steps, m.stalls_per_100 == 100 * m.stalls / 120, m.rev_forward.at(300)
    (120, True, None)
    """
    if not isinstance(result, ExperimentResult):
        raise ExperimentTypeError(
            f"result must be an ExperimentResult, got {type(result).__name__}"
        )
    run = result.run
    scores = {
        f"{key}_{scope}": _scores(run, learner, forward_only)
        for learner, key in LEARNERS
        for scope, forward_only in SCOPES
    }
    censoring = None
    if result.censored is not None and result.uncensored is not None:
        censoring = WalkMetrics(
            collisions_per_100_censored=result.censored.collisions_per_100,
            collisions_per_100_uncensored=result.uncensored.collisions_per_100,
            suppressed_per_100=result.censored.suppressed_per_100,
            forced=result.censored.forced,
            unknown=result.censored.unknown,
        )
    return RunMetrics(
        steps=len(run.rows),
        stalls=run.stalls,
        stalls_per_100=run.stalls_per_100,
        outside_model=run.outside_model,
        censoring=censoring,
        **scores,
    )


def run_config(config: RunConfig | Mapping[str, Any], *, seed: int) -> RunMetrics:
    """Run one configuration and return its metrics (picklable, deterministic).

    The default run function of parameter sweeps
    (:data:`robot.sweep.DEFAULT_RUN`): a sweep's parameters are the fields
    of :class:`RunConfig` to change, and its metrics are names of
    :class:`RunMetrics`.

    Parameters
    ----------
    config : RunConfig or mapping
        The configuration, or the fields to change in the default one
        (:meth:`RunConfig.from_mapping`; a dotted ``"sim.noise"`` sets one
        simulator option).
    seed : int
        The same seed gives the same numbers.

    Returns
    -------
    RunMetrics
        Typed fields, and a read-only mapping of the metrics by name
        (``accuracy_300``, ``q_all_balanced_accuracy_last``, …; ``None``
        when the run is too short).

    Raises
    ------
    robot.errors.ExperimentError
        On an unknown key or a bad value.
    robot.errors.ArenaError
        On an unknown arena.

    Examples
    --------
    >>> m = run_config({"arena": "II", "steps": 300}, seed=0)
    >>> m["steps"], m["accuracy_300"] is not None, m["accuracy_1000"]
    (300, True, None)
    >>> m == run_config(RunConfig(arena="II", steps=300), seed=0)
    True
    """
    return scalar_metrics(run_experiment(config, seed=seed))
