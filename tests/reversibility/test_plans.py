"""Tests of reversibility.plans: check_plan against an independent walk of the plan.

The winning regions come from the naive references of ``test_returns.py``
(iterated expansion, iterated attractor, value iteration), loaded from that
file; the walk over the states a plan may be in is written here again.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lts
import reversibility as rv
from lts.examples import door, pushing_corridor, slippery_ledge, sokoban
from lts.strategies import worlds
from reversibility.errors import OptionError

_spec = importlib.util.spec_from_file_location(
    "_returns_references", Path(__file__).with_name("test_returns.py")
)
assert _spec is not None and _spec.loader is not None
refs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(refs)

GUARANTEES = ("weak", "strong", "strong-cyclic")


def reference_walk(
    G: Any, start: Any, plan: list[Any], guarantee: str, pair: str = "strong"
) -> list[tuple[frozenset[Any], frozenset[Any], bool, bool]]:
    """Per step: (states after, blocked states, reversible, recoverable so far)."""
    succ = refs.successors(G)
    home = refs.REFERENCE[guarantee](G, {start})
    classes = refs.ref_classify(G, pair=pair, hold=guarantee)
    belief = {start}
    every_state_so_far = {start}
    out = []
    for a in plan:
        movable = {x for x in belief if succ[x].get(a)}
        nxt = set().union(*(succ[x][a] for x in movable)) if movable else set()
        reversible = bool(movable) and all(classes[x, a] for x in movable)
        every_state_so_far |= nxt
        recoverable = every_state_so_far <= home
        out.append((frozenset(nxt), frozenset(belief - movable), reversible, recoverable))
        belief = nxt
    return out


class TestCheckPlan:
    @pytest.mark.parametrize("guarantee", GUARANTEES)
    @given(G=worlds(min_transitions=1), data=st.data())
    def test_agrees_with_the_reference_walk(
        self, guarantee: str, G: Any, data: st.DataObject
    ) -> None:
        start = data.draw(st.sampled_from(sorted(G.nodes)))
        plan = data.draw(st.lists(st.sampled_from(sorted(lts.actions(G))), max_size=4))
        report = rv.check_plan(G, start, plan, hold=guarantee)
        expected = reference_walk(G, start, plan, guarantee)
        got = [(s.states, s.blocked, s.reversible, s.recoverable) for s in report.steps]
        assert got == expected
        assert [s.index for s in report.steps] == list(range(len(plan)))
        closing = next((i for i, e in enumerate(expected) if not e[3]), None)
        assert report.first_closing_step == closing
        assert report.first_irreversible_step == next(
            (i for i, e in enumerate(expected) if not e[2]), None
        )
        assert report.recoverable_at_start
        assert report.safe == (closing is None)
        # once closed, the way home stays closed
        if closing is not None:
            assert not any(step.recoverable for step in report.steps[closing:])

    def test_door(self) -> None:
        report = rv.check_plan(door(), "closed", ["open", "close", "break", "open"])
        assert report.first_closing_step == 2
        assert report.first_irreversible_step == 2
        assert [s.recoverable for s in report.steps] == [True, True, False, False]
        assert report.steps[3].blocked == frozenset({"broken"}) and not report.completes

    def test_pushing_corridor_is_recoverable_by_a_detour(self) -> None:
        G = pushing_corridor()
        report = rv.check_plan(G, (0, 0, 1), ["forward", "back"])
        assert report.steps[0].states == frozenset({(1, 0, 2), (1, 0, 3)})
        assert report.steps[1].states == frozenset({(0, 0, 2), (0, 0, 3)})
        assert report.safe and all(s.reversible for s in report.steps)
        # with reverses="actions" the push is irreversible
        assert not rv.classify(G)[(0, 0, 1), "forward"]
        # a second push may slide the object against the far wall: the way home closes
        report = rv.check_plan(G, (0, 0, 1), ["forward", "forward"])
        assert report.first_closing_step == 1
        assert (2, 0, 4) in report.steps[1].states
        assert rv.check_plan(G, (0, 0, 1), ["forward", "forward"], hold="weak").safe is False

    def test_another_home_with_a_tolerance(self) -> None:
        G = pushing_corridor()
        far = rv.check_plan(G, (0, 0, 1), ["up"], home=(4, 1, 1), hold="weak")
        assert far.safe and far.home == (4, 1, 1)
        dead = rv.check_plan(G, (0, 0, 4), [], home=(0, 0, 1))
        assert not dead.recoverable_at_start and not dead.safe
        near = rv.check_plan(
            G, (0, 0, 1), ["up"], home=(0, 0, 2), metric=lts.metrics.manhattan, eps=1.0
        )
        assert near.recoverable_at_start and near.safe

    def test_slippery_ledge(self) -> None:
        G = slippery_ledge()
        strong = rv.check_plan(G, "safe", ["step", "back"])
        assert strong.first_closing_step == 0
        assert strong.steps[1].blocked == frozenset({"fallen"})

    def test_sokoban_push_into_a_corner(self) -> None:
        G = sokoban()
        start = G.graph["initial"]  # player (2, 1), box (2, 2)
        report = rv.check_plan(G, start, ["up", "right", "down"])
        # pushing the box down against the bottom wall cannot be undone
        assert report.first_closing_step == 2
        # pushing it right is undone by walking round and pushing it back
        detour = rv.check_plan(G, start, ["right", "left"])
        assert detour.safe and detour.steps[1].states == frozenset({((2, 1), (2, 3))})

    def test_frozen_lake(self) -> None:
        env = gym.make("FrozenLake-v1", map_name="4x4", is_slippery=True)
        try:
            G = lts.from_gymnasium(env)
        finally:
            env.close()
        start = G.graph["initial"]
        plan = [2, 2, 1, 1, 1, 2]  # right, right, down, down, down, right
        for guarantee in GUARANTEES:
            report = rv.check_plan(G, start, plan, hold=guarantee)
            expected = reference_walk(G, start, plan, guarantee)
            assert [(s.states, s.blocked, s.reversible, s.recoverable) for s in report.steps] == (
                expected
            )
            # slipping into a hole is possible from the first steps on
            assert report.first_closing_step is not None

    def test_errors(self) -> None:
        with pytest.raises(lts.LtsError, match="start 'ajar' is not a state"):
            rv.check_plan(door(), "ajar", ["open"])
        with pytest.raises(OptionError, match="hold='sure'"):
            rv.check_plan(door(), "closed", ["open"], hold="sure")
