"""Incremental experiment logs: one CSV row per executed action (SPEC §7).

A run writes its log as it goes: every row is encoded whole and handed to the
operating system in one ``write`` call on an unbuffered file, so a run killed
at any moment (even by ``SIGKILL``) leaves a log of complete rows, the last
finished action included. The format is plain CSV with a header, which every
analysis tool reads; :func:`read_log` reads it back and refuses an incomplete
or malformed row, naming its line.

Columns: ``step`` (0-based action number), ``phase`` (``forward``,
``reverse``, ``random``, and ``censored``/``uncensored`` in the censoring
phases), ``action`` as ``m1``/``m2``, the state before (``s_w1 … s_d8``) and
after (``t_w1 … t_d8``), ``stall``, ``contact``, the two learners'
predictions (``pred_rev``, ``pred_q``: 1 = collision/irreversible predicted,
0 = none) and whether each was a random guess (``rand_rev``, ``rand_q``), and
``suppressed`` (actions the censoring suppressed before this one).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lts._validate import require_path
from lts.errors import LtsTypeError
from robot.errors import RobotError

__all__ = [
    "COLUMNS",
    "LogError",
    "LogRow",
    "LogWriter",
    "read_log",
]

#: Length of a robot state: two wheel counters and eight proximity values (SPEC §5.1).
STATE_LEN = 10
_STATE_NAMES = ("w1", "w2", *(f"d{i}" for i in range(1, 9)))
COLUMNS: tuple[str, ...] = (
    "step",
    "phase",
    "m1",
    "m2",
    *(f"s_{n}" for n in _STATE_NAMES),
    *(f"t_{n}" for n in _STATE_NAMES),
    "stall",
    "contact",
    "pred_rev",
    "pred_q",
    "rand_rev",
    "rand_q",
    "suppressed",
)
PHASES = ("forward", "reverse", "random", "censored", "uncensored")


class LogError(RobotError, ValueError):
    """A log that cannot be read: missing, incomplete or malformed rows.

    Examples
    --------
    >>> str(LogError("run.csv, line 3: expected 33 fields, got 7"))
    'run.csv, line 3: expected 33 fields, got 7'
    """


@dataclass(frozen=True)
class LogRow:
    """One executed action.

    ``pred_rev`` and ``pred_q`` are ``None`` when the learner made no
    prediction (a log written without that learner).

    Examples
    --------
    >>> row = LogRow(0, "forward", (100, 100), (0,) * 10, (100, 100, *(0,) * 8), False)
    >>> row.stall, row.phase
    (False, 'forward')
    """

    step: int
    phase: str
    action: tuple[int, int]
    before: tuple[int, ...]
    after: tuple[int, ...]
    stall: bool
    contact: bool = False
    pred_rev: bool | None = None
    pred_q: bool | None = None
    rand_rev: bool = False
    rand_q: bool = False
    suppressed: int = 0

    def fields(self) -> list[str]:
        """The row's CSV fields, in :data:`COLUMNS` order."""

        def flag(v: bool | None) -> str:
            return "" if v is None else str(int(v))

        return [
            str(self.step),
            self.phase,
            str(self.action[0]),
            str(self.action[1]),
            *(str(int(x)) for x in self.before),
            *(str(int(x)) for x in self.after),
            flag(self.stall),
            flag(self.contact),
            flag(self.pred_rev),
            flag(self.pred_q),
            flag(self.rand_rev),
            flag(self.rand_q),
            str(self.suppressed),
        ]


def _line(fields: list[str]) -> bytes:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(fields)
    return buf.getvalue().encode()


class LogWriter:
    """Write a log row by row, each row reaching the file before :meth:`write` returns.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file; created (with its folder) or truncated.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> with LogWriter(path) as log:
    ...     log.write(LogRow(0, "forward", (100, 100), (0,) * 10, (100, 100, *(5,) * 8), False))
    >>> [r.after[:3] for r in read_log(path)]
    [(100, 100, 5)]
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(require_path(path, "log path"))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # Unbuffered: one os-level write per row, so no row is ever half in a buffer.
        self._file: Any = open(self.path, "wb", buffering=0)  # noqa: SIM115 - closed in close()
        self._file.write(_line(list(COLUMNS)))
        self.rows = 0

    def write(self, row: LogRow) -> None:
        """Append one row and hand it to the operating system."""
        if not isinstance(row, LogRow):
            raise LtsTypeError(f"write takes a LogRow, got {type(row).__name__}")
        if len(row.before) != STATE_LEN or len(row.after) != STATE_LEN:
            raise LogError(
                f"row {row.step}: states must have {STATE_LEN} values, got "
                f"{len(row.before)} and {len(row.after)}"
            )
        self._file.write(_line(row.fields()))
        self.rows += 1

    def close(self) -> None:
        """Close the file."""
        if not self._file.closed:
            self._file.close()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _flag(value: str, column: str, where: str) -> bool | None:
    if value == "":
        return None
    if value not in ("0", "1"):
        raise LogError(f"{where}: column {column!r} must be 0 or 1, got {value!r}")
    return value == "1"


def _parse(fields: list[str], where: str) -> LogRow:
    if len(fields) != len(COLUMNS):
        raise LogError(f"{where}: expected {len(COLUMNS)} fields, got {len(fields)}")
    rec = dict(zip(COLUMNS, fields, strict=True))
    try:
        ints = {
            k: int(v)
            for k, v in rec.items()
            if k not in ("phase", "stall", "contact", "pred_rev", "pred_q", "rand_rev", "rand_q")
        }
    except ValueError as err:
        raise LogError(f"{where}: a numeric column holds a non-integer ({err})") from err
    if rec["phase"] not in PHASES:
        raise LogError(f"{where}: phase must be one of {PHASES}, got {rec['phase']!r}")
    stall = _flag(rec["stall"], "stall", where)
    if stall is None:
        raise LogError(f"{where}: column 'stall' is empty")
    return LogRow(
        step=ints["step"],
        phase=rec["phase"],
        action=(ints["m1"], ints["m2"]),
        before=tuple(ints[f"s_{n}"] for n in _STATE_NAMES),
        after=tuple(ints[f"t_{n}"] for n in _STATE_NAMES),
        stall=stall,
        contact=bool(_flag(rec["contact"], "contact", where)),
        pred_rev=_flag(rec["pred_rev"], "pred_rev", where),
        pred_q=_flag(rec["pred_q"], "pred_q", where),
        rand_rev=bool(_flag(rec["rand_rev"], "rand_rev", where)),
        rand_q=bool(_flag(rec["rand_q"], "rand_q", where)),
        suppressed=ints["suppressed"],
    )


def iter_log(path: str | os.PathLike[str]) -> Iterator[LogRow]:
    """The rows of a log, one at a time; see :func:`read_log`."""
    p = Path(require_path(path, "log path"))
    try:
        data = p.read_bytes()
    except OSError as err:
        raise LogError(f"cannot read log {str(p)!r}: {err.strerror or err}") from err
    try:
        text = data.decode()
    except UnicodeDecodeError as err:
        raise LogError(f"log {str(p)!r} is not UTF-8 text ({err})") from err
    if text and not text.endswith("\n"):
        last = text.count("\n") + 1
        raise LogError(f"{p}, line {last}: incomplete last row (no line end)")
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None or tuple(header) != COLUMNS:
        raise LogError(
            f"{p}: not an experiment log; expected the header {','.join(COLUMNS[:4])},... "
            f"got {','.join(header or [])[:60]!r}"
        )
    for number, fields in enumerate(reader, start=2):
        yield _parse(fields, f"{p}, line {number}")


def read_log(path: str | os.PathLike[str]) -> list[LogRow]:
    """Read a log written by :class:`LogWriter`.

    Raises
    ------
    LogError
        If the file cannot be read, is not a log, or holds an incomplete or
        malformed row (the message names the line).
    """
    return list(iter_log(path))
