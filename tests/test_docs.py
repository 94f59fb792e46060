"""Every page of the documentation that shows examples runs them (one runner for all).

A page's ``>>>`` examples run as one doctest, in order, in a fresh
namespace and a temporary working directory. Its script examples —
```` ```python ```` blocks without ``>>>`` — run too, in order, in one
namespace of their own. The pages are found by looking for either, so a
new page with examples is covered without being listed; the minimum counts
below keep a page from silently losing them, and a page whose scripts
cannot run here says why in :data:`SCRIPTS_EXEMPT`.
"""

from __future__ import annotations

import doctest
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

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
