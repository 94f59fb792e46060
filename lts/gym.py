"""Worlds from Gymnasium's toy-text environments (SPEC §4).

FrozenLake, CliffWalking and Taxi publish their dynamics as a table
``P[s][a] = [(prob, next_state, reward, terminated), ...]``. This module
turns such a table into a world: a transition ``(s, a, t)`` for every outcome
of positive probability, with edge attributes ``prob`` and ``reward``.

Gymnasium is not imported here: an environment object only needs its
``unwrapped.P`` (and, if present, ``unwrapped.initial_state_distrib``), and
an environment id is made with Gymnasium imported lazily, so ``lts`` works
without it installed.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Hashable, Iterable, Mapping, Sequence
from typing import Any

import networkx as nx
import numpy as np

from lts._validate import require_finite, require_hashable, require_number
from lts.errors import LtsError, LtsTypeError

__all__ = ["from_gymnasium"]


def _items(table: Any, what: str) -> Iterable[tuple[Any, Any]]:
    if isinstance(table, Mapping):
        return table.items()
    if isinstance(table, Sequence) and not isinstance(table, str | bytes):
        return enumerate(table)
    raise LtsTypeError(f"expected {what} as a mapping or a sequence, got {type(table).__name__}")


def _state(value: Any) -> Hashable:
    # Gymnasium stores next states as int or numpy.int64 (CliffWalking);
    # a world's states should not depend on which.
    if isinstance(value, np.integer):
        return int(value)
    return value


def _table(env_or_P: Any, env_kwargs: Mapping[str, Any] | None) -> tuple[Any, Any]:
    """The P table and the unwrapped environment (``None`` for a bare table)."""
    if isinstance(env_or_P, str):
        try:
            gymnasium = importlib.import_module("gymnasium")
        except ImportError as err:
            raise LtsError(
                f"making the environment {env_or_P!r} needs gymnasium installed; "
                "pass an environment object or a P table instead"
            ) from err
        if env_kwargs is not None and not isinstance(env_kwargs, Mapping):
            raise LtsTypeError(f"env_kwargs must be a mapping, got {type(env_kwargs).__name__}")
        try:
            env_or_P = gymnasium.make(env_or_P, **dict(env_kwargs or {}))
        except (gymnasium.error.Error, TypeError, ValueError) as err:
            # An unknown id, or keyword arguments the environment refuses.
            raise LtsError(f"gymnasium cannot make {env_or_P!r}: {err}") from err
    elif env_kwargs:
        raise LtsError("env_kwargs is only for an environment id such as 'FrozenLake-v1'")
    if isinstance(env_or_P, Mapping | Sequence):
        return env_or_P, None
    env = getattr(env_or_P, "unwrapped", env_or_P)
    P = getattr(env, "P", None)
    if P is None:
        raise LtsTypeError(
            f"expected an environment with a transition table P (toy text), "
            f"an environment id or a P table, got {type(env_or_P).__name__}"
        )
    return P, env


def _initial(env: Any, states: set[Hashable]) -> dict[Hashable, float]:
    distribution = getattr(env, "initial_state_distrib", None)
    if distribution is None:
        return {}
    try:
        probs = np.asarray(distribution, dtype=float).ravel()
    except (TypeError, ValueError) as err:
        raise LtsError(
            f"the environment's initial_state_distrib is not an array of probabilities: {err}"
        ) from err
    return {i: float(p) for i, p in enumerate(probs) if p > 0 and i in states}


def from_gymnasium(
    env_or_P: Any,
    *,
    initial: Hashable | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
) -> nx.MultiDiGraph:
    """Build a world from a Gymnasium toy-text environment or its P table.

    Parameters
    ----------
    env_or_P : environment, str or P table
        An environment whose ``unwrapped.P`` is the table; an environment id
        (``"FrozenLake-v1"``), made with :func:`gymnasium.make`; or the table
        ``P[s][a] = [(prob, next_state, reward, terminated), ...]`` itself, as
        a mapping or a sequence.
    initial : state, optional
        The initial state; by default the one the environment starts in,
        when it always starts in the same state.
    env_kwargs : mapping, optional
        Keyword arguments for :func:`gymnasium.make`, with an environment id.

    Returns
    -------
    networkx.MultiDiGraph
        States are the table's states, actions its action numbers. Each
        outcome of positive probability is a transition with edge attributes
        ``prob`` and ``reward``; an outcome listed twice for one pair is one
        transition with the probabilities summed and the reward their
        probability-weighted mean. ``graph`` holds ``"terminal"`` (a frozenset),
        ``"initial_distribution"`` (state -> probability, from the
        environment's ``initial_state_distrib``; empty for a bare table) and
        ``"initial"`` when the start is a single state or given.

    Raises
    ------
    LtsError
        If the table is malformed: an outcome that is not a 4-tuple, a
        probability outside ``[0, 1]``, a reward that is not finite, a next
        state that is not a state of the table, or a pair whose
        probabilities do not sum to 1; or if gymnasium cannot make the
        environment.
    LtsTypeError
        If a value has the wrong type: a table that is neither a mapping
        nor a sequence, an unhashable state or action, a probability or a
        reward that is not a real number, ``env_kwargs`` not a mapping.

    Notes
    -----
    A state is *terminal* when some outcome of positive probability enters it
    with ``terminated=True``. An episode ends there, so the world gives
    terminal states no outgoing transitions, although the table lists some
    (FrozenLake's holes loop on themselves; CliffWalking's goal has moves).
    Outcomes of probability 0 are dropped: they are not transitions.
    ``O(n + m)`` for the table's ``n`` pairs and ``m`` outcomes.

    Examples
    --------
    A two-cell corridor: moving right from cell 0 may slip and stay.

    >>> P = {0: {0: [(1.0, 0, 0.0, False)], 1: [(0.8, 1, 1.0, True), (0.2, 0, 0.0, False)]},
    ...      1: {0: [(1.0, 0, 0.0, False)], 1: [(1.0, 1, 0.0, True)]}}
    >>> G = from_gymnasium(P, initial=0)
    >>> sorted((s, a, t, d["prob"]) for s, t, a, d in G.edges(keys=True, data=True))
    [(0, 0, 0, 1.0), (0, 1, 0, 0.2), (0, 1, 1, 0.8)]
    >>> sorted(G.graph["terminal"]), G.graph["initial"]
    ([1], 0)
    """
    P, env = _table(env_or_P, env_kwargs)
    rows = [
        (require_hashable(_state(s), "state"), actions) for s, actions in _items(P, "the P table")
    ]
    states = {s for s, _ in rows}
    outcomes: list[tuple[Hashable, Hashable, Hashable, float, float]] = []
    terminal: set[Hashable] = set()
    for s, actions in rows:
        for a, listed in _items(actions, f"P[{s!r}]"):
            require_hashable(a, "action")
            total = 0.0
            if not isinstance(listed, Sequence) or isinstance(listed, str | bytes):
                raise LtsTypeError(
                    f"P[{s!r}][{a!r}] is {type(listed).__name__}, expected a list of outcomes"
                )
            for outcome in listed:
                try:
                    prob, t, reward, terminated = outcome
                except (TypeError, ValueError) as err:
                    raise LtsError(
                        f"P[{s!r}][{a!r}] holds {outcome!r}, expected a tuple "
                        "(prob, next_state, reward, terminated)"
                    ) from err
                prob = require_number(prob, f"the probability in P[{s!r}][{a!r}]")
                t = require_hashable(_state(t), f"the next state in P[{s!r}][{a!r}]")
                reward = require_finite(reward, f"the reward in P[{s!r}][{a!r}]")
                if not isinstance(terminated, bool | np.bool_ | int | np.integer):
                    raise LtsTypeError(
                        f"P[{s!r}][{a!r}] gives terminated={terminated!r}, expected a bool"
                    )
                if not 0.0 <= prob <= 1.0:
                    raise LtsError(f"P[{s!r}][{a!r}] gives probability {prob!r}, not in [0, 1]")
                if t not in states:
                    raise LtsError(
                        f"P[{s!r}][{a!r}] leads to {t!r}, which is not a state of the table"
                    )
                total += prob
                if prob > 0.0:
                    outcomes.append((s, a, t, prob, reward))
                    if terminated:
                        terminal.add(t)
            if listed and not math.isclose(total, 1.0, abs_tol=1e-9):
                raise LtsError(f"the probabilities of P[{s!r}][{a!r}] sum to {total!r}, not 1")
    G = nx.MultiDiGraph()
    G.add_nodes_from(s for s, _ in rows)
    for s, a, t, prob, reward in outcomes:
        if s in terminal:
            continue
        if G.has_edge(s, t, key=a):
            data = G.edges[s, t, a]
            merged = data["prob"] + prob
            data["reward"] = (data["reward"] * data["prob"] + reward * prob) / merged
            data["prob"] = merged
        else:
            G.add_edge(s, t, key=a, prob=prob, reward=reward)
    G.graph["terminal"] = frozenset(terminal)
    distribution = _initial(env, states) if env is not None else {}
    G.graph["initial_distribution"] = distribution
    if initial is not None:
        if require_hashable(initial, "initial state") not in states:
            raise LtsError(f"the initial state {initial!r} is not a state of the table")
        G.graph["initial"] = initial
    elif len(distribution) == 1:
        G.graph["initial"] = next(iter(distribution))
    return G
