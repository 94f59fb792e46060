"""Every page of the documentation that shows examples runs them (one runner for all).

A page's ``>>>`` examples run as one doctest, in order, in a fresh
namespace and a temporary working directory. Its script examples —
```` ```python ```` blocks without ``>>>`` — run too, in order, in one
namespace of their own. The pages are found by looking for either, so a
new page with examples is covered without being listed; the minimum counts
below keep a page from silently losing them, and a page whose scripts
cannot run here says why in :data:`SCRIPTS_EXEMPT`.

A page's console samples of our command line — ```` ```console ```` lines
``$ reversibility ...`` — run as well, in order, in a temporary folder with
the repository's ``docs/examples``, and what each prints must match the
lines the page shows below it (:func:`test_console_samples`), so a page
cannot drift from the program; the few that cannot run in the suite say
why in :data:`CONSOLE_EXEMPT`.
"""

from __future__ import annotations

import doctest
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any, NamedTuple

import pytest

from tests.support import require

DOCS = Path(__file__).resolve().parents[1] / "docs"
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
PAGES = sorted(p.name for p in DOCS.glob("*.md") if ">>>" in p.read_text(encoding="utf-8"))
#: Pages that need an optional test extra, and which.
NEEDS = {
    "interchange.md": "gymnasium",
    "probability.md": "gymnasium",
    "safe-exploration.md": "gymnasium",
}
#: The least number of examples each page has had; a page may grow, not shrink.
AT_LEAST = {
    "first-example.md": 8,
    "interchange.md": 16,
    "organisation.md": 9,
    "probability.md": 41,
    "refinement-tutorial.md": 24,
    "testing-refinements.md": 33,
    "theory.md": 58,
    "tutorial.md": 38,
}


def run_page(name: str) -> doctest.TestResults:
    """Run the examples of one page; return the counts, printing any failure."""
    text = (DOCS / name).read_text(encoding="utf-8")
    # A closing code fence would read as expected output: blank the fences.
    text = re.sub(r"^\s*```.*$", "", text, flags=re.MULTILINE)
    test = doctest.DocTestParser().get_doctest(
        text, {"__name__": "__docs__"}, name, str(DOCS / name), 0
    )
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test)
    return runner.summarize(verbose=False)


def test_every_page_with_examples_is_known() -> None:
    assert sorted(AT_LEAST) == PAGES


@pytest.mark.parametrize("page", PAGES)
def test_page_examples_run(page: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if page in NEEDS:
        require(NEEDS[page], reason=f"the examples of {page}")
    monkeypatch.chdir(tmp_path)
    results = run_page(page)
    assert results.failed == 0
    assert results.attempted >= AT_LEAST.get(page, 1)


# --------------------------------------------------------------------------- script examples

SCRIPT = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def scripts_of(name: str) -> list[str]:
    """The script examples of a page: its ```python blocks without ``>>>``."""
    text = (DOCS / name).read_text(encoding="utf-8")
    return [block for block in SCRIPT.findall(text) if ">>>" not in block]


SCRIPT_PAGES = sorted(p.name for p in DOCS.glob("*.md") if scripts_of(p.name))
#: The least number of script blocks each page has had.
SCRIPTS_AT_LEAST = {
    "checking.md": 9,
    "interchange.md": 2,
    "robot-model.md": 2,
    "safe-exploration.md": 2,
}
#: Pages whose scripts cannot run in the suite, and why.
SCRIPTS_EXEMPT = {
    "real-robot.md": "it drives a Khepera II at /dev/ttyUSB0",
    "sweeps.md": "a 40-run sweep on a Dask cluster (minutes); tests/robot/test_sweep.py runs the "
    "same calls on a small grid",
}


def run_scripts(name: str) -> dict[str, Any]:
    """Run the script examples of one page in order, in one namespace; return it."""
    namespace: dict[str, Any] = {"__name__": f"docs_{Path(name).stem.replace('-', '_')}"}
    for i, block in enumerate(scripts_of(name)):
        exec(compile(block, f"{name}[script {i}]", "exec"), namespace)
    return namespace


def test_every_page_with_scripts_is_known() -> None:
    assert sorted(set(SCRIPTS_AT_LEAST) | set(SCRIPTS_EXEMPT)) == SCRIPT_PAGES


@pytest.mark.parametrize("page", sorted(SCRIPTS_AT_LEAST))
def test_page_scripts_run(page: str, tmp_path: Path) -> None:
    # In a process of its own: a page may register things (an arena, an
    # environment id) that the rest of the suite must not see.
    if page in NEEDS:
        require(NEEDS[page], reason=f"the examples of {page}")
    assert len(scripts_of(page)) >= SCRIPTS_AT_LEAST[page]
    program = (
        "import sys; sys.path.insert(0, sys.argv[1]); "
        "from tests.test_docs import run_scripts; run_scripts(sys.argv[2])"
    )
    repo = str(DOCS.parent)
    done = subprocess.run(
        [sys.executable, "-c", program, repo, page],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert done.returncode == 0, done.stderr[-4000:]


# --------------------------------------------------------------------------- console samples

CONSOLE = re.compile(r"^( *)```console\n(.*?)^\1```", re.DOTALL | re.MULTILINE)
#: A command line of a console block: a prompt (``$``, or ``host$``) and the command.
PROMPT = re.compile(r"^(\S*\$)\s+(.*)$")
#: What a command of ours starts with.
OURS = "reversibility "


class Sample(NamedTuple):
    """One command of a console block and the lines the page shows it printing."""

    page: str
    line: int
    prompt: str
    command: str  # without the prompt and a trailing comment, spaces collapsed
    printed: tuple[str, ...]


def _command(text: str) -> str:
    return shlex.join(shlex.split(text, comments=True))


def console_samples(name: str) -> list[Sample]:
    """The commands of a page's ```console blocks (indented ones too), each with its output.

    A command's output is the lines after it up to the next command or the
    block's end; lines before a block's first command belong to none (see
    :func:`unprompted`).
    """
    text = (DOCS / name).read_text(encoding="utf-8")
    samples: list[Sample] = []
    for block in CONSOLE.finditer(text):
        indent, first = len(block.group(1)), text.count("\n", 0, block.start(2)) + 1
        for offset, raw in enumerate(block.group(2).splitlines()):
            line = raw[indent:]
            prompt = PROMPT.match(line)
            if prompt:
                command = _command(prompt.group(2))
                samples.append(Sample(name, first + offset, prompt.group(1), command, ()))
            elif samples and samples[-1].line >= first:
                last = samples[-1]
                samples[-1] = last._replace(printed=(*last.printed, line))
    return samples


def unprompted(name: str) -> list[str]:
    """Lines of a page's console blocks that name a command of ours before any prompt."""
    text = (DOCS / name).read_text(encoding="utf-8")
    found = []
    for block in CONSOLE.finditer(text):
        for line in block.group(2).splitlines():
            if PROMPT.match(line.strip()):
                break
            if re.search(r"(^|&&|;|\|)\s*reversibility ", line):
                found.append(line.strip())
    return found


def ours(name: str) -> list[Sample]:
    """The page's console samples of a command of ours."""
    return [s for s in console_samples(name) if s.command.startswith(OURS)]


CONSOLE_PAGES = sorted(p.name for p in DOCS.glob("*.md") if ours(p.name))
#: Console samples of ours that the suite does not run, each with its reason.
CONSOLE_EXEMPT = {
    ("real-robot.md", "reversibility run --actions 1d --steps 600 --seed 0 --robot /dev/ttyUSB0"):
        "it drives a Khepera II at /dev/ttyUSB0",
    ("real-robot.md",
     "reversibility run --steps 30 --robot 'spy:///dev/ttyUSB0?file=traffic.txt'"):
        "it drives a Khepera II at /dev/ttyUSB0",
    ("real-robot.md", "reversibility emulator --arena I --wire-delay"):
        "a server that runs until Ctrl-C, in a terminal of its own; tests/robot/test_emulator.py "
        "serves the emulator on a pseudo-terminal",
    ("real-robot.md", "reversibility run --steps 30 --robot /dev/pts/5"):
        "the pseudo-terminal the emulator above printed (about 20 s at 9600 baud)",
    ("reproduction.md", "reversibility reproduce --quick --out quick"):
        "the quick plan, 12 runs (36 s of CPU), and below an interruption by hand (^C); "
        "tests/robot/test_commands.py runs the command on a tiny plan and test_engine.py "
        "interrupts it and checks the line shown",
    ("reproduction.md", "reversibility reproduce --out reproduction"):
        "the full plan, minutes of two cores",
    ("sweeps.md", "reversibility sweep docs/examples/sweep-delta-eps.toml --out sweep-delta-eps"):
        "the 64-run sweep (a minute of two cores) resumed after a kill; the page's first "
        "sample runs the small grid file, tests/robot/test_engine.py kills and resumes a sweep",
    ("sweeps.md", "reversibility sweep sweep.toml --scheduler tcp://HOST:8786"):
        "it needs a Dask cluster at HOST",
}  # fmt: skip


#: Pages whose console samples another test runs, with what it adds.
CONSOLE_RUN_ELSEWHERE = {
    "checking.md": "tests/reversibility_cli/test_own_code.py::"
    "test_the_checking_page_prints_what_the_program_prints runs every sample of the page "
    "with the page's bank.py and vasy_0_1.aut beside it, comparing standard error and the "
    "samples that exit with an error too",
}


def test_every_console_sample_of_ours_is_run_or_exempt() -> None:
    """A new ``$ reversibility`` sample is run by :func:`test_console_samples` unless listed."""
    samples = {(s.page, s.command) for page in CONSOLE_PAGES for s in ours(page)}
    assert set(CONSOLE_EXEMPT) <= samples, "an exemption names no sample"
    pages = sorted(p.name for p in DOCS.glob("*.md"))
    assert [line for page in pages for line in unprompted(page)] == [], (
        "a console block names a command of ours without its '$ ' prompt: it would not be run"
    )


def run_console(sample: Sample, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run one ``$ reversibility ...`` command of a page, as ``python -m reversibility_cli``."""
    argv = shlex.split(sample.command)
    assert argv[0] == "reversibility"
    return subprocess.run(
        [sys.executable, "-m", "reversibility_cli", *argv[1:]],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg", "COLUMNS": "100"},
    )


def to_run(name: str) -> list[Sample]:
    """The console samples of ours on a page that the suite runs here."""
    if name in CONSOLE_RUN_ELSEWHERE:
        return []
    return [s for s in ours(name) if (name, s.command) not in CONSOLE_EXEMPT]


@pytest.mark.parametrize("page", [page for page in CONSOLE_PAGES if to_run(page)])
def test_console_samples(page: str, tmp_path: Path) -> None:
    """The page's ``$ reversibility`` commands print what the page shows.

    They run in order in one temporary folder that has the repository's
    ``docs/examples``; each must exit 0, and its standard output must match
    the lines below it in the sample, with ``...`` matching anything (as
    doctest's ``ELLIPSIS``; a sample that shows no output says the command
    prints none, so an output left out is written ``...``). Standard error,
    where progress goes, is not compared.
    """
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "examples").symlink_to(DOCS / "examples", target_is_directory=True)
    checker = doctest.OutputChecker()
    for sample in to_run(page):
        done = run_console(sample, tmp_path)
        where = f"{page}, line {sample.line}: {sample.command}"
        assert done.returncode == 0, f"{where}\n{done.stderr[-3000:]}"
        want = "".join(line + "\n" for line in sample.printed)
        if not checker.check_output(want, done.stdout, doctest.ELLIPSIS):
            pytest.fail(f"{where}\nthe page shows:\n{want}the program prints:\n{done.stdout}")
