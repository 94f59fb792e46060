"""``reversibility emulator``: serve the emulated Khepera II on a pseudo-terminal until stopped.

It prints the device path of a new pseudo-terminal and answers the robot's
serial protocol there, backed by the simulator
(:func:`robot.emulator.serve_pty`), so another process can drive it as it
would drive the robot: ``reversibility run --robot /dev/pts/5``. The
simulation follows the wall clock, as the robot would (``--polls``: one time
step per status poll, for a driver opened with ``timing="polls"``). It stops
on Ctrl-C, on SIGTERM, or after ``--seconds``.

Responsibility: the subcommand's arguments and the serving loop; the
firmware, the terminal and the simulator are :mod:`robot`'s.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import signal
import threading
from typing import Any

from reversibility_cli.options import (
    add_command,
    non_negative_float,
    positive_int,
    probability,
    seed,
)
from robot.protocol import BAUDRATE

__all__ = ["register"]


def _serve(args: argparse.Namespace) -> int:
    from robot.emulator import Faults, serve_pty
    from robot.experiment import experiment_arena
    from robot.sim import KheperaSim

    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO)
    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.set())
    try:
        faults = Faults(garble=args.garble, drop=args.drop)
        sim = KheperaSim(experiment_arena(args.arena), seed=args.seed)
        with serve_pty(
            sim,
            faults=faults,
            seed=args.seed,
            baudrate=args.baud,
            wire_delay=args.wire_delay,
            realtime=not args.polls,
        ) as path:
            if not args.quiet:
                print(path, flush=True)
            with contextlib.suppress(KeyboardInterrupt):  # Ctrl-C: a normal way to stop
                stop.wait(args.seconds)
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 0


def register(sub: Any) -> None:
    """Add ``emulator`` to the ``reversibility`` command's subparsers.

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
    >>> args = parser.parse_args(["emulator", "--arena", "II", "--polls"])
    >>> args.arena, args.polls, args.baud, args.seconds
    ('II', True, 9600, None)
    """
    parser = add_command(
        sub,
        "emulator",
        help="serve the emulated Khepera II on a pseudo-terminal",
        description="Serve the emulated Khepera II firmware on a pseudo-terminal, backed by "
        "the simulator; print the terminal's path, then answer the serial protocol there "
        "until Ctrl-C, SIGTERM or --seconds.",
    )
    parser.add_argument(
        "--arena",
        default="I",
        help="the experiment's arena, as reversibility run --arena builds it "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--seed", type=seed, default=0, help="simulator and fault seed (default: %(default)s)"
    )
    parser.add_argument(
        "--baud",
        type=positive_int,
        default=BAUDRATE,
        help="the robot's baud rate (default: %(default)s)",
    )
    parser.add_argument(
        "--wire-delay",
        action="store_true",
        help="hold replies back by their line time (default: off)",
    )
    parser.add_argument(
        "--garble",
        type=probability,
        default=0.0,
        help="probability per byte of a garbled byte (default: %(default)s)",
    )
    parser.add_argument(
        "--drop",
        type=probability,
        default=0.0,
        help="probability per byte of a dropped byte (default: %(default)s)",
    )
    parser.add_argument(
        "--polls",
        action="store_true",
        help="advance the simulation by one time step per status poll (for a driver opened "
        "with timing='polls'), not with the wall clock (default: the wall clock)",
    )
    parser.add_argument(
        "--seconds",
        type=non_negative_float,
        default=None,
        help="stop after this long (default: until stopped)",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing (default: off)")
    parser.set_defaults(func=_serve)
