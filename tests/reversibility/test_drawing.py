"""Tests of reversibility.drawing: DOT through pydot, PNG through matplotlib."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pydot
import pytest

import lts
import reversibility as rv
from lts.examples import door, slippery_ledge, sokoban
from reversibility import drawing
from reversibility.examples import counter, migrations

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def edge_colors(G: object, **options: object) -> dict[tuple[str, str], str]:
    P = drawing.picture_graph(G, **options)  # type: ignore[arg-type]
    labels = dict(P.nodes(data="label"))
    return {(labels[u], d["label"]): d["color"] for u, _, d in P.edges(data=True)}


class TestMarks:
    def test_irreversible_transitions_are_red(self) -> None:
        colors = edge_colors(door())
        assert colors[("'closed'", "'break'")] == drawing.IRREVERSIBLE_COLOR
        assert colors[("'open'", "'close'")] == drawing.PLAIN_COLOR

    def test_the_witness_path_is_highlighted(self) -> None:
        start, successors = migrations(2)
        G = lts.explore(start, successors)
        report = rv.check(G)
        P = drawing.picture_graph(G, report=report)
        labels = dict(P.nodes(data="label"))
        blue = [
            (labels[u], d["label"])
            for u, _, d in P.edges(data=True)
            if d["color"] == drawing.WITNESS_COLOR
        ]
        assert blue == [
            ("(0, False, False)", "'up'"),
            ("(1, False, False)", "'up'"),
            ("(2, False, False)", "'confirm'"),
        ]
        widths = {(labels[u], d["label"]): d["penwidth"] for u, _, d in P.edges(data=True)}
        assert widths[("(2, True, False)", "'purge'")] == 3.0

    def test_a_chosen_witness(self) -> None:
        G = door()
        colors = edge_colors(G, witness=("open", "close"))
        assert colors[("'closed'", "'open'")] == drawing.WITNESS_COLOR

    def test_unknown_and_frontier(self) -> None:
        start, successors = counter(9)
        G = lts.explore(start, successors, max_depth=2)
        report = rv.check(G, reverses="sequences", hold="weak")
        P = drawing.picture_graph(G, report=report)
        styles = {d["label"]: d.get("style") for _, d in P.nodes(data=True)}
        assert styles["2"] == "dashed"
        assert any(d["color"] == drawing.UNKNOWN_COLOR for _, _, d in P.edges(data=True))
        initial = [d["label"] for _, d in P.nodes(data=True) if d.get("peripheries") == 2]
        assert initial == ["0"]


# pydot's own DOT parser (used here only to read the output back) calls pyparsing's old names.
@pytest.mark.filterwarnings("ignore:'setParseAction' deprecated")
class TestDot:
    def test_dot_parses_back_with_the_same_edges(self, tmp_path: Path) -> None:
        G = slippery_ledge()
        path = tmp_path / "ledge.dot"
        drawing.write_dot(G, path)
        (graph,) = pydot.graph_from_dot_file(str(path))
        assert len(graph.get_edges()) == G.number_of_edges()
        labels = sorted(n.get("label") for n in graph.get_nodes() if n.get("label"))
        assert labels == sorted(f'"{s!r}"' for s in G)

    def test_labels_with_quotes_and_commas(self) -> None:
        G = lts.from_transitions([('say "hi", then', "a,b", (1, "x"))])
        (graph,) = pydot.graph_from_dot_data(drawing.to_dot(G))
        assert len(graph.get_edges()) == 1


class TestPng:
    def test_a_png_is_written(self, tmp_path: Path) -> None:
        path = tmp_path / "door.png"
        drawing.draw_png(door(), path)
        assert path.read_bytes()[:8] == PNG_MAGIC

    def test_large_worlds_are_refused(self, tmp_path: Path) -> None:
        with pytest.raises(lts.LtsError, match="draws at most"):
            drawing.draw_png(sokoban(), tmp_path / "x.png", max_states=100)
        start, successors = counter(drawing.MAX_PNG_STATES + 1)
        with pytest.raises(lts.LtsError, match="draws at most"):
            drawing.draw_png(lts.explore(start, successors), tmp_path / "y.png")

    def test_no_pyplot_figure_is_left_open(self, tmp_path: Path) -> None:
        code = (
            "from reversibility import drawing; from lts.examples import door; "
            f"drawing.draw_png(door(), {str(tmp_path / 'd.png')!r}); "
            "import matplotlib.pyplot as plt; print(plt.get_fignums())"
        )
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
        ).stdout
        assert out.strip() == "[]"
