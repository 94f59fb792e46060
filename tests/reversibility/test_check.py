"""Tests of rv.check and rv.assert_reversible: verdicts, witnesses, truncation, the CLI."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import networkx as nx
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.examples import door, pushing_corridor, slippery_ledge, sokoban
from lts.strategies import worlds
from reversibility.checking import initial_states
from reversibility.examples import counter, lava_grid, migrations, sliding_puzzle
from reversibility_cli import EXIT_IRREVERSIBLE, EXIT_OK, main
from tests.test_docs import run_scripts

#: "b" undoes "a"; the sequence "a a" undoes "b".
MODEL = rv.ReversibilityModel(
    rules=[rv.Rule("a", "b", None), rv.Rule("b", lts.Path(["a", "a"]), None)]
)

#: The definitions the truncation property is checked for (reverses, pair, hold, extra options).
DEFINITIONS: list[dict[str, Any]] = [
    {"reverses": "actions", "pair": "strong", "hold": "strong"},
    {"reverses": "actions", "pair": "weak", "hold": "weak"},
    {"reverses": "actions", "pair": "strong", "hold": "weak"},
    {"reverses": "sequences", "pair": "strong", "hold": "weak"},
    {"reverses": "sequences", "pair": "weak", "hold": "weak"},
    {"reverses": "sequences", "pair": "strong", "hold": "strong", "max_length": 4},
    {"reverses": "strategies", "pair": "strong", "hold": "weak"},
    {"reverses": "strategies", "pair": "strong", "hold": "strong"},
    {"reverses": "strategies", "pair": "weak", "hold": "strong-cyclic"},
    # A model with a sequence reverse: under strong holding the one non-monotone case.
    {"reverses": MODEL, "pair": "strong", "hold": "strong"},
    {"reverses": MODEL, "pair": "weak", "hold": "weak"},
]


def bfs_distance(G: nx.MultiDiGraph, starts: Any, s: Any) -> int:
    dist = nx.multi_source_dijkstra_path_length(G, set(starts))
    return int(dist[s])


class TestVerdicts:
    def test_door(self) -> None:
        report = rv.check(door())
        assert report.irreversible == [("closed", "break")]
        assert sorted(report.reversible) == [("closed", "open"), ("open", "close")]
        assert report.unknown == []
        assert not report
        assert report.witness("closed", "break") == lts.Path(["break"])

    def test_the_verdicts_are_classify_on_a_complete_world(self) -> None:
        G = pushing_corridor()
        for options in DEFINITIONS[:5]:
            report = rv.check(G, **options)
            answers = rv.classify(G, **options)
            assert set(report.reversible) == {p for p, ok in answers.items() if ok}
            assert set(report.irreversible) == {p for p, ok in answers.items() if not ok}

    def test_only_pairs_reachable_from_the_initial_states(self) -> None:
        report = rv.check(door(), initial="broken")
        assert report.reversible == report.irreversible == report.unknown == []
        assert report
        assert rv.check(door(), initial="open").witness("closed", "break") == lts.Path(
            ["close", "break"]
        )

    def test_a_world_without_initial_states_starts_everywhere(self) -> None:
        G = lts.from_transitions([(0, "a", 1), (1, "b", 2)])
        report = rv.check(G)
        assert report.initial == {0, 1, 2}
        assert report.witness(1, "b") == lts.Path(["b"])

    def test_initial_states_forms(self) -> None:
        G = lts.explore([0, 1], lambda x: [("a", (x + 1) % 3)])
        assert initial_states(G) == {0, 1}
        assert initial_states(G, [2]) == {2}
        assert initial_states(G, 2) == {2}
        with pytest.raises(lts.LtsError, match="not a state"):
            initial_states(G, 7)

    def test_a_model_as_reverses(self) -> None:
        model = rv.ReversibilityModel(rules=[rv.Rule("open", "close", None)])
        report = rv.check(door(), reverses=model)
        assert report.reversible == [("closed", "open")]
        assert set(report.irreversible) == {("closed", "break"), ("open", "close")}

    def test_str_and_bool(self) -> None:
        report = rv.check(sokoban(), reverses="sequences", hold="weak")
        text = str(report)
        assert not report
        assert text.splitlines()[0].startswith("132 states")
        assert "a shortest trace" in text and "irreversible here" in text
        assert f"... and {len(report.irreversible) - 5} more" in text
        assert rv.check(lts.from_transitions([(0, "a", 1), (1, "b", 0)]))

    def test_json(self) -> None:
        report = rv.check(slippery_ledge())
        data = json.loads(json.dumps(report.to_dict(), default=repr))
        assert data["verdict"] == "irreversible"
        assert data["irreversible"][0] == {
            "state": "safe",
            "action": "step",
            "start": "safe",
            "witness": ["step"],
        }

    def test_an_unreachable_pair_has_no_witness(self) -> None:
        report = rv.check(door(), initial="broken")
        with pytest.raises(lts.LtsError, match="not an enabled pair reachable"):
            report.witness("closed", "break")
        with pytest.raises(lts.LtsError, match="not reachable"):
            report.trace("nowhere")


class TestWitnesses:
    @pytest.mark.parametrize(
        "system, options",
        [
            (migrations(4), {}),
            (sliding_puzzle(2, 3), {}),
            (counter(6), {}),
        ],
    )
    def test_witnesses_are_shortest_and_replay_on_the_system(
        self, system: Any, options: dict[str, Any]
    ) -> None:
        start, successors = system
        G = lts.explore(start, successors)
        report = rv.check(G, **options)
        assert report.irreversible or report.reversible
        for s, a in report.irreversible + report.reversible:
            w = report.witness(s, a)
            assert isinstance(w, lts.Path)
            assert len(w) == bfs_distance(G, [start], s) + 1
            x = start
            for b in w[:-1]:
                x = dict(successors(x))[b]  # the example systems are deterministic
            assert x == s
            assert w[-1] == a and a in dict(successors(s))

    def test_the_lava_grid_witness_walks_into_lava_on_copies(self) -> None:
        env, successors, key = lava_grid()
        G = lts.explore(env, successors, key=key)
        report = rv.check(G, reverses="sequences", hold="weak")
        assert len(report.irreversible) == 2
        for s, a in report.irreversible:
            e = env.copy()
            for b in report.witness(s, a):
                assert not e.done
                e.step(b)
            assert e.done, "the witness ends in lava"
            assert len(report.witness(s, a)) == bfs_distance(G, G.graph["initial"], s) + 1

    @given(worlds(max_transitions=14), st.data())
    def test_witnesses_are_shortest_on_random_worlds(self, G: nx.MultiDiGraph, data: Any) -> None:
        if not G:
            return
        starts = data.draw(st.sets(st.sampled_from(sorted(G)), min_size=1, max_size=2))
        report = rv.check(G, initial=set(starts), pair="weak", hold="weak")
        for s, a in report.reversible + report.irreversible:
            w = report.witness(s, a)
            assert len(w) == bfs_distance(G, starts, s) + 1
            start = report.start(s)
            assert start in starts
            assert s in lts.post_sequence(G, [start], w[:-1])
            assert lts.post_sequence(G, [start], w), "the witness completes"
            assert lts.post(G, s, a)


@st.composite
def systems(draw: st.DrawFn) -> dict[int, list[tuple[str, int]]]:
    """A random successor table on 0..n-1; shrinks towards few states and moves."""
    n = draw(st.integers(1, 7))
    return {
        x: draw(st.lists(st.tuples(st.sampled_from("ab"), st.integers(0, n - 1)), max_size=4))
        for x in range(n)
    }


class TestTruncationIsNeverIrreversibility:
    @given(
        systems(),
        st.sampled_from(DEFINITIONS),
        st.one_of(
            st.fixed_dictionaries({"max_depth": st.integers(0, 4)}),
            st.fixed_dictionaries({"max_states": st.integers(1, 6)}),
        ),
    )
    def test_bounded_verdicts_hold_in_the_complete_world(
        self,
        table: dict[int, list[tuple[str, int]]],
        definition: dict[str, Any],
        bound: dict[str, int],
    ) -> None:
        bounded = rv.check(lts.explore(0, table.__getitem__, **bound), **definition)
        complete = rv.check(lts.explore(0, table.__getitem__), **definition)
        assert complete.unknown == []
        assert set(bounded.irreversible) <= set(complete.irreversible)
        assert set(bounded.reversible) <= set(complete.reversible)

    def test_a_truncated_counter_is_unknown_not_irreversible(self) -> None:
        start, successors = counter(50)
        G = lts.explore(start, successors, max_depth=5)
        report = rv.check(G, reverses="sequences", hold="weak")
        # 5 could lead anywhere: (4, "inc") is unknown; the rest return by reset and increments.
        assert report.unknown == [(4, "inc")]
        assert report.irreversible == []
        assert report.frontier == {5}
        assert report, "nothing is irreversible because of the bound"
        assert rv.check(lts.explore(start, successors), reverses="sequences", hold="weak")
        # With single actions an increment is irreversible wherever its outcome is expanded.
        single = rv.check(G)
        assert single.unknown == [(4, "inc")]
        expected = {(x, "inc") for x in (1, 2, 3)} | {(x, "reset") for x in (2, 3, 4)}
        assert set(single.irreversible) == expected
        assert expected <= set(rv.check(lts.explore(start, successors)).irreversible)

    def test_a_dead_end_seen_before_the_bound_is_irreversible(self) -> None:
        env, successors, key = lava_grid()
        G = lts.explore(env, successors, key=key, max_depth=3)
        report = rv.check(G, reverses="sequences", hold="weak")
        assert report.irreversible == [(((1, 2), 0, False), "forward")]
        assert report.frontier and report.unknown


class TestAssertReversible:
    def test_raises_an_assertion_error_with_the_trace(self) -> None:
        start, successors = migrations(2)
        G = lts.explore(start, successors)
        with pytest.raises(rv.IrreversibleError) as info:
            rv.assert_reversible(G, reverses="sequences", hold="weak")
        err = info.value
        assert isinstance(err, AssertionError) and isinstance(err, rv.ReversibilityError)
        message = str(err)
        assert "action 'purge'" in message
        for step in ("--'up'-->", "--'confirm'-->", "--'purge'-->"):
            assert step in message
        assert err.report.irreversible == [((2, True, False), "purge")]

    def test_returns_the_report_when_nothing_is_irreversible(self) -> None:
        start, successors = sliding_puzzle(2, 2)
        report = rv.assert_reversible(lts.explore(start, successors))
        assert len(report.reversible) == 24

    def test_options_are_checked(self) -> None:
        with pytest.raises(rv.OptionError):
            rv.assert_reversible(door(), pair="firm")


class TestCommandLine:
    def test_witness(self, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["check", "--example", "door", "--witness"]) == EXIT_OK
        out = capsys.readouterr().out
        assert "witness: 'break'" in out
        assert "--'break'--> {'broken'}" in out

    def test_an_aut_file_with_witnesses(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        path = tmp_path / "door.aut"
        G = lts.from_transitions([(0, "open", 1), (1, "close", 0), (1, "smash", 2)])
        G.graph["initial"] = 0
        lts.write_aut(G, path)
        assert main(["check", str(path), "--witness", "--fail-on-irreversible"]) == 3
        out = capsys.readouterr().out
        assert "irreversible: state 1, action 'smash'" in out
        assert "witness: 'open' 'smash'" in out

    def test_json(self, capsys: pytest.CaptureFixture[str]) -> None:
        main(["check", "--example", "slippery-ledge", "--json"])
        data = json.loads(capsys.readouterr().out)
        assert data["world"] == "example slippery-ledge"
        assert [p["action"] for p in data["irreversible"]] == ["step", "back"]

    def test_fail_on_irreversible(self, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["check", "--example", "door", "--fail-on-irreversible"]) == EXIT_IRREVERSIBLE
        assert main(["check", "--system", "sliding-puzzle", "--fail-on-irreversible"]) == EXIT_OK
        assert "system sliding-puzzle: 360 states" in capsys.readouterr().out

    def test_a_bounded_system(self, capsys: pytest.CaptureFixture[str]) -> None:
        main(["check", "--system", "counter", "--max-depth", "2"])
        out = capsys.readouterr().out
        assert "unknown (1 frontier states)" in out

    def test_dot_and_png(self, tmp_path: Any) -> None:
        dot, png = tmp_path / "w.dot", tmp_path / "w.png"
        main(["check", "--example", "door", "--dot", str(dot), "--png", str(png)])
        assert dot.read_text().startswith("digraph")
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


DOCS = Path(__file__).resolve().parents[2] / "docs" / "checking.md"


def test_the_checking_page_runs(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The page's scripts (run by the one docs runner) print what the page shows."""
    monkeypatch.chdir(tmp_path)
    run_scripts("checking.md")
    out = capsys.readouterr().out
    # The page shows these outputs as text; they must stay what the code prints.
    page = DOCS.read_text(encoding="utf-8")
    for line in out.splitlines():
        shown = ("irreversible here" in line, line.startswith("  before"), "did not undo" in line)
        if any(shown) or line.startswith("10 states"):
            assert line.strip() in page, line
