"""``reversibility plot``: figures from a saved log.

Responsibility: the subcommand's arguments, where the figure goes, and its
printed line; the figure is :func:`robot.plots.log_figure`'s. Errors are
raised as :class:`~robot.errors.RobotError` and reported by
:mod:`reversibility_cli`.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from reversibility_cli.options import add_command

__all__ = ["register"]


def _plot(args: argparse.Namespace) -> int:
    from robot.errors import RobotError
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
    from robot.errors import RobotError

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
    """Add ``plot`` to the ``reversibility`` command's subparsers.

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
    >>> args = parser.parse_args(["plot", "run.csv"])
    >>> args.log, args.out
    ('run.csv', None)
    """
    plot = add_command(
        sub,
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
