"""``reversibility sweep``: a grid of parameters × seeds, on local processes or on Dask.

Responsibility: the subcommand's arguments and its printed report; the work
is :func:`robot.sweep.run_sweep`'s.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from reversibility_cli.options import add_command, add_no_progress, count, resume_hint
from robot.engine import INSTALL_HINT, LOCAL_CLUSTER, SYNCHRONOUS

__all__ = ["register"]


def _format(x: float) -> str:
    return "nan" if math.isnan(x) else f"{x:.4g}"


def _sweep(args: argparse.Namespace) -> int:
    from robot.sweep import load_config, run_sweep
    from robot.sweep.results import cell

    # A relative [sweep] out is a folder of the current directory, never of the
    # config's folder (which may be the source tree's docs/examples).
    here = Path.cwd()
    config = load_config(args.config, root=here)
    if args.out is None and config.out is None:
        args.out = str(here / f"sweep-{Path(args.config).stem}")
    result = run_sweep(
        config,
        out=args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        retry_failed=args.retry_failed,
        plot=not args.no_plot,
        progress=not args.no_progress,
    )
    print(
        f"sweep: {result.total} runs; {result.skipped} recorded before, "
        f"{result.ran} ran now, {result.failed} failed"
    )
    for row in result.rows[: args.show]:
        point = ", ".join(f"{k}={cell(v)}" for k, v in row.point) or "(no grid)"
        print(
            f"  {point}: {row.metric} = {_format(row.mean)} "
            f"[{_format(row.ci_low)}, {_format(row.ci_high)}] (n={row.n})"
        )
    if len(result.rows) > args.show:
        print(f"  ... {len(result.rows) - args.show} more lines in {result.summary}")
    print(f"results: {result.results}")
    print(f"summary: {result.summary}")
    if result.plot is not None:
        print(f"plot: {result.plot}")
    if result.failed:
        print(
            f"reversibility sweep: {result.failed} runs failed; their errors are in the "
            f"'error' column of {result.results}; --retry-failed runs them again",
            file=sys.stderr,
        )
        return 1
    return 0


def register(sub: Any) -> None:
    """Add ``sweep`` to the ``reversibility`` command's subparsers.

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
    >>> args = parser.parse_args(["sweep", "s.toml", "--scheduler", "local-cluster"])
    >>> args.config, args.scheduler, args.workers
    ('s.toml', 'local-cluster', None)
    """
    parser = add_command(
        sub,
        "sweep",
        help="run a grid of parameters × seeds, on local processes or on Dask",
        description="Run every combination of a TOML file's [grid] with its seeds; "
        "append one row per run to OUT/results.csv as it arrives (a rerun skips "
        "what is recorded), then write OUT/summary.csv (mean and 95% CI per grid "
        "point and metric) and OUT/sensitivity.png.",
    )
    parser.add_argument("config", metavar="CONFIG", help="the sweep, a TOML file")
    parser.add_argument(
        "--out",
        default=None,
        help="output folder (default: the config's [sweep] out, taken from the current "
        "directory, or sweep-CONFIG there when it names none; never the config's own folder)",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on a Dask cluster: a scheduler address such as tcp://host:8786, or "
        f"'{LOCAL_CLUSTER}' to start one on this machine (needs the cluster extra: "
        f"{INSTALL_HINT}, in a clone); "
        f"'{SYNCHRONOUS}' runs in this process; default: local processes",
    )
    parser.add_argument(
        "--workers",
        type=count(1),
        default=None,
        help="runs at a time (default: the config's workers, else the CPUs)",
    )
    parser.add_argument(
        "--retry-failed",
        action="store_true",
        help="run again the runs recorded as failed (default: keep their errors)",
    )
    parser.add_argument(
        "--no-plot", action="store_true", help="skip sensitivity.png (default: draw it)"
    )
    parser.add_argument(
        "--show",
        type=count(0),
        default=20,
        help="summary lines to print, 0 for none (default: %(default)s)",
    )
    add_no_progress(parser)
    parser.set_defaults(func=_sweep, on_interrupt=resume_hint)
