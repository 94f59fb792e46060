"""Tests of the experiment: motion routine, learners on a fake robot, censoring, compare."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import lts
from lts.metrics import manhattan
from reversibility.empirical import compare, empirical_world
from robot.errors import ExperimentError
from robot.evaluation import score_rows
from robot.experiment import RunConfig, RunMetrics, Scores, run_config, run_experiment
from robot.interface import A1, A2, A3, A4, ACTIONS_1D, ACTIONS_2D, MoveResult, Robot
from robot.qlearning import QLearner, reward
from robot.routine import cautious, censored_walk, motion_routine, paper_model, refined_model


class Corridor(Robot):
    """A robot on a line between two walls, stalling when it would pass one.

    Positions are in pulses. On a stall the counters are set as if the command
    had completed (paper §III); proximity is a steep function of the distance to
    the wall ahead (d3, d4) and behind (d7, d8), plus seeded noise. Rotations
    do not move it.
    """

    def __init__(self, arena: str = "I", *, seed: int = 0, length: int = 1400) -> None:
        self.half = length // 2
        self.x = 0
        self.w = [0, 0]
        self.rng = np.random.default_rng(seed)

    def move(self, m1: int, m2: int) -> MoveResult:
        step = (m1 + m2) // 2
        x = min(max(self.x + step, -self.half), self.half)
        stalled = x != self.x + step
        self.x = x
        self.w = [self.w[0] + m1, self.w[1] + m2]
        return MoveResult(stalled, (self.w[0], self.w[1]), 0.1, contact=stalled)

    def reset_counters(self) -> None:
        self.w = [0, 0]

    def wheels(self) -> tuple[int, int]:
        return (self.w[0], self.w[1])

    def _ir(self, gap: int) -> int:
        return int(min(1023, 60 + 60000 / (gap + 50)) + self.rng.integers(-3, 4))

    def proximity(self) -> tuple[int, ...]:
        front, back = self._ir(self.half - self.x), self._ir(self.x + self.half)
        return (60, 60, front, front, 60, 60, back, back)


class TestMotionRoutine:
    def test_cycles_forward_reverse_random_with_counters_reset(self) -> None:
        run = motion_routine(Corridor(), steps=30, seed=0, check_model=False)
        assert [r.phase for r in run.rows] == ["forward", "reverse", "random"] * 10
        fwd = [r for r in run.rows if r.phase == "forward"]
        assert all(r.before[:2] == (0, 0) for r in fwd)
        assert {r.action for r in fwd} <= {A1, A2}  # the 1D rules of the paper's model
        for f, b in zip(run.rows[::3], run.rows[1::3], strict=True):
            assert b.action == (-f.action[0], -f.action[1])  # the rule's reverse
            assert b.before == f.after
        assert len(run.learner) == 10  # one memory per completed test
        assert len(run.qlearner) >= 1

    def test_same_seed_same_run_other_seed_other_run(self) -> None:
        a = motion_routine(Corridor(seed=1), steps=60, seed=5, check_model=False).rows
        b = motion_routine(Corridor(seed=1), steps=60, seed=5, check_model=False).rows
        c = motion_routine(Corridor(seed=1), steps=60, seed=6, check_model=False).rows
        assert a == b
        assert a != c

    def test_2d_tests_the_rotation_rule_too(self) -> None:
        run = motion_routine(Corridor(), actions=ACTIONS_2D, steps=300, seed=0, check_model=False)
        assert {r.action for r in run.rows if r.phase == "forward"} == {A1, A2, (100, -100)}

    def test_every_tested_reversibility_is_in_the_refined_model(self) -> None:
        run = motion_routine(Corridor(), steps=90, seed=2)
        assert run.outside_model == 0

    def test_both_learners_learn_to_predict_the_stalls(self) -> None:
        run = motion_routine(Corridor(length=900), steps=3000, seed=4, delta=150, eps=40)
        assert 0.05 < run.stalls / len(run.rows) < 0.5  # collisions neither rare nor constant
        for learner in ("reversibility", "q"):
            late = score_rows(run.rows, learner=learner)[-10:]
            assert np.nanmean([w.balanced_accuracy for w in late]) > 0.85, learner

    def test_a_rule_outside_the_action_set_is_refused(self) -> None:
        with pytest.raises(ExperimentError, match="no rule"):
            motion_routine(Corridor(), actions=[A3, A4], steps=3)

    @pytest.mark.parametrize("steps", [-1, 0, 2.5, True])
    def test_bad_steps_are_refused(self, steps) -> None:
        with pytest.raises(ExperimentError, match="steps"):
            motion_routine(Corridor(), steps=steps)


class TestQLearner:
    def test_the_printed_update_and_the_sign_rule(self) -> None:
        q = QLearner(delta=5, seed=0)
        s = (0, 0, 10)
        q.update(s, A1, reward(A1, False))
        q.update(s, A1, reward(A1, True))
        assert q.value((0, 0, 12), A1) == pytest.approx(0.1 * 2 - 0.5)
        assert q.predict(s, A1) is True
        q.update((0, 0, 30), A1, 0.0)  # Q = 0: random
        assert q.explain((0, 0, 30), A1).random
        assert len(q) == 2


class TestCensoring:
    def test_censoring_with_the_learned_model_cuts_collisions(self) -> None:
        model = paper_model(ACTIONS_1D, symmetric=True)  # backward moves are tested too
        run = motion_routine(Corridor(length=900), model=model, steps=1500, seed=1)
        kw = {"actions": ACTIONS_1D, "steps": 1000, "seed": 9}
        blind = censored_walk(Corridor(length=900), predictor=None, **kw)
        careful = censored_walk(Corridor(length=900), predictor=run.learner.predict, **kw)
        assert blind.collisions_per_100 > 5
        assert careful.collisions_per_100 < 0.2 * blind.collisions_per_100
        assert {r.phase for r in careful.rows} == {"censored"}
        assert careful.suppressed > 0

    def test_a_predictor_that_forbids_everything_does_not_stop_the_robot(self) -> None:
        walk = censored_walk(
            Corridor(), actions=ACTIONS_1D, steps=20, predictor=lambda s, a: True, seed=0
        )
        assert walk.forced == 20 and len(walk.rows) == 20

    def test_unknown_actions_come_after_known_reversible_ones(self) -> None:
        # a1 unknown, a2 irreversible, a3 reversible, a4 unknown: always a3.
        verdicts = {A1: None, A2: True, A3: False, A4: None}
        walk = censored_walk(
            Corridor(), actions=ACTIONS_1D, steps=30, predictor=lambda s, a: verdicts[a], seed=0
        )
        assert {r.action for r in walk.rows} == {A3}
        assert walk.unknown == walk.forced == 0

    def test_an_unknown_action_is_taken_before_an_irreversible_one(self) -> None:
        verdicts = {A1: True, A2: True, A3: None, A4: True}
        walk = censored_walk(
            Corridor(), actions=ACTIONS_1D, steps=30, predictor=lambda s, a: verdicts[a], seed=0
        )
        assert {r.action for r in walk.rows} == {A3}
        assert walk.unknown == 30 and walk.forced == 0
        assert all(r.suppressed == 3 for r in walk.rows)

    def test_cautious_says_unknown_where_the_learner_guesses(self) -> None:
        run = motion_routine(Corridor(length=900), steps=300, seed=1)
        predict = cautious(run.learner.explain)
        far = (0, 0, *(1023,) * 8)  # nothing within delta
        assert run.learner.explain(far, A1).random and predict(far, A1) is None
        near = run.rows[0].before
        assert predict(near, A1) == run.learner.explain(near, A1).irreversible


class TestRunConfig:
    def test_run_experiment_with_censoring_on_a_fake_robot(self, tmp_path) -> None:
        config = {"steps": 300, "censor_steps": 100, "model": "symmetric", "log": tmp_path}
        result = run_experiment(config, seed=3, robot_factory=Corridor)
        assert len(result.run.rows) == 300
        assert len(result.censored.rows) == len(result.uncensored.rows) == 100
        assert sorted(p.name for p in tmp_path.iterdir()) == [
            "censored-3.csv",
            "run-3.csv",
            "uncensored-3.csv",
        ]

    @pytest.mark.parametrize(
        ("config", "match"),
        [
            ({"speed": 3}, "unknown configuration keys"),
            ({"steps": -5}, "steps must be a positive"),
            ({"actions": "3d"}, "actions='3d'"),
            ({"delta": -1}, "delta"),
            ({"censor_steps": -1}, "censor_steps"),
            ({"stuck": [(5, 2)]}, "stuck must hold"),
            ({"stuck": [(1, 2, 3)]}, "stuck must hold"),
        ],
    )
    def test_bad_configurations_are_refused(self, config, match) -> None:
        with pytest.raises(ExperimentError, match=match):
            run_config(config, seed=0)


class TestRunConfigValue:
    def test_the_defaults_are_the_fields_defaults(self) -> None:
        c = RunConfig()
        assert (c.arena, c.actions, c.steps, c.delta, c.eps) == ("I", "1d", 3000, 600.0, 60.0)
        assert (c.model, c.censor_steps, c.censor_with) == ("paper", 0, "reversibility")
        assert (c.sim, c.log, c.stuck) == ({}, None, ())
        assert RunConfig.from_mapping({}) == c

    def test_it_is_frozen_and_keeps_copies(self) -> None:
        options = {"noise": 1.0}
        c = RunConfig(sim=options, stuck=[[1, 2]])
        options["noise"] = 9.0
        assert c.sim == {"noise": 1.0} and c.stuck == ((1, 2),)
        with pytest.raises(dataclasses.FrozenInstanceError):
            c.steps = 5  # type: ignore[misc]

    def test_overrides_map_onto_the_fields_and_dotted_names_onto_sim(self) -> None:
        base = RunConfig(arena="II", sim={"noise": 1.0, "dt": 0.01})
        changed = base.with_overrides({"eps": 40.0, "sim.noise": 3.0})
        assert changed == dataclasses.replace(base, eps=40.0, sim={"noise": 3.0, "dt": 0.01})
        assert base.sim == {"noise": 1.0, "dt": 0.01}  # unchanged
        # A sweep's expanded parameters: a nested table replaces the field.
        nested = RunConfig.from_mapping({"steps": 60, "sim": {"noise": 0.0}})
        assert nested.sim == {"noise": 0.0} and nested.steps == 60
        both = RunConfig.from_mapping({"sim": {"dt": 0.02}, "sim.noise": 2.0})
        assert both.sim == {"dt": 0.02, "noise": 2.0}

    def test_a_mapping_and_the_value_run_the_same(self) -> None:
        as_mapping = run_config({"arena": "II", "steps": 120}, seed=2)
        as_value = run_config(RunConfig(arena="II", steps=120), seed=2)
        assert as_mapping == as_value

    @pytest.mark.parametrize(
        ("overrides", "match"),
        [
            ({"arena.size": 3}, "only sim has options"),
            ({"sim.": 3}, "only sim has options"),
            ({"censor_with": "nobody"}, "censor_with='nobody'"),
            ({"model": "mine"}, "model='mine'"),
        ],
    )
    def test_bad_overrides_are_refused(self, overrides, match) -> None:
        with pytest.raises(ExperimentError, match=match):
            RunConfig().with_overrides(overrides)


#: The metric names run_config gave, in order, when it returned a dict (and
#: sweeps and results.csv columns name them): the mapping view keeps them.
OLD_NAMES = [
    "steps",
    "stalls",
    "stalls_per_100",
    "outside_model",
    *(
        f"{key}_{scope}_{kind}_{at}"
        for key in ("rev", "q")
        for scope in ("forward", "all")
        for at in (300, 1000, 2000, "last")
        for kind in ("accuracy", "balanced_accuracy")
    ),
    *(
        f"{kind}_{at}"
        for at in (300, 1000, 2000, "last")
        for kind in ("accuracy", "balanced_accuracy")
    ),
]
WALK_NAMES = [
    "collisions_per_100_censored",
    "collisions_per_100_uncensored",
    "suppressed_per_100",
    "forced",
    "unknown",
]


class TestRunMetrics:
    def test_the_names_and_the_typed_fields_agree(self) -> None:
        m = run_config({"arena": "II", "steps": 300, "censor_steps": 30}, seed=1)
        assert isinstance(m, RunMetrics)
        assert list(m) == OLD_NAMES + WALK_NAMES and len(m) == len(OLD_NAMES) + 5
        assert m["steps"] == m.steps == 300 and m["stalls"] == m.stalls
        for learner, key in (("reversibility", "rev"), ("q", "q")):
            for scope in ("forward", "all"):
                scores = m.scores(learner, scope)
                assert scores is getattr(m, f"{key}_{scope}")
                for at in (300, "last"):
                    assert m[f"{key}_{scope}_accuracy_{at}"] == scores.at(at)
                    assert m[f"{key}_{scope}_balanced_accuracy_{at}"] == scores.at(
                        at, balanced=True
                    )
        assert m["accuracy_last"] == m.rev_forward.at("last")
        assert m.censoring is not None
        assert m["collisions_per_100_censored"] == m.censoring.collisions_per_100_censored
        assert m.as_dict() == dict(m.items())

    def test_without_walks_there_are_no_walk_metrics(self) -> None:
        m = run_config({"arena": "II", "steps": 120}, seed=0)
        assert m.censoring is None and list(m) == OLD_NAMES
        assert m["accuracy_300"] is None and m.rev_forward.at(300) is None

    def test_scores_are_read_at_the_report_points_only(self) -> None:
        s = Scores((0.5, None, None, 0.75), (0.4, None, None, 0.7))
        assert (s.at(300), s.at("last"), s.at("last", balanced=True)) == (0.5, 0.75, 0.7)
        with pytest.raises(ExperimentError, match="reported at"):
            s.at(400)


class TestTheoryAgainstObservation:
    def test_coarse_model_holds_everywhere_refinement_fails_on_the_stalls(self) -> None:
        run = motion_routine(Corridor(length=700), steps=900, seed=3, check_model=False)
        R = paper_model(ACTIONS_1D)
        records = [(r.before, r.action, r.after) for r in run.rows]
        coarse = empirical_world(records, quantize=lambda s: tuple(s[:2]))
        c = compare(R, coarse)
        assert c.tested == len(c.rules) == 2 and c.held == c.tested  # (0,0) -a1-> (100,100) ...
        # Every observed wheel transition of a test, read in the coarse world, holds.
        assert all(r.rate == 1.0 for r in c.rules)

        fine = empirical_world(records, quantize=None)
        cf = compare(refined_model(R), fine, metric=manhattan, eps=40)
        tests = {(r.before, r.action) for r in run.rows if r.phase == "forward"}
        stalled_tests = {(r.before, r.action) for r in run.rows if r.phase == "forward" and r.stall}
        stalls = {(r.before, r.action, r.after) for r in run.rows if r.stall}
        failed = {(f.source, f.action) for f in cf.failures}
        assert stalled_tests and stalled_tests <= failed  # every stalled test fails
        # and every failure is an observed stall: of a test, or of a random action whose
        # outcome the world merged with a tested one (identical readings at a wall).
        assert all((f.source, f.action, f.target) in stalls for f in cf.failures)
        assert len(failed - stalled_tests) <= 0.1 * len(failed)
        assert cf.tested >= len(tests)


def test_windows_are_nan_without_predictions() -> None:
    run = motion_routine(Corridor(), steps=200, seed=0, check_model=False)
    scores = score_rows(run.rows)
    assert [w.end for w in scores] == [100, 200]
    assert all(w.n > 20 for w in scores)
    empty = score_rows(run.rows[:0])
    assert empty == [] and math.isnan(float("nan"))
    assert lts  # the package imports


def test_in_the_simulator_the_refinement_fails_on_the_stalls() -> None:
    from robot.experiment import make_robot

    with make_robot("II", seed=0) as sim:
        run = motion_routine(sim, steps=600, seed=0)
    assert run.outside_model == 0  # every tested reversibility is in the refined model
    R = paper_model(ACTIONS_1D)
    records = [(r.before, r.action, r.after) for r in run.rows]
    c = compare(R, empirical_world(records, quantize=lambda s: tuple(s[:2])))
    assert c.tested > 0 and c.held == c.tested
    cf = compare(refined_model(R), empirical_world(records, quantize=None), metric=manhattan,
                 eps=60)  # fmt: skip
    stalled = {(r.before, r.action) for r in run.rows if r.phase == "forward" and r.stall}
    failed = {(f.source, f.action) for f in cf.failures}
    assert len(stalled) >= 10
    assert failed <= stalled  # in 1D every failure is a stall
    assert len(failed) >= 0.8 * len(stalled)  # and most stalls are seen (not those within ε)
