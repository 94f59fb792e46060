"""One definition, one dispatch, local answers (issue 13)."""

from __future__ import annotations

import dataclasses
import math

import pytest

import lts
import reversibility as rv
from lts.examples import door, slippery_ledge
from reversibility.definition import Definition
from reversibility.errors import OptionTypeError
from reversibility.kinds import KINDS, REVERSES, define, kind_of


class TestDefinition:
    def test_is_frozen(self):
        _, d = define(reverses="sequences", hold="weak")
        with pytest.raises(dataclasses.FrozenInstanceError):
            d.pair = "weak"  # type: ignore[misc]

    def test_holds_the_validated_values(self):
        kind, d = define(reverses="sequences", hold="strong", max_length=2, eps=1, budget=7)
        assert kind is KINDS["sequences"]
        assert (d.kind, d.hold, d.eps, d.max_length, d.budget) == ("sequences", "strong", 1.0, 2, 7)
        assert isinstance(d.eps, float)

    def test_a_model_selects_the_actions_kind(self):
        R = rv.ReversibilityModel(rules=[("open", "close")])
        kind, d = define(reverses=R)
        assert kind.name == "actions" and d.model is R

    def test_every_kind_is_reachable_from_reverses(self):
        assert tuple(KINDS) == REVERSES == ("actions", "sequences", "strategies", "probability")
        assert all(kind_of(name).name == name for name in REVERSES)

    def test_a_wrong_type_is_also_a_type_error(self):
        with pytest.raises(TypeError):
            define(reverses=3)
        with pytest.raises(OptionTypeError, match="eps='1'"):
            define(eps="1")
        with pytest.raises(rv.OptionError, match=r"max_length=1\.5"):
            define(reverses="sequences", hold="strong", max_length=1.5)

    def test_build_is_what_every_entry_point_uses(self):
        # The same message from each public function: validated in one place.
        for call in (
            lambda: rv.classify(door(), pair="firm"),
            lambda: rv.is_reversible(door(), "closed", "open", pair="firm"),
            lambda: rv.classify(door(), reverses="sequences", hold="weak", pair="firm"),
            lambda: rv.classify(door(), reverses="strategies", pair="firm"),
            lambda: Definition.build(KINDS["actions"], pair="firm"),
        ):
            with pytest.raises(rv.OptionError, match="pair='firm' is not accepted"):
                call()


def _island_world():
    """A small question beside a part of the world the metric cannot measure."""
    G = lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 2)])
    G.add_edges_from([("far", "far2", "x"), ("far2", "far", "y")])
    return G


def _near_only(x, y):
    if isinstance(x, str) or isinstance(y, str):
        raise AssertionError(f"the metric was asked about {x!r} and {y!r}, outside the question")
    return abs(x - y)


@pytest.fixture
def no_whole_world_compile(monkeypatch):
    """Fail if anything compiles a whole graph: a local answer compiles only its part."""

    def refuse(G):
        pytest.fail("the whole world was compiled for a local question")

    monkeypatch.setattr(lts, "compile", refuse)
    monkeypatch.setattr(lts.compiled, "compile", refuse)


@pytest.mark.usefixtures("no_whole_world_compile")
class TestLocality:
    @pytest.mark.parametrize("reverses", ["sequences", "strategies"])
    def test_is_reversible_reads_only_what_the_pair_reaches(self, reverses):
        G = _island_world()
        kw = {"hold": "weak"} if reverses == "sequences" else {}
        got = rv.is_reversible(G, 0, "a", reverses=reverses, metric=_near_only, eps=0.5, **kw)
        assert got is rv.is_reversible(
            lts.from_transitions([(0, "a", 1), (1, "b", 0), (1, "c", 2)]),
            0,
            "a",
            reverses=reverses,
            **kw,
        )

    def test_conformant_reversal_reads_only_what_the_sources_reach(self):
        G = _island_world()
        r = rv.conformant_reversal(G, 1, 0, max_length=3, metric=_near_only, eps=0.5)
        assert r.found and list(r.path) == ["b"]

    def test_return_strategy_reads_only_what_reaches_the_targets(self):
        G = _island_world()
        s = rv.return_strategy(G, {0}, guarantee="strong")
        assert sorted(s.winning, key=repr) == [0, 1]
        assert dict(s.policy) == {1: "b"}


class TestCompiledInput:
    def test_return_strategy_solves_a_compiled_world(self):
        C = lts.compile(slippery_ledge())
        s = rv.return_strategy(C, {"safe"}, guarantee="strong")
        assert sorted(s.winning) == ["edge", "safe"] and s.policy["edge"] == "back"
        g = rv.return_strategy(slippery_ledge(), {"safe"}, guarantee="strong")
        assert (s.winning, dict(s.policy), dict(s.rank)) == (
            g.winning,
            dict(g.policy),
            dict(g.rank),
        )

    def test_classify_strategies_on_a_compiled_world_needs_no_graph(self, monkeypatch):
        C = lts.compile(slippery_ledge())
        monkeypatch.setattr(lts.CompiledLTS, "to_graph", lambda self: pytest.fail("to_graph"))
        assert rv.classify(C, reverses="strategies").array.tolist() == [False, False, True]


class TestFrozenValues:
    def test_a_strategy_cannot_be_changed(self):
        s = rv.return_strategy(slippery_ledge(), {"safe"})
        with pytest.raises(TypeError):
            s.policy["fallen"] = "step"  # type: ignore[index]
        with pytest.raises(TypeError):
            s.rank["fallen"] = 0  # type: ignore[index]

    def test_a_strategy_built_from_dicts_copies_them(self):
        policy = {1: "b"}
        s = rv.Strategy("strong", frozenset({0}), frozenset({0, 1}), policy, {0: 0, 1: 1})
        policy[2] = "c"
        assert dict(s.policy) == {1: "b"}

    def test_a_plan_report_holds_a_tuple_of_steps(self):
        report = rv.check_plan(door(), "closed", ["open", "close"])
        assert isinstance(report.steps, tuple) and len(report.steps) == 2


class TestNoDeprecatedAliases:
    """The forwarders of the first redesign are gone (0.x, no release has shipped them)."""

    def test_holding_post_is_gone_and_post_action_answers(self):
        import reversibility.holding as holding

        with pytest.raises(AttributeError):
            holding.post  # noqa: B018
        assert holding.post_action(door(), "closed", "open") == {"open"}

    def test_the_pairs_module_is_gone_and_its_names_live_elsewhere(self):
        import importlib

        with pytest.raises(ModuleNotFoundError):
            importlib.import_module("reversibility.pairs")
        assert rv.is_reversible(door(), "closed", "open")
        assert tuple(KINDS) == REVERSES

    def test_an_unknown_attribute_is_still_an_attribute_error(self):
        import reversibility.holding as holding

        with pytest.raises(AttributeError):
            holding.nothing_here  # noqa: B018


def test_the_bulk_and_reference_paths_agree_on_inf_tolerances():
    G = slippery_ledge()
    for R in ("actions", "strategies"):
        assert rv.classify(G, reverses=R, eps_prime=math.inf) == rv.classify_reference(
            G, reverses=R, eps_prime=math.inf
        )
