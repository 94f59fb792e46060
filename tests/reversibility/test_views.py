"""Tests of reversibility.views: the answers on arrays, read as read-only mappings.

``classify`` returns one type, :class:`reversibility.Verdicts`, for a graph and
a compiled world alike; it must read like the dictionary it replaces, equal
it, and hold no Python object per pair until it is read whole.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest
from hypothesis import given

import lts
import reversibility as rv
from lts.compiled import CompiledLTS, IntegerStates
from lts.examples import door, slippery_ledge
from lts.strategies import worlds
from reversibility.views import PairMapping, StateMapping


class TestVerdicts:
    def test_one_type_for_a_graph_and_a_compiled_world(self) -> None:
        G = door()
        on_graph, on_arrays = rv.classify(G), rv.classify(lts.compile(G))
        assert type(on_graph) is type(on_arrays) is rv.Verdicts
        assert on_graph == on_arrays
        assert on_graph.array.tolist() == on_arrays.array.tolist() == [True, False, True]

    def test_reads_like_the_dictionary(self) -> None:
        v = rv.classify(slippery_ledge())
        expected = {("safe", "step"): False, ("edge", "back"): False, ("edge", "wait"): True}
        assert repr(v) == repr(expected)
        assert v == expected and expected == v and dict(v) == expected
        assert list(v) == list(expected) and len(v) == 3
        assert list(v.items()) == list(expected.items())
        assert list(v.values()) == list(expected.values())
        assert v.get(("fallen", "step")) is None and ("safe", "step") in v
        assert v != {("safe", "step"): True}
        assert isinstance(v, Mapping)

    def test_read_only(self) -> None:
        v = rv.classify(door())
        with pytest.raises(TypeError):
            v["closed", "break"] = True  # type: ignore[index]
        with pytest.raises(AttributeError):
            v.array = np.zeros(3, dtype=bool)  # type: ignore[misc]
        with pytest.raises(ValueError):
            v.array[0] = False
        with pytest.raises(TypeError):
            hash(v)

    def test_aligned_with_the_pairs_of_its_world(self) -> None:
        C = lts.compile(slippery_ledge())
        v = rv.classify(C)
        assert v.world is C and v.pairs is C.pairs()
        ps, pa, _ = C.pairs()
        keys = [(C.states[s], C.actions[a]) for s, a in zip(ps.tolist(), pa.tolist(), strict=True)]
        assert list(v) == keys
        assert [v[k] for k in keys] == v.array.tolist()

    def test_a_lookup_builds_no_dictionary(self) -> None:
        v = rv.classify(lts.compile(door()))
        assert v["closed", "break"] is False and v["open", "close"] is True
        with pytest.raises(KeyError):
            v["broken", "break"]
        with pytest.raises(KeyError):
            v["closed", "fly"]
        with pytest.raises(KeyError):
            v["closed"]
        assert v._whole is None  # white-box: looked up by search, not by a dict of all pairs
        dict(v)
        assert v._whole is not None

    def test_integer_states_held_as_an_array(self) -> None:
        states = IntegerStates(np.array([40, 10, 30]))
        C = CompiledLTS.from_arrays(3, [0, 1, 2], [0, 0, 0], [1, 0, 2], states=states)
        v = rv.classify(C)
        assert v[40, 0] is True and v[10, 0] is True and v[30, 0] is True
        with pytest.raises(KeyError):
            v[20, 0]
        assert v._whole is None
        assert dict(v) == {(40, 0): True, (10, 0): True, (30, 0): True}

    @given(G=worlds(min_transitions=1))
    def test_equals_the_dictionary_of_its_pairs(self, G: Any) -> None:
        v = rv.classify(G)
        C = v.world
        assert v == C.pair_dict(v.array)
        assert all(v[p] == ok for p, ok in C.pair_dict(v.array).items())


class TestPairAndStateMappings:
    def test_a_pair_mapping_of_numbers(self) -> None:
        C = lts.compile(lts.from_transitions([(0, "a", 1), (1, "b", 0)]))
        m = PairMapping(C, [0.25, 1.0])
        assert m[0, "a"] == 0.25 and isinstance(m[0, "a"], float)
        assert repr(m) == "{(0, 'a'): 0.25, (1, 'b'): 1.0}"

    def test_a_state_mapping_over_some_states(self) -> None:
        m = StateMapping(["a", "b", "c"], np.array([3, 1]), where=np.array([0, 2]))
        assert dict(m) == {"a": 3, "c": 1} and m["c"] == 1 and isinstance(m["c"], int)
        with pytest.raises(KeyError):
            m["b"]

    def test_a_state_mapping_of_labels(self) -> None:
        m = StateMapping(["x", "y"], [1, 0], labels=["go", "stay"])
        assert dict(m) == {"x": "stay", "y": "go"}

    def test_integer_states_are_found_without_a_dictionary(self) -> None:
        states = IntegerStates(range(5, 9))
        m = StateMapping(states, np.array([1.5, 2.5]), where=np.array([1, 3]))
        assert m[6] == 1.5 and m[8] == 2.5
        for missing in (5, 9, "x"):
            with pytest.raises(KeyError):
                m[missing]
        assert m._index is None  # white-box: arithmetic, not a dict of every state


class TestRecordsAreFrozen:
    def test_a_check_report_hands_out_lists_and_keeps_its_definition(self) -> None:
        report = rv.check(door())
        # SPEC: lists of (s, a); each read is a new list, so changing it changes nothing.
        assert isinstance(report.reversible, list) and isinstance(report.irreversible, list)
        report.irreversible.clear()
        assert report.irreversible == [("closed", "break")]
        assert isinstance(report.definition, rv.Definition)
        assert report.definition.kind == "actions" and report.definition.hold == "strong"
        with pytest.raises(AttributeError):
            report.irreversible = ()  # type: ignore[misc]
        with pytest.raises(AttributeError):
            report.extra = 1  # type: ignore[attr-defined]

    def test_the_report_prints_the_definition_as_before(self) -> None:
        report = rv.check(door(), reverses="sequences", hold="strong", max_length=3)
        assert report.summary().endswith("(strong pairs, strong holding, reverses=sequences)")
        assert report.to_dict()["options"] == {
            "reverses": "sequences",
            "pair": "strong",
            "hold": "strong",
            "metric": None,
            "eps": 0.0,
            "eps_prime": 0.0,
            "max_length": 3,
        }

    def test_the_shield_carries_its_definition(self) -> None:
        gym = pytest.importorskip("gymnasium")
        from reversibility.shield import ReversibilityShield

        env = gym.make("CliffWalking-v1")
        shield = ReversibilityShield(env, world=lts.from_gymnasium(env), pair="weak", hold="weak")
        assert shield.definition == rv.Definition.build(
            rv.kinds.KINDS["actions"], pair="weak", hold="weak"
        )

    def test_a_strategy_holds_read_only_mappings(self) -> None:
        s = rv.return_strategy(slippery_ledge(), {"safe"}, hold="strong")
        assert isinstance(s.policy, Mapping) and isinstance(s.rank, Mapping)
        assert dict(s.policy) == {"edge": "back"} and dict(s.rank) == {"safe": 0, "edge": 1}
        with pytest.raises(TypeError):
            s.policy["safe"] = "step"  # type: ignore[index]

    def test_the_policy_of_state_values_is_a_mapping_in_both_cases(self) -> None:
        G = lts.from_transitions([])
        G.add_edge(0, 1, key="a", prob=1.0)
        G.add_edge(1, 2, key="b", prob=1.0)
        unbounded = rv.return_probability(G, {2}, policy=True).policy
        bounded = rv.return_probability(G, {2}, within=2, policy=True).policy
        assert isinstance(unbounded, Mapping) and isinstance(bounded, Mapping)
        assert dict(unbounded) == {0: "a", 1: "b"}
        assert dict(bounded) == {(1, 1): "b", (2, 0): "a", (2, 1): "b"}


class TestOneWordForHolding:
    def test_holds_takes_hold_and_its_spec_alias(self) -> None:
        G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "b", 2)])
        r = rv.Reversibility(0, "a", 1, "b")
        assert rv.holds(G, r, hold="weak") is rv.holds(G, r, strength="weak") is True
        assert rv.holds(G, r) is rv.holds(G, r, hold="strong") is False
        with pytest.raises(rv.errors.OptionTypeError, match="one option"):
            rv.holds(G, r, hold="weak", strength="weak")

    def test_return_strategy_takes_hold_and_its_spec_alias(self) -> None:
        G = slippery_ledge()
        assert (
            rv.return_strategy(G, {"safe"}, hold="weak").winning
            == rv.return_strategy(G, {"safe"}, guarantee="weak").winning
        )
        with pytest.raises(rv.errors.OptionTypeError, match="one option"):
            rv.return_strategy(G, {"safe"}, hold="weak", guarantee="weak")
        with pytest.raises(rv.OptionError, match="guarantee='sure'"):
            rv.return_strategy(G, {"safe"}, guarantee="sure")

    def test_classify_takes_the_budget_of_the_conformant_search(self) -> None:
        from lts.examples import pushing_corridor

        G = pushing_corridor()
        with pytest.raises(rv.SearchBudgetExceeded):
            rv.classify(G, reverses="sequences", hold="strong", max_length=12, budget=2)
        with pytest.raises(rv.SearchBudgetExceeded):
            rv.is_reversible(
                G,
                (0, 0, 1),
                "forward",
                reverses="sequences",
                hold="strong",
                max_length=12,
                budget=2,
            )
