"""``write_aut`` of any world ``lts.explore`` returns, and the names sidecar (issue 25)."""

from __future__ import annotations

import io
import json
import os

import pytest

import lts
from lts.aut import NAMES_SUFFIX
from lts.errors import LtsError, LtsFormatError


def bank():
    """A user's system: an account that opens, takes deposits and withdrawals, closes."""

    def successors(state):
        opened, balance = state
        if not opened:
            yield "open", (True, 0)
            return
        if balance < 20:
            yield f"deposit({10})", (True, balance + 10)
        if balance >= 10:
            yield f"withdraw({10})", (True, balance - 10)
        if balance == 0:
            yield "close", (False, 0)

    return lts.explore((False, 0), successors)


class TestAnyExploredWorld:
    def test_an_explored_world_is_written_where_it_raised_before(self, tmp_path) -> None:
        G = bank()
        assert isinstance(G.graph["initial"], frozenset)  # what made write_aut raise
        numbering = lts.write_aut(G, tmp_path / "bank.aut")
        assert numbering[(False, 0)] == 0
        H = lts.read_aut(tmp_path / "bank.aut")
        assert set(H.nodes) == set(G.nodes)  # the user's states, not numbers
        assert {(s, a, t) for s, t, a in H.edges(keys=True)} == {
            (s, a, t) for s, t, a in G.edges(keys=True)
        }
        assert H.graph == G.graph

    def test_several_initial_states_are_numbered_first(self, tmp_path) -> None:
        G = lts.explore([5, 2], lambda n: [("down", n - 1)] if n > 0 else [])
        out = io.StringIO()
        numbering = lts.write_aut(G, out)
        assert sorted([numbering[5], numbering[2]]) == [0, 1]
        assert out.getvalue().startswith("des (0,5,6)\n")  # the header names state 0
        lts.write_aut(G, tmp_path / "w.aut")
        assert lts.read_aut(tmp_path / "w.aut").graph["initial"] == frozenset({5, 2})
        # Without the sidecar, the file's own initial state.
        assert lts.read_aut(tmp_path / "w.aut", names=False).graph["initial"] == 0

    def test_initial_may_name_several_states(self) -> None:
        G = lts.from_transitions([("a", "x", "b"), ("b", "x", "c")])
        numbering = lts.write_aut(G, io.StringIO(), initial=frozenset({"c", "b"}))
        assert {numbering["b"], numbering["c"]} == {0, 1}
        with pytest.raises(LtsError, match="not a state"):
            lts.write_aut(G, io.StringIO(), initial=frozenset({"b", "nowhere"}))

    def test_the_identity_numbering_writes_no_sidecar(self, tmp_path) -> None:
        G = lts.read_aut(io.StringIO("des (0,2,2)\n(0,a,1)\n(1,b,0)\n"))
        lts.write_aut(G, tmp_path / "plain.aut")
        assert not os.path.exists(tmp_path / ("plain.aut" + NAMES_SUFFIX))


class TestTheSidecar:
    def test_it_keeps_labels_of_every_kind_graph_attributes_and_prob(self, tmp_path) -> None:
        G = lts.from_transitions(
            [(("s", 1), lts.Path(["a", "b"]), frozenset({2})), (frozenset({2}), 7, ("s", 1))]
        )
        for (u, v, a), p in zip(G.edges(keys=True), (1.0, 1.0), strict=True):
            G.edges[u, v, a]["prob"] = p
        G.graph.update(initial=("s", 1), terminal=frozenset(), note={"k": [1, 2.5, None]})
        lts.write_aut(G, tmp_path / "w.aut")
        H = lts.read_aut(tmp_path / "w.aut")
        assert set(H.nodes) == set(G.nodes)
        assert {(s, a, t, d["prob"]) for s, t, a, d in H.edges(keys=True, data=True)} == {
            (("s", 1), lts.Path(["a", "b"]), frozenset({2}), 1.0),
            (frozenset({2}), 7, ("s", 1), 1.0),
        }
        assert H.graph == G.graph
        C = lts.read_aut(tmp_path / "w.aut", compiled=True)
        assert C.prob is not None and C.prob.tolist() == [1.0, 1.0]

    def test_it_is_found_beside_the_file_or_given_or_ignored(self, tmp_path) -> None:
        G = lts.from_transitions([("up", "go", "down")])
        G.graph["initial"] = "up"
        lts.write_aut(G, tmp_path / "w.aut")
        assert set(lts.read_aut(tmp_path / "w.aut").nodes) == {"up", "down"}
        assert set(lts.read_aut(tmp_path / "w.aut", names=False).nodes) == {0, 1}
        sidecar = tmp_path / ("w.aut" + NAMES_SUFFIX)
        with open(tmp_path / "w.aut", "rb") as f:  # a file object, the sidecar given
            assert set(lts.read_aut(f, names=sidecar).nodes) == {"up", "down"}
        with pytest.raises(LtsError, match="names=True"):
            lts.read_aut(io.StringIO("des (0,0,1)\n"), names=True)
        os.remove(sidecar)
        with pytest.raises(LtsFormatError, match="does not exist"):
            lts.read_aut(tmp_path / "w.aut", names=True)

    def test_a_file_object_gets_one_only_when_asked(self, tmp_path) -> None:
        G = lts.from_transitions([("up", "go", "down")])
        out = io.StringIO()
        lts.write_aut(G, out, initial="up", names=tmp_path / "names.json")
        H = lts.read_aut(io.StringIO(out.getvalue()), names=tmp_path / "names.json")
        assert set(H.nodes) == {"up", "down"}

    def test_one_for_another_file_is_refused(self, tmp_path) -> None:
        G = lts.from_transitions([("up", "go", "down")])
        lts.write_aut(G, tmp_path / "w.aut", initial="up")
        text = (tmp_path / "w.aut").read_text().replace("(0,go,1)", "(1,go,0)")
        (tmp_path / "w.aut").write_text(text)
        with pytest.raises(LtsFormatError, match="another file"):
            lts.read_aut(tmp_path / "w.aut")
        assert set(lts.read_aut(tmp_path / "w.aut", names=False).nodes) == {0, 1}

    @pytest.mark.parametrize(
        ("edit", "message"),
        [
            (lambda d: "not json", "not JSON"),
            (lambda d: {**d, "format": "x"}, "not a names sidecar"),
            (lambda d: {**d, "version": 99}, "version"),
            (lambda d: {**d, "states": ["a", "a"]}, "two states alike"),
            (lambda d: {**d, "states": ["a"]}, "names 1 states"),
            (lambda d: {**d, "actions": [["go", "x"], ["gone", "x"]]}, "two actions alike"),
            (lambda d: {**d, "actions": [["went", "x"]]}, "does not name the label"),
            (lambda d: {**d, "actions": "go"}, r"\[text, label\] pairs"),
            (lambda d: {**d, "graph": {"oops": 1, "more": 2}}, "bad label"),
            (lambda d: {**d, "prob": [0.5, 0.5]}, "per transition line"),
        ],
    )
    def test_a_malformed_one_is_refused(self, tmp_path, edit, message) -> None:
        G = lts.from_transitions([("up", "go", "down")])
        lts.write_aut(G, tmp_path / "w.aut", initial="up")
        sidecar = tmp_path / ("w.aut" + NAMES_SUFFIX)
        doc = edit(json.loads(sidecar.read_text()))
        sidecar.write_text(doc if isinstance(doc, str) else json.dumps(doc))
        with pytest.raises(LtsFormatError, match=message):
            lts.read_aut(tmp_path / "w.aut")

    def test_writing_plainly_again_removes_a_stale_one(self, tmp_path) -> None:
        named = lts.from_transitions([("up", "go", "down")])
        lts.write_aut(named, tmp_path / "w.aut", initial="up")
        sidecar = tmp_path / ("w.aut" + NAMES_SUFFIX)
        assert sidecar.exists()
        lts.write_aut(lts.from_transitions([(0, "go", 1)]), tmp_path / "w.aut", initial=0)
        assert not sidecar.exists()
        assert set(lts.read_aut(tmp_path / "w.aut").nodes) == {0, 1}

    def test_a_label_it_cannot_write_fails_before_any_file(self, tmp_path) -> None:
        class Opaque:
            pass

        G = lts.from_transitions([(Opaque(), "a", 1)])
        with pytest.raises(lts.LtsTypeError, match="cannot write the state"):
            lts.write_aut(G, tmp_path / "w.aut", initial=1)
        assert list(tmp_path.iterdir()) == []
