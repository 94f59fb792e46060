"""The laws of SPEC §2.6, each as a Hypothesis property (or, for law 5, a search).

The worlds, refinements, reversibilities and models come from
:mod:`refinement.strategies` (and :mod:`lts.strategies`), the same
strategies users get. Every law runs the profile's number of examples (200
under ``ci``).
"""

from __future__ import annotations

import math
from typing import Any

import networkx as nx
from hypothesis import event, find, given, settings, target
from hypothesis import strategies as st

import lts
import refinement
import reversibility as rv
from lts.metrics import manhattan
from lts.strategies import vector_worlds, worlds
from refinement.strategies import (
    RefinementCase,
    refinements,
    reversibilities,
    reversibility_models,
)

# Tolerances: small integers (the coordinates are 0..3) and "any state".
TOLERANCES = st.one_of(st.integers(0, 4), st.just(math.inf))

# Refinements with at least one transition, for draws that need a state.
NONEMPTY = refinements(coarse=worlds(min_transitions=1, max_transitions=8))
# Few coordinates (0..2), so that tolerances reach neighbouring states.
NONEMPTY_VECTORS = refinements(
    coarse=vector_worlds(coordinates=st.integers(0, 2), min_transitions=1, max_transitions=8),
    tuple_states=True,
    extra_dimension=2,
    readings=st.integers(0, 2),
)


def _paths(G: nx.MultiDiGraph, max_length: int) -> st.SearchStrategy[lts.Path]:
    acts = sorted(lts.actions(G), key=repr) or ["a"]
    return st.lists(st.sampled_from(acts), min_size=1, max_size=max_length).map(lts.Path)


def _reverses(G: nx.MultiDiGraph) -> list[Any]:
    """Every single action and every sequence of two actions: all reverses worth trying."""
    acts = sorted(lts.actions(G), key=repr)
    return [*acts, *(lts.Path((a, b)) for a in acts for b in acts)]


def _claims(G: nx.MultiDiGraph) -> list[rv.Reversibility]:
    """Every reversibility on a transition of ``G`` with a reverse from :func:`_reverses`."""
    revs = _reverses(G)
    return [rv.Reversibility(s, a, t, b) for s, a, t in lts.transitions(G) for b in revs]


def _claims_with_tolerance(G: nx.MultiDiGraph, data: st.DataObject) -> list[rv.Reversibility]:
    """:func:`_claims`, plus drawn ones whose target need not be an outcome (for eps' > 0)."""
    reverses = st.sampled_from(sorted(lts.actions(G), key=repr) or ["a"]) | _paths(G, 2)
    free = data.draw(st.lists(reversibilities(G, reverses=reverses), max_size=4), label="claims")
    return _claims(G) + free


def _record(held: int) -> None:
    """Show that a conditional law was not vacuous: how often its premise held.

    ``event`` lists, in Hypothesis's statistics (``pytest --hypothesis-show-statistics``),
    the share of examples where some claim held; ``target`` steers the search
    towards examples with more of them.
    """
    event("some claim holds" if held else "no claim holds")
    target(float(held), label="claims whose premise holds")


# --------------------------------------------------------------------------- law 1


@given(case=refinements(), data=st.data())
def test_law1_identity_is_a_refinement_and_fixes_every_model(
    case: RefinementCase, data: st.DataObject
) -> None:
    W = case.fine
    i = refinement.identity(W)
    assert i.violations() == []
    assert i.mapping == {s: s for s in W}
    R = data.draw(reversibility_models(W), label="R")
    iR = refinement.refine_model(R, i)
    assert iR.candidates(W) == R.candidates(W)
    for r in R.entries:
        assert r in iR
    if W.number_of_nodes():
        for r in data.draw(st.lists(reversibilities(W), max_size=6), label="claims"):
            assert (r in iR) == (r in R)


# --------------------------------------------------------------------------- law 2


@given(outer=refinements(max_fibre_size=2), data=st.data())
def test_law2_refinements_compose_and_refined_models_compose(
    outer: RefinementCase, data: st.DataObject
) -> None:
    q = outer.p  # W -> V
    inner = data.draw(refinements(coarse=st.just(outer.fine), max_fibre_size=2), label="inner")
    p = inner.p  # W' -> W
    qp = refinement.compose(q, p)
    assert qp.fine is inner.fine and qp.coarse is outer.coarse
    assert qp.violations() == []
    assert qp.mapping == {s: q(p(s)) for s in inner.fine}

    R = data.draw(reversibility_models(outer.coarse), label="R")
    left = refinement.refine_model(R, qp)
    right = refinement.refine_model(refinement.refine_model(R, q), p)
    assert left.candidates(inner.fine) == right.candidates(inner.fine)
    if inner.fine.number_of_nodes():
        for r in data.draw(st.lists(reversibilities(inner.fine), max_size=6), label="claims"):
            assert (r in left) == (r in right)


@given(case=refinements(tuple_states=True, extra_dimension=2))
def test_law2_projections_compose_as_state_maps(case: RefinementCase) -> None:
    # Dropping the last reading, then the other, is dropping both.
    two_steps = refinement.compose(refinement.projection((0, 1)), refinement.projection((0, 1, 2)))
    for s in case.fine:
        assert two_steps(s) == case.p(s)


# --------------------------------------------------------------------------- law 3


@given(case=refinements(), data=st.data())
def test_law3_transitions_paths_and_loops_map_to_the_coarse_world(
    case: RefinementCase, data: st.DataObject
) -> None:
    coarse, fine, p = case
    for t in lts.transitions(fine):
        x, a, y = p.transition(t)
        assert coarse.has_edge(x, y, key=a)

    if fine.number_of_nodes():
        walk = [data.draw(st.sampled_from(sorted(fine.nodes, key=repr)), label="start")]
        labels: list[Any] = []
        for _ in range(data.draw(st.integers(0, 4), label="length")):
            steps = sorted(((a, v) for _, v, a in fine.out_edges(walk[-1], keys=True)), key=repr)
            if not steps:
                break
            a, v = data.draw(st.sampled_from(steps))
            labels.append(a)
            walk.append(v)
        images = [p(s) for s in walk]
        for x, a, y in zip(images, labels, images[1:], strict=False):
            assert coarse.has_edge(x, y, key=a)
        assert images[-1] in lts.post_sequence(coarse, [images[0]], lts.Path(labels))

    for s in fine:
        assert set(lts.loops(fine, s, max_length=3)) <= set(lts.loops(coarse, p(s), max_length=3))


# --------------------------------------------------------------------------- law 4


@given(case=refinements())
def test_law4_weak_holding_is_reflected_downward(case: RefinementCase) -> None:
    coarse, fine, p = case
    held = 0
    for r in _claims(fine):
        if rv.holds_weakly(fine, r):
            held += 1
            assert rv.holds_weakly(coarse, p.reversibility(r)), r
    _record(held)


@given(case=NONEMPTY_VECTORS, data=st.data())
def test_law4_with_tolerances_when_the_map_does_not_expand_distances(
    case: RefinementCase, data: st.DataObject
) -> None:
    coarse, fine, p = case
    states = list(fine)
    for x in states:  # a projection does not expand L1 distances
        for y in states:
            assert manhattan(p(x), p(y)) <= manhattan(x, y)
    eps = data.draw(TOLERANCES, label="eps")
    eps_prime = data.draw(TOLERANCES, label="eps_prime")
    held = 0
    for r in _claims_with_tolerance(fine, data):
        if rv.holds_weakly(fine, r, metric=manhattan, eps=eps, eps_prime=eps_prime):
            held += 1
            image = p.reversibility(r)
            assert rv.holds_weakly(coarse, image, metric=manhattan, eps=eps, eps_prime=eps_prime)
    _record(held)


# --------------------------------------------------------------------------- law 5


@st.composite
def _with_claim(draw: st.DrawFn, side: str) -> tuple[RefinementCase, rv.Reversibility]:
    case = draw(NONEMPTY)
    world = case.fine if side == "fine" else case.coarse
    return case, draw(reversibilities(world))


# A generous budget: the search stops at the first counterexample and shrinks it.
SEARCH = settings(max_examples=5000, derandomize=True, database=None)


def _strong_in_fine_not_in_coarse(x: tuple[RefinementCase, rv.Reversibility]) -> bool:
    case, r = x
    return rv.holds_strongly(case.fine, r) and not rv.holds_strongly(
        case.coarse, case.p.reversibility(r)
    )


def _strong_in_coarse_a_lift_fails(x: tuple[RefinementCase, rv.Reversibility]) -> bool:
    case, r = x
    if not rv.holds_strongly(case.coarse, r):
        return False
    return any(
        case.fine.has_edge(lift.source, lift.target, key=lift.action)
        and not rv.holds_strongly(case.fine, lift)
        for lift in case.p.lifts(r)
    )


def test_law5_strong_holding_in_the_fine_world_does_not_transfer_down() -> None:
    case, r = find(_with_claim("fine"), _strong_in_fine_not_in_coarse, settings=SEARCH)
    coarse, fine, p = case
    image = p.reversibility(r)
    assert p.violations() == []  # a genuine refinement ...
    assert rv.holds_strongly(fine, r)  # ... where r holds strongly ...
    assert not rv.holds_strongly(coarse, image)  # ... and its image does not
    assert rv.holds_weakly(coarse, image)  # (law 4: weakly it must)
    assert fine.number_of_edges() <= 3  # shrunk to a small example


def test_law5_strong_holding_in_the_coarse_world_does_not_transfer_up() -> None:
    case, r = find(_with_claim("coarse"), _strong_in_coarse_a_lift_fails, settings=SEARCH)
    coarse, fine, p = case
    assert p.violations() == []
    assert rv.holds_strongly(coarse, r)
    failing = [
        lift
        for lift in p.lifts(r)
        if fine.has_edge(lift.source, lift.target, key=lift.action)
        and not rv.holds_strongly(fine, lift)
    ]
    assert failing  # a lift whose forward transition exists fails strongly
    assert fine.number_of_edges() <= 3


@given(case=refinements(max_fibre_size=1, cover_transitions=True), data=st.data())
def test_law5_strong_holding_transfers_along_an_isomorphism(
    case: RefinementCase, data: st.DataObject
) -> None:
    # The counterexamples need a fibre of two states or an unlifted
    # transition: with neither, p is an isomorphism and both directions hold.
    coarse, fine, p = case
    for r in _claims(fine):
        assert rv.holds_strongly(fine, r) == rv.holds_strongly(coarse, p.reversibility(r))


@given(case=refinements())
def test_law5_what_survives_strong_holding_reflects_as_weak(case: RefinementCase) -> None:
    coarse, fine, p = case
    held = 0
    for r in _claims(fine):
        if rv.holds_strongly(fine, r):
            held += 1
            assert rv.holds_weakly(coarse, p.reversibility(r))
    _record(held)


# --------------------------------------------------------------------------- law 6


@given(case=refinements(), hold=st.sampled_from(["strong", "weak"]), data=st.data())
def test_law6_pruning_only_removes_and_keeps_what_holds(
    case: RefinementCase, hold: str, data: st.DataObject
) -> None:
    coarse, fine, p = case
    R = data.draw(reversibility_models(coarse), label="R")
    Rp = refinement.refine_model(R, p)
    kept, failures = Rp.prune(fine, hold=hold)
    assert kept.rules == []
    assert not set(kept.entries) & set(failures)
    assert set(kept.entries) | set(failures) == set(Rp.candidates(fine))
    for r in kept.entries:
        assert r in Rp
        assert rv.holds(fine, r, strength=hold)
    for r in failures:
        assert r in Rp
        assert not rv.holds(fine, r, strength=hold)


@given(case=NONEMPTY_VECTORS, data=st.data())
def test_law6_with_tolerances(case: RefinementCase, data: st.DataObject) -> None:
    coarse, fine, p = case
    eps, eps_prime = data.draw(TOLERANCES, label="eps"), data.draw(TOLERANCES, label="eps'")
    R = data.draw(reversibility_models(coarse), label="R")
    Rp = refinement.refine_model(R, p.state_map)  # a plain state map will do
    kept, failures = Rp.prune(fine, metric=manhattan, eps=eps, eps_prime=eps_prime)
    for r in kept.entries:
        assert r in Rp
        assert rv.holds_strongly(fine, r, metric=manhattan, eps=eps, eps_prime=eps_prime)
    assert set(kept.entries) | set(failures) == set(Rp.candidates(fine))


# --------------------------------------------------------------------------- law 7


@given(case=refinements(deterministic=True))
def test_law7_in_a_deterministic_world_weak_and_strong_coincide(case: RefinementCase) -> None:
    for W in (case.fine, case.coarse):
        assert lts.is_deterministic(W)
        for r in _claims(W):
            assert rv.holds_weakly(W, r) == rv.holds_strongly(W, r), r


@given(
    case=refinements(
        deterministic=True,
        tuple_states=True,
        coarse=vector_worlds(min_transitions=1, max_transitions=8, deterministic=True),
    ),
    data=st.data(),
)
def test_law7_with_tolerances(case: RefinementCase, data: st.DataObject) -> None:
    eps, eps_prime = data.draw(TOLERANCES, label="eps"), data.draw(TOLERANCES, label="eps'")
    for W in (case.fine, case.coarse):
        for r in _claims_with_tolerance(W, data):
            # post(s, a) has one element at most, so X does too, whatever eps'.
            options: dict[str, Any] = {"metric": manhattan, "eps": eps, "eps_prime": eps_prime}
            assert rv.holds_weakly(W, r, **options) == rv.holds_strongly(W, r, **options)


# --------------------------------------------------------------------------- law 8


@given(outer=refinements(max_fibre_size=2), data=st.data())
def test_law8_path_is_functorial(outer: RefinementCase, data: st.DataObject) -> None:
    k = 2
    P = refinement.path_refinement(outer.p, k)
    assert P.violations() == []
    assert P.mapping == outer.p.mapping
    assert set(P.fine.nodes) == set(outer.fine.nodes)
    # Path(q ∘ p) = Path(q) ∘ Path(p), and Path(id) = id.
    inner = data.draw(refinements(coarse=st.just(outer.fine), max_fibre_size=2), label="inner")
    Pqp = refinement.path_refinement(refinement.compose(outer.p, inner.p), k)
    PqPp = refinement.compose(P, refinement.path_refinement(inner.p, k))
    assert PqPp.violations() == []
    assert Pqp.mapping == PqPp.mapping
    assert set(lts.transitions(Pqp.fine)) == set(lts.transitions(PqPp.fine))
    assert set(lts.transitions(Pqp.coarse)) == set(lts.transitions(PqPp.coarse))
    Pid = refinement.path_refinement(refinement.identity(outer.fine), k)
    assert Pid.violations() == [] and all(Pid(s) == s for s in outer.fine)


# --------------------------------------------------------------------------- law 9


@given(G=worlds(min_transitions=1, max_transitions=10), data=st.data())
def test_law9_reversibilities_of_the_path_world_are_loops(
    G: nx.MultiDiGraph, data: st.DataObject
) -> None:
    k = 2
    PG = lts.path_closure(G, k)
    states = st.sampled_from(sorted(G.nodes))
    # Half the draws follow the bounded path world, so that loops are common.
    steps = st.sampled_from(sorted(PG.edges(keys=True), key=repr))
    for _ in range(4):
        s, s2, a = data.draw(steps | st.tuples(states, states, _paths(G, k)), label="s, s', a")
        back = sorted({b for b in PG.succ[s2].get(s, {})}, key=repr)
        b = data.draw((st.sampled_from(back) | _paths(G, k)) if back else _paths(G, k), label="b")
        loop = (a + b) in lts.loops(G, s, max_length=len(a) + len(b))
        # Ignoring s' (eps' = inf), as the paper's experiments do: exactly the loops.
        r_any = rv.Reversibility(s, a, s2, b)
        assert rv.holds_weakly(G, r_any, eps_prime=math.inf) == loop
        # With s' fixed: a loop through s' after a, as the bounded path world shows.
        r = rv.Reversibility(s, a, s2, b)
        assert rv.holds_weakly(G, r) == (PG.has_edge(s, s2, key=a) and PG.has_edge(s2, s, key=b))
        # Holding in the path world itself, where a and b are single labels.
        assert rv.holds_weakly(PG, r) == rv.holds_weakly(G, r)
        assert loop == any(rv.holds_weakly(G, rv.Reversibility(s, a, x, b)) for x in G)


# --------------------------------------------------------------------------- law 10


@given(G=worlds(max_transitions=10))
def test_law10_weakly_reversible_over_sequences_iff_one_component(G: nx.MultiDiGraph) -> None:
    n = G.number_of_nodes()
    PG = lts.path_closure(G, n)  # a shortest way back has fewer than n steps
    component = {s: i for i, c in enumerate(nx.strongly_connected_components(G)) for s in c}
    undoable: dict[tuple[Any, Any], list[bool]] = {}
    for s, a, t in lts.transitions(G):
        # A return of length zero counts (SPEC §2.4): t == s needs no undoing.
        back = t == s or any(
            rv.holds_weakly(G, rv.Reversibility(s, a, t, b)) for b in PG.succ[t].get(s, {})
        )
        assert back == (component[s] == component[t])
        undoable.setdefault((s, a), []).append(back)
    # The library's classification over sequences (which runs by components)
    # agrees with the law evaluated directly, for both pair definitions.
    assert rv.classify(G, reverses="sequences", hold="weak", pair="strong") == {
        k: all(v) for k, v in undoable.items()
    }
    assert rv.classify(G, reverses="sequences", hold="weak", pair="weak") == {
        k: any(v) for k, v in undoable.items()
    }


# --------------------------------------------------------------------------- law 11


@given(case=NONEMPTY_VECTORS, data=st.data())
def test_law11_more_tolerance_never_hurts_weak_holding(
    case: RefinementCase, data: st.DataObject
) -> None:
    e1, e2 = sorted(data.draw(st.tuples(TOLERANCES, TOLERANCES), label="eps"))
    p1, p2 = sorted(data.draw(st.tuples(TOLERANCES, TOLERANCES), label="eps'"))
    held = 0
    for W in (case.fine, case.coarse):
        for r in _claims_with_tolerance(W, data):
            if rv.holds_weakly(W, r, metric=manhattan, eps=e1, eps_prime=p1):
                held += 1
                assert rv.holds_weakly(W, r, metric=manhattan, eps=e2, eps_prime=p1)
                assert rv.holds_weakly(W, r, metric=manhattan, eps=e1, eps_prime=p2)
                assert rv.holds_weakly(W, r, metric=manhattan, eps=e2, eps_prime=p2)
    _record(held)
