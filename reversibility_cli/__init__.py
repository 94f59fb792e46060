"""The ``reversibility`` command line: the one package above the four others (SPEC §4).

Responsibility: put the subcommands together and handle every failure in one
place. The whole command line lives here, one module per subcommand —
:mod:`~reversibility_cli.check`, :mod:`~reversibility_cli.reproduce`,
:mod:`~reversibility_cli.run`, :mod:`~reversibility_cli.plot`,
:mod:`~reversibility_cli.sweep`, :mod:`~reversibility_cli.emulator` — with
their argument types and shared options in :mod:`~reversibility_cli.options`;
no package below holds argparse (a test holds it). Each subcommand module
asks its package's public API. The formal subcommand (``check``) imports nothing of
:mod:`robot`: the robot's subcommands are registered only when another
subcommand is asked for (:data:`FORMAL_COMMANDS`).

Exit codes (:func:`main`):

* ``0`` — success;
* ``1`` — an error in the input or the run: one line on stderr,
  ``reversibility COMMAND: error: …``, never a traceback (every
  :class:`~lts.errors.ReversibilityError`, an unreadable or unwritable path, a
  broken serial line, an input too large for memory);
* ``2`` — bad arguments (argparse's usage message);
* ``3`` — ``check --fail-on-irreversible`` found an irreversible pair
  (:data:`EXIT_IRREVERSIBLE`, :mod:`reversibility_cli.check`'s);
* ``130`` — interrupted (``Ctrl-C``): one line; the runs finished so far are
  kept, and the same command run again resumes.

The list is in ``reversibility --help``'s epilog and on the installation page.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from collections.abc import Sequence
from typing import Any

from reversibility_cli import check
from reversibility_cli.check import EXIT_IRREVERSIBLE


def _process_start() -> float:
    """When this process started, as a :func:`time.monotonic` reading.

    On Linux from the kernel's record of the start (``/proc/self/stat``, in
    clock ticks since boot), so that interpreter start-up and imports count,
    as they do for ``/usr/bin/time``; elsewhere, now.
    """
    now = time.monotonic()
    try:
        import os
        from pathlib import Path

        stat = Path("/proc/self/stat").read_text()
        ticks = int(stat[stat.rindex(")") + 2 :].split()[19])
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - age if 0 <= age < 3600 else now


#: When the command started, on the monotonic clock: the reproduction measures
#: its wall time from here, as ``/usr/bin/time`` does from the start.
STARTED = _process_start()

__all__ = [
    "EXIT_ERROR",
    "EXIT_INTERRUPTED",
    "EXIT_IRREVERSIBLE",
    "EXIT_OK",
    "EXIT_USAGE",
    "FORMAL_COMMANDS",
    "build_parser",
    "main",
]

#: Exit codes: success, an error in the input or the run, bad arguments
#: (argparse's), interrupted (128 + SIGINT, as a shell reports it).
EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
#: Subcommands that are formal: they are parsed without importing :mod:`robot`.
FORMAL_COMMANDS = ("check",)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("reversibility-models")
    except PackageNotFoundError:  # pragma: no cover - run from a source tree
        return "unknown"


def build_parser(*, with_robot: bool = True) -> argparse.ArgumentParser:
    """The argument parser of the ``reversibility`` command.

    With ``with_robot=False`` only the formal subcommands are registered, so
    that nothing of :mod:`robot` (pyserial, pymunk) is imported.

    Examples
    --------
    >>> parser = build_parser(with_robot=False)
    >>> parser.parse_args(["check", "--example", "door"]).example
    ['door']
    """
    from lts.errors import LtsTypeError

    if not isinstance(with_robot, bool):
        raise LtsTypeError(f"with_robot must be a bool, got {with_robot!r}")

    parser = argparse.ArgumentParser(
        prog="reversibility",
        description="Which actions can be undone, and how: reversibility models.",
        epilog=f"Exit codes: {EXIT_OK} success, {EXIT_ERROR} error, {EXIT_USAGE} bad arguments, "
        f"{EXIT_IRREVERSIBLE} check --fail-on-irreversible found an irreversible pair, "
        f"{EXIT_INTERRUPTED} interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    check.register(sub)
    if with_robot:
        from reversibility_cli import emulator, plot, reproduce, run, sweep

        sweep.register(sub)
        reproduce.register(sub)
        run.register(sub)
        plot.register(sub)
        emulator.register(sub)
    return parser


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            found: argparse.ArgumentParser | None = action.choices.get(command)
            return found
    return None


def _with_flags(message: str, parser: argparse.ArgumentParser | None) -> str:
    """The message with each Python parameter (``max_length``) named by its flag."""
    if parser is None:
        return message
    for action in parser._actions:
        flags = [s for s in action.option_strings if s.startswith("--")]
        if flags and "_" in action.dest and flags[0] != f"--{action.dest}":
            message = re.sub(rf"\b{re.escape(action.dest)}\b", flags[0], message)
    return message


def _fail(command: str, message: str) -> int:
    print(f"reversibility {command}: error: {message}", file=sys.stderr)
    return EXIT_ERROR


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (see the module's description).

    Examples
    --------
    >>> main(["check", "--example", "door"])
    example door: 3 states, 3 transitions, 3 enabled pairs; 2 reversible, 1 irreversible \
(strong pairs, strong holding, reverses=actions)
      irreversible: state 'closed', action 'break'
        why: 'break' at 'closed' is not undone by one action; no weaker definition undoes it \
(tried --reverses sequences, strategies and --hold weak)
    0
    """
    from lts.errors import LtsTypeError, ReversibilityError

    if argv is not None and (
        isinstance(argv, str | bytes)
        or not isinstance(argv, Sequence)
        or not all(isinstance(a, str) for a in argv)
    ):
        raise LtsTypeError(f"argv must be a sequence of str (or None), got {argv!r}")
    argv = list(sys.argv[1:] if argv is None else argv)
    # A formal subcommand never loads the robot package (SPEC §3).
    parser = build_parser(with_robot=not (argv and argv[0] in FORMAL_COMMANDS))
    args = parser.parse_args(argv)
    command = args.command
    args.started = STARTED
    try:
        code: int = args.func(args)
    except KeyboardInterrupt:
        hint: Any = getattr(args, "on_interrupt", None)
        more = f"; {hint(args)}" if callable(hint) else ""
        print(f"\nreversibility {command}: interrupted{more}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except ReversibilityError as err:
        return _fail(command, _with_flags(str(err), _subparser(parser, command)))
    except MemoryError:
        return _fail(command, "out of memory: the input is too large")
    except OSError as err:  # an unreadable or unwritable path, a serial line that broke
        where = f" ({err.filename})" if getattr(err, "filename", None) else ""
        return _fail(command, f"{err.strerror or err}{where}")
    return code
