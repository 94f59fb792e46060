"""Plan checking: does a plan keep a way home open? (the paper's "safe homing").

The paper's conclusion asks for plans checked for reversibility. Given a
start state (home, by default) and an open-loop plan, :func:`check_plan`
follows every execution of the plan and reports, step by step, the set of
states the plan may be in, whether the step's state-action pair is
reversible with return strategies of the chosen guarantee, and whether a
return strategy home still exists from every state the plan may be in. It
names the first step that closes the way home.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from dataclasses import dataclass
from typing import Any

import networkx as nx

import lts
from lts._validate import require_hashable, require_state
from reversibility._kernels import ball_mask, reachable_world
from reversibility.holding import Metric
from reversibility.kinds import define
from reversibility.probability._arrays import world_arrays
from reversibility.probability._fixpoints import solve

__all__ = ["PlanReport", "PlanStep", "check_plan"]


@dataclass(frozen=True)
class PlanStep:
    """One step of a checked plan.

    Attributes
    ----------
    index : int
        The position of the action in the plan (from ``0``).
    action : object
        The action.
    states : frozenset
        The states the plan may be in after the step (over every execution
        that has not blocked).
    blocked : frozenset
        The states the plan may be in before the step where the action is
        not enabled: there the plan cannot go on.
    reversible : bool
        Whether ``(x, action)`` is reversible (with return strategies of the
        chosen guarantee as reverses, ``classify(G, reverses="strategies")``)
        for every state ``x`` the plan may be in where the action is enabled.
    recoverable : bool
        Whether every execution so far can still be taken home by a return
        strategy: every state in ``states`` is in the winning region, and so
        was every state at the earlier steps (an execution that blocked
        stays where it blocked). Once false, it stays false.

    Examples
    --------
    >>> import reversibility as rv
    >>> from lts.examples import door
    >>> step = rv.check_plan(door(), "closed", ["break"]).steps[0]
    >>> step.index, step.action, sorted(step.states), step.reversible, step.recoverable
    (0, 'break', ['broken'], False, False)
    """

    index: int
    action: Any
    states: frozenset[Any]
    blocked: frozenset[Any]
    reversible: bool
    recoverable: bool


@dataclass(frozen=True)
class PlanReport:
    """The result of :func:`check_plan`.

    Attributes
    ----------
    start, home : state
        Where the plan starts and where a return must lead (within ``eps``).
    hold : str
        The guarantee the returns must have (the ``hold`` of :func:`check_plan`).
    steps : tuple of PlanStep
        One entry per action of the plan.
    recoverable_at_start : bool
        Whether home can be reached from ``start`` at all (true when
        ``home`` is ``start``).
    first_closing_step : int or None
        The index of the first step after which home is no longer
        recoverable from every state the plan may be in; ``None`` if the
        way home stays open, or if it was closed at the start already
        (see ``recoverable_at_start``).
    first_irreversible_step : int or None
        The index of the first step that is not reversible.

    Examples
    --------
    >>> import reversibility as rv
    >>> from lts.examples import door
    >>> report = rv.check_plan(door(), "closed", ["open", "close", "break"])
    >>> report.first_closing_step, report.first_irreversible_step, report.safe, report.completes
    (2, 2, False, True)
    """

    start: Any
    home: Any
    hold: str
    steps: tuple[PlanStep, ...]
    recoverable_at_start: bool
    first_closing_step: int | None
    first_irreversible_step: int | None

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", tuple(self.steps))

    @property
    def safe(self) -> bool:
        """Whether home stays recoverable throughout the plan."""
        return self.recoverable_at_start and self.first_closing_step is None

    @property
    def completes(self) -> bool:
        """Whether no execution of the plan blocks."""
        return all(not step.blocked for step in self.steps)


def check_plan(
    G: nx.MultiDiGraph,
    start: Hashable,
    plan: Iterable[Hashable],
    *,
    hold: str = "strong",
    home: Hashable | None = None,
    pair: str = "strong",
    metric: Metric | None = None,
    eps: float = 0.0,
    eps_prime: float = 0.0,
) -> PlanReport:
    """Walk a plan and report, per step, reversibility and whether home stays recoverable.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        The world.
    start : state
        Where the plan starts.
    plan : iterable of actions
        The actions in order (a list or an :class:`lts.Path`; a plain tuple
        would be one action elsewhere in the library, but here the plan is
        always read as a sequence).
    hold : {"strong", "weak", "strong-cyclic"}
        What a return home, and the undoing of each step, must guarantee
        (see :func:`~reversibility.return_strategy`).
    home : state, optional
        Where a return must lead; default ``start``.
    pair : {"strong", "weak"}
        For the per-step reversibility: every outcome, or some outcome,
        must be undoable.
    metric, eps, eps_prime
        The tolerances: home is the ball ``B(home, eps)``; as for
        :func:`~reversibility.holds` in the per-step reversibility.

    Returns
    -------
    PlanReport

    Raises
    ------
    LtsError
        If ``start`` or ``home`` is not a state of ``G``.
    OptionError
        On an unknown option value or a negative tolerance.

    Notes
    -----
    One return game home, plus one per distinct state the plan may be in
    (for its step's reversibility): ``O(L · b · k · (n + m))`` for a plan of
    length ``L`` with at most ``b`` states per step (``k = 1`` except for
    strong-cyclic).

    Examples
    --------
    In the slippery ledge, stepping towards the edge may fall: with a
    strong guarantee the first step already closes the way home, with a
    weak one it does not.

    >>> import reversibility as rv
    >>> from lts.examples import slippery_ledge
    >>> G = slippery_ledge()
    >>> r = rv.check_plan(G, "safe", ["step", "back"])
    >>> r.first_closing_step, [sorted(step.states) for step in r.steps]
    (0, [['edge', 'fallen'], ['safe']])
    >>> [step.blocked for step in r.steps]
    [frozenset(), frozenset({'fallen'})]
    >>> rv.check_plan(G, "safe", ["step"], hold="weak").safe
    False
    >>> rv.check_plan(G, "edge", ["wait", "back"], hold="weak").first_closing_step is None
    True
    """
    lts.check_world(G)
    # The per-step question is the strategies kind's, through the one dispatch.
    kind, d = define(
        reverses="strategies", pair=pair, hold=hold, metric=metric, eps=eps, eps_prime=eps_prime
    )
    home = start if home is None else home
    for what, x in (("start", start), ("home", home)):
        require_state(G, x, what)
    if not isinstance(plan, Iterable):
        raise lts.LtsTypeError(
            f"plan={plan!r} must be an iterable of actions, got {type(plan).__name__}"
        )
    actions = [require_hashable(a, "plan action") for a in plan]
    # The plan only goes forward from start: the rest of the world is never read.
    C = reachable_world(G, [start, home])
    st = C.states
    home_win = solve(world_arrays(C), ball_mask(C, C.state_index(home), d.metric, d.eps), d.hold)[0]
    undo: dict[tuple[int, int], bool] = {}

    def reversible(i: int, j: int) -> bool:
        v = undo.get((i, j))
        if v is None:
            v = undo[i, j] = kind.answer(C, st[i], C.actions[j], d)
        return v

    at_start = bool(home_win[C.state_index(start)])
    back = at_start
    belief = {C.state_index(start)}
    steps: list[PlanStep] = []
    closing: int | None = None
    irreversible: int | None = None
    for index, a in enumerate(actions):
        try:
            j = C.action_index(a)
        except lts.LtsError:
            j = -1
        movable = [x for x in belief if j >= 0 and len(C.post(x, j))]
        blocked = frozenset(st[x] for x in belief if x not in movable)
        nxt = {int(t) for x in movable for t in C.post(x, j)}
        ok = bool(movable) and all(reversible(x, j) for x in movable)
        back = back and all(home_win[t] for t in nxt)
        steps.append(PlanStep(index, a, frozenset(st[t] for t in nxt), blocked, ok, back))
        if closing is None and at_start and not back:
            closing = index
        if irreversible is None and not ok:
            irreversible = index
        belief = nxt
    return PlanReport(
        start=start,
        home=home,
        hold=d.hold,
        steps=tuple(steps),
        recoverable_at_start=at_start,
        first_closing_step=closing,
        first_irreversible_step=irreversible,
    )
