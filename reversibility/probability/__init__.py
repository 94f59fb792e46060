"""Probabilistic reversibility: the chance of getting back and how long it takes (SPEC §10).

A world whose transitions carry ``prob`` (as :func:`lts.from_gymnasium` gives)
is a Markov decision process: the controller picks the action, the world picks
the outcome with the given probabilities. This package answers, soundly,

* :func:`return_probability` — ``max`` over policies of ``P[reach targets]``
  (within ``k`` steps when ``within=k``);
* :func:`expected_return_time` — ``min`` over policies of the expected number
  of steps to the targets (``math.inf`` where the probability is below 1);
* :func:`reversibility_probability` — per enabled pair ``(s, a)``, the
  probability of getting back to ``s`` after ``a``:
  ``sum_t P(t | s, a) · P_t[reach s]`` (``t = s`` counts as returned at once);
* :func:`pair_return_probability` and :func:`probability_regions` — one pair
  of it, and the exact regions of probability 0 and 1.

The qualitative parts are graph fixpoints, exact: probability 0 is the
complement of ``EF targets`` (backward reachability), probability 1 the
strong-cyclic region ``νW. μS. T ∪ {x | ∃a: post(x,a) ∩ S ≠ ∅ ∧ post(x,a) ⊆ W}``
(the ``prob1E`` algorithm of de Alfaro; SPEC §2.7). Only the rest is numeric,
by *interval iteration* (Haddad & Monmege 2014; Baier, Klein, Leuschner,
Parker, Wunderlich 2017) after collapsing the end components of the
remaining states: iterates from below and from above enclose the answer, and
iteration stops when they are ``2 · precision`` apart; on slow worlds, by
policy iteration with exact sparse solves and an a-posteriori certificate.
The achieved bound is reported with every answer (``result.bound``). See
:func:`return_probability`'s Notes for the proofs, and ``docs/probability.md``
for the theory.

The package's modules, from the bottom up:

* ``probability._arrays`` — ``probability._arrays.Mdp``,
  the one array form of a world's pairs (shared with the return strategies);
* ``probability._fixpoints`` — the graph fixpoints (weak,
  strong, strong-cyclic; end components);
* ``probability._solvers`` — interval iteration, certified
  policy iteration, bounded backward induction;
* :mod:`~reversibility.probability.results` — :class:`StateValues`,
  :class:`PairProbabilities`, :class:`Regions`;
* :mod:`~reversibility.probability.queries` — the public functions.
"""

from reversibility.probability.queries import (
    DEFAULT_MAX_ITERATIONS,
    DEFAULT_PRECISION,
    METHODS,
    expected_return_time,
    pair_return_probability,
    probability_regions,
    return_probability,
    reversibility_probability,
)
from reversibility.probability.results import PairProbabilities, Regions, StateValues

__all__ = [
    "DEFAULT_MAX_ITERATIONS",
    "DEFAULT_PRECISION",
    "METHODS",
    "PairProbabilities",
    "Regions",
    "StateValues",
    "expected_return_time",
    "pair_return_probability",
    "probability_regions",
    "return_probability",
    "reversibility_probability",
]
