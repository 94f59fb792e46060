"""Reversibilities, their holding, reversible pairs, models and classification.

Implements §II of Kruusmaa, Gavshin, Eppendahl, "Don't Do Things You Can't
Undo" (SPEC §2.3–2.5): which actions of a world can be undone, and how.

Examples
--------
>>> import reversibility as rv
>>> from lts.examples import door
>>> sorted(rv.classify(door()).items())
[(('closed', 'break'), False), (('closed', 'open'), True), (('open', 'close'), True)]
"""

from lts.errors import ReversibilityError
from reversibility.candidates import candidate_reverses
from reversibility.checking import CheckReport, IrreversibleError, assert_reversible, check
from reversibility.classification import classify, classify_reference, is_reversible
from reversibility.definition import Definition
from reversibility.empirical import ReversibilityLearner, compare, empirical_world
from reversibility.errors import ModelError, OptionError, SearchBudgetExceeded
from reversibility.holding import (
    Reversibility,
    as_reversibility,
    forward_outcomes,
    holds,
    holds_strongly,
    holds_weakly,
)
from reversibility.model import ModelBase, ReversibilityModel, Rule, Shift
from reversibility.plans import PlanReport, PlanStep, check_plan
from reversibility.probability import (
    expected_return_time,
    return_probability,
    reversibility_probability,
)
from reversibility.returns import Strategy, return_strategy
from reversibility.reversals import ConformantResult, conformant_reversal, shortest_reversal
from reversibility.views import Verdicts

__all__ = [
    "CheckReport",
    "ConformantResult",
    "Definition",
    "IrreversibleError",
    "ModelBase",
    "ModelError",
    "OptionError",
    "PlanReport",
    "PlanStep",
    "Reversibility",
    "ReversibilityError",
    "ReversibilityLearner",
    "ReversibilityModel",
    "Rule",
    "SearchBudgetExceeded",
    "Shift",
    "Strategy",
    "Verdicts",
    "as_reversibility",
    "assert_reversible",
    "candidate_reverses",
    "check",
    "check_plan",
    "classify",
    "classify_reference",
    "compare",
    "conformant_reversal",
    "empirical_world",
    "expected_return_time",
    "forward_outcomes",
    "holds",
    "holds_strongly",
    "holds_weakly",
    "is_reversible",
    "return_probability",
    "return_strategy",
    "reversibility_probability",
    "shortest_reversal",
]
