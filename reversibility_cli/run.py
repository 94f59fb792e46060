"""``reversibility run``: one run of the motion routine, simulated or on a robot.

Responsibility: the subcommand's arguments, the log it writes beside the run
(``run-<place>-<actions>-<seed>.csv`` and its ``.json``) and its printed
report; the routine is :func:`robot.routine.motion_routine`. Errors are
raised as :class:`~robot.errors.RobotError` and reported by
:mod:`reversibility_cli`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from reversibility_cli.options import (
    add_command,
    add_no_progress,
    non_negative_float,
    positive_int,
    seed,
    show_progress,
)

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from robot.errors import RobotError
    from robot.evaluation import accuracy_at, score_rows
    from robot.logs import LogWriter
    from robot.routine import ACTION_SETS, DEFAULT_DELTA, DEFAULT_EPS, motion_routine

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
    bar = tqdm(total=args.steps, unit="action", disable=not show_progress(args))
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


def register(sub: Any) -> None:
    """Add ``run`` to the ``reversibility`` command's subparsers.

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
    >>> args = parser.parse_args(["run", "--arena", "II", "--steps", "30"])
    >>> args.arena, args.actions, args.steps, args.seed
    ('II', '1d', 30, 0)
    """
    run = add_command(
        sub,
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
        "--steps", type=positive_int, default=600, help="actions to execute (default: %(default)s)"
    )
    run.add_argument("--seed", type=seed, default=0, help="random seed (default: %(default)s)")
    run.add_argument(
        "--delta",
        type=non_negative_float,
        default=None,
        help="the learners' δ (default: the calibrated 600)",
    )
    run.add_argument(
        "--eps",
        type=non_negative_float,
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
    add_no_progress(run, runs=False)
    run.set_defaults(func=_run)
