"""``reversibility reproduce``: the paper's four experiments in the simulator (the main job).

Responsibility: the subcommand's arguments and its printed summary; the work
is :func:`robot.reproduce.reproduce`'s. Errors are raised as
:class:`~robot.errors.RobotError` and reported, with the exit codes, by
:mod:`reversibility_cli` in one place.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
from typing import Any

from reversibility_cli.options import add_command, add_no_progress, positive_int, resume_hint

__all__ = ["register"]


def _reproduce(args: argparse.Namespace) -> int:
    from robot import reproduce as job
    from robot.errors import RobotError

    plan = job.QUICK if args.quick else job.FULL
    if args.seeds is not None:
        plan = replace(plan, seeds=args.seeds)
    out = Path(args.out)
    try:
        summary = job.reproduce(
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
        print(
            f"  arena {e['arena']:>2} {e['actions']} {e['learner']:<13} "
            f"accuracy @300 {_score(acc['300'])}  last {_score(acc['last'])}   "
            f"balanced @300 {_score(bal['300'])}  last {_score(bal['last'])}"
        )
    for e in summary["censoring"]:
        c = e["collisions_per_100"]
        print(
            f"  censoring, arena {e['arena']} {e['actions']}: collisions per 100 actions "
            f"{c['censored']:.2f} censored, {c['uncensored']:.2f} uncensored"
        )
    print(f"  see {out / 'report.md'}")
    return 0


def _score(v: float | None) -> str:
    return " n/a" if v is None else f"{v:.2f}"


def register(sub: Any) -> None:
    """Add ``reproduce`` to the ``reversibility`` command's subparsers.

    Parameters
    ----------
    sub : argparse subparsers
        What :meth:`argparse.ArgumentParser.add_subparsers` returned.

    Raises
    ------
    lts.errors.LtsTypeError
        If ``sub`` is not the subparsers of an argparse parser.

    Examples
    --------
    >>> parser = argparse.ArgumentParser(prog="reversibility")
    >>> register(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["reproduce", "--quick", "--jobs", "1"])
    >>> args.quick, args.jobs, args.out, args.seeds
    (True, 1, 'reproduction', None)
    """
    rep = add_command(
        sub,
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
        type=positive_int,
        default=2,
        help="worker processes, or local-cluster workers; 1 runs in this process "
        "(default: %(default)s)",
    )
    rep.add_argument(
        "--seeds",
        type=positive_int,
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
    add_no_progress(rep)
    rep.set_defaults(func=_reproduce, on_interrupt=resume_hint)
