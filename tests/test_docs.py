"""Every page of the documentation that shows examples runs them (one runner for all).

A page's ``>>>`` examples run as one doctest, in order, in a fresh
namespace and a temporary working directory. The pages are found by
looking for ``>>>``, so a new page with examples is covered without being
listed; the minimum counts below keep a page from silently losing them.
"""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

from tests.support import require

DOCS = Path(__file__).resolve().parents[1] / "docs"
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
PAGES = sorted(p.name for p in DOCS.glob("*.md") if ">>>" in p.read_text(encoding="utf-8"))
#: Pages that need an optional test extra, and which.
NEEDS = {"interchange.md": "gymnasium", "probability.md": "gymnasium"}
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
