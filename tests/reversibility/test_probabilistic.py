"""The probability kind of reverse (reversibility.probabilistic) through the one dispatch."""

from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.strategies import worlds
from reversibility.errors import OptionError, OptionTypeError, ProbabilityError
from reversibility.kinds import KINDS, REVERSES
from tests.reversibility.test_probability import mdp_from, random_lake, with_probabilities


def jumpy() -> nx.MultiDiGraph:
    # (0, jump) stays with probability 1/4 and falls into the trap 2 otherwise.
    return mdp_from(
        [(0, "go", 1, 1.0), (1, "back", 0, 1.0), (0, "jump", 0, 0.25), (0, "jump", 2, 0.75)]
    )


class TestTheKindIsRegistered:
    def test_it_is_one_of_the_accepted_values(self):
        assert "probability" in REVERSES
        assert KINDS["probability"].threshold == "required"


class TestClassify:
    def test_thresholds_split_the_pairs_by_their_probability(self):
        G = jumpy()
        assert rv.classify(G, reverses="probability", threshold=0.25) == {
            (0, "go"): True,
            (0, "jump"): True,
            (1, "back"): True,
        }
        assert rv.classify(G, reverses="probability", threshold=0.3)[0, "jump"] is False

    def test_the_compiled_form_gives_the_same_array(self):
        G = jumpy()
        C = lts.compile(G)
        d = rv.classify(G, reverses="probability", threshold=0.5)
        arr = rv.classify(C, reverses="probability", threshold=0.5)
        ps, pa, _ = C.pairs()
        got = {
            (C.states[s], C.actions[a]): bool(v)
            for s, a, v in zip(ps.tolist(), pa.tolist(), arr.array.tolist(), strict=True)
        }
        assert got == d

    @given(worlds(max_transitions=10), st.data())
    def test_threshold_one_is_the_strong_cyclic_strong_pair(self, G, data):
        # SPEC §10's law, through the dispatch.
        with_probabilities(G, data)
        one = rv.classify(G, reverses="probability", threshold=1.0)
        cyclic = rv.classify(G, reverses="strategies", hold="strong-cyclic", pair="strong")
        event(f"pairs reversible almost surely: {sum(one.values()) > 0}")
        assert one == cyclic

    @given(worlds(max_transitions=10), st.data(), st.sampled_from([0.0, 0.3, 0.5, 0.9, 1.0]))
    def test_classify_agrees_with_the_per_pair_answers_and_the_values(self, G, data, p):
        with_probabilities(G, data)
        values = rv.reversibility_probability(G)
        bulk = rv.classify(G, reverses="probability", threshold=p)
        ref = rv.classify_reference(G, reverses="probability", threshold=p)
        assert bulk == ref == {pair: v >= p for pair, v in values.items()}

    def test_frozenlake_values_and_verdicts_agree(self):
        G = random_lake(4, 3)
        values = rv.reversibility_probability(G)
        for p in (0.2, 0.6, 1.0):
            verdict = rv.classify(G, reverses="probability", threshold=p)
            assert verdict == {pair: v >= p for pair, v in values.items()}


class TestIsReversible:
    def test_one_pair_is_answered_locally_and_as_classify(self):
        G = jumpy()
        G.add_edge(5, 6, key="far", prob=1.0)  # another component, never read
        assert rv.is_reversible(G, 0, "jump", reverses="probability", threshold=0.25)
        assert not rv.is_reversible(G, 0, "jump", reverses="probability", threshold=0.26)
        assert not rv.is_reversible(G, 1, "jump", reverses="probability", threshold=0.0)

    def test_a_missing_probability_is_an_error_naming_the_pair(self):
        G = lts.from_transitions([(0, "a", 1), (1, "b", 0)])
        with pytest.raises(ProbabilityError, match="prob"):
            rv.is_reversible(G, 0, "a", reverses="probability", threshold=0.5)


class TestOptions:
    @pytest.mark.parametrize(
        ("options", "error", "match"),
        [
            ({"reverses": "probability"}, OptionError, "threshold is required"),
            ({"threshold": 0.5}, OptionError, "only applies to reverses='probability'"),
            ({"reverses": "probability", "threshold": 1.5}, OptionError, r"in \[0, 1\]"),
            ({"reverses": "probability", "threshold": float("nan")}, OptionError, r"\[0, 1\]"),
            ({"reverses": "probability", "threshold": "1"}, OptionTypeError, "probability"),
            ({"reverses": "probability", "threshold": 0.5, "pair": "weak"}, OptionError, "pair"),
            ({"reverses": "probability", "threshold": 0.5, "eps": 1}, OptionError, "exact"),
            (
                {"reverses": "probability", "threshold": 0.5, "hold": "strong-cyclic"},
                OptionError,
                "hold",
            ),
        ],
    )
    def test_bad_options_are_refused_by_the_definition(self, options, error, match):
        with pytest.raises(error, match=match):
            rv.classify(jumpy(), **options)


class TestCheckAndShield:
    def test_check_reports_with_a_threshold(self):
        report = rv.check(jumpy(), reverses="probability", threshold=0.5, initial={0})
        assert report.irreversible == [(0, "jump")]
        assert report.witness(0, "jump") == lts.Path(["jump"])

    def test_the_command_line_takes_a_threshold(self, tmp_path, capsys):
        from reversibility_cli import main

        path = tmp_path / "w.aut"
        G = lts.from_transitions([(0, "a", 1), (1, "b", 0)])
        G.graph["initial"] = 0
        lts.write_aut(G, path)
        # .aut files carry no probabilities: the error names the pair, exit 1.
        assert main(["check", str(path), "--reverses", "probability", "--threshold", "1"]) == 1
        assert "prob" in capsys.readouterr().err
