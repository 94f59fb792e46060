"""Storm's DRN and PRISM's explicit files (``lts.drn``, ``lts.prism``; issue 25).

The writers' output is read back as the same world (``test_interchange.py``
does it for every world of the suite); here: the format's details, Storm's
own files, malformed input with its line, and -- when stormpy imports --
Storm reading what we write and agreeing with ``rv.return_probability`` on
``Pmax`` within 1e-9 on the Gymnasium toy-text worlds.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

import lts
import reversibility as rv
from lts.drn import DEADLOCK_ACTION
from lts.errors import LtsError, LtsFormatError
from tests.lts.worlds import GYM, gym_targets, gym_world

STORM_MDP = """// Exported by storm
// Original model type: MDP
@type: MDP
@parameters

@reward_models
coin
@nr_states
3
@nr_choices
4
@model
state 0 [0] init
\taction heads [1]
\t\t1 : 0.5
\t\t2 : 0.5
\taction tails [0]
\t\t2 : 1
state 1 [0] done "two words"
//[x=1]
\taction 0 [0]
\t\t1 : 1
state 2 [2]
\taction 0 [0]
\t\t0 : 1/3
\t\t2 : 2/3
"""


class TestReadingStormsFiles:
    def test_an_mdp_with_rewards_labels_and_valuation_comments(self) -> None:
        G = lts.read_drn(io.StringIO(STORM_MDP))
        assert sorted((s, a, t, d["prob"]) for s, t, a, d in G.edges(keys=True, data=True)) == [
            (0, "heads", 1, 0.5),
            (0, "heads", 2, 0.5),
            (0, "tails", 2, 1.0),
            (1, "0", 1, 1.0),
            (2, "0", 0, 1 / 3),
            (2, "0", 2, 2 / 3),
        ]
        assert G.graph["initial"] == 0
        assert G.graph["labels"] == {"done": frozenset({1}), "two words": frozenset({1})}

    def test_compiled(self) -> None:
        C = lts.read_drn(io.StringIO(STORM_MDP), compiled=True)
        assert isinstance(C, lts.CompiledLTS) and C.n_transitions == 6 and C.prob is not None

    def test_two_choices_of_one_name_in_a_state_are_told_apart(self) -> None:
        text = STORM_MDP.replace("action tails", "action heads")
        G = lts.read_drn(io.StringIO(text))
        assert sorted(a for _, _, a in G.out_edges(0, keys=True)) == ["heads", "heads", "heads#1"]

    @pytest.mark.parametrize(
        ("edit", "line", "fragment"),
        [
            (("@type: MDP", "@type: CTMC"), 3, "not supported"),
            (("@parameters\n\n", "@parameters\np q\n"), 5, "parametric"),
            (("3\n@nr_choices", "x\n@nr_choices"), 9, "number of states"),
            (("\t\t1 : 0.5", "\t\t1 : 1.5"), 15, "not in [0, 1]"),
            (("\t\t1 : 0.5", "\t\t1 : 0.4"), 14, "sum to"),
            (("\t\t1 : 0.5", "\t\t7 : 0.5"), 15, "out of range"),
            (("\t\t1 : 0.5", "\t\t1 - 0.5"), 15, "target : probability"),
            (("state 1 [0]", "state 5 [0]"), 19, "states come in order"),
            (("@nr_choices\n4", "@nr_choices\n5"), 1 + 10, "@nr_choices declares 5"),
            (("@model", "@modle"), 12, "header line"),
            (("state 2 [2]", "  junk"), 23, "'state'"),
        ],
    )
    def test_malformed_input_names_its_line(self, edit, line, fragment) -> None:
        text = STORM_MDP.replace(*edit, 1)
        with pytest.raises(LtsFormatError) as err:
            lts.read_drn(io.StringIO(text))
        assert fragment in str(err.value)
        assert err.value.line == line, str(err.value)

    def test_an_endless_line_is_refused(self) -> None:
        class Endless:
            def readline(self, size: int = -1) -> bytes:
                assert 0 < size < 1 << 24
                return b"x" * size

        with pytest.raises(LtsFormatError, match="longer than") as err:
            lts.read_drn(Endless())
        assert err.value.line == 1


class TestWriting:
    def test_a_state_without_actions_gets_a_marked_self_loop(self) -> None:
        G = lts.from_transitions([(0, "go", 1)])
        out = io.StringIO()
        lts.write_drn(G, out, initial=0)
        assert f"state 1\n\taction {DEADLOCK_ACTION}\n\t\t1 : 1\n" in out.getvalue()
        assert "@nr_choices\n2\n" in out.getvalue()
        H = lts.read_drn(io.StringIO(out.getvalue()))
        assert sorted(H.edges(keys=True)) == [(0, 1, "go")]

    def test_action_names_without_blanks_distinct_and_restored(self) -> None:
        G = lts.from_transitions([(0, "a b", 0), (0, "a_b", 0), (0, 7, 0), (0, "[x", 0)])
        out = io.StringIO()
        lts.write_drn(G, out, initial=0)
        text = out.getvalue()
        assert "\taction a_b\n" in text and "\taction a_b#1\n" in text and "\taction _[x\n" in text
        H = lts.read_drn(io.StringIO(text))
        assert sorted(map(str, (a for _, _, a in H.edges(keys=True)))) == ["7", "[x", "a b", "a_b"]

    def test_labels_for_storms_properties(self) -> None:
        G = lts.from_transitions([(0, "go", 1), (1, "go", 0)])
        out = io.StringIO()
        lts.write_drn(G, out, initial=0, labels={"target": [1], "two words": [0, 1]})
        assert 'state 0 init "two words"\n' in out.getvalue()
        assert 'state 1 target "two words"\n' in out.getvalue()
        with pytest.raises(LtsError, match="quote"):
            lts.write_drn(G, io.StringIO(), labels={'say "hi"': [0]})

    def test_a_world_with_a_missing_prob_is_refused(self) -> None:
        G = lts.from_transitions([(0, "a", 0), (0, "a", 1)])
        G.edges[0, 0, "a"]["prob"] = 1.0
        with pytest.raises(LtsError, match="has no prob"):
            lts.write_drn(G, io.StringIO(), initial=0)


class TestPrism:
    def test_the_files_of_an_mdp(self, tmp_path) -> None:
        pytest.importorskip("gymnasium")
        G = gym_world("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True})
        prefix = tmp_path / "lake"
        lts.write_prism(G, prefix, labels={"goal": [15]})
        tra = (tmp_path / "lake.tra").read_text().splitlines()
        n, _, m = map(int, tra[0].split())
        assert (n, m) == (16, G.number_of_edges() + 5)  # 5 terminal states loop
        lab = (tmp_path / "lake.lab").read_text().splitlines()
        assert lab[0] == '0="init" 1="deadlock" 2="goal"'
        assert "15: 1 2" in lab
        H = lts.read_prism(tmp_path / "lake.tra")
        assert H.graph["initial"] == 0
        assert H.graph["labels"]["goal"] == frozenset({15})
        assert H.graph["labels"]["deadlock"] == G.graph["terminal"]

    def test_tuple_states_make_a_sta_file(self, tmp_path) -> None:
        G = lts.from_transitions([((0, True), "flip", (0, False)), ((0, False), "flip", (0, True))])
        lts.write_prism(G, tmp_path / "w", initial=(0, True))
        assert (tmp_path / "w.sta").read_text().splitlines()[0] == "(v0,v1)"
        H = lts.read_prism(tmp_path / "w.tra")
        assert set(H.nodes) == {(0, True), (0, False)}

    def test_other_states_are_numbers_and_an_old_sta_goes(self, tmp_path) -> None:
        (tmp_path / "w.sta").write_text("(v)\n0:(9)\n")
        lts.write_prism(lts.from_transitions([("x", "a", "y")]), tmp_path / "w", initial="x")
        assert not (tmp_path / "w.sta").exists()
        assert set(lts.read_prism(tmp_path / "w.tra").nodes) == {0, 1}

    def test_a_dtmc(self, tmp_path) -> None:
        (tmp_path / "c.tra").write_text("2 3\n0 0 0.5\n0 1 0.5\n1 1 1\n")
        (tmp_path / "c.lab").write_text('0="init" 1="heads"\n0: 0\n1: 1\n')
        G = lts.read_prism(tmp_path / "c.tra")
        assert sorted(G.edges(keys=True)) == [(0, 0, "0"), (0, 1, "0"), (1, 1, "0")]
        assert G.graph["labels"] == {"heads": frozenset({1})}


# --------------------------------------------------------------------------
# Storm reads what we write (runs where stormpy imports; CI may install it)


@pytest.mark.parametrize(("env_id", "options", "which"), GYM, ids=lambda x: str(x)[:30])
def test_storms_pmax_on_our_drn_equals_ours(env_id, options, which, tmp_path) -> None:
    stormpy = pytest.importorskip("stormpy")
    pytest.importorskip("gymnasium")
    from stormpy import environments

    G = gym_world(env_id, options)
    targets = gym_targets(G, which)
    path = tmp_path / "world.drn"
    numbering = lts.write_drn(G, path, labels={"target": targets})
    model = stormpy.build_model_from_drn(str(path))
    assert model.nr_states == G.number_of_nodes()
    prop = stormpy.parse_properties('Pmax=? [F "target"]')[0]
    env = environments.sound()  # interval iteration: a sound bound, tighter than ours
    solver = env.solver().min_max()
    solver.relative_termination_criterion = False
    solver.precision = stormpy.Rational(1e-12)
    result = stormpy.model_checking(model, prop, only_initial_states=False, environment=env)
    storm = np.array(result.get_value_vector())
    ours = rv.return_probability(G, targets)
    by_number = np.array([ours[s] for s in sorted(numbering, key=numbering.__getitem__)])
    assert np.abs(storm - by_number).max() <= 1e-9
