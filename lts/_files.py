"""Files written whole or not at all, and logs appended a whole line at a time.

A file that the program writes again (a summary, a figure, a saved world)
must never be seen half written, and must never be lost because the new
version could not be written: a kill or a full disk in the middle of the
write leaves the old file as it was. So it is written to a temporary file
in the same folder, flushed, handed to the disk (``fsync``) and renamed over
the old one (:func:`os.replace`, atomic on POSIX and Windows), and the
folder is synced so that the rename itself survives a crash:
:func:`replacing`, :func:`write_file`, :func:`save_figure`.

A log that grows by one record at a time (``runs.jsonl``, ``results.csv``)
is appended to instead (:class:`Appender`): a record is written with as
many ``write`` calls as it takes and synced; when a write fails (the disk is
full) the file is cut back to where the record began, so the file holds only
whole records whatever happens short of a kill, and a kill leaves at most a
last record without its line end, which the readers drop.

The module is private to the library, its names are not: every package
writes its files through it.

Examples
--------
>>> import os, tempfile
>>> from lts._files import replacing, write_file
>>> folder = tempfile.mkdtemp()
>>> path = os.path.join(folder, "summary.txt")
>>> write_file(path, "old\\n")
>>> try:
...     with replacing(path) as f:
...         _ = f.write("half of the new ")
...         raise OSError(28, "No space left on device")
... except OSError as err:
...     print(err.strerror)
No space left on device
>>> open(path).read(), sorted(os.listdir(folder))
('old\\n', ['summary.txt'])
"""

from __future__ import annotations

import contextlib
import errno
import os
from collections.abc import Iterator
from typing import IO, Any

from lts._validate import require_path
from lts.errors import LtsError, LtsTypeError

__all__ = [
    "FILE_MODE",
    "TEMPORARY_SUFFIX",
    "Appender",
    "replacing",
    "save_figure",
    "sync_folder",
    "write_file",
]

#: What a file being replaced is called while it is written: its name and this.
#: One name per file, so that what a kill leaves behind is overwritten (and
#: renamed away) by the next successful write instead of piling up.
TEMPORARY_SUFFIX = ".tmp"
#: The permissions a new file is created with, less the umask: those of open().
FILE_MODE = 0o666


def sync_folder(folder: str | os.PathLike[str]) -> None:
    """Hand a folder's entries (a rename, a new file) to the disk.

    Where a folder cannot be opened for it (Windows), the rename is already
    durable when it returns, and nothing is done.

    Examples
    --------
    >>> import tempfile
    >>> sync_folder(tempfile.mkdtemp())
    """
    path = os.fspath(require_path(folder, "folder"))
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except (PermissionError, IsADirectoryError):  # Windows: folders cannot be opened
        return
    try:
        with contextlib.suppress(OSError):  # EINVAL: a file system that syncs folders itself
            os.fsync(fd)
    finally:
        os.close(fd)


def _folder_of(path: str) -> str:
    return os.path.dirname(os.path.abspath(path))


@contextlib.contextmanager
def replacing(
    path: str | os.PathLike[str],
    mode: str = "w",
    *,
    encoding: str | None = "utf-8",
    newline: str | None = None,
) -> Iterator[IO[Any]]:
    """Write ``path`` whole or not at all: yield a file that replaces it when the block ends.

    The file yielded is ``path`` + :data:`TEMPORARY_SUFFIX` in the same
    folder. When the block ends normally it is flushed, synced, renamed over
    ``path`` and the folder synced; when it raises (or the write fails) the
    temporary file is removed and ``path`` is as it was.

    Parameters
    ----------
    path : path
        The file to write; its folder must exist.
    mode : {"w", "wb"}
        Text or bytes.
    encoding, newline : str or None
        As for :func:`open`, in text mode (``encoding`` is ignored for bytes).

    Yields
    ------
    file object

    Raises
    ------
    LtsTypeError
        ``path`` is not a path.
    LtsError
        ``mode`` is neither ``"w"`` nor ``"wb"`` (also a :class:`ValueError`).
    OSError
        The file cannot be written; ``path`` is unchanged.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "a.txt")
    >>> with replacing(path) as f:
    ...     _ = f.write("one\\n")
    >>> open(path).read()
    'one\\n'
    """
    target = os.fspath(require_path(path, "path"))
    if mode not in ("w", "wb"):
        raise LtsError(f"mode must be 'w' or 'wb', got {mode!r}")
    temporary = target + TEMPORARY_SUFFIX
    # Not tempfile.mkstemp: its files are private (0600), and the file that
    # replaces the old one keeps the permissions of a file made by open().
    flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_BINARY", 0)
    fd = os.open(temporary, flags, FILE_MODE)
    try:
        if mode == "wb":
            file: IO[Any] = os.fdopen(fd, "wb")
        else:
            file = os.fdopen(fd, "w", encoding=encoding, newline=newline)
    except BaseException:
        os.close(fd)
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise
    try:
        with file:
            yield file
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise
    sync_folder(_folder_of(target))


def write_file(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` whole or not at all.

    See :func:`replacing`.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "b.bin")
    >>> write_file(path, b"\\x00\\x01")
    >>> open(path, "rb").read()
    b'\\x00\\x01'
    """
    if not isinstance(data, str | bytes):
        raise LtsTypeError(f"data must be str or bytes, got {type(data).__name__}")
    with replacing(path, "wb" if isinstance(data, bytes) else "w", newline="") as f:
        f.write(data)


def save_figure(figure: Any, path: str | os.PathLike[str], **options: Any) -> None:
    """``figure.savefig`` into ``path`` whole or not at all (see :func:`replacing`).

    The format is the one the file's suffix names (``.png``, ``.pdf``, ...),
    as when matplotlib is given the path itself; ``options`` go to
    ``savefig``.

    Examples
    --------
    >>> import os, tempfile
    >>> from matplotlib.figure import Figure
    >>> path = os.path.join(tempfile.mkdtemp(), "f.png")
    >>> save_figure(Figure(figsize=(1, 1)), path, dpi=10)
    >>> open(path, "rb").read()[:4]
    b'\\x89PNG'
    """
    if not callable(getattr(figure, "savefig", None)):
        raise LtsTypeError(f"figure must have a savefig method, got {type(figure).__name__}")
    target = os.fspath(require_path(path, "path"))
    options.setdefault("format", os.path.splitext(target)[1][1:].lower() or None)
    with replacing(target, "wb") as f:
        figure.savefig(f, **options)


class Appender:
    """A file grown by whole records: each :meth:`append` is written in full and synced.

    Opened for appending (created if missing). A write that fails cuts the
    file back to the length it had before the record, then raises, so a
    record is in the file whole or not at all unless the process is killed
    in the middle of writing it (then the record lacks its line end, which
    readers of the file drop).

    Parameters
    ----------
    path : path
        The file; its folder must exist.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "log.jsonl")
    >>> with Appender(path) as log:
    ...     log.append(b'{"n": 1}\\n')
    ...     log.append(b'{"n": 2}\\n')
    >>> open(path).read().splitlines()
    ['{"n": 1}', '{"n": 2}']
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = os.fspath(require_path(path, "path"))
        flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_BINARY", 0)
        self.fd: int | None = os.open(self.path, flags, FILE_MODE)

    def append(self, record: bytes) -> None:
        """Write ``record`` at the end of the file, whole, and sync it.

        Raises
        ------
        OSError
            The write failed (for example, the disk is full); the file is as
            it was before the call.
        """
        if not isinstance(record, bytes):
            raise LtsTypeError(f"a record is bytes, got {type(record).__name__}")
        if self.fd is None:
            raise LtsError(f"{self.path} is closed")
        fd = self.fd
        start = os.lseek(fd, 0, os.SEEK_END)
        view = memoryview(record)
        try:
            while view:
                written = os.write(fd, view)
                if written == 0:  # pragma: no cover - a write that neither fails nor writes
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), self.path)
                view = view[written:]
            os.fsync(fd)
        except BaseException as err:
            # A failed write or sync: the record may not be on the disk, take it back.
            # An interruption (Ctrl-C) after the whole record was written keeps it:
            # the system has it, and the caller's next step was only to count it.
            if view or isinstance(err, OSError):
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, start)
            raise

    def close(self) -> None:
        """Close the file (again: nothing)."""
        if self.fd is not None:
            fd, self.fd = self.fd, None
            os.close(fd)

    def __enter__(self) -> Appender:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
