"""Serve the emulated Khepera II on a pseudo-terminal until interrupted.

``python -m robot.emulator --arena II`` prints the device path of a new
pseudo-terminal and answers the robot's serial protocol there, backed by the
simulator, so another process can drive it as it would drive the robot:
``reversibility run --robot /dev/pts/5``. The simulation follows the wall
clock, as the robot would (``--polls``: one time step per status poll, for a
driver opened with ``timing="polls"``). It stops on Ctrl-C, on SIGTERM,
or after ``--seconds``.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import signal
import sys
import threading
from collections.abc import Sequence

from robot.emulator.firmware import Faults
from robot.emulator.terminal import serve_pty
from robot.khepera import protocol as kp

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the command line and serve; returns the exit status.

    (pytest does not collect doctests from ``__main__`` modules; the test
    suite runs this one as a separate process instead.)
    """
    parser = argparse.ArgumentParser(
        prog="python -m robot.emulator",
        description="Serve the emulated Khepera II firmware on a pseudo-terminal.",
    )
    parser.add_argument(
        "--arena",
        default="I",
        help="the experiment's arena, as reversibility run --arena builds it (default I)",
    )
    parser.add_argument("--seed", type=int, default=0, help="simulator and fault seed")
    parser.add_argument("--baud", type=int, default=kp.BAUDRATE, help="the robot's baud rate")
    parser.add_argument(
        "--wire-delay", action="store_true", help="hold replies back by their line time"
    )
    parser.add_argument("--garble", type=float, default=0.0, help="probability per byte")
    parser.add_argument("--drop", type=float, default=0.0, help="probability per byte")
    parser.add_argument(
        "--polls",
        action="store_true",
        help="advance the simulation by one time step per status poll (for a driver opened "
        "with timing='polls'), not with the wall clock",
    )
    parser.add_argument("--seconds", type=float, default=None, help="stop after this long")
    parser.add_argument("--quiet", action="store_true", help="print nothing")
    args = parser.parse_args(argv)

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


if __name__ == "__main__":
    sys.exit(main())
