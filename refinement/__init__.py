"""Refinements of worlds and refined reversibility models (paper §II, SPEC §2.6).

A refinement from a fine world ``W'`` to a coarse world ``W`` is a state map
``p``, surjective on states, that sends every transition of ``W'`` to one of
``W`` with the same label. A model ``R`` of ``W`` refines to ``p*(R)`` on
``W'``, which the robot prunes to learn what still holds.
:mod:`refinement.strategies` offers Hypothesis strategies for refinements and
models, to test one's own abstractions.

Examples
--------
>>> import lts, refinement
>>> fine = lts.from_transitions([((0, 0, 15), (10, 10), (10, 10, 5))])
>>> p = refinement.quotient(fine, refinement.projection((0, 1)))
>>> sorted(lts.transitions(p.coarse))
[((0, 0), (10, 10), (10, 10))]
"""

from typing import Any

from refinement.errors import RefinementError, RefinementTypeError, Violation
from refinement.maps import (
    Composite,
    Identity,
    Projection,
    Refinement,
    as_state_map,
    compose,
    identity,
    path_refinement,
    projection,
    quotient,
    violations,
)
from refinement.models import RefinedModel, refine_model

__all__ = [
    "Composite",
    "Identity",
    "Projection",
    "RefinedModel",
    "Refinement",
    "RefinementError",
    "RefinementTypeError",
    "Violation",
    "as_state_map",
    "compose",
    "identity",
    "path_refinement",
    "projection",
    "quotient",
    "refine_model",
    "strategies",
    "violations",
]


def __getattr__(name: str) -> Any:
    # refinement.strategies imports Hypothesis: it loads on first use, so
    # `import refinement` stays light (as lts.strategies does for lts).
    if name == "strategies":
        import importlib

        return importlib.import_module("refinement.strategies")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
