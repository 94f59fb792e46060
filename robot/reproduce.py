"""The reproduction of the paper's four experiments: the main job (SPEC §4, paper §IV).

:func:`reproduce` runs, in the simulator, arenas I and II × the 1D and 2D
action sets, several seeds each, in parallel processes; every run scores
both learners (they learn from the same run, as in the paper). Then a
censoring comparison per arena: after a learning run, a random walk that
suppresses the actions the learned model predicts irreversible, against the
same walk uncensored. It writes into one folder:

* ``logs/`` — one CSV log per run and per walk (:mod:`robot.logs`);
* ``fig-<arena>-<actions>.png`` — both learners' prediction rate per 100
  actions, mean and spread over seeds (the paper's Figs. 2–5), and
  ``collisions.png`` — collisions per 100 actions with and without censoring;
* ``summary.json`` — the numbers;
* ``report.md`` — the tables, and theory against observation
  (:func:`reversibility.empirical.compare`) on one run per configuration.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from lts._validate import require_count, require_finite, require_path, require_seed
from lts.errors import LtsTypeError
from robot.errors import ExperimentError, RobotError
from robot.evaluation import WINDOW, score_rows
from robot.experiment import REPORT_AT, RunConfig, run_experiment, scalar_metrics
from robot.interface import ACTIONS_1D, ACTIONS_2D
from robot.logs import read_log
from robot.routine import (
    ACTION_SETS,
    DEFAULT_DELTA,
    DEFAULT_EPS,
    WHEEL_INDICES,
    paper_model,
    refined_model,
)

__all__ = [
    "FULL",
    "QUICK",
    "Plan",
    "PlanRun",
    "RunOutcome",
    "reproduce",
    "run_one",
    "summary_document",
]

#: The files of a reproduction's folder beside its logs and figures.
RUNS_FILE, SUMMARY_FILE, INCOMPLETE_FILE = "runs.jsonl", "summary.json", "INCOMPLETE"

LEARNER_NAMES = ("reversibility", "q")
AT_KEYS = (*(str(a) for a in REPORT_AT), "last")


@dataclass(frozen=True)
class Plan:
    """What a reproduction runs.

    Attributes
    ----------
    name : str
    seeds : int
        Seeds per configuration: ``1 … seeds`` (seed 0 was used to calibrate
        ``δ``, ``ε`` and the arenas, so the reproduction does not score on it).
    steps : mapping
        Actions of a learning run per action set (``"1d"``, ``"2d"``).
    arenas : sequence of str
    censor_learning_steps, censor_steps : int
        The learning run before the censoring comparison, and the actions of
        each walk.
    censor_actions : sequence of str
        The action sets of the censoring comparison (one entry per arena and set).
    censor_model : str
        ``"paper"`` (three rules) or ``"symmetric"`` (every action tested).
    delta, eps : float
        The learners' tolerances.
    extra : mapping
        Other fields of :class:`~robot.experiment.RunConfig` set on every run
        (:meth:`~robot.experiment.RunConfig.with_overrides`).
    faults : sequence of (arena, actions, start, stop)
        Learning runs with both wheels stuck for actions ``start … stop-1``
        (the paper's uneven floor in Environment II, §IV), ``fault_seeds``
        seeds each.
    """

    name: str
    seeds: int
    steps: Mapping[str, int]
    arenas: Sequence[str] = ("I", "II")
    censor_learning_steps: int = 3000
    censor_steps: int = 1000
    censor_actions: Sequence[str] = ("1d", "2d")
    censor_model: str = "symmetric"
    delta: float = DEFAULT_DELTA
    eps: float = DEFAULT_EPS
    extra: Mapping[str, Any] = field(default_factory=dict)
    faults: Sequence[tuple[str, str, int, int]] = ()
    fault_seeds: int = 3

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise LtsTypeError(f"a plan's name is a str, got {self.name!r}")
        require_count(self.seeds, "seeds", minimum=1)
        require_count(self.fault_seeds, "fault_seeds")
        if not isinstance(self.steps, Mapping):
            raise LtsTypeError(f"steps must map action sets to counts, got {self.steps!r}")
        for actions, n in self.steps.items():
            if actions not in ACTION_SETS:
                raise ExperimentError(f"steps: unknown action set {actions!r}; known: 1d, 2d")
            require_count(n, f"steps[{actions!r}]", minimum=1)
        require_finite(self.delta, "delta")
        require_finite(self.eps, "eps")

    def runs(self) -> list[PlanRun]:
        """Every run of the plan as a typed record, longest first (better packing).

        Examples
        --------
        >>> from collections import Counter
        >>> sorted(Counter(run.kind for run in QUICK.runs()).items())
        [('censor', 4), ('learn', 8)]
        >>> sorted(Counter(run.kind for run in FULL.runs()).items())
        [('censor', 20), ('fault', 6), ('learn', 20)]
        >>> QUICK.runs()[0].config.censor_steps
        300
        """
        out: list[PlanRun] = []
        for arena in self.arenas:
            for actions, steps in self.steps.items():
                for seed in self.seed_list:
                    config = self._config(arena=arena, actions=actions, steps=steps)
                    out.append(PlanRun("learn", config, seed))
            for actions in self.censor_actions:
                for seed in self.seed_list:
                    config = self._config(
                        arena=arena,
                        actions=actions,
                        steps=self.censor_learning_steps,
                        censor_steps=self.censor_steps,
                        model=self.censor_model,
                    )
                    out.append(PlanRun("censor", config, seed))
        for arena, actions, start, stop in self.faults:
            for seed in range(1, self.fault_seeds + 1):
                config = self._config(
                    arena=arena,
                    actions=actions,
                    # long enough for three windows after the span
                    steps=max(self.steps[actions], stop + 3 * WINDOW),
                    stuck=((start, stop),),
                )
                out.append(PlanRun("fault", config, seed))
        return sorted(out, key=lambda run: -run.cost)

    @property
    def seed_list(self) -> list[int]:
        """The seeds of every configuration."""
        return list(range(1, self.seeds + 1))

    def _config(self, **fields: Any) -> RunConfig:
        config = RunConfig(**fields, delta=self.delta, eps=self.eps)
        return config.with_overrides(self.extra) if self.extra else config


#: The full reproduction: five seeds, runs as long as the paper's.
FULL = Plan(
    "full",
    seeds=5,
    steps={"1d": 3000, "2d": 4000},
    # where the paper's wheels got stuck in Environment II (§IV, Figs. 4 and 5)
    faults=(("II", "1d", 1400, 1700), ("II", "2d", 3700, 4100)),
)
#: A quick look (about a minute on two cores): shorter runs, two seeds.
QUICK = Plan(
    "quick",
    seeds=2,
    steps={"1d": 600, "2d": 900},
    censor_learning_steps=900,
    censor_steps=300,
    censor_actions=("1d",),
)


# --- the runs: typed records in, typed records out ---------------------------------


#: The fields of a run's configuration that ``runs.jsonl`` records and a run's
#: key hashes, per kind of run, in the order written: the fields a plan sets.
#: Any other field that differs from :class:`~robot.experiment.RunConfig`'s
#: default (a plan's ``extra``) follows them.
RECORDED: dict[str, tuple[str, ...]] = {
    "learn": ("arena", "actions", "steps", "delta", "eps"),
    "censor": ("arena", "actions", "steps", "censor_steps", "model", "delta", "eps"),
    "fault": ("arena", "actions", "steps", "stuck", "delta", "eps"),
}
_DEFAULT = RunConfig()


@dataclass(frozen=True)
class PlanRun:
    """One run of a plan: its kind, its configuration and its seed.

    Attributes
    ----------
    kind : str
        ``"learn"`` (a learning run), ``"censor"`` (a learning run and both
        walks) or ``"fault"`` (a learning run with stuck wheels).
    config : RunConfig
        Given as a :class:`~robot.experiment.RunConfig` or as the fields to
        change in the default one (:meth:`RunConfig.from_mapping
        <robot.experiment.RunConfig.from_mapping>`).
    seed : int

    Examples
    --------
    >>> run = QUICK.runs()[0]
    >>> run.kind, run.config.arena, run.seed, len(run.key)
    ('censor', 'I', 1, 16)
    >>> PlanRun("learn", {"arena": "II", "steps": 100}, 1).settings
    {'arena': 'II', 'actions': '1d', 'steps': 100, 'delta': 600.0, 'eps': 60.0}
    """

    kind: str
    config: RunConfig
    seed: int

    def __post_init__(self) -> None:
        if self.kind not in RECORDED:
            raise ExperimentError(
                f"a run's kind is 'learn', 'censor' or 'fault', got {self.kind!r}"
            )
        if not isinstance(self.config, RunConfig):
            if not isinstance(self.config, Mapping):
                raise LtsTypeError(
                    f"a run's config is a RunConfig or a mapping, got {self.config!r}"
                )
            object.__setattr__(self, "config", RunConfig.from_mapping(self.config))
        require_seed(self.seed)

    @property
    def settings(self) -> dict[str, Any]:
        """The configuration as ``runs.jsonl`` records it: the fields of :data:`RECORDED`.

        Then any other field that differs from the default (JSON values).
        """
        names = [f.name for f in fields(RunConfig)]
        shown = [*RECORDED[self.kind]]
        shown += [n for n in names if n not in shown and _differs(self.config, n)]
        return {name: _plain(getattr(self.config, name)) for name in shown}

    @property
    def key(self) -> str:
        """The run's identity in ``runs.jsonl``: a stable hash of kind, settings and seed."""
        from robot.sweep.runs import run_key

        return run_key({"kind": self.kind, **self.settings}, self.seed)

    @property
    def cost(self) -> int:
        """Actions the run executes (learning run and walks)."""
        return self.config.steps + 2 * self.config.censor_steps

    def describe(self) -> str:
        """A short name: ``learn II 2d, seed 3``."""
        return f"{self.kind} {self.config.arena} {self.config.actions}, seed {self.seed}"


def _differs(config: RunConfig, name: str) -> bool:
    value: Any = getattr(config, name)
    return bool(value != getattr(_DEFAULT, name))


def _plain(value: Any) -> Any:
    """A field's value as JSON holds it: tuples as lists (the stuck spans), folders as str."""
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value


@dataclass(frozen=True)
class RunOutcome:
    """What one run of a plan measured (picklable, and one line of ``runs.jsonl``).

    Attributes
    ----------
    run : PlanRun
    curves : mapping of str to tuple of float
        Per window of actions, ``"<learner>/<scope>/<measure>"``: learner
        ``reversibility`` or ``q``, scope ``forward`` or ``all``, measure
        ``accuracy`` or ``balanced`` (see :meth:`curve`).
    stalls_per_100 : float
        Of the learning run.
    logs : tuple of str
    censored, uncensored, suppressed_per_100 : float or None
        The walks' collisions per 100 actions and the censored walk's suppressed
        actions per 100 (censoring runs only).
    forced, unknown : int
        The censored walk's forced and unknown choices.
    """

    run: PlanRun
    curves: Mapping[str, tuple[float, ...]]
    stalls_per_100: float
    logs: tuple[str, ...] = ()
    censored: float | None = None
    uncensored: float | None = None
    suppressed_per_100: float | None = None
    forced: int = 0
    unknown: int = 0

    def curve(
        self, learner: str, scope: str = "forward", measure: str = "accuracy"
    ) -> tuple[float, ...]:
        """One learner's windowed score on ``forward`` or ``all`` actions."""
        key = f"{learner}/{scope}/{measure}"
        if key not in self.curves:
            raise ExperimentError(f"no curve {key!r}; the run has {sorted(self.curves)}")
        return tuple(self.curves[key])

    def to_json(self) -> dict[str, Any]:
        """The outcome as plain JSON values (the run's ``key`` included)."""
        doc = {f.name: getattr(self, f.name) for f in fields(self)}
        doc["run"] = {"kind": self.run.kind, "config": self.run.settings, "seed": self.run.seed}
        doc["curves"] = dict(self.curves)
        doc["key"] = self.run.key
        return doc

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> RunOutcome:
        """The outcome back from :meth:`to_json`.

        Examples
        --------
        >>> run = PlanRun("learn", {"arena": "I", "actions": "1d", "steps": 100}, 1)
        >>> out = RunOutcome(run, {"q/forward/accuracy": (0.5,)}, 2.0)
        >>> RunOutcome.from_json(json.loads(json.dumps(out.to_json()))) == out
        True
        """
        if not isinstance(doc, Mapping):
            raise LtsTypeError(f"an outcome is a JSON object, got {type(doc).__name__}")
        missing = {"run", "curves", "stalls_per_100"} - set(doc)
        if missing:
            raise ExperimentError(f"an outcome needs {sorted(missing)}")
        values = {k: v for k, v in doc.items() if k not in ("key", "run", "curves", "logs")}
        r = doc["run"]
        return cls(
            run=PlanRun(r["kind"], r["config"], int(r["seed"])),
            curves={k: tuple(v) for k, v in doc["curves"].items()},
            logs=tuple(doc.get("logs", ())),
            **values,
        )


def _curves(rows: Sequence[Any]) -> dict[str, tuple[float, ...]]:
    out = {}
    for learner in LEARNER_NAMES:
        for forward_only, scope in ((True, "forward"), (False, "all")):
            scores = score_rows(rows, learner=learner, forward_only=forward_only)
            out[f"{learner}/{scope}/accuracy"] = tuple(w.accuracy for w in scores)
            out[f"{learner}/{scope}/balanced"] = tuple(w.balanced_accuracy for w in scores)
    return out


def run_one(run: PlanRun, log_dir: str) -> RunOutcome:
    """Execute one run of a plan (in a worker) and measure it.

    Examples
    --------
    >>> import tempfile
    >>> run = PlanRun("learn", {"arena": "II", "actions": "1d", "steps": 100}, 1)
    >>> out = run_one(run, tempfile.mkdtemp())
    >>> len(out.curve("reversibility")), out.stalls_per_100 >= 0
    (1, True)
    """
    if not isinstance(run, PlanRun):
        raise LtsTypeError(f"run must be a PlanRun, got {type(run).__name__}")
    require_path(log_dir, "log_dir")
    folder = os.path.join(log_dir, f"{run.kind}-{run.config.arena}-{run.config.actions}")
    result = run_experiment(replace(run.config, log=folder), seed=run.seed)
    metrics = scalar_metrics(result)
    walks = metrics.censoring
    return RunOutcome(
        run=run,
        curves=_curves(result.run.rows),
        stalls_per_100=metrics.stalls_per_100,
        logs=result.logs,
        censored=None if walks is None else walks.collisions_per_100_censored,
        uncensored=None if walks is None else walks.collisions_per_100_uncensored,
        suppressed_per_100=None if walks is None else walks.suppressed_per_100,
        forced=0 if walks is None else walks.forced,
        unknown=0 if walks is None else walks.unknown,
    )


# --- aggregation ---------------------------------------------------------------------


def _nanmean(values: Sequence[float | None]) -> float | None:
    a = np.asarray([v for v in values if v is not None], dtype=float)
    if a.size == 0 or np.all(np.isnan(a)):
        return None
    return round(float(np.nanmean(a)), 4)


def _at(curves: Sequence[Sequence[float]], at: str) -> float | None:
    """Mean over seeds of the window ending at action ``at`` (``"last"``: the last one)."""
    vals = []
    for curve in curves:
        i = len(curve) - 1 if at == "last" else int(at) // WINDOW - 1
        if 0 <= i < len(curve):
            vals.append(curve[i])
    return _nanmean(vals)


def summary_document(results: Sequence[RunOutcome], plan: Plan) -> dict[str, Any]:
    """The ``summary.json`` document from the runs' outcomes."""
    if isinstance(results, str | bytes) or not isinstance(results, Sequence):
        raise LtsTypeError(f"results must be a sequence of RunOutcome, got {results!r}")
    if not isinstance(plan, Plan):
        raise LtsTypeError(f"plan must be a Plan, got {type(plan).__name__}")
    configs = []
    learn = [r for r in results if r.run.kind == "learn"]
    for arena in plan.arenas:
        for actions in plan.steps:
            runs = _runs_of(learn, "learn", arena, actions)
            for learner in LEARNER_NAMES:
                entry: dict[str, Any] = {
                    "arena": arena,
                    "actions": actions,
                    "learner": learner,
                    "seeds": len(runs),
                    "steps": plan.steps[actions],
                }
                for scope, target in (("forward", entry), ("all", {})):
                    acc = [r.curve(learner, scope, "accuracy") for r in runs]
                    bal = [r.curve(learner, scope, "balanced") for r in runs]
                    target["accuracy_at"] = {k: _at(acc, k) for k in AT_KEYS}
                    target["balanced_accuracy_at"] = {k: _at(bal, k) for k in AT_KEYS}
                    if scope == "all":
                        entry["all_actions"] = target
                entry["stalls_per_100"] = _nanmean([r.stalls_per_100 for r in runs])
                configs.append(entry)
    censoring = []
    for arena, actions in [(a, x) for a in plan.arenas for x in plan.censor_actions]:
        runs = _runs_of(results, "censor", arena, actions)
        if not runs:
            continue
        c = _nanmean([r.censored for r in runs])
        u = _nanmean([r.uncensored for r in runs])
        censoring.append(
            {
                "arena": arena,
                "actions": actions,
                "model": plan.censor_model,
                "seeds": len(runs),
                "learning_steps": plan.censor_learning_steps,
                "walk_steps": plan.censor_steps,
                "collisions_per_100": {"censored": c, "uncensored": u},
                "reduction": None if not u or c is None else round(1 - c / u, 4),
                "per_seed": {
                    "censored": [_round3(r.censored) for r in runs],
                    "uncensored": [_round3(r.uncensored) for r in runs],
                },
                "suppressed_per_100": _nanmean([r.suppressed_per_100 for r in runs]),
                "unknown": int(sum(r.unknown for r in runs)),
                "forced": int(sum(r.forced for r in runs)),
            }
        )
    faults = []
    for arena, actions, start, stop in plan.faults:
        runs = _runs_of(results, "fault", arena, actions)
        if not runs:
            continue
        fault: dict[str, Any] = {
            "arena": arena,
            "actions": actions,
            "stuck": [start, stop],
            "seeds": len(runs),
            "steps": runs[0].run.config.steps,
        }
        # Windows wholly before, inside and after the span (three each side).
        first, last = -(-start // WINDOW), stop // WINDOW  # inside: windows first..last-1
        phases = {
            "before": range(max(0, first - 3), first),
            "during": range(first, last),
            "after": range(-(-stop // WINDOW), -(-stop // WINDOW) + 3),
        }
        for learner in LEARNER_NAMES:
            curves = [r.curve(learner) for r in runs]
            fault[learner] = {
                name: _nanmean([c[i] for c in curves for i in idx if i < len(c)])
                for name, idx in phases.items()
            }
        faults.append(fault)
    return {
        "plan": plan.name,
        "delta": plan.delta,
        "eps": plan.eps,
        "window": WINDOW,
        "configs": configs,
        "censoring": censoring,
        "faults": faults,
    }


# --- theory against observation -----------------------------------------------------


def theory_report(log: str | os.PathLike[str], actions: str, *, eps: float) -> str:
    """Markdown: the coarse model and its refinement checked against one run's log."""
    from lts.metrics import manhattan
    from reversibility.empirical import compare, empirical_world

    rows = [r for r in read_log(log) if r.phase in ("forward", "reverse", "random")]
    R = paper_model(ACTIONS_1D if actions == "1d" else ACTIONS_2D)
    records = [(r.before, r.action, r.after) for r in rows]
    coarse = empirical_world(records, quantize=lambda s: tuple(s[i] for i in WHEEL_INDICES))
    fine = empirical_world(records, quantize=None)
    c = compare(R, coarse)
    f = compare(refined_model(R), fine, metric=manhattan, eps=eps)
    stalled = {(r.before, r.action) for r in rows if r.phase == "forward" and r.stall}
    failed = {(x.source, x.action) for x in f.failures}
    lines = [
        f"Coarse model `R` on wheel states `(w1, w2)` ({coarse.number_of_nodes()} states, "
        f"{coarse.number_of_edges()} transitions):",
        "",
        c.to_markdown(),
        "",
        f"Refined model `p*(R)` on full states, `ε = {eps:g}` ({fine.number_of_nodes()} states):",
        "",
        f.to_markdown(),
        "",
        f"Forward tests that stalled: {len(stalled)}; of them failing in the refined model: "
        f"{len(stalled & failed)}; failures without a stalled test from that state: "
        f"{len(failed - stalled)}.",
    ]
    return "\n".join(lines)


# --- the driver ----------------------------------------------------------------------


def _fmt(v: float | None) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.2f}"


def write_report(
    summary: Mapping[str, Any], out: Path, *, theory: Mapping[str, str], seconds: float
) -> str:
    """``report.md``: the tables of the summary and the theory-vs-observation sections."""
    lines = [
        f"# Reproduction ({summary['plan']})",
        "",
        f"δ = {summary['delta']:g}, ε = {summary['eps']:g}; windows of {summary['window']} "
        f"actions; mean over seeds; "
        + (f"{seconds:.0f} s wall clock." if seconds >= 0 else "wall clock unknown."),
        "",
        "## Prediction rate on forward actions (accuracy / balanced accuracy)",
        "",
        "| arena | actions | learner | seeds | stalls/100 | @300 | @1000 | @2000 | last |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for e in summary["configs"]:
        cells = [
            f"{_fmt(e['accuracy_at'][k])} / {_fmt(e['balanced_accuracy_at'][k])}" for k in AT_KEYS
        ]
        lines.append(
            f"| {e['arena']} | {e['actions']} | {e['learner']} | {e['seeds']} | "
            f"{_fmt(e['stalls_per_100'])} | " + " | ".join(cells) + " |"
        )
    lines += [
        "",
        "## Prediction rate on all actions (accuracy / balanced accuracy)",
        "",
        "| arena | actions | learner | @300 | @1000 | @2000 | last |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: |",
    ]
    for e in summary["configs"]:
        a = e["all_actions"]
        cells = [
            f"{_fmt(a['accuracy_at'][k])} / {_fmt(a['balanced_accuracy_at'][k])}" for k in AT_KEYS
        ]
        lines.append(
            f"| {e['arena']} | {e['actions']} | {e['learner']} | " + " | ".join(cells) + " |"
        )
    lines += [
        "",
        "## Censoring: collisions per 100 actions",
        "",
        "| arena | actions | model | seeds | censored | uncensored | reduction "
        "| suppressed/100 | unknown | forced |",
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for e in summary["censoring"]:
        cp = e["collisions_per_100"]
        red = "–" if e["reduction"] is None else f"{100 * e['reduction']:.0f}%"
        lines.append(
            f"| {e['arena']} | {e['actions']} | {e['model']} | {e['seeds']} | "
            f"{_fmt(cp['censored'])} | {_fmt(cp['uncensored'])} | {red} | "
            f"{_fmt(e['suppressed_per_100'])} | {e.get('unknown', 0)} | {e['forced']} |"
        )
    if summary.get("faults"):
        lines += [
            "",
            "## Stuck wheels: accuracy on forward actions around the span",
            "",
            "| arena | actions | stuck (actions) | seeds | learner | before | during | after |",
            "| --- | --- | --- | ---: | --- | ---: | ---: | ---: |",
        ]
        for e in summary["faults"]:
            for learner in LEARNER_NAMES:
                v = e[learner]
                lines.append(
                    f"| {e['arena']} | {e['actions']} | {e['stuck'][0]}–{e['stuck'][1]} | "
                    f"{e['seeds']} | {learner} | {_fmt(v['before'])} | {_fmt(v['during'])} | "
                    f"{_fmt(v['after'])} |"
                )
    lines += ["", "## Theory against observation (the first seed of each configuration)", ""]
    for name, text in theory.items():
        lines += [f"### {name}", "", text, ""]
    lines += ["## Figures", ""]
    for e in summary["configs"][:: len(LEARNER_NAMES)]:
        name = f"fig-{e['arena']}-{e['actions']}.png"
        lines.append(f"![arena {e['arena']}, {e['actions']}]({name})")
    lines.append("![collisions with and without censoring](collisions.png)")
    for e in summary.get("faults", []):
        name = f"fig-{e['arena']}-{e['actions']}-stuck.png"
        lines.append(f"![arena {e['arena']}, {e['actions']}, stuck wheels]({name})")
    text = "\n".join(lines) + "\n"
    (out / "report.md").write_text(text)
    return text


def _runs_of(
    results: Sequence[RunOutcome], kind: str, arena: str, actions: str
) -> list[RunOutcome]:
    """The outcomes of one kind of run for one configuration."""
    return [
        r
        for r in results
        if r.run.kind == kind and r.run.config.arena == arena and r.run.config.actions == actions
    ]


def _forward_accuracy_curves(runs: Sequence[RunOutcome]) -> dict[str, list[Any]]:
    """Each learner's windowed accuracy on forward actions, one curve per run."""
    return {learner: [list(r.curve(learner)) for r in runs] for learner in LEARNER_NAMES}


def _round3(x: float | None) -> float | None:
    return None if x is None else round(x, 3)


def reproduce(
    out: str | os.PathLike[str],
    *,
    plan: Plan = FULL,
    jobs: int = 2,
    progress: bool = True,
    scheduler: Any = None,
    started: float | None = None,
) -> dict[str, Any]:
    """Run a reproduction plan and write logs, figures, ``summary.json`` and ``report.md``.

    The runs go to the run engine (:mod:`robot.engine`), as a sweep's do. Each
    finished run is appended to ``OUT/runs.jsonl`` as it arrives, and a rerun
    into the same folder does only the runs not recorded there. Until the end
    the folder holds a file ``INCOMPLETE`` and no ``summary.json``: a
    ``summary.json`` always summarises exactly the runs beside it.

    Parameters
    ----------
    out : path
        The output folder (created).
    plan : Plan
        :data:`FULL` or :data:`QUICK` (or your own).
    jobs : int
        Worker processes on this machine (``1``: run in this process), or the
        workers of a ``local-cluster``.
    progress : bool
        Report progress on stderr: a bar on a terminal, otherwise one line
        per finished run.
    scheduler : None, str or distributed.Client
        ``None``: local processes; ``"synchronous"``, ``"local-cluster"`` or a
        Dask scheduler's address, as for :func:`robot.sweep.run_sweep`.
    started : float, optional
        A :func:`time.monotonic` reading to measure the wall time from (the
        command line passes its own start); default: now.

    Returns
    -------
    dict
        The summary, as written to ``summary.json``; ``seconds`` is the wall
        time of this call from a monotonic clock, ``ran`` the runs it did.

    Raises
    ------
    robot.errors.RobotError
        The folder holds the runs of another plan, or cannot be written; a
        run failed; a bad scheduler.

    Examples
    --------
    >>> import tempfile
    >>> tiny = Plan("tiny", seeds=1, steps={"1d": 100}, arenas=("II",),
    ...             censor_learning_steps=60, censor_steps=30, censor_actions=("1d",))
    >>> folder = tempfile.mkdtemp()
    >>> s = reproduce(folder, plan=tiny, jobs=1, progress=False)
    >>> [(e["arena"], e["learner"], e["seeds"]) for e in s["configs"]]
    [('II', 'reversibility', 1), ('II', 'q', 1)]
    >>> sorted(s["censoring"][0]["collisions_per_100"])
    ['censored', 'uncensored']
    >>> again = reproduce(folder, plan=tiny, jobs=1, progress=False)
    >>> again["ran"], again["configs"] == s["configs"]
    (0, True)
    """
    from robot.engine import SYNCHRONOUS, Progress, execute

    outdir = Path(require_path(out, "out"))
    if not isinstance(plan, Plan):
        raise LtsTypeError(f"plan must be a Plan, got {type(plan).__name__}")
    require_count(jobs, "jobs", minimum=1)
    if started is not None:
        require_finite(started, "started")
    start = time.monotonic() if started is None else started
    log_dir = outdir / "logs"
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        store = _RunsFile(outdir / RUNS_FILE, plan.name)
    except OSError as err:
        raise RobotError(
            f"cannot write the reproduction into {str(outdir)!r}: {_reason(err)}"
        ) from err
    runs = plan.runs()
    with store:
        pending = [run for run in runs if run.key not in store.done]
        if scheduler is None and jobs <= 1:
            scheduler = SYNCHRONOUS
        with Progress(len(pending), desc=f"reproduce ({plan.name})", enabled=progress) as bar:

            def on_result(run: PlanRun, outcome: RunOutcome) -> None:
                store.write(outcome)
                bar.done(run.describe())

            execute(
                run_one,
                [(run, (run, str(log_dir))) for run in pending],
                on_result,
                scheduler=scheduler,
                workers=jobs,
            )
        results = [store.done[run.key] for run in runs]
    results.sort(key=lambda r: (r.run.kind, r.run.config.arena, r.run.config.actions, r.run.seed))
    try:
        return _write_outputs(outdir, plan, results, start=start, ran=len(pending))
    except OSError as err:
        raise RobotError(
            f"cannot write the reproduction into {str(outdir)!r}: {_reason(err)}"
        ) from err


def _write_outputs(
    outdir: Path, plan: Plan, results: list[RunOutcome], *, start: float, ran: int
) -> dict[str, Any]:
    from robot.plots import collisions_figure, learning_figure

    log_dir = outdir / "logs"
    summary = summary_document(results, plan)
    for arena in plan.arenas:
        for actions in plan.steps:
            runs = _runs_of(results, "learn", arena, actions)
            learning_figure(
                _forward_accuracy_curves(runs),
                outdir / f"fig-{arena}-{actions}.png",
                title=f"Arena {arena}, {actions.upper()} actions ({len(runs)} seeds)",
            )
    collisions_figure(summary["censoring"], outdir / "collisions.png")
    for arena, actions, first, stop in plan.faults:
        runs = _runs_of(results, "fault", arena, actions)
        learning_figure(
            _forward_accuracy_curves(runs),
            outdir / f"fig-{arena}-{actions}-stuck.png",
            title=f"Arena {arena}, {actions.upper()}, wheels stuck {first}–{stop} "
            f"({len(runs)} seeds)",
            spans=[(first, stop)],
        )
    theory: dict[str, str] = {}
    for arena in plan.arenas:
        for actions in plan.steps:
            log = log_dir / f"learn-{arena}-{actions}" / f"run-{plan.seed_list[0]}.csv"
            if log.exists():
                theory[f"Arena {arena}, {actions}"] = theory_report(log, actions, eps=plan.eps)
    seconds = time.monotonic() - start
    summary["seconds"] = round(seconds, 1)
    summary["ran"] = ran
    write_report(summary, outdir, theory=theory, seconds=seconds)
    # The summary last: while it is missing, INCOMPLETE says the folder is not done.
    _write_atomically(outdir / SUMMARY_FILE, json.dumps(summary, indent=2) + "\n")
    (outdir / INCOMPLETE_FILE).unlink(missing_ok=True)
    return summary


def _reason(err: OSError) -> str:
    return err.strerror or str(err)


def _write_atomically(path: Path, text: str) -> None:
    part = path.with_name(path.name + ".part")
    part.write_text(text)
    os.replace(part, path)


class _RunsFile:
    """``runs.jsonl``: one JSON line per finished run, appended and flushed as it arrives.

    Opening it marks the folder incomplete (``INCOMPLETE``, no ``summary.json``),
    drops a last line cut short by a kill, and refuses the runs of another plan.
    """

    def __init__(self, path: Path, plan: str) -> None:
        self.path, self.plan = path, plan
        self.done: dict[str, RunOutcome] = {}
        folder = path.parent
        (folder / INCOMPLETE_FILE).write_text(
            "This reproduction is not finished: run the same command again to complete it.\n"
        )
        for name in (SUMMARY_FILE, "report.md"):
            (folder / name).unlink(missing_ok=True)
        good: list[str] = []
        if path.exists():
            with path.open(encoding="utf-8", newline="") as f:
                text = f.read()
            for line in text.split("\n")[:-1]:  # after the last \n: a line cut short
                try:
                    doc = json.loads(line)
                except ValueError:
                    continue
                if doc.get("plan") != plan:
                    raise RobotError(
                        f"{folder} holds a reproduction of plan {doc.get('plan')!r}, not "
                        f"{plan!r}; use another --out"
                    )
                outcome = RunOutcome.from_json(doc["outcome"])
                self.done[outcome.run.key] = outcome
                good.append(line)
        self._file = path.open("w", encoding="utf-8", newline="")
        self._file.write("".join(line + "\n" for line in good))
        self._file.flush()

    def write(self, outcome: RunOutcome) -> None:
        line = json.dumps({"plan": self.plan, "outcome": outcome.to_json()}, allow_nan=True)
        self._file.write(line + "\n")
        self._file.flush()
        self.done[outcome.run.key] = outcome

    def __enter__(self) -> _RunsFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self._file.close()
