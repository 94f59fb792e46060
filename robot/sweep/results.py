"""``results.csv``: one row per finished run, appended as it arrives, read back for resuming.

Responsibility: the results file's format — writing a row, repairing a row
cut short by a kill, reading the rows back exactly as written.
"""

from __future__ import annotations

import csv
import io
import logging
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import IO, Any

from lts._files import Appender, write_file
from lts._validate import require_path
from robot.errors import SweepError
from robot.sweep.config import ID_COLUMNS, TAIL_COLUMNS, SweepConfig, canonical
from robot.sweep.runs import SweepRun

__all__ = ["read_results"]

logger = logging.getLogger("robot.sweep")


def cell(value: Any) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, bool) or value is None or not isinstance(value, (int, float)):
        return canonical(value)
    return repr(value)


def header(config: SweepConfig) -> list[str]:
    return [
        *ID_COLUMNS,
        *config.grid,
        *config.base,
        *config.metrics,
        *TAIL_COLUMNS,
    ]


def read_results(path: str | os.PathLike[str]) -> list[dict[str, str]]:
    """The rows of a sweep's ``results.csv``, as strings, in the order written.

    A run that was retried has several rows; the last one counts. A last row
    cut short by a kill is left out.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp, "results.csv")
    ...     _ = path.write_text("key,status\\nab,ok\\ncd,err")
    ...     read_results(path)
    [{'key': 'ab', 'status': 'ok'}]
    """
    records, _ = _records(Path(require_path(path, "results path")))
    if not records:
        return []
    header, *rows = records
    return [dict(zip(header, row, strict=False)) for row in rows]


def _records(path: Path) -> tuple[list[list[str]], bool]:
    """The complete CSV records of ``path``, and whether the file ends with one.

    Records are split by the csv module alone, on the ``\\n`` the writer ends
    them with: values holding ``\\r``, ``\\x0c``, ``\\x1e``, ``\\x85`` or
    ``\\u2028`` (line breaks to :meth:`str.splitlines`) stay inside their row.
    """
    if not path.exists():
        return [], True
    with path.open(newline="", encoding="utf-8") as f:
        text = f.read()
    records: list[list[str]] = []
    try:
        records.extend(csv.reader(io.StringIO(text, newline=""), strict=True))
    except csv.Error:  # cut inside a quoted value: that record is left out
        return records, False
    if text and not text.endswith("\n"):  # cut short: the last record is incomplete
        records.pop()
        return records, False
    return records, True


class _Writer:
    """Rows ended by ``\\n``; a row with a ``\\r`` in a value is written fully quoted.

    (The csv module quotes only the line terminator's characters, ``\\n``
    here, and a bare ``\\r`` would end the record when it is read back.)
    """

    def __init__(self, file: IO[str]) -> None:
        self._plain = csv.writer(file, lineterminator="\n")
        self._quoted = csv.writer(file, lineterminator="\n", quoting=csv.QUOTE_ALL)

    def writerow(self, row: Iterable[Any]) -> None:
        row = list(row)
        quoted = any("\r" in value for value in row if isinstance(value, str))
        (self._quoted if quoted else self._plain).writerow(row)


def latest_rows(rows: Iterable[Mapping[str, str]]) -> dict[str, Mapping[str, str]]:
    return {row["key"]: row for row in rows}


class ResultsFile:
    """``results.csv`` opened for appending: the header once, then one synced row per run.

    Only one sweep writes a file at a time (an exclusive lock on it). A last
    row cut short by a kill is dropped when the file is opened: the file is
    written again without it through a temporary file that replaces it
    (:func:`lts._files.write_file`), so no complete row is ever lost. Rows
    are appended whole or not at all (:class:`lts._files.Appender`).
    """

    def __init__(self, path: Path, header: list[str]) -> None:
        self.path = path
        self.header = header
        path.parent.mkdir(parents=True, exist_ok=True)
        self._log = Appender(path)
        try:
            self._lock()
            records, complete = _records(path)
            if not complete:
                # Written again while the old file is locked; then the new file is locked.
                logger.warning("%s: dropping an incomplete last row", path)
                write_file(path, _text(records))
                self._log.close()
                self._log = Appender(path)
                self._lock()
            if not records:
                self._log.append(_text([header]).encode("utf-8"))
            elif records[0] != header:
                raise SweepError(
                    f"{path} has the columns {records[0]}, but this sweep writes {header}; "
                    "use another output folder for a sweep with other parameters or metrics"
                )
        except BaseException:
            self._log.close()
            raise

    def _lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no guard against two writers
            return
        assert self._log.fd is not None
        try:
            fcntl.flock(self._log.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            raise SweepError(f"another sweep is writing to {self.path}") from err

    def write(self, run: SweepRun, record: Mapping[str, Any]) -> None:
        values: dict[str, Any] = {"key": run.key, "status": record["status"], "seed": run.seed}
        values.update({k: cell(v) for k, v in run.point})
        values.update({k: cell(run.params[k]) for k in self.header if k in run.params})
        values.update({k: repr(v) for k, v in record.get("metrics", {}).items()})
        values["elapsed_s"] = repr(record.get("elapsed_s", 0.0))
        values["error"] = record.get("error", "")
        row = [values.get(column, "") for column in self.header]
        self._log.append(_text([row]).encode("utf-8"))

    def close(self) -> None:
        self._log.close()

    def __enter__(self) -> ResultsFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _text(rows: Iterable[Iterable[Any]]) -> str:
    """Rows as the results file holds them (see :class:`_Writer`)."""
    buffer = io.StringIO(newline="")
    writer = _Writer(buffer)
    for row in rows:
        writer.writerow(row)
    return buffer.getvalue()
