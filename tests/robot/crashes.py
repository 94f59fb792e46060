"""Kill a resumed reproduction, or fill its disk, at every moment it changes a file.

The harness of ``tests/robot/test_reproduce_crashes.py`` (issue 27, criterion
2), run in a process of its own (``python -m tests.robot.crashes SCRATCH``)
because it forks: it imports everything once, then each attempt is a child
process that runs ``reversibility reproduce`` on a copy of one half-done
folder with a fault armed, so an attempt costs what the command does after
its imports.

What the child does to the folder goes through a few calls (``open`` for
writing, ``os.open``, ``os.write``, ``os.fsync``, ``os.ftruncate``,
``os.replace``, ``os.rename``, ``os.unlink``), each wrapped here; every call
on a file of the folder is an *event*, numbered in the order it happens. A
dry run lists the events; then for each event ``k`` one child is killed
(``SIGKILL``) just before it, one is killed in the middle of it when it
writes to a file under its final name (half the bytes written: a torn
write), and one gets ``ENOSPC`` there when it writes or syncs (half the bytes
written first; from then on the disk stays full). The runs themselves are
replaced by the outcomes of a reference reproduction, read back from its
``runs.jsonl``, and the figures are blank ones written the same way
(:func:`_blank_figure`), so that an attempt spends its time on files, not
on the simulator or on drawing.

After each attempt the harness checks the folder: every run recorded before
the attempt, and every run whose line the attempt finished writing, is still
a valid line of ``runs.jsonl``; a ``summary.json``, ``report.md``,
``INCOMPLETE`` or figure present is whole; under ``ENOSPC`` the command
exited with status 1 and one line. Then it resumes the folder without
faults (once per distinct state of the folder) and checks that the resume
exits 0 with the reference ``summary.json`` and leaves no temporary file.
It prints a JSON report: the events, the attempts, the problems found.
"""

from __future__ import annotations

import builtins
import contextlib
import errno
import hashlib
import io
import json
import os
import re
import shutil
import signal
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import robot.plots
import robot.reproduce
from lts._files import TEMPORARY_SUFFIX, save_figure
from reversibility_cli import main as cli
from robot.reproduce import Plan, RunOutcome, reproduce

#: The plan of every attempt: one arena and action set (two figures), two seeds.
PLAN = Plan(
    "tiny",
    seeds=2,
    steps={"1d": 100},
    arenas=("II",),
    censor_learning_steps=100,
    censor_steps=20,
    censor_actions=("1d",),
)
#: The text of ``INCOMPLETE`` (robot.reproduce writes it).
INCOMPLETE_TEXT = "This reproduction is not finished: run the same command again to complete it.\n"
PNG_END = b"IEND\xaeB`\x82"
#: ``report.md`` and ``summary.json`` differ between runs only by the wall time.
TIMING = re.compile(r"\d+ s wall clock")

_real = {
    name: getattr(os, name)
    for name in ("open", "write", "fsync", "ftruncate", "replace", "rename", "unlink", "remove")
}
_real_open = builtins.open
_WRITING = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND


class Faults:
    """Counts the events on files under ``root`` and fires the armed fault at event ``at``."""

    def __init__(self, root: str, *, mode: str | None, at: int, log_fd: int) -> None:
        self.root = os.path.abspath(root) + os.sep
        self.mode, self.at, self.log_fd = mode, at, log_fd
        self.count = 0
        self.full = False  # after an ENOSPC: every later write fails
        self.fds: dict[int, str] = {}

    def under(self, path: Any) -> str | None:
        if isinstance(path, int):
            return self.fds.get(path)
        if not isinstance(path, str | os.PathLike):
            return None
        full = os.path.abspath(os.fsdecode(os.fspath(path)))
        return os.path.relpath(full, self.root) if full.startswith(self.root) else None

    def log(self, **event: Any) -> None:
        _real["write"](self.log_fd, (json.dumps(event) + "\n").encode())

    def event(self, kind: str, path: str) -> str | None:
        """Number the event; kill before it if armed so; return the fault to apply to it."""
        self.count += 1
        self.log(n=self.count, kind=kind, path=path)
        if self.count != self.at:
            return None
        if self.mode == "kill":
            os.kill(os.getpid(), signal.SIGKILL)
        return self.mode

    def write(self, kind: str, path: str, data: bytes, do: Any) -> Any:
        """A write of ``data`` (``do(data)`` performs it): counted, maybe torn or failed."""
        if self.full:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)
        fault = self.event(kind, path)
        if fault in ("torn", "enospc"):
            do(data[: len(data) // 2])
            if fault == "torn":
                os.kill(os.getpid(), signal.SIGKILL)
            self.full = True
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)
        result = do(data)
        self.log(done=self.count, data=data.decode("utf-8", "replace"))
        return result

    def other(self, kind: str, path: str, do: Any) -> Any:
        """An event that writes no bytes (open, sync, rename, unlink)."""
        if kind == "fsync" and self.full:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)
        fault = self.event(kind, path)
        if fault == "enospc" and kind == "fsync":
            self.full = True
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)
        return do()


class _File:
    """A file object opened for writing under the root: every write is an event, unbuffered."""

    def __init__(self, file: Any, path: str, faults: Faults) -> None:
        self._file, self._path, self._faults = file, path, faults

    def write(self, data: Any) -> Any:
        raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)

        def do(part: bytes) -> Any:
            if isinstance(data, str):
                self._file.write(part.decode("utf-8", "ignore"))
            else:
                self._file.write(part)
            self._file.flush()  # the bytes reach the system now, as an unbuffered file's
            return len(data)

        return self._faults.write("write", self._path, raw, do)

    def writelines(self, lines: Any) -> None:
        for line in lines:
            self.write(line)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._file, name)

    def __enter__(self) -> _File:
        return self

    def __exit__(self, *exc: object) -> None:
        self._file.close()

    def __iter__(self) -> Any:
        return iter(self._file)


def install(faults: Faults) -> None:
    """Wrap the calls that change files (in this process: a forked child)."""

    def open_(file: Any, mode: str = "r", *args: Any, **kwargs: Any) -> Any:
        f = _real_open(file, mode, *args, **kwargs)
        path = faults.under(file)
        if path is None:
            return f
        if isinstance(file, int):  # os.fdopen of a descriptor os.open counted
            return _File(f, path, faults) if any(c in mode for c in "wax+") else f
        if not any(c in mode for c in "wax+"):
            faults.fds.pop(f.fileno(), None)
            return f
        faults.other("open", path, lambda: None)
        faults.fds[f.fileno()] = path
        return _File(f, path, faults)

    def os_open(path: Any, flags: int, *args: Any, **kwargs: Any) -> int:
        rel = faults.under(path)
        if rel is None or not flags & _WRITING:
            fd = _real["open"](path, flags, *args, **kwargs)
            faults.fds.pop(fd, None)
            return int(fd)
        fd = faults.other("open", rel, lambda: _real["open"](path, flags, *args, **kwargs))
        faults.fds[fd] = rel
        return int(fd)

    def os_write(fd: int, data: Any) -> int:
        path = faults.fds.get(fd)
        if path is None:
            return int(_real["write"](fd, data))
        return int(faults.write("write", path, bytes(data), lambda part: _real["write"](fd, part)))

    def os_fsync(fd: Any) -> None:
        number = fd if isinstance(fd, int) else fd.fileno()
        path = faults.fds.get(number)
        if path is None:
            return _real["fsync"](fd)  # type: ignore[no-any-return]
        faults.other("fsync", path, lambda: _real["fsync"](fd))
        faults.log(done=faults.count)

    def os_ftruncate(fd: int, length: int) -> None:
        path = faults.fds.get(fd)
        if path is None:
            return _real["ftruncate"](fd, length)  # type: ignore[no-any-return]
        return faults.other("ftruncate", path, lambda: _real["ftruncate"](fd, length))  # type: ignore[no-any-return]

    def renaming(name: str) -> Any:
        def rename(src: Any, dst: Any, *args: Any, **kwargs: Any) -> None:
            path = faults.under(dst) or faults.under(src)
            if path is None:
                return _real[name](src, dst, *args, **kwargs)  # type: ignore[no-any-return]
            return faults.other(name, path, lambda: _real[name](src, dst, *args, **kwargs))  # type: ignore[no-any-return]

        return rename

    def removing(name: str) -> Any:
        def remove(path: Any, *args: Any, **kwargs: Any) -> None:
            rel = faults.under(path)
            if rel is None:
                return _real[name](path, *args, **kwargs)  # type: ignore[no-any-return]
            return faults.other("unlink", rel, lambda: _real[name](path, *args, **kwargs))  # type: ignore[no-any-return]

        return remove

    builtins.open = io.open = open_  # type: ignore[assignment]
    os.open, os.write, os.fsync, os.ftruncate = os_open, os_write, os_fsync, os_ftruncate  # type: ignore[assignment]
    os.replace, os.rename = renaming("replace"), renaming("rename")  # type: ignore[assignment]
    os.unlink, os.remove = removing("unlink"), removing("remove")  # type: ignore[assignment]


def _blank_figure(_: Any, path: Any, **__: Any) -> None:
    """The figures of :mod:`robot.plots`, blank: written as they are (through
    :func:`lts._files.save_figure`), at a fraction of the drawing time.
    ``tests/lts/test_files.py`` checks that every figure is written so."""
    from matplotlib.figure import Figure

    save_figure(Figure(figsize=(1, 1)), path, dpi=20)


# --------------------------------------------------------------------------- the folder


def records(folder: Path) -> dict[str, str]:
    """The valid lines of ``runs.jsonl``: run key -> line."""
    path = folder / "runs.jsonl"
    found: dict[str, str] = {}
    if not path.exists():
        return found
    *lines, _ = path.read_bytes().split(b"\n")
    for line in lines:
        try:
            doc = json.loads(line)
            outcome = RunOutcome.from_json(doc["outcome"])
        except Exception:
            continue
        found[outcome.run.key] = line.decode()
    return found


def whole_files(folder: Path, reference: Path) -> list[str]:
    """What is present in the folder but not whole."""
    problems = []
    summary = folder / "summary.json"
    if summary.exists():
        try:
            doc = json.loads(summary.read_text())
        except ValueError:
            problems.append("summary.json is not JSON (half written)")
        else:
            if without_timing(doc) != without_timing(
                json.loads((reference / "summary.json").read_text())
            ):
                problems.append("summary.json differs from the reference")
    report = folder / "report.md"
    if report.exists():
        same = TIMING.sub("", report.read_text()) == TIMING.sub(
            "", (reference / "report.md").read_text()
        )
        if not same:
            problems.append("report.md is not the reference's (half written?)")
    incomplete = folder / "INCOMPLETE"
    if incomplete.exists() and incomplete.read_text() != INCOMPLETE_TEXT:
        problems.append("INCOMPLETE is half written")
    for png in folder.glob("*.png"):
        if not png.read_bytes().endswith(PNG_END):
            problems.append(f"{png.name} is half written")
    return problems


def without_timing(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if k not in ("seconds", "ran")}


def state(folder: Path) -> str:
    """A hash of what the folder holds, timing left out: equal folders resume alike."""
    digest = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        data = path.read_bytes()
        if path.name in ("report.md", "report.md" + TEMPORARY_SUFFIX):
            data = TIMING.sub("", data.decode("utf-8", "replace")).encode()
        elif path.name == "summary.json":
            with contextlib.suppress(ValueError):
                data = json.dumps(without_timing(json.loads(data)), sort_keys=True).encode()
        digest.update(str(path.relative_to(folder)).encode() + b"\0" + data + b"\0")
    return digest.hexdigest()


# --------------------------------------------------------------------------- attempts


def attempt(
    start: Path, work: Path, scratch: Path, *, mode: str | None, at: int, outcomes: dict[str, Any]
) -> dict[str, Any]:
    """Run the command in a child on a copy of ``start`` with one fault armed."""
    if work.exists():
        shutil.rmtree(work)
    shutil.copytree(start, work)
    events_path, err_path = scratch / "events.jsonl", scratch / "stderr.txt"
    for path in (events_path, err_path):
        path.unlink(missing_ok=True)
    pid = os.fork()
    if pid == 0:  # the child: never returns
        code = 1
        try:
            err = _real["open"](str(err_path), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            null = _real["open"](os.devnull, os.O_WRONLY)
            os.dup2(null, 1)
            os.dup2(err, 2)
            log_fd = _real["open"](str(events_path), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            sys.stdout = open(1, "w", closefd=False)  # noqa: SIM115
            sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115
            robot.reproduce.run_one = lambda run, log_dir: outcomes[run.key]  # type: ignore[assignment]
            robot.reproduce.QUICK = PLAN
            robot.plots.learning_figure = robot.plots.collisions_figure = _blank_figure
            install(Faults(str(work), mode=mode, at=at, log_fd=log_fd))
            argv = ["reproduce", "--quick", "--jobs", "1", "--no-progress", "--out", str(work)]
            code = cli(argv)
        except BaseException:
            traceback.print_exc()
        finally:
            sys.stderr.flush()
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    logged = [json.loads(line) for line in events_path.read_text().splitlines()]
    events = [e for e in logged if "n" in e]
    paths = {e["n"]: e["path"] for e in events}
    # A line of runs.jsonl is recorded once the append returned: written, then synced.
    written, pending = [], []
    for e in logged:
        if "done" in e and paths[e["done"]] == "runs.jsonl":
            if "data" in e:
                pending.append(e["data"])
            else:
                written += pending
                pending = []
    return {
        "appended": written,
        "killed": os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGKILL,
        "code": os.WEXITSTATUS(status) if os.WIFEXITED(status) else None,
        "events": events,
        "stderr": err_path.read_text(),
    }


def half_done(reference: Path, start: Path) -> None:
    """``start``: the reference with half its runs recorded and a last line cut short, as a
    kill in the middle of an append leaves it (so that the resume writes the file again)."""
    shutil.copytree(reference, start)
    for name in ("summary.json", "report.md", *(p.name for p in reference.glob("*.png"))):
        (start / name).unlink()
    lines = (reference / "runs.jsonl").read_text().splitlines(keepends=True)
    kept = lines[: len(lines) // 2]
    cut = lines[len(lines) // 2][:40]
    (start / "runs.jsonl").write_text("".join(kept) + cut)
    (start / "INCOMPLETE").write_text(INCOMPLETE_TEXT)


def run(scratch: Path) -> dict[str, Any]:
    began = time.monotonic()
    reference, start, work = scratch / "reference", scratch / "start", scratch / "work"
    reproduce(reference, plan=PLAN, jobs=1, progress=False)
    outcomes = {
        RunOutcome.from_json(json.loads(line)["outcome"]).run.key: RunOutcome.from_json(
            json.loads(line)["outcome"]
        )
        for line in (reference / "runs.jsonl").read_text().splitlines()
    }
    half_done(reference, start)
    before = set(records(start))

    dry = attempt(start, work, scratch, mode=None, at=0, outcomes=outcomes)
    problems: list[str] = []
    if dry["code"] != 0:
        problems.append(f"the run without faults failed: {dry['stderr'][-2000:]}")
    events = dry["events"]
    plan: list[tuple[str, int]] = []
    for i, e in enumerate(events):
        same = [(x["kind"], x["path"]) for x in events[i - 1 : i + 2]]
        if i and 0 < i < len(events) - 1 and same[0] == same[1] == same[2]:
            continue  # a write between two like it (a figure's chunks): the ends stand for it
        plan.append(("kill", e["n"]))
        if e["kind"] == "write" and not e["path"].endswith(TEMPORARY_SUFFIX):
            plan.append(("torn", e["n"]))  # torn writes matter where a file is written in place
        if e["kind"] in ("write", "fsync"):
            plan.append(("enospc", e["n"]))
    if [e["n"] for e in events] != list(range(1, len(events) + 1)):
        problems.append("the dry run's events are not numbered 1, 2, ...")
    resumed: dict[str, str] = {}  # state of the folder -> what its resume gave
    attempts = []
    for mode, at in plan:
        done = attempt(start, work, scratch, mode=mode, at=at, outcomes=outcomes)
        what = f"{mode} at event {at} ({events[at - 1]['kind']} {events[at - 1]['path']})"
        finished = {
            RunOutcome.from_json(json.loads(line)["outcome"]).run.key
            for data in done["appended"]
            for line in data.splitlines()
            if line
        }
        lost = (before | finished) - set(records(work))
        if lost:
            problems.append(f"{what}: lost the finished runs {sorted(lost)}")
        problems += [f"{what}: {p}" for p in whole_files(work, reference)]
        if mode == "enospc":
            errors = [line for line in done["stderr"].splitlines() if "error:" in line]
            if (
                done["code"] != 1
                or "Traceback" in done["stderr"]
                or len(errors) != 1
                or "No space left on device" not in errors[0]
                or not done["stderr"].endswith(errors[0] + "\n")
            ):
                problems.append(f"{what}: exit {done['code']}, stderr {done['stderr']!r}")
        elif not done["killed"]:
            problems.append(f"{what}: the fault did not fire (exit {done['code']})")
        key = state(work)
        if key not in resumed:
            after = attempt(work, scratch / "resumed", scratch, mode=None, at=0, outcomes=outcomes)
            folder = scratch / "resumed"
            summary = folder / "summary.json"
            verdict = "ok"
            if after["code"] != 0:
                verdict = f"the resume failed: {after['stderr'][-2000:]}"
            elif without_timing(json.loads(summary.read_text())) != without_timing(
                json.loads((reference / "summary.json").read_text())
            ):
                verdict = "the resume's summary.json differs from an uninterrupted run's"
            elif set(records(folder)) != set(outcomes):
                verdict = "the resume's runs.jsonl does not hold every run"
            elif (folder / "INCOMPLETE").exists() or list(folder.glob("*" + TEMPORARY_SUFFIX)):
                verdict = "the resume left INCOMPLETE or a temporary file"
            resumed[key] = verdict
        if resumed[key] != "ok":
            problems.append(f"{what}: {resumed[key]}")
        attempts.append({"fault": what, "killed": done["killed"], "code": done["code"]})
    return {
        "events": [f"{e['kind']} {e['path']}" for e in events],
        "attempts": attempts,
        "states": len(resumed),
        "seconds": round(time.monotonic() - began, 1),
        "problems": problems,
    }


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    print(json.dumps(run(Path(sys.argv[1]))))
