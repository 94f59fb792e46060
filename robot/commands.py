"""The robot's subcommands of the ``reversibility`` command line (SPEC §4).

``reproduce`` (the main job), ``run`` (one run, simulated or on a robot) and
``plot`` (figures from a saved log). :func:`register` only builds the
parsers; the handlers import the simulator, the serial driver and
matplotlib when they run, so ``reversibility check`` stays light.

Responsibility: these subcommands' arguments and printed reports. Errors
are raised as :class:`~robot.errors.RobotError` and reported, with the exit
codes, by :mod:`reversibility_cli` in one place: 0 on success, 1 on an error
in the input or the run, 2 on bad arguments (argparse's), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

from robot.errors import RobotError

__all__ = ["register"]


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is a number >= 0, got {value}")
    return value


def _non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {value}")
    return value


def _show_progress(args: argparse.Namespace) -> bool:
    return not args.no_progress and sys.stderr.isatty()


def _resume_hint(args: argparse.Namespace) -> str:
    return f"the finished runs are kept in {args.out}; run the same command again to resume"


def _reproduce(args: argparse.Namespace) -> int:
    from robot.reproduce import FULL, QUICK, reproduce

    plan = QUICK if args.quick else FULL
    if args.seeds is not None:
        from dataclasses import replace

        plan = replace(plan, seeds=args.seeds)
    out = Path(args.out)
    try:
        summary = reproduce(
            out,
            plan=plan,
            jobs=args.jobs,
            progress=not args.no_progress,
            scheduler=args.scheduler,
            started=getattr(args, "started", None),
        )
    except OSError as err:
        raise RobotError(f"cannot write the reproduction into {str(out)!r}: {err}") from err
    print(
        f"reproduction ({plan.name}) written to {out} in {summary['seconds']:.0f} s "
        f"({summary['ran']} runs now, the others recorded before)"
    )
    for e in summary["configs"]:
        acc, bal = e["accuracy_at"], e["balanced_accuracy_at"]

        def f(v: float | None) -> str:
            return " n/a" if v is None else f"{v:.2f}"

        print(
            f"  arena {e['arena']:>2} {e['actions']} {e['learner']:<13} "
            f"accuracy @300 {f(acc['300'])}  last {f(acc['last'])}   "
            f"balanced @300 {f(bal['300'])}  last {f(bal['last'])}"
        )
    for e in summary["censoring"]:
        c = e["collisions_per_100"]
        print(
            f"  censoring, arena {e['arena']} {e['actions']}: collisions per 100 actions "
            f"{c['censored']:.2f} censored, {c['uncensored']:.2f} uncensored"
        )
    print(f"  see {out / 'report.md'}")
    return 0


def _run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from robot.evaluation import accuracy_at, score_rows
    from robot.experiment import ACTION_SETS, DEFAULT_DELTA, DEFAULT_EPS, motion_routine
    from robot.logs import LogWriter

    if args.delta is None:
        args.delta = DEFAULT_DELTA
    if args.eps is None:
        args.eps = DEFAULT_EPS

    if args.robot:
        try:
            from robot.khepera import open_robot
        except ImportError as err:
            raise RobotError(f"the serial driver is not available: {err}") from err
        try:
            robot = open_robot(args.robot)
        except (OSError, ValueError) as err:  # SerialException; an unknown URL scheme
            raise RobotError(f"cannot open the robot at {args.robot!r}: {err}") from err
        where = args.robot
    else:
        from robot.experiment import make_robot

        robot = make_robot(args.arena, seed=args.seed)
        where = f"arena {args.arena} (simulated)"
    out = Path(args.out)
    place = "robot" if args.robot else args.arena
    log_path = out / f"run-{place}-{args.actions}-{args.seed}.csv"
    bar = tqdm(total=args.steps, unit="action", disable=not _show_progress(args))
    try:
        try:
            log = LogWriter(log_path)
        except OSError as err:
            raise RobotError(f"cannot write the log {str(log_path)!r}: {err}") from err
        with log:
            run = motion_routine(
                robot,
                actions=ACTION_SETS[args.actions],
                steps=args.steps,
                seed=args.seed,
                delta=args.delta,
                eps=args.eps,
                log=log,
                progress=bar.update,
            )
    finally:
        bar.close()
        robot.close()
    meta = {
        "arena": args.arena,
        "actions": args.actions,
        "steps": args.steps,
        "seed": args.seed,
        "delta": args.delta,
        "eps": args.eps,
        "robot": args.robot,
    }
    log_path.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"{len(run.rows)} actions on {where}: {run.stalls} stalls; log {log_path}")
    for learner in ("reversibility", "q"):
        scores = score_rows(run.rows, learner=learner)
        last = accuracy_at(scores, "last")
        bal = accuracy_at(scores, "last", balanced=True)
        shown = "n/a (fewer than 100 actions)" if last is None else f"{last:.2f} / {bal:.2f}"
        print(f"  {learner}: last window on forward actions, accuracy / balanced {shown}")
    return 0


def _plot(args: argparse.Namespace) -> int:
    from robot.evaluation import LEARNING_PHASES
    from robot.logs import read_log
    from robot.plots import log_figure

    rows = read_log(args.log)
    if not rows:
        raise RobotError(f"log {args.log!r} has no rows to plot")
    if not any(r.phase in LEARNING_PHASES for r in rows):
        phases = sorted({r.phase for r in rows})
        raise RobotError(
            f"log {args.log!r} holds no learning run (its phases: {', '.join(phases)}); "
            "plot draws the learners' predictions, which a censoring walk does not log"
        )
    out = _figure_path(args.out, args.log)
    try:
        log_figure(rows, out, title=os.path.basename(args.log))
    except OSError as err:
        raise RobotError(f"cannot write the figure {str(out)!r}: {err.strerror or err}") from err
    print(f"figure of {len(rows)} actions written to {out}")
    return 0


def _figure_path(out: str | None, log: str) -> Path:
    """Where ``plot`` writes: ``--out`` (``.png`` added when it has no suffix), or LOG.png."""
    if not out:
        return Path(log).with_suffix(".png")
    path = Path(out)
    if not path.suffix:
        return path.with_name(path.name + ".png")
    from matplotlib.figure import Figure

    kinds = Figure().canvas.get_supported_filetypes()
    if path.suffix[1:].lower() not in kinds:
        raise RobotError(
            f"cannot write a figure as {path.suffix!r}; known formats: {', '.join(sorted(kinds))}"
        )
    return path


def register(sub: Any) -> None:
    """Add ``reproduce``, ``run`` and ``plot`` to the ``reversibility`` subparsers.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="reversibility")
    >>> register(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["run", "--arena", "II", "--steps", "30"])
    >>> args.arena, args.actions, args.steps, args.seed
    ('II', '1d', 30, 0)
    """
    rep = sub.add_parser(
        "reproduce",
        help="the paper's four experiments in the simulator (the main job)",
        description="Run arenas I and II x 1D and 2D actions for both learners and several "
        "seeds, then the censoring comparison; write logs, figures, summary.json and "
        "report.md into --out. Each finished run is recorded in OUT/runs.jsonl; run the "
        "same command again after an interruption and it does only the missing runs.",
    )
    rep.add_argument("--out", default="reproduction", help="output folder (default: %(default)s)")
    rep.add_argument(
        "--quick",
        action="store_true",
        help="short runs, two seeds, about a minute (default: the full plan, five seeds)",
    )
    rep.add_argument(
        "--jobs",
        type=_positive_int,
        default=2,
        help="worker processes, or local-cluster workers; 1 runs in this process "
        "(default: %(default)s)",
    )
    rep.add_argument(
        "--seeds",
        type=_positive_int,
        default=None,
        help="seeds per configuration (default: 5, or 2 with --quick)",
    )
    rep.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on Dask: a scheduler address such as tcp://host:8786, or "
        "'local-cluster' to start one here (default: local processes)",
    )
    rep.add_argument(
        "--no-progress",
        action="store_true",
        help="say nothing while running (default: a bar on a terminal, otherwise a line "
        "per finished run)",
    )
    rep.set_defaults(func=_reproduce, on_interrupt=_resume_hint)

    run = sub.add_parser(
        "run",
        help="one run of the motion routine, simulated or on a robot",
        description="Run the paper's motion routine with both learners and log every action.",
    )
    run.add_argument(
        "--arena", default="I", help="simulator arena: I, II or box (default: %(default)s)"
    )
    run.add_argument(
        "--actions", choices=("1d", "2d"), default="1d", help="action set (default: %(default)s)"
    )
    run.add_argument(
        "--steps", type=_positive_int, default=600, help="actions to execute (default: %(default)s)"
    )
    run.add_argument("--seed", type=_seed, default=0, help="random seed (default: %(default)s)")
    run.add_argument(
        "--delta",
        type=_non_negative_float,
        default=None,
        help="the learners' δ (default: the calibrated 600)",
    )
    run.add_argument(
        "--eps",
        type=_non_negative_float,
        default=None,
        help="the learners' ε (default: the calibrated 60)",
    )
    run.add_argument(
        "--robot",
        metavar="URL",
        default=None,
        help="a serial port or pyserial URL (khepera-sim:// for the emulator) instead of "
        "the simulator (default: the simulator)",
    )
    run.add_argument(
        "--out",
        default="runs",
        help="folder for the log (default: %(default)s, a folder of the current directory)",
    )
    run.add_argument(
        "--no-progress", action="store_true", help="no progress bar (default: a bar on a terminal)"
    )
    run.set_defaults(func=_run)

    plot = sub.add_parser(
        "plot",
        help="figures from a saved log",
        description="Plot both learners' prediction rate per 100 actions from a run's CSV log.",
    )
    plot.add_argument("log", metavar="LOG", help="a CSV log written by run or reproduce")
    plot.add_argument(
        "--out",
        default=None,
        help="the figure to write; .png is added to a name without suffix (default: LOG with .png)",
    )
    plot.set_defaults(func=_plot)
