"""The README's tour runs, and the values its comments show are the values it gets.

A line of a ```` ```python ```` block of the README written ``expression  # value``,
where ``value`` is a Python literal, claims that the expression gives that
value; the test evaluates it and compares, dictionaries in order too (a
dictionary's order is what ``print`` shows). Other comments are prose.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from tests.support import require

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def claims(source: str) -> list[tuple[int, str]]:
    """``(line number, literal)`` of each line of ``source`` shown as ``expression  # literal``."""
    found = []
    for i, line in enumerate(source.splitlines(), start=1):
        code, sep, comment = line.partition("  # ")
        if not sep or not code.strip():
            continue
        try:
            ast.literal_eval(comment.strip())
            ast.parse(code.strip(), mode="eval")
        except (SyntaxError, ValueError):
            continue
        found.append((i, comment.strip()))
    return found


def same(value: Any, literal: Any) -> bool:
    """Equal, and a mapping in the same order as the literal shows it."""
    if isinstance(value, Mapping) and isinstance(literal, dict):
        return list(value.items()) == list(literal.items())
    return bool(value == literal)


def test_the_tour_runs_and_shows_what_it_gets(tmp_path: Path, monkeypatch: Any) -> None:
    require("gymnasium", reason="the README's tour reads a Gymnasium world")
    monkeypatch.chdir(tmp_path)
    blocks = BLOCK.findall(README.read_text(encoding="utf-8"))
    assert len(blocks) >= 3
    namespace: dict[str, Any] = {"__name__": "readme"}
    checked = 0
    for k, block in enumerate(blocks):
        shown = dict(claims(block))
        tree = ast.parse(block)
        for node in tree.body:
            if isinstance(node, ast.Expr) and node.lineno in shown:
                value = eval(compile(ast.Expression(node.value), f"README[{k}]", "eval"), namespace)
                literal = ast.literal_eval(shown[node.lineno])
                assert same(value, literal), (
                    f"README block {k}, line {node.lineno}: shows {shown[node.lineno]}, "
                    f"gets {value!r}"
                )
                checked += 1
            else:
                exec(compile(ast.Module([node], []), f"README[{k}]", "exec"), namespace)
    assert checked >= 1


@pytest.mark.parametrize(
    ("line", "expected"),
    [
        ("x  # {'a': 1}", [(1, "{'a': 1}")]),
        ("x = 1  # a comment", []),
        ("rv.classify(G)  # linear, by components", []),
    ],
)
def test_claims_are_literals_after_an_expression(line: str, expected: list[Any]) -> None:
    assert claims(line) == expected


def test_a_mapping_in_another_order_is_not_the_same() -> None:
    assert same({"a": 1, "b": 2}, {"a": 1, "b": 2})
    assert not same({"b": 2, "a": 1}, {"a": 1, "b": 2})
