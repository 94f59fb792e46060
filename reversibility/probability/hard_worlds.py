"""Worlds that are hard for numeric solvers: sticky, slow-loop and tie MDPs (issue 27).

Three families of MDPs, each with a state ``"goal"`` to return to and a
``"hole"`` that ends everything, and every probability a dyadic rational
(an exact float), so a rational solve of the floats is the exact answer:

* ``"sticky"`` — a random world where most pairs go to one successor with a
  near-1 probability (``16373/16384``) and elsewhere with the rest
  (``11/16384``, some of it into the hole): paths of many thousands of steps
  before anything is decided;
* ``"slow-loop"`` — a ring of gadgets ``x --a--> y (1 - ε), next (ε/2), hole
  (ε/2); y --b--> x (1)``: each gadget is passed with probability exactly
  ``1/2`` after about ``1/ε`` rounds of the loop;
* ``"tie"`` — a chain of the same loops entered by two routes of exactly equal
  value (``x --a--> u``; ``x --b--> y --c--> u``), so optimal actions tie.

Value iteration stopped when iterates are close is wrong on all three, and
interval iteration needs about ``1/ε`` sweeps on the last two; the tests and
``benchmarks/bench_probability.py`` use them to hold the solvers to a bound
of an exact rational solve in about a second.
"""

from __future__ import annotations

from typing import Any

import networkx as nx
import numpy as np

import lts
from reversibility.errors import OptionError, OptionTypeError, check_option

__all__ = ["FAMILIES", "hard_world"]

#: The families of :func:`hard_world`.
FAMILIES = ("sticky", "slow-loop", "tie")
#: The near-1 probability of the sticky family and its complement, in 1/16384ths.
STICKY, SLIP = 16373, 11


def hard_world(
    family: str, n_states: int, *, eps: float = 2.0**-20, seed: int = 0
) -> nx.MultiDiGraph:
    """An MDP of about ``n_states`` states of one hard family, with ``"goal"`` and ``"hole"``.

    Parameters
    ----------
    family : {"sticky", "slow-loop", "tie"}
        Which family (see the module's docstring).
    n_states : int
        About how many states (at least 6; the loops come in whole gadgets).
    eps : float
        The loops' leaving probability ``ε``, a power of two in
        ``[2**-40, 2**-2]`` (``"slow-loop"`` and ``"tie"``).
    seed : int
        The random structure of ``"sticky"`` (the others are deterministic).

    Returns
    -------
    networkx.MultiDiGraph
        Every transition carries ``prob``; every state but ``"hole"`` has
        an action, and ``"goal"`` leads back into the world, so returns are
        numeric questions.

    Raises
    ------
    OptionError
        An unknown family, fewer than 6 states, or an ``eps`` that is not
        such a power of two (an :class:`~reversibility.errors.OptionTypeError`
        for a value of the wrong type).

    Notes
    -----
    ``O(n_states)`` to build.

    Examples
    --------
    >>> import reversibility as rv
    >>> G = hard_world("slow-loop", 6, eps=2**-30)
    >>> r = rv.return_probability(G, {"goal"})
    >>> r["x0"], r.bound <= 1e-9
    (0.25, True)
    """
    check_option("family", family, FAMILIES)
    if isinstance(n_states, bool) or not isinstance(n_states, int | np.integer):
        raise OptionTypeError(f"n_states={n_states!r} must be an integer of at least 6")
    if n_states < 6:
        raise OptionError(f"n_states={n_states!r} must be an integer of at least 6")
    if isinstance(eps, bool) or not isinstance(eps, int | float | np.floating):
        raise OptionTypeError(f"eps={eps!r} must be a power of two in [2**-40, 2**-2]")
    mantissa, exponent = np.frexp(float(eps)) if np.isfinite(eps) else (0.0, 0)
    if mantissa != 0.5 or not -39 <= exponent <= -1:
        raise OptionError(f"eps={eps!r} must be a power of two in [2**-40, 2**-2]")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise OptionTypeError(f"seed={seed!r} must be an integer")
    G = lts.from_transitions([])
    add: Any = G.add_edge
    if family == "sticky":
        _sticky(add, int(n_states), np.random.default_rng(int(seed)))
    elif family == "slow-loop":
        _slow_loops(add, (int(n_states) - 2) // 2, float(eps))
    else:
        _ties(add, (int(n_states) - 2) // 4, float(eps))
    return G


def _loop(add: Any, x: Any, a: str, y: Any, nxt: Any, eps: float) -> None:
    add(x, y, key=a, prob=1.0 - eps)
    add(x, nxt, key=a, prob=eps / 2)
    add(x, "hole", key=a, prob=eps / 2)


def _slow_loops(add: Any, m: int, eps: float) -> None:
    """A ring x0 -> ... -> x_{m-1} -> goal -> x0, each step through a slow loop."""
    for i in range(m):
        nxt = f"x{i + 1}" if i + 1 < m else "goal"
        _loop(add, f"x{i}", "a", f"y{i}", nxt, eps)
        add(f"y{i}", f"x{i}", key="b", prob=1.0)
    add("goal", "x0", key="r", prob=1.0)


def _ties(add: Any, m: int, eps: float) -> None:
    """A chain of tie gadgets; each loop's exit enters the next gadget, the last the goal."""
    for i in range(m):
        x, y, u, v = f"x{i}", f"y{i}", f"u{i}", f"v{i}"
        nxt = f"x{i + 1}" if i + 1 < m else "goal"
        add(x, u, key="a", prob=1.0)
        add(x, y, key="b", prob=1.0)
        add(y, u, key="c", prob=1.0)
        _loop(add, u, "g", v, nxt, eps)
        add(v, u, key="r", prob=1.0)
        add(v, x, key="s", prob=1.0)  # back to the entrance: the same value again
    add("goal", "x0", key="r", prob=1.0)


def _sticky(add: Any, n: int, rng: np.random.Generator) -> None:
    """Random pairs, most with one near-1 outcome; some light mass falls into the hole."""
    states = [f"s{i}" for i in range(n - 2)] + ["goal"]
    for i, x in enumerate(states):
        for a in ("a", "b")[: 1 + int(rng.integers(0, 2))]:
            heavy = states[int(rng.integers(0, len(states)))]
            while heavy == x:
                heavy = states[int(rng.integers(0, len(states)))]
            light = states[(i + 1) % len(states)]  # the ring keeps the world connected
            if light == heavy:
                light = states[(i + 2) % len(states)]
            if rng.random() < 0.75:
                add(x, heavy, key=a, prob=STICKY / 16384)
                add(x, light, key=a, prob=(SLIP - 3) / 16384)
                add(x, "hole", key=a, prob=3 / 16384)
            else:
                add(x, heavy, key=a, prob=0.5)
                add(x, light, key=a, prob=0.5)
