"""Gauss–Seidel sweeps of sound bounds over the collapsed MDP, rounding included.

Interval iteration by Jacobi sweeps (``L ← F(L)``, every node from the old
vector) moves information one node per sweep: on a grid of diameter ``d``
it needs ``d`` sweeps before a goal is felt across it. A *Gauss–Seidel*
sweep updates the nodes one after the other, each from the values already
updated in the same sweep; alternating the node order forwards and
backwards lets information cross the world in a few sweeps. This module
does so for both iterates, soundly:

* **Lower iterate.** ``L`` starts at 0, a *post-fixpoint* (``L ≤ F(L)``).
  Replacing ``L(x)`` by a number ``q ≤ F(L)(x)`` with ``q ≥ L(x)`` keeps it
  one: at ``x``, ``F(L)(x)`` can only have grown since ``F`` is monotone
  and ``L`` grew; elsewhere ``F(L)`` grew and ``L`` did not change. The
  collapsed MDP has a unique fixpoint ``v*`` (no end component is left,
  Baier et al. 2017, Lemma 3), and a post-fixpoint of a monotone map on
  ``[0, 1]ⁿ`` lies below its greatest fixpoint (Knaster–Tarski), so ``L ≤
  v*`` after every update.
* **Upper iterate.** ``U`` starts at 1, a *pre-fixpoint*; replacing
  ``U(x)`` by ``q`` with ``F(U)(x) ≤ q ≤ U(x)`` keeps it one, and ``U ≥
  v*``.
* **Rounding.** ``q`` is computed as a float with a margin that makes the
  two inequalities hold in exact arithmetic for the probabilities as given:
  with ``k`` outcomes leaving the node, the float dot product ``s = Σ p_e
  v(y_e)`` is within ``γ_k s`` of the exact one (``γ_k = k u / (1 - k
  u)``, ``u = 2⁻⁵³``; Higham, *Accuracy and Stability of Numerical
  Algorithms*, §3.1), and the mass ``leave = Σ p_e`` is enclosed in
  ``[leave_lo, leave_hi]``; the lower update takes ``s · scale_lo`` with
  ``scale_lo ≤ (1 - (k + 4) u) / leave_hi`` and the upper one ``(s + 2⁻⁹⁰⁰)
  · scale_hi`` with ``scale_hi ≥ (1 + γ_{k+4}) / leave_lo``, both scales
  computed with a further factor ``1 ∓ 4 (k + 8) u`` that covers their own
  rounding and the final product's. Products below the normal range lose
  at most ``2⁻¹⁰⁷⁵`` each: the lower update counts a sum below ``2⁻⁹⁰⁰`` as
  0, the upper one adds ``2⁻⁹⁰⁰``.

So ``L ≤ v* ≤ U`` holds for the floats after every sweep, with no allowance
for the number of sweeps. The price of the margins is a relative ``~4 k u``
per step: the iterates settle about ``4 k u`` times the expected stay away
from ``v*``, far below any precision asked of worlds whose stays the sweeps
can cross at all.

The compiled sweep is ``reversibility.probability._gs`` (``setup.py``);
:func:`gauss_seidel_py` is its Python twin, the same float operations in
the same order (the tests hold the two to equal values).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from reversibility.probability._certificates import UNIT_ROUNDOFF, Quotient

try:  # the compiled sweep (setup.py); without it the Jacobi sweeps of _solvers are used
    from reversibility.probability._gs import gauss_seidel as compiled_gauss_seidel
except ImportError:  # pragma: no cover - an install without a C compiler
    compiled_gauss_seidel = None  # type: ignore[assignment]

__all__ = ["SMALLEST_SUM", "Sweeper", "gauss_seidel_py"]

#: ``2⁻⁹⁰⁰``: a sum of products below it may hold products rounded below the normal range.
SMALLEST_SUM = 2.0**-900

FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.int64]


def gauss_seidel_py(
    group_ptr: IndexArray,
    edge_ptr: IndexArray,
    edge_node: npt.NDArray[np.int32],
    edge_p: FloatArray,
    edge_value: FloatArray,
    scale: FloatArray,
    values: FloatArray,
    upper: bool,
    backward: bool,
) -> float:
    """One Gauss–Seidel sweep of ``values`` in place; the largest change of a value.

    The twin of the compiled ``gauss_seidel`` (``_gs.c``), operation for
    operation: Python floats are IEEE doubles rounded to nearest, as the C
    ones. ``O(m)`` Python steps: for tests and tiny worlds.
    """
    n = len(values)
    gp, ep, en = group_ptr.tolist(), edge_ptr.tolist(), edge_node.tolist()
    ps, ev, sc = edge_p.tolist(), edge_value.tolist(), scale.tolist()
    v = values.tolist()
    change = 0.0
    for x in range(n - 1, -1, -1) if backward else range(n):
        if gp[x] == gp[x + 1]:
            continue
        best = -1.0
        for a in range(gp[x], gp[x + 1]):
            s = 0.0
            for e in range(ep[a], ep[a + 1]):
                y = en[e]
                s += ps[e] * (v[y] if y >= 0 else ev[e])
            lower = s * sc[a] if s >= SMALLEST_SUM else 0.0
            q = (s + SMALLEST_SUM) * sc[a] if upper else lower
            best = max(best, q)
        old = v[x]
        if (best < old) if upper else (best > old):
            v[x] = best
            change = max(change, abs(best - old))
    values[:] = v
    return change


class Sweeper:
    """Sound Gauss–Seidel sweeps of a :class:`Quotient`'s lower and upper iterates.

    Holds the quotient's rows in the layout of the compiled sweep and the
    per-row scales of the module's docstring. ``compiled=False`` uses the
    Python twin (tests).
    """

    def __init__(self, quo: Quotient, *, compiled: bool = True) -> None:
        self.group_ptr = np.append(quo.group_starts, quo.n_rows).astype(np.int64)
        self.edge_ptr = np.ascontiguousarray(quo.edge_ptr, dtype=np.int64)
        # 32-bit node numbers: a third less memory traffic per outcome in the sweeps.
        if quo.n_nodes >= 2**31:
            raise ValueError(f"{quo.n_nodes} nodes: more than 32-bit indices can number")
        self.edge_node = np.ascontiguousarray(quo.edge_node, dtype=np.int32)
        self.edge_p = np.ascontiguousarray(quo.edge_p, dtype=np.float64)
        self.edge_value = np.ascontiguousarray(quo.edge_value, dtype=np.float64)
        k = np.diff(self.edge_ptr).astype(np.float64)
        leave = np.bincount(quo.edge_row, weights=self.edge_p, minlength=quo.n_rows)
        u = UNIT_ROUNDOFF
        # The float sum of k positive terms is within (k - 1) u (1 + O(u)) of the exact one.
        leave_hi = leave * (1.0 + 4.0 * (k + 1.0) * u)
        leave_lo = leave * (1.0 - 4.0 * (k + 1.0) * u)
        margin = 4.0 * (k + 8.0) * u
        self.scale_lo = (1.0 / leave_hi) * (1.0 - margin)
        self.scale_hi = (1.0 / leave_lo) * (1.0 + margin)
        self.n_nodes = quo.n_nodes
        self._sweep: Any = (
            compiled_gauss_seidel
            if compiled and compiled_gauss_seidel is not None
            else gauss_seidel_py
        )

    def sweep(self, values: FloatArray, *, upper: bool, backward: bool) -> float:
        """One sweep of the lower (``upper=False``) or upper iterate, in place."""
        scale = self.scale_hi if upper else self.scale_lo
        return float(
            self._sweep(
                self.group_ptr,
                self.edge_ptr,
                self.edge_node,
                self.edge_p,
                self.edge_value,
                scale,
                values,
                upper,
                backward,
            )
        )
