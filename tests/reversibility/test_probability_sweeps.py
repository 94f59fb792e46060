"""The sound Gauss–Seidel sweeps (``reversibility.probability._sweeps``, issue 27 item 18).

The compiled sweep (``reversibility.probability._gs``) must equal its Python
twin value for value; after any number of sweeps the lower iterate must be a
post-fixpoint and the upper one a pre-fixpoint of the Bellman operator *in
exact rational arithmetic*, for the probabilities as given (what makes them
bounds of the least fixpoint, rounding included); and ``return_probability``
must answer within its bound whether it sweeps Gauss–Seidel's way (and
seeds policy iteration with the sweeps) or Jacobi's.
"""

from __future__ import annotations

import os
from fractions import Fraction

import numpy as np
import pytest

import reversibility as rv
from reversibility.probability import _solvers
from reversibility.probability._certificates import Quotient
from reversibility.probability._sweeps import Sweeper, compiled_gauss_seidel
from tests.reversibility.test_probability import (
    exact_reach,
    factorisations,
    random_lake,
    slippery_grid,
)


def test_the_extension_is_built() -> None:
    """CI builds ``reversibility.probability._gs``; elsewhere its absence is a skip."""
    if compiled_gauss_seidel is None:
        if os.environ.get("CI") == "true":
            pytest.fail("reversibility.probability._gs is not built under CI (setup.py)")
        pytest.skip("reversibility.probability._gs is not built here: Jacobi sweeps run")


needs_extension = pytest.mark.skipif(
    compiled_gauss_seidel is None, reason="reversibility.probability._gs is not built"
)


def random_quotient(seed: int, n: int = 30) -> Quotient:
    """Nodes with 1–3 rows of 1–4 outcomes each: other nodes, or fixed values 0 and 1.

    Probabilities are awkward floats (not summing to 1: a row's outcomes
    leaving its node), some tiny, so the margins of the sweeps matter.
    """
    rng = np.random.default_rng(seed)
    rows_per_node = rng.integers(1, 4, size=n)
    group_of_row = np.repeat(np.arange(n), rows_per_node)
    n_rows = len(group_of_row)
    lens = rng.integers(1, 5, size=n_rows)
    edge_ptr = np.zeros(n_rows + 1, dtype=np.int64)
    np.cumsum(lens, out=edge_ptr[1:])
    n_edges = int(edge_ptr[-1])
    owner = np.repeat(np.arange(n_rows), lens)
    node = rng.integers(0, n, size=n_edges)
    node = np.where(node == group_of_row[owner], (node + 1) % n, node)
    fixed = rng.random(n_edges) < 0.25
    edge_node = np.where(fixed, -1, node).astype(np.int64)
    edge_value = np.where(fixed, (rng.random(n_edges) < 0.3).astype(float), 0.0)
    edge_p = rng.random(n_edges) * 10.0 ** rng.integers(-12, 1, size=n_edges)
    group_starts = np.flatnonzero(np.r_[True, group_of_row[1:] != group_of_row[:-1]])
    dummy = _solvers.sp.csr_matrix((n_rows, n))  # M and reward are not what the sweeps read
    return Quotient(
        dummy,
        np.zeros(n_rows),
        group_starts,
        group_of_row,
        edge_ptr,
        edge_p,
        edge_node,
        edge_value,
    )


def exact_bellman(quo: Quotient, v: np.ndarray) -> list[Fraction]:
    """``F(v)`` at every node, in rational arithmetic, for the probabilities as given."""
    out = []
    for x in range(quo.n_nodes):
        stop = quo.group_starts[x + 1] if x + 1 < quo.n_nodes else quo.n_rows
        best = None
        for a in range(quo.group_starts[x], stop):
            num = den = Fraction(0)
            for e in range(quo.edge_ptr[a], quo.edge_ptr[a + 1]):
                y = quo.edge_node[e]
                val = Fraction(float(v[y])) if y >= 0 else Fraction(float(quo.edge_value[e]))
                p = Fraction(float(quo.edge_p[e]))
                num += p * val
                den += p
            q = num / den
            best = q if best is None else max(best, q)
        out.append(best)
    return out


@needs_extension
@pytest.mark.parametrize("seed", range(12))
def test_the_compiled_sweep_equals_its_twin_value_for_value(seed: int) -> None:
    quo = random_quotient(seed)
    compiled, twin = Sweeper(quo), Sweeper(quo, compiled=False)
    for upper in (False, True):
        a = np.full(quo.n_nodes, 1.0 if upper else 0.0)
        b = a.copy()
        for i in range(25):
            ca = compiled.sweep(a, upper=upper, backward=i % 2 == 1)
            cb = twin.sweep(b, upper=upper, backward=i % 2 == 1)
            assert np.array_equal(a, b) and ca == cb
        assert ca == 0.0 or np.any(a != (1.0 if upper else 0.0))


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("seed", range(6))
def test_the_iterates_are_post_and_pre_fixpoints_exactly(seed: int, compiled: bool) -> None:
    quo = random_quotient(seed, n=20)
    sweeper = Sweeper(quo, compiled=compiled)
    L, U = np.zeros(quo.n_nodes), np.ones(quo.n_nodes)
    for i in range(40):
        sweeper.sweep(L, upper=False, backward=i % 2 == 1)
        sweeper.sweep(U, upper=True, backward=i % 2 == 1)
        if i in (0, 3, 39):
            FL, FU = exact_bellman(quo, L), exact_bellman(quo, U)
            assert all(Fraction(float(L[x])) <= FL[x] for x in range(quo.n_nodes))
            assert all(FU[x] <= Fraction(float(U[x])) for x in range(quo.n_nodes))
    assert np.all(L <= U) and np.max(U - L) < 1.0  # and they moved


def test_the_sweeps_refuse_inconsistent_arrays() -> None:
    quo = random_quotient(0, n=5)
    sweeper = Sweeper(quo)
    if compiled_gauss_seidel is None:
        pytest.skip("the checks are the compiled sweep's")
    with pytest.raises(ValueError, match="lengths"):
        sweeper.sweep(np.zeros(4), upper=False, backward=False)
    sweeper.edge_node = sweeper.edge_node.copy()
    sweeper.edge_node[0] = 99
    with pytest.raises(ValueError, match="out of range"):
        sweeper.sweep(np.zeros(5), upper=False, backward=False)
    with pytest.raises(TypeError, match="format"):
        sweeper.sweep(np.zeros(5, dtype=np.float32), upper=False, backward=False)


def without_gauss_seidel(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_solvers, "compiled_gauss_seidel", None)


@pytest.mark.parametrize("seed", range(4))
def test_both_sweeps_answer_within_their_bound(seed: int, monkeypatch) -> None:
    G = random_lake(6, seed)
    exact = exact_reach(G, {35})
    gs = rv.return_probability(G, {35}, method="interval")
    assert max(abs(gs[x] - float(exact[x])) for x in G) <= gs.bound <= 1e-9
    without_gauss_seidel(monkeypatch)
    jacobi = rv.return_probability(G, {35}, method="interval")
    assert max(abs(jacobi[x] - float(exact[x])) for x in G) <= jacobi.bound <= 1e-9
    if compiled_gauss_seidel is not None:
        assert gs.iterations <= jacobi.iterations


def test_seeded_policy_iteration_answers_as_the_unseeded_one(monkeypatch) -> None:
    # Treated as a large world: sweeps seed the first policy and run between rounds.
    G, goal = slippery_grid(30)
    monkeypatch.setattr(_solvers, "DIRECT_SOLVE_NODES", 10)
    made = factorisations(monkeypatch)
    seeded = rv.return_probability(G, goal, policy=True)
    assert seeded.method == "policy-iteration" and seeded.bound <= 1e-9
    seeded_rounds = len(made)
    made.clear()
    without_gauss_seidel(monkeypatch)
    plain = rv.return_probability(G, goal, policy=True)
    assert plain.method == "policy-iteration" and plain.bound <= 1e-9
    assert max(abs(seeded[x] - plain[x]) for x in G) <= seeded.bound + plain.bound
    if compiled_gauss_seidel is not None:
        assert seeded.iterations > plain.iterations  # the seed's sweeps are counted
        assert seeded_rounds < len(made)
