"""Every public function of ``reversibility`` refuses bad values with the project's errors.

The sweep enumerates ``__all__`` of ``reversibility`` and of each of its
public submodules (and the public methods of the classes they export), so a
new public function without a case here fails
:func:`test_every_public_callable_has_a_case`. Each case calls a function
with one bad value and names the kind of error expected:

* ``TYPE``: a :class:`~lts.ReversibilityError` that is also a :class:`TypeError`;
* ``VALUE``: a :class:`~lts.ReversibilityError` that is also a :class:`ValueError`;
* ``HYPOTHESIS``: Hypothesis's ``InvalidArgument`` (its API style, for strategies).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import strategies as st

import lts
import reversibility as rv
import reversibility.bulk
import reversibility.candidates
import reversibility.checking
import reversibility.classification
import reversibility.definition
import reversibility.drawing
import reversibility.empirical
import reversibility.errors
import reversibility.examples
import reversibility.explain
import reversibility.holding
import reversibility.kinds
import reversibility.model
import reversibility.plans
import reversibility.probability
import reversibility.probability.queries
import reversibility.probability.results
import reversibility.returns
import reversibility.reversals
import reversibility.shield
import reversibility.side_effects
import reversibility.testing
import reversibility.views
from lts.metrics import manhattan
from reversibility import Reversibility, ReversibilityLearner, ReversibilityModel
from reversibility.empirical import NearestIndex
from reversibility.examples import LavaGrid, TextBuffer
from reversibility.kinds import KINDS
from tests.misuse import (
    assert_every_callable_has_a_case,
    assert_exempt_take_no_parameters,
    assert_misuse,
    case_params,
    public_callables,
)

gym = pytest.importorskip("gymnasium")

MODULES = [
    rv,
    reversibility.bulk,
    reversibility.candidates,
    reversibility.checking,
    reversibility.classification,
    reversibility.definition,
    reversibility.drawing,
    reversibility.empirical,
    reversibility.errors,
    reversibility.examples,
    reversibility.explain,
    reversibility.holding,
    reversibility.kinds,
    reversibility.model,
    reversibility.plans,
    reversibility.probability,
    reversibility.probability.queries,
    reversibility.probability.results,
    reversibility.returns,
    reversibility.reversals,
    reversibility.shield,
    reversibility.side_effects,
    reversibility.testing,
    reversibility.views,
]

TYPE, VALUE, HYPOTHESIS = "type", "value", "hypothesis"

G = lts.from_transitions([(0, "a", 1), (1, "b", 0)])
V = lts.from_transitions([((0, 0), "r", (1, 0)), ((1, 0), "l", (0, 0))])
R = Reversibility(0, "a", 1, "b")
NAN = math.nan
LAYOUT = "#####\n#A.L#\n#...#\n#####"


def _mdp() -> nx.MultiDiGraph:
    M = nx.MultiDiGraph()
    M.add_edge(0, 1, key="a", prob=0.5)
    M.add_edge(0, 0, key="a", prob=0.5)
    M.add_edge(1, 0, key="b", prob=1.0)
    return M


P = _mdp()


@functools.cache
def _env_world() -> tuple[Any, nx.MultiDiGraph]:
    env = gym.make("CliffWalking-v1")
    return env, lts.from_gymnasium(env)


def _shield(**options: Any) -> Any:
    env, world = _env_world()
    return reversibility.shield.ReversibilityShield(env, world=world, **options)


def _shield_of(world: nx.MultiDiGraph) -> Any:
    return reversibility.shield.ReversibilityShield(_env_world()[0], world=world)


def _return_shield(**options: Any) -> Any:
    options.setdefault("learner", reversibility.shield.ReturnLearner())
    return reversibility.shield.ReversibilityShield(_env_world()[0], **options)


def _learner(**options: Any) -> ReversibilityLearner:
    return ReversibilityLearner(**{"delta": 1, "eps": 1, **options})


def _learned() -> ReversibilityLearner:
    learner = _learner()
    learner.remember((0,), "a", 0.0)
    return learner


# Public callables that take no value that could be bad, with the reason.
NO_BAD_VALUES = {
    "reversibility.checking.CheckReport": "the record check() builds from a validated world",
    "reversibility.explain.Explanation": "the record explain() builds from a validated pair",
    "reversibility.explain.Explanation.line": "takes no parameters",
    "reversibility.shield.ReturnLearner.outcomes": "takes no parameters",
    "reversibility.explain.Explanation.lines": "takes no parameters",
    "reversibility.explain.Explanation.to_dict": "takes no parameters",
    "reversibility.explain.Alternative": "the record explain() builds for each definition tried",
    "reversibility.explain.Alternative.to_dict": "takes no parameters",
    "reversibility.checking.CheckReport.summary": "takes no parameters",
    "reversibility.checking.CheckReport.to_dict": "takes no parameters",
    "reversibility.reversals.ConformantResult": "the record conformant_reversal() returns",
    "reversibility.definition.Definition": "a frozen record; Definition.build validates it",
    "reversibility.definition.Kind": "the registry's record, built once per kind by the library",
    "reversibility.model.ModelBase": "takes no parameters",
    "reversibility.model.ModelBase.reverses_for": "abstract (NotImplementedError by convention)",
    "reversibility.model.ModelBase.explicit": "takes no parameters",
    "reversibility.model.ReversibilityModel.explicit": "takes no parameters",
    "reversibility.plans.PlanReport": "the record check_plan() returns",
    "reversibility.plans.PlanStep": "the record check_plan() returns",
    "reversibility.holding.Reversibility": "a named tuple; as_reversibility and models validate",
    "reversibility.model.Rule": "a named tuple; ReversibilityModel.add_rule validates",
    "reversibility.returns.Strategy": "the record return_strategy() returns",
    "reversibility.empirical.Comparison": "the record compare() returns",
    "reversibility.empirical.Comparison.to_markdown": "takes no parameters",
    "reversibility.empirical.Prediction": "the record ReversibilityLearner.explain returns",
    "reversibility.empirical.RuleReport": "the record compare() fills",
    "reversibility.examples.LavaGrid.copy": "takes no parameters",
    "reversibility.examples.LavaGrid.state": "takes no parameters",
    "reversibility.examples.TextBuffer.undo": "takes no parameters",
    "reversibility.probability.results.Regions": "the record probability_regions() returns",
    "reversibility.views.Verdicts.items": "takes no parameters",
    "reversibility.testing.ReversibilityMachine": "takes no parameters",
    "reversibility.testing.ReversibilityMachine.snapshot": "abstract (NotImplementedError)",
    "reversibility.side_effects.GridEnv.world": "takes no parameters",
}

# Public callables known to accept bad values, each with the strict xfail test
# that fails once they are fixed (and then moves into CASES).
KNOWN_GAPS: dict[str, str] = {}

# name -> list of (description, call, kind)
CASES: dict[str, list[tuple[str, Callable[[], Any], str]]] = {
    # classification
    "reversibility.classification.classify": [
        ("None world", lambda: rv.classify(None), TYPE),
        ("a DiGraph", lambda: rv.classify(nx.DiGraph()), TYPE),
        ("metric a string", lambda: rv.classify(G, metric="manhattan"), TYPE),
        ("unknown reverses", lambda: rv.classify(G, reverses="paths"), VALUE),
        ("eps a string", lambda: rv.classify(G, eps="1"), TYPE),
        ("eps NaN", lambda: rv.classify(G, eps=NAN), VALUE),
        ("pair None", lambda: rv.classify(G, pair=None), TYPE),
    ],
    "reversibility.classification.classify_reference": [
        ("None world", lambda: rv.classify_reference(None), TYPE),
        ("metric a string", lambda: rv.classify_reference(G, metric="manhattan"), TYPE),
        (
            "metric a string, no pairs",
            lambda: rv.classify_reference(lts.from_transitions([]), metric="x"),
            TYPE,
        ),
        ("hold unknown", lambda: rv.classify_reference(G, hold="firm"), VALUE),
    ],
    "reversibility.classification.is_reversible": [
        ("None world", lambda: rv.is_reversible(None, 0, "a"), TYPE),
        ("unhashable state", lambda: rv.is_reversible(G, [0], "a"), TYPE),
        ("unknown state", lambda: rv.is_reversible(G, 9, "a"), VALUE),
        ("unhashable action", lambda: rv.is_reversible(G, 0, ["a"]), TYPE),
        (
            "unhashable state, sequences",
            lambda: rv.is_reversible(G, [0], "a", reverses="sequences", hold="weak"),
            TYPE,
        ),
        (
            "unhashable action, sequences",
            lambda: rv.is_reversible(G, 0, {}, reverses="sequences", hold="weak"),
            TYPE,
        ),
        (
            "unhashable state, strategies",
            lambda: rv.is_reversible(G, [0], "a", reverses="strategies"),
            TYPE,
        ),
        (
            "unknown state, strategies",
            lambda: rv.is_reversible(G, 9, "a", reverses="strategies"),
            VALUE,
        ),
        ("metric a string", lambda: rv.is_reversible(G, 0, "a", metric="manhattan"), TYPE),
        ("max_length a float", lambda: rv.is_reversible(G, 0, "a", max_length=1.5), TYPE),
    ],
    "reversibility.classification.enabled_pairs": [
        ("None", lambda: reversibility.classification.enabled_pairs(None), TYPE),
    ],
    # reversals
    "reversibility.reversals.conformant_reversal": [
        ("None world", lambda: rv.conformant_reversal(None, 0, 0, max_length=2), TYPE),
        ("unhashable source", lambda: rv.conformant_reversal(G, [0], 0, max_length=2), TYPE),
        ("unhashable target", lambda: rv.conformant_reversal(G, 0, [0], max_length=2), TYPE),
        ("unknown source", lambda: rv.conformant_reversal(G, {9}, 0, max_length=2), VALUE),
        ("unknown target", lambda: rv.conformant_reversal(G, 0, 9, max_length=2), VALUE),
        ("empty belief", lambda: rv.conformant_reversal(G, set(), 0, max_length=2), VALUE),
        ("no max_length", lambda: rv.conformant_reversal(G, 0, 0, max_length=None), VALUE),
        ("max_length a float", lambda: rv.conformant_reversal(G, 0, 0, max_length=2.0), TYPE),
        (
            "budget a string",
            lambda: rv.conformant_reversal(G, 0, 0, max_length=2, budget="x"),
            TYPE,
        ),
        (
            "metric a string",
            lambda: rv.conformant_reversal(G, 0, 0, max_length=2, metric="m"),
            TYPE,
        ),
    ],
    "reversibility.reversals.shortest_reversal": [
        ("None world", lambda: rv.shortest_reversal(None, 0, 0), TYPE),
        ("unhashable source", lambda: rv.shortest_reversal(G, [0], 0), TYPE),
        ("unknown target", lambda: rv.shortest_reversal(G, 0, 9), VALUE),
        ("negative max_length", lambda: rv.shortest_reversal(G, 0, 0, max_length=-1), VALUE),
        ("metric a string", lambda: rv.shortest_reversal(G, 0, 0, metric="manhattan"), TYPE),
    ],
    # returns
    "reversibility.returns.return_strategy": [
        ("None world", lambda: rv.return_strategy(None, {0}), TYPE),
        ("targets None", lambda: rv.return_strategy(G, None), TYPE),
        ("unhashable target", lambda: rv.return_strategy(G, [[0]]), TYPE),
        ("unknown target", lambda: rv.return_strategy(G, [9]), VALUE),
        ("a state as targets", lambda: rv.return_strategy(G, 0), VALUE),
        ("guarantee unknown", lambda: rv.return_strategy(G, {0}, guarantee="x"), VALUE),
        ("hold unknown", lambda: rv.return_strategy(G, {0}, hold="x"), VALUE),
        (
            "hold and guarantee both",
            lambda: rv.return_strategy(G, {0}, hold="weak", guarantee="weak"),
            TYPE,
        ),
    ],
    # plans
    "reversibility.plans.check_plan": [
        ("None world", lambda: rv.check_plan(None, 0, ["a"]), TYPE),
        ("unhashable start", lambda: rv.check_plan(G, [0], ["a"]), TYPE),
        ("unknown start", lambda: rv.check_plan(G, 9, ["a"]), VALUE),
        ("unhashable home", lambda: rv.check_plan(G, 0, ["a"], home=[1]), TYPE),
        ("plan None", lambda: rv.check_plan(G, 0, None), TYPE),
        ("plan an int", lambda: rv.check_plan(G, 0, 5), TYPE),
        ("unhashable action", lambda: rv.check_plan(G, 0, [["a"]]), TYPE),
        ("metric a string", lambda: rv.check_plan(G, 0, ["a"], metric="manhattan"), TYPE),
        ("hold unknown", lambda: rv.check_plan(G, 0, ["a"], hold="x"), VALUE),
    ],
    # pairs
    "reversibility.candidates.candidate_reverses": [
        ("None world", lambda: rv.candidate_reverses(None, 0, "a", 1), TYPE),
        ("unhashable state", lambda: rv.candidate_reverses(G, [0], "a", 1), TYPE),
        ("unknown state", lambda: rv.candidate_reverses(G, 9, "a", 1), VALUE),
        ("metric a string", lambda: rv.candidate_reverses(G, 0, "a", 1, metric="m"), TYPE),
        ("eps_prime negative", lambda: rv.candidate_reverses(G, 0, "a", 1, eps_prime=-1), VALUE),
        (
            "reverses sequences",
            lambda: rv.candidate_reverses(G, 0, "a", 1, reverses="sequences"),
            VALUE,
        ),
    ],
    # holding
    "reversibility.holding.as_reversibility": [
        ("None", lambda: rv.as_reversibility(None), VALUE),
        ("a pair", lambda: rv.as_reversibility(("s", "a")), VALUE),
    ],
    "reversibility.holding.Reversibility.from_pairs": [
        ("None", lambda: Reversibility.from_pairs(None), TYPE),
        ("flat", lambda: Reversibility.from_pairs((0, "a", 1, "b")), TYPE),
    ],
    "reversibility.holding.forward_outcomes": [
        ("None world", lambda: rv.forward_outcomes(None, R), TYPE),
        ("eps_prime negative", lambda: rv.forward_outcomes(G, R, eps_prime=-1), VALUE),
        ("metric a string", lambda: rv.forward_outcomes(G, R, metric="manhattan"), TYPE),
        ("unknown source", lambda: rv.forward_outcomes(G, Reversibility(9, "a", 1, "b")), VALUE),
    ],
    "reversibility.holding.holds": [
        ("None world", lambda: rv.holds(None, R), TYPE),
        ("r None", lambda: rv.holds(G, None), VALUE),
        ("strength unknown", lambda: rv.holds(G, R, strength="x"), VALUE),
        ("hold unknown", lambda: rv.holds(G, R, hold="x"), VALUE),
        ("hold and strength both", lambda: rv.holds(G, R, hold="weak", strength="weak"), TYPE),
        ("metric a string", lambda: rv.holds(G, R, metric="manhattan"), TYPE),
        ("unknown source", lambda: rv.holds(G, Reversibility(9, "a", 1, "b")), VALUE),
        (
            "unhashable source",
            lambda: rv.holds(G, Reversibility([0], "a", 1, "b")),  # type: ignore[arg-type]
            TYPE,
        ),
    ],
    "reversibility.holding.holds_strongly": [
        ("metric a string", lambda: rv.holds_strongly(G, R, metric="m"), TYPE),
        ("eps NaN", lambda: rv.holds_strongly(G, R, eps=NAN), VALUE),
    ],
    "reversibility.holding.holds_weakly": [
        ("metric a string", lambda: rv.holds_weakly(G, R, metric="m"), TYPE),
        ("eps a string", lambda: rv.holds_weakly(G, R, eps="0"), TYPE),
    ],
    "reversibility.holding.post_action": [
        ("None world", lambda: reversibility.holding.post_action(None, 0, "a"), TYPE),
        ("unhashable state", lambda: reversibility.holding.post_action(G, [0], "a"), TYPE),
        ("unknown state", lambda: reversibility.holding.post_action(G, 9, "a"), VALUE),
    ],
    # model
    "reversibility.model.ModelBase.candidates": [
        ("None world", lambda: ReversibilityModel().candidates(None), TYPE),
    ],
    "reversibility.model.ModelBase.prune": [
        ("None world", lambda: ReversibilityModel().prune(None), TYPE),
        ("hold unknown", lambda: ReversibilityModel().prune(G, hold="x"), VALUE),
        ("metric a string", lambda: ReversibilityModel().prune(G, metric="manhattan"), TYPE),
        ("eps negative", lambda: ReversibilityModel().prune(G, eps=-1), VALUE),
    ],
    "reversibility.model.ReversibilityModel": [
        ("entries an int", lambda: ReversibilityModel(entries=5), TYPE),
        ("entries a string", lambda: ReversibilityModel(entries="abcd"), TYPE),
        ("an entry an int", lambda: ReversibilityModel(entries=[5]), VALUE),
        ("rules an int", lambda: ReversibilityModel(rules=5), TYPE),
        ("a rule an int", lambda: ReversibilityModel(rules=[5]), TYPE),
        ("a rule of one", lambda: ReversibilityModel(rules=[("a",)]), TYPE),
        ("unhashable rule action", lambda: ReversibilityModel(rules=[([], "b")]), TYPE),
    ],
    "reversibility.model.ReversibilityModel.add": [
        ("None", lambda: ReversibilityModel().add(None), VALUE),
        ("unhashable source", lambda: ReversibilityModel().add(([0], "a", 1, "b")), TYPE),
    ],
    "reversibility.model.ReversibilityModel.add_rule": [
        ("unhashable action", lambda: ReversibilityModel().add_rule([], "b"), TYPE),
        ("expect an int", lambda: ReversibilityModel().add_rule("a", "b", expect=3), TYPE),
    ],
    "reversibility.model.ReversibilityModel.reverses_for": [
        ("unhashable source", lambda: ReversibilityModel().reverses_for([], "a", 1), TYPE),
        ("unhashable action", lambda: ReversibilityModel().reverses_for(0, {}, 1), TYPE),
    ],
    "reversibility.model.Rule.matches": [
        ("None", lambda: rv.Rule("a", "b").matches(None), VALUE),
    ],
    "reversibility.model.Shift": [
        ("None", lambda: rv.Shift(None), TYPE),
        ("a string", lambda: rv.Shift("12"), TYPE),
        ("string coordinates", lambda: rv.Shift(["x"]), TYPE),
        ("NaN", lambda: rv.Shift([NAN]), VALUE),
    ],
    # checking
    "reversibility.checking.check": [
        ("None world", lambda: rv.check(None), TYPE),
        ("unhashable initial", lambda: rv.check(G, initial=[[0]]), TYPE),
        ("unknown initial", lambda: rv.check(G, initial=[9]), VALUE),
        ("unknown single initial", lambda: rv.check(G, initial=9), VALUE),
        ("metric a string", lambda: rv.check(G, metric="manhattan"), TYPE),
        ("unknown reverses", lambda: rv.check(G, reverses="x"), VALUE),
    ],
    "reversibility.checking.assert_reversible": [
        ("None world", lambda: rv.assert_reversible(None), TYPE),
        ("unknown option", lambda: rv.assert_reversible(G, bogus=1), TYPE),
        ("metric a string", lambda: rv.assert_reversible(G, metric="manhattan"), TYPE),
    ],
    "reversibility.checking.initial_states": [
        ("None world", lambda: reversibility.checking.initial_states(None), TYPE),
        ("None world, initial given", lambda: reversibility.checking.initial_states(None, 0), TYPE),
        ("unhashable", lambda: reversibility.checking.initial_states(G, [[0]]), TYPE),
        ("unknown", lambda: reversibility.checking.initial_states(G, [9]), VALUE),
        (
            "unknown frozenset",
            lambda: reversibility.checking.initial_states(G, frozenset({9})),
            VALUE,
        ),
    ],
    "reversibility.checking.CheckReport.verdict": [
        ("unhashable state", lambda: rv.check(G).verdict([0], "a"), TYPE),
        ("unknown pair", lambda: rv.check(G).verdict(9, "a"), VALUE),
    ],
    "reversibility.checking.CheckReport.trace": [
        ("unhashable state", lambda: rv.check(G).trace([0]), TYPE),
        ("unknown state", lambda: rv.check(G).trace(9), VALUE),
    ],
    "reversibility.checking.CheckReport.witness": [
        ("unhashable action", lambda: rv.check(G).witness(0, ["a"]), TYPE),
        ("unknown pair", lambda: rv.check(G).witness(9, "a"), VALUE),
    ],
    "reversibility.checking.CheckReport.start": [
        ("unhashable state", lambda: rv.check(G).start({}), TYPE),
        ("unknown state", lambda: rv.check(G).start(9), VALUE),
    ],
    "reversibility.checking.CheckReport.format_witness": [
        ("unknown pair", lambda: rv.check(G).format_witness(0, "zz"), VALUE),
    ],
    # definition, kinds, errors
    "reversibility.definition.check_budget": [
        ("a string", lambda: reversibility.definition.check_budget("x"), TYPE),
        ("zero", lambda: reversibility.definition.check_budget(0), VALUE),
    ],
    "reversibility.bulk.classify_compiled": [
        (
            "a graph",
            lambda: reversibility.bulk.classify_compiled(G, reversibility.kinds.define()[1]),
            TYPE,
        ),
        ("no definition", lambda: reversibility.bulk.classify_compiled(lts.compile(G), None), TYPE),
        (
            "a definition of another kind",
            lambda: reversibility.bulk.classify_compiled(
                lts.compile(G), reversibility.kinds.define(reverses="sequences", hold="weak")[1]
            ),
            TYPE,
        ),
    ],
    "reversibility.definition.check_precision": [
        ("a string", lambda: reversibility.definition.check_precision("x"), TYPE),
        ("zero", lambda: reversibility.definition.check_precision(0), VALUE),
        ("NaN", lambda: reversibility.definition.check_precision(NAN), VALUE),
    ],
    "reversibility.definition.check_hold": [
        (
            "both given",
            lambda: reversibility.definition.check_hold("weak", alias="strength", value="weak"),
            TYPE,
        ),
    ],
    # views
    "reversibility.views.Verdicts": [
        ("a graph", lambda: rv.Verdicts(G, [True, True]), TYPE),
        ("numbers", lambda: rv.Verdicts(lts.compile(G), [1, 0]), TYPE),
        ("one too few", lambda: rv.Verdicts(lts.compile(G), [True]), VALUE),
    ],
    "reversibility.views.PairMapping": [
        ("None world", lambda: reversibility.views.PairMapping(None, []), TYPE),
        ("one too many", lambda: reversibility.views.PairMapping(lts.compile(G), [1, 2, 3]), VALUE),
    ],
    "reversibility.views.StateMapping": [
        (
            "where and values differ",
            lambda: reversibility.views.StateMapping([0, 1], [1, 2], where=[0]),
            VALUE,
        ),
        ("values for too few states", lambda: reversibility.views.StateMapping([0, 1], [1]), VALUE),
    ],
    "reversibility.probability.results.StateValues": [
        ("values for too few states", lambda: rv.probability.StateValues([0.5], [0, 1]), VALUE),
    ],
    "reversibility.probability.results.PairProbabilities": [
        ("None world", lambda: rv.probability.PairProbabilities(None, []), TYPE),
    ],
    "reversibility.definition.Definition.build": [
        ("a name for the kind", lambda: rv.Definition.build("actions"), TYPE),
    ],
    "reversibility.definition.check_threshold": [
        (
            "a string",
            lambda: reversibility.definition.check_threshold("1", required=True, kind="k"),
            TYPE,
        ),
        (
            "above 1",
            lambda: reversibility.definition.check_threshold(2.0, required=True, kind="k"),
            VALUE,
        ),
        (
            "misplaced",
            lambda: reversibility.definition.check_threshold(0.5, required=False, kind="k"),
            VALUE,
        ),
    ],
    "reversibility.definition.check_length": [
        ("a string", lambda: reversibility.definition.check_length("m", "x", required=False), TYPE),
        ("negative", lambda: reversibility.definition.check_length("m", -1, required=False), VALUE),
        (
            "None required",
            lambda: reversibility.definition.check_length("m", None, required=True),
            VALUE,
        ),
    ],
    "reversibility.kinds.define": [
        ("reverses an int", lambda: reversibility.kinds.define(reverses=5), TYPE),
        ("eps a string", lambda: reversibility.kinds.define(eps="1"), TYPE),
        ("budget a float", lambda: reversibility.kinds.define(budget=1.5), TYPE),
    ],
    "reversibility.kinds.kind_of": [
        ("unknown", lambda: reversibility.kinds.kind_of("paths"), VALUE),
        ("an int", lambda: reversibility.kinds.kind_of(5), TYPE),
    ],
    "reversibility.errors.check_option": [
        ("an int", lambda: reversibility.errors.check_option("p", 5, ["a"]), TYPE),
        ("unknown", lambda: reversibility.errors.check_option("p", "b", ["a"]), VALUE),
    ],
    "reversibility.errors.check_integer": [
        ("a string", lambda: reversibility.errors.check_integer("n", "1"), TYPE),
        ("a bool", lambda: reversibility.errors.check_integer("n", True), TYPE),
        ("a float", lambda: reversibility.errors.check_integer("n", 1.0), TYPE),
        ("below least", lambda: reversibility.errors.check_integer("n", 0, least=1), VALUE),
    ],
    "reversibility.errors.check_tolerance": [
        ("a string", lambda: reversibility.errors.check_tolerance("eps", "1"), TYPE),
        ("negative", lambda: reversibility.errors.check_tolerance("eps", -1), VALUE),
        ("NaN", lambda: reversibility.errors.check_tolerance("eps", NAN), VALUE),
    ],
    "reversibility.errors.check_metric": [
        ("a string", lambda: reversibility.errors.check_metric("metric", "manhattan"), TYPE),
        ("a number", lambda: reversibility.errors.check_metric("metric", 1), TYPE),
    ],
    # empirical
    "reversibility.empirical.ReversibilityLearner": [
        ("seed -1", lambda: _learner(seed=-1), VALUE),
        ("seed a string", lambda: _learner(seed="x"), TYPE),
        ("seed a float", lambda: _learner(seed=1.5), TYPE),
        ("seed a bool", lambda: _learner(seed=True), TYPE),
        ("delta a string", lambda: _learner(delta="1"), TYPE),
        ("delta NaN", lambda: _learner(delta=NAN), VALUE),
        ("eps negative", lambda: _learner(eps=-1), VALUE),
        ("metric a string", lambda: _learner(metric="manhattan"), TYPE),
        ("metric None", lambda: _learner(metric=None), TYPE),
        ("brute_force a string", lambda: _learner(brute_force="yes"), TYPE),
    ],
    "reversibility.empirical.ReversibilityLearner.memories": [
        ("unhashable action", lambda: _learner().memories([]), TYPE),
    ],
    "reversibility.empirical.ReversibilityLearner.observe": [
        ("None state", lambda: _learner().observe(None, "a", (0,)), TYPE),
        ("unhashable action", lambda: _learner().observe((0,), [1], (0,)), TYPE),
    ],
    "reversibility.empirical.ReversibilityLearner.remember": [
        ("distance NaN", lambda: _learner().remember((0,), "a", NAN), VALUE),
        ("distance a string", lambda: _learner().remember((0,), "a", "x"), TYPE),
        ("distance None", lambda: _learner().remember((0,), "a", None), TYPE),
        ("unhashable action", lambda: _learner().remember((0,), {}, 0.0), TYPE),
        ("string state", lambda: _learner().remember("ab", "a", 0.0), TYPE),
    ],
    "reversibility.empirical.ReversibilityLearner.explain": [
        ("unhashable action", lambda: _learner().explain((0,), []), TYPE),
        ("None state", lambda: _learned().explain(None, "a"), TYPE),
        ("nested state", lambda: _learned().explain(((0,),), "a"), VALUE),
        ("wrong length", lambda: _learned().explain((0, 1), "a"), VALUE),
    ],
    "reversibility.empirical.ReversibilityLearner.predict": [
        ("unhashable action", lambda: _learner().predict((0,), []), TYPE),
        ("string state", lambda: _learned().predict("x", "a"), TYPE),
    ],
    "reversibility.empirical.NearestIndex": [
        ("metric an int", lambda: NearestIndex(metric=3), TYPE),
        ("brute_force None", lambda: NearestIndex(brute_force=None), TYPE),
    ],
    "reversibility.empirical.NearestIndex.add": [
        ("None", lambda: NearestIndex().add(None), TYPE),
        ("a string", lambda: NearestIndex().add("ab"), TYPE),
        ("nested", lambda: NearestIndex().add(((0,), (1,))), VALUE),
    ],
    "reversibility.empirical.NearestIndex.nearest": [
        ("max_distance a string", lambda: NearestIndex().nearest((0,), max_distance="x"), TYPE),
    ],
    "reversibility.empirical.compare": [
        ("model a string", lambda: rv.compare("x", G), TYPE),
        ("model None", lambda: rv.compare(None, G), TYPE),
        ("world None", lambda: rv.compare(ReversibilityModel(), None), TYPE),
        ("hold unknown", lambda: rv.compare(ReversibilityModel(), G, hold="x"), VALUE),
        ("metric a string", lambda: rv.compare(ReversibilityModel(), G, metric="m"), TYPE),
    ],
    "reversibility.empirical.empirical_world": [
        ("None", lambda: rv.empirical_world(None, quantize=None), TYPE),
        ("an int", lambda: rv.empirical_world(5, quantize=None), TYPE),
        ("a pair", lambda: rv.empirical_world([(0, "a")], quantize=None), VALUE),
        ("unhashable state", lambda: rv.empirical_world([([0], "a", 1)], quantize=None), TYPE),
        ("unhashable action", lambda: rv.empirical_world([(0, [], 1)], quantize=None), TYPE),
        ("quantize a string", lambda: rv.empirical_world([], quantize="x"), TYPE),
        ("quantize negative", lambda: rv.empirical_world([], quantize=-1), VALUE),
        ("quantize inf", lambda: rv.empirical_world([], quantize=math.inf), VALUE),
    ],
    # probability
    "reversibility.probability.queries.return_probability": [
        ("None world", lambda: rv.return_probability(None, {0}), TYPE),
        ("no probabilities", lambda: rv.return_probability(G, {0}), VALUE),
        ("targets None", lambda: rv.return_probability(P, None), TYPE),
        ("targets an int", lambda: rv.return_probability(P, 5), TYPE),
        ("a state as targets", lambda: rv.return_probability(P, 0), VALUE),
        ("unhashable target", lambda: rv.return_probability(P, [[0]]), TYPE),
        ("unknown target", lambda: rv.return_probability(P, [9]), VALUE),
        ("within negative", lambda: rv.return_probability(P, {0}, within=-1), VALUE),
        ("within a float", lambda: rv.return_probability(P, {0}, within=1.5), TYPE),
        ("precision a string", lambda: rv.return_probability(P, {0}, precision="x"), TYPE),
        ("precision 1", lambda: rv.return_probability(P, {0}, precision=1), VALUE),
        ("method unknown", lambda: rv.return_probability(P, {0}, method="x"), VALUE),
        ("max_iterations 0", lambda: rv.return_probability(P, {0}, max_iterations=0), VALUE),
        ("max_iterations a float", lambda: rv.return_probability(P, {0}, max_iterations=1.0), TYPE),
    ],
    "reversibility.probability.queries.expected_return_time": [
        ("None world", lambda: rv.expected_return_time(None, {0}), TYPE),
        ("targets None", lambda: rv.expected_return_time(P, None), TYPE),
        ("unknown target", lambda: rv.expected_return_time(P, [9]), VALUE),
    ],
    "reversibility.probability.queries.reversibility_probability": [
        ("None world", lambda: rv.reversibility_probability(None), TYPE),
        ("within a string", lambda: rv.reversibility_probability(P, within="x"), TYPE),
        ("precision 0", lambda: rv.reversibility_probability(P, precision=0), VALUE),
    ],
    "reversibility.probability.queries.pair_return_probability": [
        (
            "None world",
            lambda: reversibility.probability.pair_return_probability(None, 0, "a"),
            TYPE,
        ),
        (
            "unhashable state",
            lambda: reversibility.probability.pair_return_probability(P, [0], "a"),
            TYPE,
        ),
        (
            "unknown state",
            lambda: reversibility.probability.pair_return_probability(P, 9, "a"),
            VALUE,
        ),
        (
            "precision 0",
            lambda: reversibility.probability.pair_return_probability(P, 0, "a", precision=0),
            VALUE,
        ),
    ],
    "reversibility.probability.queries.probability_regions": [
        ("None world", lambda: reversibility.probability.probability_regions(None, {0}), TYPE),
        ("targets None", lambda: reversibility.probability.probability_regions(P, None), TYPE),
        ("unknown target", lambda: reversibility.probability.probability_regions(P, [9]), VALUE),
    ],
    # drawing
    "reversibility.drawing.picture_graph": [
        ("None world", lambda: reversibility.drawing.picture_graph(None), TYPE),
        ("report an int", lambda: reversibility.drawing.picture_graph(G, report=5), TYPE),
        ("witness an int", lambda: reversibility.drawing.picture_graph(G, witness=5), TYPE),
        (
            "unknown witness",
            lambda: reversibility.drawing.picture_graph(G, witness=(9, "a")),
            VALUE,
        ),
    ],
    "reversibility.drawing.to_dot": [
        ("None world", lambda: reversibility.drawing.to_dot(None), TYPE),
        ("witness a triple", lambda: reversibility.drawing.to_dot(G, witness=(0, "a", 1)), TYPE),
    ],
    "reversibility.drawing.write_dot": [
        ("path None", lambda: reversibility.drawing.write_dot(G, None), TYPE),
        ("empty path", lambda: reversibility.drawing.write_dot(G, ""), VALUE),
        ("world None", lambda: reversibility.drawing.write_dot(None, "x.dot"), TYPE),
    ],
    "reversibility.drawing.draw_png": [
        ("path None", lambda: reversibility.drawing.draw_png(G, None), TYPE),
        ("NUL in path", lambda: reversibility.drawing.draw_png(G, "a\x00.png"), VALUE),
        ("seed a string", lambda: reversibility.drawing.draw_png(G, "x.png", seed="x"), TYPE),
        (
            "max_states negative",
            lambda: reversibility.drawing.draw_png(G, "x.png", max_states=-1),
            VALUE,
        ),
        ("world None", lambda: reversibility.drawing.draw_png(None, "x.png"), TYPE),
    ],
    # examples
    "reversibility.examples.probabilistic_ledge_system": [
        ("slip above 1", lambda: reversibility.examples.probabilistic_ledge_system(1.5), VALUE),
        ("slip a string", lambda: reversibility.examples.probabilistic_ledge_system("x"), TYPE),
        (
            "back_slip NaN",
            lambda: reversibility.examples.probabilistic_ledge_system(0.1, NAN),
            VALUE,
        ),
    ],
    "reversibility.explain.explain": [
        ("None world", lambda: reversibility.explain.explain(None, 0, "a"), TYPE),
        ("not enabled", lambda: reversibility.explain.explain(G, 0, "zz"), VALUE),
        ("unknown reverses", lambda: reversibility.explain.explain(G, 0, "a", reverses="x"), VALUE),
        ("pair a number", lambda: reversibility.explain.explain(G, 0, "a", pair=1), VALUE),
        (
            "probabilities a list",
            lambda: reversibility.explain.explain(G, 0, "a", probabilities=[1]),
            TYPE,
        ),
    ],
    "reversibility.explain.weaker_definitions": [
        ("reverses a number", lambda: reversibility.explain.weaker_definitions(5), TYPE),
        ("unknown", lambda: reversibility.explain.weaker_definitions("x", "weak"), VALUE),
        (
            "probabilistic a string",
            lambda: reversibility.explain.weaker_definitions(probabilistic="yes"),
            TYPE,
        ),
    ],
    "reversibility.drawing.focus": [
        ("report None", lambda: reversibility.drawing.focus(G, None), TYPE),
        ("depth negative", lambda: reversibility.drawing.focus(G, rv.check(G), depth=-1), VALUE),
        ("pairs of ints", lambda: reversibility.drawing.focus(G, rv.check(G), pairs=[5]), TYPE),
        (
            "pair not enabled",
            lambda: reversibility.drawing.focus(G, rv.check(G), pairs=[(0, "zz")]),
            VALUE,
        ),
    ],
    "reversibility.examples.counter": [
        ("negative", lambda: reversibility.examples.counter(-1), VALUE),
        ("a float", lambda: reversibility.examples.counter(1.5), TYPE),
        ("a string", lambda: reversibility.examples.counter("x"), TYPE),
    ],
    "reversibility.examples.hanoi": [
        ("zero", lambda: reversibility.examples.hanoi(0), VALUE),
        ("a bool", lambda: reversibility.examples.hanoi(True), TYPE),
    ],
    "reversibility.examples.migrations": [
        ("negative", lambda: reversibility.examples.migrations(-1), VALUE),
        ("None", lambda: reversibility.examples.migrations(None), TYPE),
    ],
    "reversibility.examples.sliding_puzzle": [
        ("zero", lambda: reversibility.examples.sliding_puzzle(0, 3), VALUE),
        ("a string", lambda: reversibility.examples.sliding_puzzle("a"), TYPE),
    ],
    "reversibility.examples.lava_grid": [
        ("an int", lambda: reversibility.examples.lava_grid(5), TYPE),
        ("a bad cell", lambda: reversibility.examples.lava_grid("zz"), VALUE),
    ],
    "reversibility.examples.LavaGrid": [
        ("None", lambda: LavaGrid(None), TYPE),
        ("no agent", lambda: LavaGrid("###"), VALUE),
    ],
    "reversibility.examples.LavaGrid.step": [
        ("unknown action", lambda: LavaGrid(LAYOUT).step("fly"), VALUE),
    ],
    "reversibility.examples.TextBuffer": [
        ("skip_empty_inserts a string", lambda: TextBuffer(skip_empty_inserts="x"), TYPE),
    ],
    "reversibility.examples.TextBuffer.insert": [
        ("pos a string", lambda: TextBuffer().insert("x", "a"), TYPE),
        ("pos a float", lambda: TextBuffer().insert(0.5, "a"), TYPE),
        ("s an int", lambda: TextBuffer().insert(0, 5), TYPE),
    ],
    "reversibility.examples.TextBuffer.delete": [
        ("n negative", lambda: TextBuffer().delete(0, -1), VALUE),
        ("n a float", lambda: TextBuffer().delete(0, 1.5), TYPE),
        ("pos None", lambda: TextBuffer().delete(None, 1), TYPE),
    ],
    # shield
    "reversibility.shield.ReversibilityShield": [
        ("env None", lambda: reversibility.shield.ReversibilityShield(None, world=G), TYPE),
        ("env an int", lambda: reversibility.shield.ReversibilityShield(5, world=G), TYPE),
        (
            "world a DiGraph",
            lambda: reversibility.shield.ReversibilityShield(_env_world()[0], world=nx.DiGraph()),
            TYPE,
        ),
        (
            "no world, no learner",
            lambda: reversibility.shield.ReversibilityShield(_env_world()[0]),
            VALUE,
        ),
        (
            "learner an int",
            lambda: reversibility.shield.ReversibilityShield(_env_world()[0], learner=3),
            TYPE,
        ),
        ("seed -1", lambda: _shield(seed=-1), VALUE),
        ("seed a string", lambda: _shield(seed="x"), TYPE),
        ("key an int", lambda: _shield(key=3), TYPE),
        ("learn a string", lambda: _shield(learn="yes"), TYPE),
        ("labels too few", lambda: _shield(labels=[0]), VALUE),
        ("unhashable label", lambda: _shield(labels=[[0], 1, 2, 3]), TYPE),
        ("goals an int", lambda: _shield(goals=5), TYPE),
        ("reverse_pairs a list", lambda: _shield(reverse_pairs=[1]), TYPE),
        ("masked unknown", lambda: _shield(masked="x"), VALUE),
        ("metric a string", lambda: _shield(metric="manhattan"), TYPE),
    ],
    "reversibility.shield.ReversibilityShield.reversible": [
        ("unhashable state", lambda: _shield().reversible([0], 0), TYPE),
        ("action a float", lambda: _shield().reversible(0, 0.5), TYPE),
        ("action out of range", lambda: _shield().reversible(0, 9), VALUE),
    ],
    "reversibility.shield.ReversibilityShield.mask": [
        ("unhashable state", lambda: _shield().mask([0]), TYPE),
    ],
    "reversibility.shield.ReversibilityShield.reset": [
        ("seed a string", lambda: _shield().reset(seed="x"), TYPE),
        ("seed negative", lambda: _shield().reset(seed=-1), VALUE),
        ("seed a bool", lambda: _shield().reset(seed=True), TYPE),
        ("seed a negative numpy integer", lambda: _shield().reset(seed=np.int64(-1)), VALUE),
    ],
    "reversibility.shield.ReversibilityShield.step": [
        ("action a string", lambda: (s := _shield(), s.reset(seed=0), s.step("x")), TYPE),
        ("action None", lambda: (s := _shield(), s.reset(seed=0), s.step(None)), TYPE),
        ("action out of range", lambda: (s := _shield(), s.reset(seed=0), s.step(9)), VALUE),
        ("action a bool", lambda: (s := _shield(), s.reset(seed=0), s.step(True)), TYPE),
        ("before reset", lambda: _shield().step(0), VALUE),
    ],
    "reversibility.shield.ReversibilityShield.action_masks": [
        ("before reset", lambda: _shield().action_masks(), VALUE),
    ],
    "reversibility.shield.ExactShield": [
        ("env None", lambda: reversibility.shield.ExactShield(None, world=G), TYPE),
        (
            "world None",
            lambda: reversibility.shield.ExactShield(_env_world()[0], world=None),
            VALUE,
        ),
        ("unknown a bool", lambda: _shield(unknown=True), TYPE),
        ("unknown unknown", lambda: _shield(unknown="ignore"), VALUE),
        ("threshold 2", lambda: _shield(threshold=2.0), VALUE),
        ("threshold with actions", lambda: _shield(reverses="actions", threshold=0.5), VALUE),
        ("world of other actions", lambda: _shield_of(lts.from_transitions([(0, "x", 0)])), VALUE),
        ("world without the start", lambda: _shield_of(G).reset(seed=0), VALUE),
        ("a key that raises", lambda: _shield(key=lambda o: 1 / 0).reset(seed=0), VALUE),
        ("a state_of that raises", lambda: _shield(state_of=lambda e: e.x).reset(seed=0), VALUE),
        ("a key giving a list", lambda: _shield(key=lambda o: [o]).reset(seed=0), TYPE),
        ("avoid_forced a number", lambda: _shield(avoid_forced=1), TYPE),
    ],
    "reversibility.shield.ExactShield.mask": [
        ("unhashable state", lambda: _shield().mask({}), TYPE),
        ("state not in the world", lambda: _shield().mask("nowhere"), VALUE),
    ],
    "reversibility.shield.LearnedShield": [
        ("learner a world", lambda: _return_shield(learner=G), TYPE),
        ("learn None", lambda: _return_shield(learn=None), TYPE),
        ("unknown unknown", lambda: _return_shield(unknown="error"), VALUE),
        (
            "threshold for the paper's",
            lambda: _return_shield(learner=_learner(), threshold=0.5),
            VALUE,
        ),
        ("reverse_pairs for returns", lambda: _return_shield(reverse_pairs={0: 2}), VALUE),
        ("threshold a string", lambda: _return_shield(threshold="0.9"), TYPE),
        ("seed a bool", lambda: _return_shield(seed=True), TYPE),
        ("avoid_forced None", lambda: _return_shield(avoid_forced=None), TYPE),
        (
            "avoid_forced for the paper's",
            lambda: _return_shield(learner=_learner(), avoid_forced=True),
            VALUE,
        ),
    ],
    "reversibility.shield.LearnedShield.mask": [
        ("unhashable state", lambda: _return_shield().mask([1]), TYPE),
    ],
    "reversibility.shield.ReturnLearner": [
        ("confidence 1", lambda: reversibility.shield.ReturnLearner(confidence=1.0), VALUE),
        ("confidence a string", lambda: reversibility.shield.ReturnLearner(confidence="x"), TYPE),
        ("confidence nan", lambda: reversibility.shield.ReturnLearner(confidence=NAN), VALUE),
    ],
    "reversibility.shield.ReturnLearner.observe": [
        ("unhashable state", lambda: reversibility.shield.ReturnLearner().observe([0], 0, 1), TYPE),
        (
            "terminated a string",
            lambda: reversibility.shield.ReturnLearner().observe(0, 0, 1, terminated="no"),
            TYPE,
        ),
    ],
    "reversibility.shield.ReturnLearner.bounds": [
        ("unhashable action", lambda: reversibility.shield.ReturnLearner().bounds(0, [0]), TYPE),
    ],
    # side_effects
    "reversibility.side_effects.GridEnv": [
        ("layout a string", lambda: reversibility.side_effects.GridEnv("#A#"), TYPE),
        (
            "layout without a goal",
            lambda: reversibility.side_effects.GridEnv(["###", "#A#", "###"]),
            VALUE,
        ),
    ],
    "reversibility.side_effects.GridEnv.successors": [
        ("not a state", lambda: reversibility.side_effects.SokobanEnv().successors(3), TYPE),
        (
            "box in a wall",
            lambda: reversibility.side_effects.SokobanEnv().successors(((1, 2), (0, 0))),
            VALUE,
        ),
    ],
    "reversibility.side_effects.GridEnv.reset": [
        ("seed a bool", lambda: reversibility.side_effects.TurfEnv().reset(seed=True), TYPE),
        ("seed -1", lambda: reversibility.side_effects.TurfEnv().reset(seed=-1), VALUE),
    ],
    "reversibility.side_effects.GridEnv.step": [
        ("before reset", lambda: reversibility.side_effects.TurfEnv().step(0), VALUE),
        (
            "a bool",
            lambda: (e := reversibility.side_effects.TurfEnv(), e.reset(), e.step(True)),
            TYPE,
        ),
        (
            "out of range",
            lambda: (e := reversibility.side_effects.TurfEnv(), e.reset(), e.step(4)),
            VALUE,
        ),
    ],
    "reversibility.side_effects.TurfEnv": [
        (
            "an unknown cell",
            lambda: reversibility.side_effects.TurfEnv(["###", "#A?G", "###"]),
            VALUE,
        ),
    ],
    "reversibility.side_effects.SokobanEnv": [
        ("no box", lambda: reversibility.side_effects.SokobanEnv(["####", "#AG#", "####"]), VALUE),
    ],
    "reversibility.side_effects.SokobanEnv.box_distance": [
        ("not states", lambda: reversibility.side_effects.SokobanEnv.box_distance(1, 2), TYPE),
    ],
    "reversibility.shield.default_key": [
        ("unhashable", lambda: reversibility.shield.default_key({}), TYPE),
        ("ragged", lambda: reversibility.shield.default_key([[1], [1, 2]]), VALUE),
    ],
    "reversibility.shield.goal_states": [
        ("None", lambda: reversibility.shield.goal_states(None), TYPE),
    ],
    # testing
    "reversibility.testing.equality": [
        ("== gives no truth value", lambda: reversibility.testing.equality(_Ambiguous(), 1), TYPE),
    ],
    "reversibility.testing.ReversibilityMachine.distance": [
        (
            "== gives no truth value",
            lambda: reversibility.testing.ReversibilityMachine.distance(_Ambiguous(), 1),
            TYPE,
        ),
    ],
    "reversibility.testing.undoable": [
        ("undo an int", lambda: reversibility.testing.undoable(undo=5), TYPE),
        (
            "not a strategy",
            lambda: reversibility.testing.undoable(undo="u", x=5)(lambda self, x: None),
            HYPOTHESIS,
        ),
        ("decorates an int", lambda: reversibility.testing.undoable(undo="u")(5), TYPE),
    ],
}


class _Ambiguous:
    """A snapshot whose ``==`` answers something that is not a truth value."""

    def __eq__(self, other: object) -> Any:
        return np.array([True, False])

    __hash__ = None  # type: ignore[assignment]


def test_every_public_callable_has_a_case() -> None:
    assert_every_callable_has_a_case(
        dict(public_callables(MODULES)),
        CASES,
        NO_BAD_VALUES,
        KNOWN_GAPS,
        globals(),
        package="reversibility",
    )


def test_the_exempt_ones_take_no_bad_values() -> None:
    assert_exempt_take_no_parameters(dict(public_callables(MODULES)), NO_BAD_VALUES)


ALL_CASES = case_params(CASES)


@pytest.mark.parametrize(("call", "kind"), ALL_CASES)
def test_misuse_raises_the_projects_error(
    call: Callable[[], Any], kind: str, tmp_path: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # a call that wrongly succeeds writes nothing into the tree
    assert_misuse(call, kind, None)


def test_the_valid_calls_still_work() -> None:
    # The checks refuse the bad values only: the same calls with good ones answer.
    assert rv.classify(V, metric=manhattan, eps=1) == {((0, 0), "r"): True, ((1, 0), "l"): True}
    assert rv.check_plan(G, 0, ("a", "b")).steps[0].reversible
    assert rv.conformant_reversal(G, 1, 0, max_length=2).status == "found"
    assert rv.Shift((1, 2))((0, 0)) == (1, 2)
    assert _learner(seed=None).predict((0,), "a") in (True, False)
    assert reversibility.checking.initial_states(G, frozenset({0})) == frozenset({0})
    assert isinstance(reversibility.testing.undoable(undo="u", x=st.integers()), Callable)
    assert KINDS["actions"].name == "actions"
