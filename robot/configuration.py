"""One configuration of the experiment, from a plain mapping: its keys, its run, its metrics.

Responsibility: what a configuration may hold (:data:`CONFIG_DEFAULTS`) and
its validation; running it (:func:`run_experiment`: the learning run, then
both censoring walks); and its scalar metrics (:func:`scalar_metrics`,
:func:`run_config`), the unit of work of parameter sweeps. The motion routine
and censoring themselves are :mod:`robot.experiment`'s.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from lts.errors import LtsTypeError
from reversibility.errors import OptionError, check_option
from robot.evaluation import accuracy_at, score_rows
from robot.experiment import (
    ACTION_SETS,
    DEFAULT_DELTA,
    DEFAULT_EPS,
    REPORT_AT,
    ExperimentError,
    LearningRun,
    WalkResult,
    cautious,
    censored_walk,
    check_steps,
    make_robot,
    motion_routine,
    paper_model,
)
from robot.interface import Robot
from robot.logs import LogWriter

__all__ = [
    "CONFIG_DEFAULTS",
    "ExperimentResult",
    "run_config",
    "run_experiment",
    "scalar_metrics",
]

#: The keys :func:`run_config` accepts, with their defaults.
CONFIG_DEFAULTS: dict[str, Any] = {
    "arena": "I",
    "actions": "1d",
    "steps": 3000,
    "delta": DEFAULT_DELTA,
    "eps": DEFAULT_EPS,
    "model": "paper",  # or "symmetric": a rule for every action of the set
    "censor_steps": 0,  # actions of each censoring phase; 0 = none
    "censor_with": "reversibility",  # or "q"
    "sim": {},  # keyword options of robot.sim.KheperaSim (noise, faults, ...)
    "log": None,  # a folder: write run-<seed>.csv (and the walks) there
    "stuck": (),  # (start, stop) spans of the learning run's actions with stuck wheels
}


def _resolve(config: Mapping[str, Any]) -> dict[str, Any]:
    if not isinstance(config, Mapping):
        raise LtsTypeError(f"config must be a mapping, got {type(config).__name__}")
    unknown = sorted(set(config) - set(CONFIG_DEFAULTS))
    if unknown:
        raise ExperimentError(
            f"unknown configuration keys {unknown}; expected some of {sorted(CONFIG_DEFAULTS)}"
        )
    c = {**CONFIG_DEFAULTS, **config}
    try:
        check_option("actions", c["actions"], ACTION_SETS)
        check_option("model", c["model"], ("paper", "symmetric"))
        check_option("censor_with", c["censor_with"], ("reversibility", "q"))
    except OptionError as err:
        raise ExperimentError(str(err)) from err
    c["steps"] = check_steps(c["steps"])
    c["censor_steps"] = check_steps(c["censor_steps"], "censor_steps", allow_zero=True)
    for name in ("delta", "eps"):
        v = c[name]
        if isinstance(v, bool) or not isinstance(v, int | float) or not v >= 0:
            raise ExperimentError(f"{name} must be a non-negative number, got {v!r}")
    if not isinstance(c["sim"], Mapping):
        raise ExperimentError(f"sim must be a mapping of simulator options, got {c['sim']!r}")
    spans = []
    for span in c["stuck"]:
        ok = isinstance(span, Sequence) and len(span) == 2
        ok = ok and all(isinstance(x, int) and not isinstance(x, bool) for x in span)
        if not ok or not 0 <= span[0] <= span[1]:
            raise ExperimentError(
                f"stuck must hold (start, stop) pairs with 0 <= start <= stop, got {span!r}"
            )
        spans.append((int(span[0]), int(span[1])))
    c["stuck"] = tuple(spans)
    return c


@dataclass
class ExperimentResult:
    """Everything one configuration produced: the run, the walks, and where the logs went."""

    config: dict[str, Any]
    seed: int
    run: LearningRun
    censored: WalkResult | None = None
    uncensored: WalkResult | None = None
    logs: list[str] = field(default_factory=list)


def run_experiment(
    config: Mapping[str, Any],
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
    config : mapping
        Keys of :data:`CONFIG_DEFAULTS`.
    seed : int
    progress : callable, optional
        Called with ``1`` after every action.
    robot_factory : callable, optional
        ``robot_factory(arena, seed=..., **sim)``; default :func:`make_robot`.

    Examples
    --------
    >>> r = run_experiment({"arena": "II", "steps": 60, "censor_steps": 20}, seed=1)
    >>> len(r.run.rows), len(r.censored.rows), len(r.uncensored.rows)
    (60, 20, 20)
    """
    c = _resolve(config)
    factory = make_robot if robot_factory is None else robot_factory
    acts = ACTION_SETS[c["actions"]]
    R = paper_model(acts, symmetric=c["model"] == "symmetric")
    folder = None if c["log"] is None else os.fspath(c["log"])
    logs: list[str] = []

    def writer(name: str) -> LogWriter | None:
        if folder is None:
            return None
        path = os.path.join(folder, f"{name}-{seed}.csv")
        logs.append(path)
        return LogWriter(path)

    learning_sim = dict(c["sim"])
    if c["stuck"]:  # the paper's uneven floor (§IV), in the learning run only
        from robot.sim import SimFaults, StuckWheels

        learning_sim["faults"] = SimFaults(stuck=tuple(StuckWheels(a, b) for a, b in c["stuck"]))
    robot = factory(c["arena"], seed=seed, **learning_sim)
    log = writer("run")
    try:
        run = motion_routine(
            robot,
            actions=acts,
            model=R,
            steps=c["steps"],
            seed=seed,
            delta=c["delta"],
            eps=c["eps"],
            log=log,
            progress=progress,
        )
    finally:
        if log is not None:
            log.close()
        robot.close()
    result = ExperimentResult(c, seed, run, logs=logs)
    if c["censor_steps"]:
        learner = run.learner if c["censor_with"] == "reversibility" else run.qlearner
        for name, predictor in (("censored", cautious(learner.explain)), ("uncensored", None)):
            robot = factory(c["arena"], seed=seed, **c["sim"])
            log = writer(name)
            try:
                walk = censored_walk(
                    robot,
                    actions=acts,
                    steps=c["censor_steps"],
                    predictor=predictor,
                    seed=seed + 1,
                    log=log,
                    progress=progress,
                )
            finally:
                if log is not None:
                    log.close()
                robot.close()
            setattr(result, name, walk)
    return result


def scalar_metrics(result: ExperimentResult) -> dict[str, Any]:
    """Scalar metrics of one configuration's result (see :func:`run_config`).

    (Named ``metrics`` before; "metrics" is also the list of names a sweep collects.)

    Examples
    --------
    >>> m = scalar_metrics(run_experiment({"arena": "II", "steps": 120}, seed=0))
    >>> m["steps"], m["stalls_per_100"] == 100 * m["stalls"] / 120
    (120, True)
    """
    if not isinstance(result, ExperimentResult):
        raise LtsTypeError(f"result must be an ExperimentResult, got {type(result).__name__}")
    out: dict[str, Any] = {
        "steps": len(result.run.rows),
        "stalls": result.run.stalls,
        "stalls_per_100": result.run.stalls_per_100,
        "outside_model": result.run.outside_model,
    }
    for learner, key in (("reversibility", "rev"), ("q", "q")):
        for forward_only, scope in ((True, "forward"), (False, "all")):
            scores = score_rows(result.run.rows, learner=learner, forward_only=forward_only)
            for at in (*REPORT_AT, "last"):
                for balanced, kind in ((False, "accuracy"), (True, "balanced_accuracy")):
                    v = accuracy_at(scores, at, balanced=balanced)
                    out[f"{key}_{scope}_{kind}_{at}"] = None if v is None else float(v)
    # The short names the sweeps use: the reversibility learner on forward actions.
    for at in (*REPORT_AT, "last"):
        out[f"accuracy_{at}"] = out[f"rev_forward_accuracy_{at}"]
        out[f"balanced_accuracy_{at}"] = out[f"rev_forward_balanced_accuracy_{at}"]
    if result.censored is not None and result.uncensored is not None:
        out["collisions_per_100_censored"] = result.censored.collisions_per_100
        out["collisions_per_100_uncensored"] = result.uncensored.collisions_per_100
        out["suppressed_per_100"] = result.censored.suppressed_per_100
        out["forced"] = result.censored.forced
        out["unknown"] = result.censored.unknown
    return out


def run_config(config: Mapping[str, Any], *, seed: int) -> dict[str, Any]:
    """Run one configuration and return its scalar metrics (picklable, deterministic).

    Parameters
    ----------
    config : mapping
        Any of the keys of :data:`CONFIG_DEFAULTS`: ``arena``, ``actions``
        (``"1d"``/``"2d"``), ``steps``, ``delta``, ``eps``, ``model``
        (``"paper"``/``"symmetric"``), ``censor_steps`` (``0``: no censoring
        phase), ``censor_with`` (``"reversibility"``/``"q"``), ``sim``
        (options of the simulator: ``noise``, ``faults``, …), ``log`` (a
        folder for the CSV logs, or ``None``), ``stuck`` (``(start, stop)``
        spans of the learning run's actions during which both wheels are
        stuck: the paper's uneven floor).
    seed : int
        The same seed gives the same numbers.

    Returns
    -------
    dict
        ``accuracy_{300,1000,2000,last}`` and ``balanced_accuracy_…`` of the
        reversibility learner on forward actions, the same for both learners
        on forward and on all actions (``rev_forward_accuracy_300``,
        ``q_all_balanced_accuracy_last``, …; ``None`` when the run is too
        short), ``stalls``, ``stalls_per_100`` and, with a censoring phase,
        ``collisions_per_100_censored``/``_uncensored``,
        ``suppressed_per_100``, ``unknown`` and ``forced``.

    Raises
    ------
    ExperimentError
        On an unknown key or a bad value.
    robot.errors.ArenaError
        On an unknown arena.

    Examples
    --------
    >>> m = run_config({"arena": "II", "steps": 300}, seed=0)
    >>> m["steps"], m["accuracy_300"] is not None, m["accuracy_1000"]
    (300, True, None)
    >>> m == run_config({"arena": "II", "steps": 300}, seed=0)
    True
    """
    return scalar_metrics(run_experiment(config, seed=seed))
