"""Every public function of ``refinement`` refuses bad values with the project's errors.

The sweep enumerates ``__all__`` of ``refinement`` and of each of its
submodules (and the public methods of the classes they export), so a new
public function without a case here fails
:func:`test_every_public_callable_has_a_case`. Each case calls a function
with one bad value and names the kind of error expected:

* ``TYPE``: a :class:`~lts.ReversibilityError` that is also a :class:`TypeError`;
* ``VALUE``: a :class:`~lts.ReversibilityError` that is also a :class:`ValueError`;
* ``HYPOTHESIS``: Hypothesis's ``InvalidArgument``, for the strategies
  (:mod:`refinement.strategies` follows Hypothesis's API style, as
  :mod:`lts.strategies` does).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import networkx as nx
import pytest
from hypothesis import strategies as st

import lts
import refinement
import refinement.errors
import refinement.examples
import refinement.maps
import refinement.models
import refinement.strategies
from refinement import Composite, Projection, RefinedModel, Refinement
from refinement.strategies import Expectation
from reversibility import ReversibilityModel
from tests.misuse import (
    assert_every_callable_has_a_case,
    assert_exempt_take_no_parameters,
    assert_misuse,
    case_params,
    public_callables,
)

MODULES = [
    refinement,
    refinement.errors,
    refinement.examples,
    refinement.maps,
    refinement.models,
    refinement.strategies,
]

TYPE, VALUE, HYPOTHESIS = "type", "value", "hypothesis"

FINE = lts.from_transitions([((0, 0), "a", (1, 0)), ((1, 0), "b", (0, 0))])
COARSE = lts.from_transitions([((0,), "a", (1,)), ((1,), "b", (0,))])
P = refinement.quotient(FINE, refinement.projection((0,)))
R = ReversibilityModel(rules=[("a", "b")])
PR = refinement.refine_model(R, P)


def _first(x: Any) -> Any:
    return (x[0],)


# Public callables that take no value that could be bad, with the reason.
NO_BAD_VALUES = {
    "refinement.maps.Identity": "takes no parameters",
    "refinement.maps.Refinement.violations": "takes no parameters",
    "refinement.models.RefinedModel.explicit": "takes no parameters",
    "refinement.errors.Violation": "the record the verification builds, one per violation",
    "refinement.strategies.RefinementCase": "the record refinements() draws",
}

# Public callables known to accept bad values, each with the strict xfail test
# that fails once they are fixed (and then moves into CASES).
KNOWN_GAPS: dict[str, str] = {}

# name -> list of (description, call, kind)
CASES: dict[str, list[tuple[str, Callable[[], Any], str]]] = {
    "refinement.maps.Composite": [
        ("None maps", lambda: Composite(None, None), TYPE),
        ("outer an int", lambda: Composite(5, _first), TYPE),
        ("inner a string", lambda: Composite(_first, "x"), TYPE),
    ],
    "refinement.maps.Projection": [
        ("None", lambda: Projection(None), TYPE),
        ("an int", lambda: Projection(3), TYPE),
        ("a negative index", lambda: Projection([-1]), VALUE),
        ("a bool index", lambda: Projection([True]), TYPE),
        ("a string", lambda: Projection("ab"), TYPE),
        ("repeated", lambda: Projection([0, 0]), VALUE),
        ("a short state", lambda: refinement.projection((3,))((0,)), VALUE),
        ("a scalar state", lambda: refinement.projection((0,))(5), VALUE),
    ],
    "refinement.maps.Projection.bind": [
        ("fine None", lambda: refinement.projection((0,)).bind(None), TYPE),
        ("coarse an int", lambda: refinement.projection((0,)).bind(FINE, 5), TYPE),
        ("check a string", lambda: refinement.projection((0,)).bind(FINE, COARSE, check="x"), TYPE),
        (
            "check a string, no coarse",
            lambda: refinement.projection((0,)).bind(FINE, check="x"),
            TYPE,
        ),
        ("not a refinement", lambda: refinement.projection((1,)).bind(FINE, COARSE), VALUE),
    ],
    "refinement.models.RefinedModel": [
        ("model None", lambda: RefinedModel(None, _first), TYPE),
        ("model a dict", lambda: RefinedModel({}, _first), TYPE),
        ("map an int", lambda: RefinedModel(R, 5), TYPE),
    ],
    "refinement.models.RefinedModel.reverses_for": [
        ("unhashable source", lambda: PR.reverses_for([], "a", (1, 0)), TYPE),
        ("unknown source", lambda: PR.reverses_for((9, 9), "a", (1, 0)), VALUE),
        ("unhashable action", lambda: PR.reverses_for((0, 0), [], (1, 0)), TYPE),
    ],
    "refinement.maps.Refinement": [
        ("fine None", lambda: Refinement(None, COARSE, _first), TYPE),
        ("coarse a DiGraph", lambda: Refinement(FINE, nx.DiGraph(), _first), TYPE),
        ("map an int", lambda: Refinement(FINE, COARSE, 5), TYPE),
        ("check a string", lambda: Refinement(FINE, COARSE, _first, check="yes"), TYPE),
        ("not a refinement", lambda: Refinement(FINE, COARSE, lambda x: 7), VALUE),
    ],
    "refinement.maps.Refinement.fibre": [
        ("unhashable", lambda: P.fibre([]), TYPE),
        ("unknown", lambda: P.fibre(9), VALUE),
    ],
    "refinement.maps.Refinement.transition": [
        ("None", lambda: P.transition(None), TYPE),
        ("a pair", lambda: P.transition(((0, 0), "a")), TYPE),
        ("unknown", lambda: P.transition(((9, 9), "a", (1, 0))), VALUE),
        ("unhashable", lambda: P.transition(([0], "a", (1, 0))), TYPE),
    ],
    "refinement.maps.Refinement.reversibility": [
        ("None", lambda: P.reversibility(None), VALUE),
        ("unknown state", lambda: P.reversibility(((9, 9), "a", (1, 0), "b")), VALUE),
        ("unhashable state", lambda: P.reversibility(([0], "a", (1, 0), "b")), TYPE),
    ],
    "refinement.maps.Refinement.lifts": [
        ("None", lambda: P.lifts(None), VALUE),
        ("unknown state", lambda: P.lifts((9, "a", (1,), "b")), VALUE),
        ("unhashable state", lambda: P.lifts(([9], "a", (1,), "b")), TYPE),
    ],
    "refinement.maps.as_state_map": [
        ("an int", lambda: refinement.as_state_map(5), TYPE),
        ("None", lambda: refinement.as_state_map(None), TYPE),
    ],
    "refinement.maps.compose": [
        ("an int and a refinement", lambda: refinement.compose(5, P), TYPE),
        ("None", lambda: refinement.compose(None, None), TYPE),
        ("worlds that do not meet", lambda: refinement.compose(P, P), VALUE),
        (
            "check a string",
            lambda: refinement.compose(refinement.identity(COARSE), P, check="x"),
            TYPE,
        ),
    ],
    "refinement.maps.identity": [
        ("None", lambda: refinement.identity(None), TYPE),
        ("a DiGraph", lambda: refinement.identity(nx.DiGraph()), TYPE),
    ],
    "refinement.maps.path_refinement": [
        ("None", lambda: refinement.path_refinement(None, 2), TYPE),
        ("negative max_length", lambda: refinement.path_refinement(P, -1), VALUE),
        ("float max_length", lambda: refinement.path_refinement(P, 1.5), TYPE),
        ("check a string", lambda: refinement.path_refinement(P, 1, check="x"), TYPE),
    ],
    "refinement.maps.projection": [
        ("None", lambda: refinement.projection(None), TYPE),
        ("a float index", lambda: refinement.projection([0.5]), TYPE),
    ],
    "refinement.maps.quotient": [
        ("fine None", lambda: refinement.quotient(None, _first), TYPE),
        ("map an int", lambda: refinement.quotient(FINE, 5), TYPE),
        ("a map that raises", lambda: refinement.quotient(FINE, lambda x: 1 / 0), VALUE),
        ("unhashable images", lambda: refinement.quotient(FINE, lambda x: [x]), VALUE),
    ],
    "refinement.models.refine_model": [
        ("model None", lambda: refinement.refine_model(None, P), TYPE),
        ("map an int", lambda: refinement.refine_model(R, 5), TYPE),
    ],
    "refinement.maps.violations": [
        ("fine None", lambda: refinement.violations(None, COARSE, _first), TYPE),
        ("map an int", lambda: refinement.violations(FINE, COARSE, 5), TYPE),
    ],
    "refinement.examples.corridor": [
        ("step zero", lambda: refinement.examples.corridor(step=0), VALUE),
        ("step a string", lambda: refinement.examples.corridor(step="x"), TYPE),
        ("start_gaps None", lambda: refinement.examples.corridor(start_gaps=None), TYPE),
        ("start_gaps empty", lambda: refinement.examples.corridor(start_gaps=()), VALUE),
        ("a string gap", lambda: refinement.examples.corridor(start_gaps=["x"]), TYPE),
        ("wheel_range reversed", lambda: refinement.examples.corridor(wheel_range=(5, 1)), VALUE),
        ("wheel_range None", lambda: refinement.examples.corridor(wheel_range=None), TYPE),
        ("box_length negative", lambda: refinement.examples.corridor(box_length=-1), VALUE),
        ("wall a string", lambda: refinement.examples.corridor(wall="x"), TYPE),
    ],
    "refinement.examples.wheel_model": [
        ("step zero", lambda: refinement.examples.wheel_model(step=0), VALUE),
        ("step a string", lambda: refinement.examples.wheel_model(step="x"), TYPE),
    ],
    "refinement.strategies.Expectation": [
        ("None", lambda: Expectation(None), TYPE),
        ("a list", lambda: Expectation([(0, 1)]), TYPE),
        ("unhashable state", lambda: Expectation({0: 1})([5]), TYPE),
    ],
    # refinement.strategies follows Hypothesis's API style: InvalidArgument.
    "refinement.strategies.lifts": [
        ("p None", lambda: refinement.strategies.lifts(None, (0, "a", 1, "b")), HYPOTHESIS),
    ],
    "refinement.strategies.refinements": [
        (
            "negative fibre",
            lambda: refinement.strategies.refinements(max_fibre_size=-1),
            HYPOTHESIS,
        ),
        ("coarse a world", lambda: refinement.strategies.refinements(coarse=COARSE), HYPOTHESIS),
    ],
    "refinement.strategies.reversibilities": [
        ("world None", lambda: refinement.strategies.reversibilities(None), HYPOTHESIS),
    ],
    "refinement.strategies.reversibility_models": [
        (
            "negative entries",
            lambda: refinement.strategies.reversibility_models(COARSE, max_entries=-1),
            HYPOTHESIS,
        ),
    ],
}


def test_every_public_callable_has_a_case() -> None:
    assert_every_callable_has_a_case(
        dict(public_callables(MODULES)),
        CASES,
        NO_BAD_VALUES,
        KNOWN_GAPS,
        globals(),
        package="refinement",
    )


def test_the_exempt_ones_take_no_bad_values() -> None:
    assert_exempt_take_no_parameters(dict(public_callables(MODULES)), NO_BAD_VALUES)


ALL_CASES = case_params(CASES)


@pytest.mark.parametrize(("call", "kind"), ALL_CASES)
def test_misuse_raises_the_projects_error(call: Callable[[], Any], kind: str) -> None:
    assert_misuse(call, kind, None)


def test_the_valid_calls_still_work() -> None:
    # The checks refuse the bad values only: the same calls with good ones answer.
    assert P((0, 0)) == (0,)
    assert sorted(P.fibre((0,))) == [(0, 0)]
    assert PR.reverses_for((0, 0), "a", (1, 0)) == {"b"}
    assert Composite(_first, _first)((3, 4)) == (3,)
    assert Expectation({0: 1})(0) == 1
    assert refinement.examples.corridor().number_of_nodes() > 0
    assert isinstance(refinement.strategies.reversibilities(COARSE), st.SearchStrategy)
