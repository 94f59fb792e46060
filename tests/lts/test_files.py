"""Tests of :mod:`lts._files`: files written whole or not at all, logs grown by whole records."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path
from typing import Any

import pytest

import lts._files as files
from lts._files import TEMPORARY_SUFFIX, Appender, replacing, save_figure, write_file
from lts.errors import LtsError, LtsTypeError


def full_disk_after(monkeypatch: pytest.MonkeyPatch, allowed: int) -> None:
    """``os.write`` writes ``allowed`` bytes in all, then fails with ENOSPC."""
    real = os.write
    left = [allowed]

    def write(fd: int, data: Any) -> int:
        if left[0] <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        n = real(fd, bytes(data)[: left[0]])
        left[0] -= n
        return n

    monkeypatch.setattr(os, "write", write)


class TestReplacing:
    def test_a_failure_in_the_block_leaves_the_old_file_and_no_temporary(
        self, tmp_path: Path
    ) -> None:
        path = tmp_path / "summary.json"
        write_file(path, "old\n")
        with pytest.raises(RuntimeError), replacing(path) as f:
            f.write("new, half")
            raise RuntimeError("stop")
        assert path.read_text() == "old\n"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]

    def test_a_full_disk_leaves_the_old_file(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        path = tmp_path / "report.md"
        write_file(path, b"old\n")
        real = os.fdopen

        class Full:
            def __init__(self, f: Any) -> None:
                self.f = f

            def write(self, data: bytes) -> int:
                self.f.write(data[:3])
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

            def __getattr__(self, name: str) -> Any:
                return getattr(self.f, name)

            def __enter__(self) -> Full:
                return self

            def __exit__(self, *exc: object) -> None:
                self.f.close()

        monkeypatch.setattr(os, "fdopen", lambda *a, **k: Full(real(*a, **k)))
        with pytest.raises(OSError) as caught:
            write_file(path, b"a new report that does not fit\n" * 1000)
        assert caught.value.errno == errno.ENOSPC
        assert path.read_bytes() == b"old\n"
        assert not (tmp_path / ("report.md" + TEMPORARY_SUFFIX)).exists()

    def test_a_failed_sync_leaves_the_old_file(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        path = tmp_path / "a.txt"
        write_file(path, "old")

        def fsync(fd: int) -> None:
            raise OSError(errno.EIO, os.strerror(errno.EIO))

        monkeypatch.setattr(os, "fsync", fsync)
        with pytest.raises(OSError):
            write_file(path, "new")
        assert path.read_text() == "old"

    def test_a_new_file_has_the_permissions_open_gives(self, tmp_path: Path) -> None:
        umask = os.umask(0o022)
        try:
            write_file(tmp_path / "a.txt", "x")
            (tmp_path / "b.txt").write_text("x")
        finally:
            os.umask(umask)
        mode = stat.S_IMODE((tmp_path / "a.txt").stat().st_mode)
        assert mode == stat.S_IMODE((tmp_path / "b.txt").stat().st_mode)

    def test_text_is_written_as_given(self, tmp_path: Path) -> None:
        write_file(tmp_path / "a.csv", "a,b\r\nc,d\n")
        assert (tmp_path / "a.csv").read_bytes() == b"a,b\r\nc,d\n"

    def test_bad_arguments(self, tmp_path: Path) -> None:
        with pytest.raises(LtsError), replacing(tmp_path / "a", "a"):
            pass
        with pytest.raises(LtsTypeError):
            write_file(tmp_path / "a", 3)  # type: ignore[arg-type]
        with pytest.raises(LtsTypeError):
            write_file(None, "x")  # type: ignore[arg-type]
        with pytest.raises(LtsTypeError):
            save_figure(object(), tmp_path / "f.png")
        assert list(tmp_path.iterdir()) == []


class TestSaveFigure:
    def test_the_format_follows_the_suffix(self, tmp_path: Path) -> None:
        from matplotlib.figure import Figure

        save_figure(Figure(figsize=(1, 1)), tmp_path / "f.pdf")
        save_figure(Figure(figsize=(1, 1)), tmp_path / "f.svg")
        assert (tmp_path / "f.pdf").read_bytes().startswith(b"%PDF")
        assert b"<svg" in (tmp_path / "f.svg").read_bytes()

    def test_a_figure_that_fails_to_draw_leaves_the_old_one(self, tmp_path: Path) -> None:
        class Broken:
            def savefig(self, f: Any, **options: Any) -> None:
                f.write(b"\x89PNG half")
                raise ValueError("cannot draw")

        path = tmp_path / "f.png"
        path.write_bytes(b"old")
        with pytest.raises(ValueError):
            save_figure(Broken(), path)
        assert path.read_bytes() == b"old"
        assert [p.name for p in tmp_path.iterdir()] == ["f.png"]


class TestAppender:
    def test_a_full_disk_in_the_middle_of_a_record_takes_it_back(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        path = tmp_path / "runs.jsonl"
        with Appender(path) as log:
            log.append(b'{"n": 1}\n')
            full_disk_after(monkeypatch, 4)
            with pytest.raises(OSError):
                log.append(b'{"n": 2}\n')
            monkeypatch.undo()
            log.append(b'{"n": 3}\n')
        assert path.read_bytes() == b'{"n": 1}\n{"n": 3}\n'

    def test_a_failed_sync_takes_the_record_back(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        path = tmp_path / "runs.jsonl"
        with Appender(path) as log:
            log.append(b"1\n")

            def fsync(fd: int) -> None:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

            monkeypatch.setattr(os, "fsync", fsync)
            with pytest.raises(OSError):
                log.append(b"2\n")
        assert path.read_bytes() == b"1\n"

    def test_an_interruption_after_the_whole_record_keeps_it(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        # Ctrl-C while the record is synced: it was written whole, it stays.
        path = tmp_path / "runs.jsonl"

        def fsync(fd: int) -> None:
            raise KeyboardInterrupt

        with Appender(path) as log:
            monkeypatch.setattr(os, "fsync", fsync)
            with pytest.raises(KeyboardInterrupt):
                log.append(b"1\n")
        assert path.read_bytes() == b"1\n"

    def test_it_appends_to_what_is_there(self, tmp_path: Path) -> None:
        path = tmp_path / "log"
        path.write_bytes(b"a\n")
        with Appender(path) as log:
            log.append(b"b\n")
        with Appender(path) as log:
            log.append(b"c\n")
        assert path.read_bytes() == b"a\nb\nc\n"

    def test_bad_arguments(self, tmp_path: Path) -> None:
        log = Appender(tmp_path / "log")
        with pytest.raises(LtsTypeError):
            log.append("text")  # type: ignore[arg-type]
        log.close()
        log.close()
        with pytest.raises(LtsError, match="closed"):
            log.append(b"x\n")
        with pytest.raises(LtsTypeError):
            Appender(None)  # type: ignore[arg-type]


def test_the_folder_is_synced_after_a_replace(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    synced: list[str] = []
    monkeypatch.setattr(files, "sync_folder", lambda folder: synced.append(os.fspath(folder)))
    write_file(tmp_path / "a", "x")
    assert synced == [str(tmp_path)]


# --------------------------------------------------------------------------- every writer

PACKAGES = ("lts", "reversibility", "refinement", "robot", "reversibility_cli")
#: The calls that write or rename files outside :mod:`lts._files`, each with its reason.
WRITERS_ELSEWHERE = {
    # A temporary file, flushed, synced and os.replace'd in TextOut.close (the
    # text is streamed, so it cannot be one write_file call).
    ("lts/_flat.py", "open"): "streams to path.tmp, synced and replaced in close()",
    ("lts/_flat.py", "os.replace"): "TextOut.close: after flush and fsync",
    # A folder cannot be replaced by os.replace: synced files in a temporary
    # folder, then renamed (see lts.save's Notes).
    ("lts/storage.py", "open"): "_synced: new files of the temporary folder, fsynced",
    ("lts/storage.py", "np.save"): "into a file _synced opened",
    ("lts/storage.py", "os.rename"): "the synced temporary folder takes the world's name",
    # Appended a row at a time, unbuffered, by the run that owns it; a last
    # row cut short by a kill is reported when read (robot.logs.iter_log).
    ("robot/logs.py", "open"): "LogWriter: a run's log, appended row by row",
}


WRITING_METHODS = ("write_text", "write_bytes", "savefig", "to_csv", "tofile", "dump")
WRITING_FUNCTIONS = ("np.save", "np.savez", "os.replace", "os.rename", "shutil.move")


def _writers(path: Path) -> list[str]:
    """The calls of a module that write or rename files, by name."""
    import ast

    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        name = ast.unparse(func)
        attr = func.attr if isinstance(func, ast.Attribute) else name
        if attr in WRITING_METHODS or name in WRITING_FUNCTIONS:
            found.append(name)
        elif attr == "open":
            modes = [a for a in node.args if isinstance(a, ast.Constant)]
            modes += [k.value for k in node.keywords if k.arg == "mode"]
            texts = [m.value for m in modes if isinstance(m, ast.Constant)]
            if any(isinstance(m, str) and set(m) & set("wax+") for m in texts):
                found.append("open")
    return found


def test_every_file_the_library_writes_goes_through_lts_files() -> None:
    """Item 1: files are replaced whole (a temporary file, synced, os.replace)."""
    repo = Path(__file__).resolve().parents[2]
    seen = set()
    problems = []
    for package in PACKAGES:
        for path in sorted((repo / package).rglob("*.py")):
            rel = path.relative_to(repo).as_posix()
            if rel == "lts/_files.py":
                continue
            for call in _writers(path):
                if (rel, call) in WRITERS_ELSEWHERE:
                    seen.add((rel, call))
                else:
                    problems.append(f"{rel}: {call}(...) writes a file; use lts._files")
    assert problems == []
    assert seen == set(WRITERS_ELSEWHERE), "an exemption that is no longer needed"


def test_the_scan_sees_the_writers(tmp_path: Path) -> None:
    path = tmp_path / "m.py"
    path.write_text(
        "from pathlib import Path\n"
        "def f(p, fig, q):\n"
        "    '''>>> open(p, 'w')'''\n"
        "    Path(p).write_text('x')\n"
        "    fig.savefig(p)\n"
        "    open(p, 'a').write('x')\n"
        "    q.open(mode='w')\n"
        "    open(p).read()\n"
        "    os.replace(p, q)\n"
    )
    found = sorted(_writers(path))
    assert found == ["Path(p).write_text", "fig.savefig", "open", "open", "os.replace"]
