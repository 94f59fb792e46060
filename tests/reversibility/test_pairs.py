"""Reversible state-action pairs: the four definitions (SPEC §2.4, paper §II)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.examples import door, slippery_ledge, wheel_line
from lts.metrics import manhattan
from lts.strategies import worlds
from reversibility import ReversibilityModel, Shift, candidate_reverses, is_reversible

DEFINITIONS = list(itertools.product(["strong", "weak"], ["strong", "weak"]))  # (pair, hold)


def four_definitions_world():
    """One source per verdict pattern over (SS, SW, WS, WW) = (pair, hold).

    * ``p``: outcome ``p1`` returns surely, ``p2`` only maybe -> (F, T, T, T)
    * ``q``: both outcomes return only maybe -> (F, T, F, T)
    * ``r``: ``r1`` returns surely, ``r2`` never -> (F, F, T, T)
    * ``u``: ``u1`` returns maybe, ``u2`` never -> (F, F, F, T)
    * ``v``: the one outcome returns surely -> (T, T, T, T)
    """
    return lts.from_transitions(
        [
            ("p", "a", "p1"),
            ("p", "a", "p2"),
            ("p1", "b", "p"),
            ("p2", "b", "p"),
            ("p2", "b", "sink"),
            ("q", "a", "q1"),
            ("q", "a", "q2"),
            ("q1", "b", "q"),
            ("q1", "b", "sink"),
            ("q2", "c", "q"),
            ("q2", "c", "sink"),
            ("r", "a", "r1"),
            ("r", "a", "r2"),
            ("r1", "b", "r"),
            ("u", "a", "u1"),
            ("u", "a", "u2"),
            ("u1", "b", "u"),
            ("u1", "b", "sink"),
            ("v", "a", "v1"),
            ("v1", "b", "v"),
        ]
    )


VERDICTS = {
    # (SS, SW, WS, WW) in the order of DEFINITIONS
    "p": (False, True, True, True),
    "q": (False, True, False, True),
    "r": (False, False, True, True),
    "u": (False, False, False, True),
    "v": (True, True, True, True),
}


class TestFourDefinitions:
    @pytest.mark.parametrize("source", sorted(VERDICTS))
    def test_verdicts(self, source):
        G = four_definitions_world()
        got = tuple(is_reversible(G, source, "a", pair=p, hold=h) for p, h in DEFINITIONS)
        assert got == VERDICTS[source]

    def test_every_two_definitions_are_told_apart_by_some_pair(self):
        columns = list(zip(*VERDICTS.values(), strict=True))
        for i, j in itertools.combinations(range(4), 2):
            assert columns[i] != columns[j], (DEFINITIONS[i], DEFINITIONS[j])

    @pytest.mark.parametrize(("pair", "hold"), DEFINITIONS)
    def test_classify_agrees_with_is_reversible(self, pair, hold):
        G = four_definitions_world()
        result = rv.classify(G, pair=pair, hold=hold)
        k = DEFINITIONS.index((pair, hold))
        for source, verdicts in VERDICTS.items():
            assert result[(source, "a")] is verdicts[k]
        assert result == rv.classify_reference(G, pair=pair, hold=hold)

    def test_the_slippery_ledge(self):
        G = slippery_ledge()
        assert not is_reversible(G, "safe", "step")
        assert is_reversible(G, "safe", "step", pair="weak")
        assert is_reversible(G, "edge", "wait")

    def test_eps_prime_inf_pools_the_outcomes(self):
        # With the target ignored every outcome counts for every reversibility:
        # p's outcomes must all return under one action.
        G = four_definitions_world()
        assert is_reversible(G, "p", "a", pair="weak", hold="strong")
        assert not is_reversible(G, "p", "a", pair="weak", hold="strong", eps_prime=math.inf)
        assert is_reversible(G, "p", "a", pair="strong", hold="weak", eps_prime=math.inf)
        # In the paper's setting (ε' = inf) strong and weak pairs coincide.
        for s in VERDICTS:
            for h in ("strong", "weak"):
                assert is_reversible(
                    G, s, "a", pair="strong", hold=h, eps_prime=math.inf
                ) == is_reversible(G, s, "a", pair="weak", hold=h, eps_prime=math.inf)

    def test_tolerances_under_manhattan(self):
        G = lts.from_transitions([((0, 0), "a", (1, 0)), ((1, 0), "b", (1, 1))])
        assert not is_reversible(G, (0, 0), "a", metric=manhattan, eps=1)
        assert is_reversible(G, (0, 0), "a", metric=manhattan, eps=2)


class TestPairsWithoutUndo:
    def test_an_action_that_is_not_enabled_is_not_reversible(self):
        G = door()
        for p, h in DEFINITIONS:
            assert not is_reversible(G, "broken", "open", pair=p, hold=h)
            assert not is_reversible(G, "closed", "close", pair=p, hold=h)

    def test_a_state_not_in_the_world_is_an_error(self):
        with pytest.raises(lts.LtsError, match="'attic' is not a state"):
            is_reversible(door(), "attic", "open")

    def test_an_irreversible_action(self):
        assert not is_reversible(door(), "closed", "break", pair="weak", hold="weak")


class TestModelsAsReverses:
    def test_only_the_models_reverses_count(self):
        G = wheel_line(3)
        R = ReversibilityModel()
        R.add_rule((100, 100), (-100, -100), expect=Shift((100, 100)))
        assert is_reversible(G, (0, 0), (100, 100), reverses=R)
        assert not is_reversible(G, (100, 100), (-100, -100), reverses=R)
        assert is_reversible(G, (100, 100), (-100, -100))

    def test_a_model_that_expects_the_wrong_target(self):
        G = wheel_line(2)
        R = ReversibilityModel(rules=[((100, 100), (-100, -100), Shift((300, 300)))])
        assert not is_reversible(G, (0, 0), (100, 100), reverses=R)

    def test_a_model_with_sequence_reverses(self):
        G = lts.from_transitions([(0, "a", 1), (1, "b", 2), (2, "c", 0)])
        R = ReversibilityModel([(0, "a", 1, lts.Path("bc"))])
        assert is_reversible(G, 0, "a", reverses=R)
        assert not is_reversible(G, 0, "a")


class TestCandidateReverses:
    def test_actions_enabled_at_a_counted_outcome(self):
        G = lts.from_transitions([(0, "a", 1), (0, "a", 2), (1, "b", 0), (2, "c", 0)])
        assert candidate_reverses(G, 0, "a", 1) == {"b"}
        assert candidate_reverses(G, 0, "a", 1, eps_prime=math.inf) == {"b", "c"}

    def test_a_models_reverses(self):
        R = ReversibilityModel([(0, "a", 1, "z")])
        assert candidate_reverses(door(), 0, "a", 1, reverses=R) == {"z"}

    @given(worlds(), st.data())
    def test_no_other_single_action_can_hold(self, G, data):
        # The candidate set is exact: an action outside it never holds, weakly or strongly.
        if not G.number_of_edges():
            return
        s, a, t = data.draw(st.sampled_from(sorted(lts.transitions(G), key=repr)))
        found = candidate_reverses(G, s, a, t)
        for b in ("a", "b", "c"):
            if b not in found:
                assert not rv.holds(G, (s, a, t, b), strength="weak")


class TestOptions:
    def test_unknown_reverses_lists_the_accepted_ones(self):
        with pytest.raises(ValueError, match=r"reverses='everything'.*'actions'.*model"):
            is_reversible(door(), "closed", "open", reverses="everything")
        with pytest.raises(rv.OptionError, match="reverses=3"):
            rv.classify(door(), reverses=3)

    @pytest.mark.parametrize(("name", "value"), [("pair", "firm"), ("hold", "loose")])
    def test_unknown_pair_or_hold(self, name, value):
        with pytest.raises(rv.OptionError, match=f"{name}='{value}'"):
            is_reversible(door(), "closed", "open", **{name: value})
        with pytest.raises(rv.OptionError, match=f"{name}='{value}'"):
            rv.classify(door(), **{name: value})

    def test_max_length_only_applies_to_sequences(self):
        with pytest.raises(
            rv.OptionError, match="max_length=3 only applies to reverses='sequences'"
        ):
            is_reversible(door(), "closed", "open", max_length=3)
        with pytest.raises(rv.OptionError, match="only applies to reverses='sequences'"):
            rv.classify(door(), max_length=3)
        R = ReversibilityModel()
        with pytest.raises(rv.OptionError, match="only applies"):
            rv.classify(door(), reverses=R, max_length=3)

    def test_negative_tolerance(self):
        with pytest.raises(rv.OptionError, match="eps=-1"):
            is_reversible(door(), "closed", "open", eps=-1)
        with pytest.raises(rv.OptionError, match=r"eps_prime=-0\.5"):
            rv.classify(door(), eps_prime=-0.5)

    def test_a_registered_kind_is_dispatched_and_not_taken_for_actions(self, monkeypatch):
        # A new kind of reverses is one Kind in the registry; classify and
        # is_reversible must send its questions there, never to the
        # single-action code, and candidate_reverses has no candidates for it.
        from reversibility import kinds
        from reversibility.definition import Kind

        seen = []

        def classify_world(C, d, graph):
            seen.append(("classify", d.kind, d.pair))
            return np.zeros(len(C.pairs().src), dtype=bool)

        def answer(G, s, a, d):
            seen.append(("answer", d.kind, s, a))
            return True

        novel = Kind(
            "novel", ("strong", "weak"), "none", "novel returns take none", classify_world, answer
        )
        monkeypatch.setitem(kinds.KINDS, "novel", novel)
        assert rv.classify(door(), reverses="novel") == dict.fromkeys(rv.classify(door()), False)
        assert is_reversible(door(), "closed", "open", reverses="novel", pair="weak")
        assert seen == [("classify", "novel", "strong"), ("answer", "novel", "closed", "open")]
        with pytest.raises(rv.OptionError, match="novel returns take none"):
            rv.classify(door(), reverses="novel", max_length=2)
        with pytest.raises(rv.OptionError, match="'probability', 'novel' or a reversibility model"):
            rv.classify(door(), reverses="x")
        with pytest.raises(rv.OptionError, match="no finite set of candidates"):
            candidate_reverses(door(), "closed", "open", "open", reverses="novel")
