"""The pymunk simulator of the Khepera II: the physics the paper's result rests on.

Sections follow the issue's acceptance criteria: reversal in open space,
stalls against walls, pushing a box, stuck wheels, the infrared response,
determinism, never leaving the arena; then the firmware-level controls the
serial emulator drives, the options and errors, and the pictures.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from lts.errors import ReversibilityError
from robot.arenas import Arena, Movable, get_arena, rectangle
from robot.constants import (
    BODY_RADIUS_MM,
    IR_AMBIENT,
    IR_MAX,
    IR_RANGE_MM,
    IR_TABLE,
    PULSE_MM,
    WHEEL_BASE_MM,
    ir_value,
    profile_time,
)
from robot.errors import ArenaError, RobotError, SimulationError, SimulationTypeError
from robot.interface import (
    A1,
    A2,
    A3,
    A4,
    A5,
    A6,
    ACTIONS_1D,
    ACTIONS_2D,
    MoveResult,
    Robot,
)
from robot.sim import MAX_MOVE_PULSES, KheperaSim, NoiseBurst, SimFaults, StuckWheels

REVERSE = {A1: A3, A2: A4, A5: A6, A3: A1, A4: A2, A6: A5}
NOISE_SD = 3.0


def manhattan(s: tuple[int, ...], t: tuple[int, ...]) -> int:
    return sum(abs(a - b) for a, b in zip(s, t, strict=True))


def facing_wall(sim: KheperaSim, gap: float) -> None:
    """Put the robot in arena I facing its right wall (x = width) with ``gap`` mm to spare."""
    xmax = sim.arena.bounds()[2]
    sim.set_pose(xmax - BODY_RADIUS_MM - gap, 100.0, 0.0)


# --- the interface ----------------------------------------------------------------------
class TestInterface:
    def test_is_a_robot_with_the_paper_state(self) -> None:
        sim = KheperaSim("I", seed=0)
        assert isinstance(sim, Robot)
        state = sim.state()
        assert len(state) == 10
        assert state[:2] == (0, 0)
        assert all(isinstance(v, int) and 0 <= v <= IR_MAX for v in state[2:])

    def test_move_returns_counters_and_duration(self) -> None:
        sim = KheperaSim("I", seed=0)
        result = sim.move(*A2)
        assert isinstance(result, MoveResult)
        assert result.wheels == (300, 300) == sim.wheels()
        assert not result.stalled and not result.contact and not result.pushed
        # a 24 mm trapezoidal move at the firmware's profile takes about 0.7 s
        assert result.duration == pytest.approx(profile_time(300), abs=0.1)
        assert result.pose is not None
        assert result.pose[0] == pytest.approx(150.0 + 300 * PULSE_MM, abs=0.1)

    def test_reset_counters_makes_states_relative(self) -> None:
        sim = KheperaSim("I", seed=0)
        sim.move(*A1)
        sim.reset_counters()
        assert sim.wheels() == (0, 0)
        assert sim.move(*A3).wheels == (-100, -100)

    def test_actions_are_the_papers(self) -> None:
        assert ACTIONS_1D == ((100, 100), (300, 300), (-100, -100), (-300, -300))
        assert ACTIONS_2D[:4] == ACTIONS_1D
        assert ACTIONS_2D[4:] == ((100, -100), (-100, 100))

    def test_rotation_turns_by_the_wheel_geometry(self) -> None:
        sim = KheperaSim("I", seed=0)
        sim.move(*A5)  # clockwise: the heading decreases
        expected = -2 * 100 * PULSE_MM / WHEEL_BASE_MM
        assert sim.pose()[2] == pytest.approx(expected, abs=1e-3)
        assert math.degrees(-expected) == pytest.approx(17.3, abs=0.1)
        assert sim.pose()[:2] == pytest.approx((150.0, 100.0), abs=1e-6)

    def test_context_manager_closes(self) -> None:
        with KheperaSim("I") as sim:
            sim.move(*A1)
        with pytest.raises(SimulationError, match="closed"):
            sim.move(*A1)


# --- 1. reversal in open space ------------------------------------------------------------
class TestOpenSpace:
    @pytest.mark.parametrize("action", ACTIONS_2D)
    def test_forward_then_reverse_returns_exactly_without_noise(
        self, action: tuple[int, int]
    ) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        before, pose = sim.state(), sim.pose()
        forward = sim.move(*action)
        back = sim.move(*REVERSE[action])
        assert not forward.stalled and not back.stalled
        assert sim.state() == before
        assert sim.pose() == pytest.approx(pose, abs=1e-6)

    @pytest.mark.parametrize("action", ACTIONS_2D)
    def test_forward_then_reverse_returns_within_noise(self, action: tuple[int, int]) -> None:
        sim = KheperaSim("I", seed=4, noise=NOISE_SD)
        before = sim.state()
        sim.move(*action)
        sim.move(*REVERSE[action])
        after = sim.state()
        assert after[:2] == before[:2]
        # two independent readings per sensor: each difference has sd 3*sqrt(2)
        assert max(abs(a - b) for a, b in zip(after[2:], before[2:], strict=True)) <= 6 * NOISE_SD
        assert manhattan(after, before) <= 8 * 3 * NOISE_SD

    def test_forward_changes_the_readings_it_should(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        facing_wall(sim, 60.0)
        before = sim.proximity()
        sim.move(*A2)
        after = sim.proximity()
        assert after[2] > before[2] and after[3] > before[3]  # the front pair sees the wall nearer


# --- 1. stalling against a wall ----------------------------------------------------------
class TestWallStall:
    def test_stall_reports_success_and_the_commanded_counters(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        facing_wall(sim, 10.0)
        x0 = sim.pose()[0]
        result = sim.move(*A2)
        assert result.stalled and result.contact
        assert result.wheels == (300, 300) == sim.wheels()
        # the body stopped at the wall: it moved the gap, not the commanded 24 mm
        assert sim.pose()[0] - x0 == pytest.approx(10.0, abs=0.3)
        # the routine waited for its timeout
        timeout = sim.command_timeout(*A2)
        assert timeout - sim.dt <= result.duration <= timeout + sim.dt

    def test_return_after_a_stall_leaves_the_readings_changed(self) -> None:
        sim = KheperaSim("I", seed=2, noise=NOISE_SD)
        facing_wall(sim, 10.0)
        start = sim.state()
        assert sim.move(*A2).stalled
        back = sim.move(*A4)
        assert not back.stalled
        end = sim.state()
        assert end[:2] == start[:2]  # the wheel model holds
        # the robot is 14 mm further from the wall: the front sensors read far less
        assert end[4] < start[4] - 100 and end[5] < start[5] - 100
        assert manhattan(end, start) > 300

    def test_the_same_action_in_open_space_does_not_stall(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        facing_wall(sim, 40.0)
        assert not sim.move(*A2).stalled

    def test_triangle_stalls_often_under_1d_motion(self) -> None:
        sim = KheperaSim("II", seed=0)
        rng = np.random.default_rng(0)
        stalls = sum(sim.move(*ACTIONS_1D[int(rng.integers(4))]).stalled for _ in range(200))
        rect = KheperaSim("I", seed=0)
        rng = np.random.default_rng(0)
        rect_stalls = sum(rect.move(*ACTIONS_1D[int(rng.integers(4))]).stalled for _ in range(200))
        assert stalls > rect_stalls
        assert 20 <= stalls <= 150


# --- 1. pushing a box (the paper's case 2) ----------------------------------------------
class TestPushing:
    def test_pushing_moves_the_box_and_the_return_changes_the_readings(self) -> None:
        sim = KheperaSim("box", seed=1, noise=NOISE_SD)
        ((bx, by, _),) = sim.objects()
        gap = 8.0
        sim.set_pose(bx - 20.0 - BODY_RADIUS_MM - gap, by, 0.0)
        start = sim.state()
        forward = sim.move(*A2)
        assert forward.pushed and forward.contact
        assert not forward.stalled  # the box slides: the motors do not stall
        ((bx2, by2, _),) = sim.objects()
        assert bx2 - bx == pytest.approx(300 * PULSE_MM - gap, abs=1.0)
        assert by2 == pytest.approx(by, abs=0.5)
        back = sim.move(*A4)
        assert not back.stalled and not back.pushed
        end = sim.state()
        assert end[:2] == start[:2]
        # the box stays where it was pushed: it now looks further away
        assert end[4] < start[4] - 100 and end[5] < start[5] - 100
        assert sim.objects()[0][0] == pytest.approx(bx2, abs=0.5)

    def test_a_heavy_object_stalls_the_motors(self) -> None:
        heavy = Movable.box(40, position=(255.0, 150.0), mass=2000.0, friction=0.6)
        arena = rectangle(400, 300, name="heavy", start=(190.0, 150.0, 0.0), movables=(heavy,))
        sim = KheperaSim(arena, seed=0, noise=0.0)
        result = sim.move(*A2)
        assert result.stalled and result.contact
        assert sim.objects()[0][0] == pytest.approx(255.0, abs=0.5)

    def test_box_pushed_into_a_wall_stalls(self) -> None:
        box = Movable.box(40, position=(375.0, 150.0))  # 5 mm from the right wall
        arena = rectangle(400, 300, name="boxwall", start=(310.0, 150.0, 0.0), movables=(box,))
        sim = KheperaSim(arena, seed=0, noise=0.0)
        result = sim.move(*A2)
        assert result.stalled and result.pushed
        assert sim.objects()[0][0] == pytest.approx(380.0, abs=0.3)


# --- 1. stuck wheels: a stall whose return is perfect (paper §IV) -----------------------
class TestStuckWheels:
    def test_stuck_wheels_stall_but_return_perfectly(self) -> None:
        faults = SimFaults(stuck=(StuckWheels(1, 3),))
        sim = KheperaSim("I", seed=0, noise=0.0, faults=faults)
        assert not sim.move(*A1).stalled  # command 0: the wheels turn
        start, pose = sim.state(), sim.pose()
        forward = sim.move(*A2)  # commands 1 and 2: stuck
        assert forward.stalled and not forward.contact
        assert forward.wheels == (start[0] + 300, start[1] + 300)
        assert sim.pose() == pytest.approx(pose, abs=1e-6)  # the robot did not move
        back = sim.move(*A4)
        assert back.stalled
        assert sim.state() == start  # a perfect return
        assert not sim.move(*A1).stalled  # command 3: free again

    def test_one_stuck_wheel_pivots_about_it(self) -> None:
        sim = KheperaSim(
            "I", seed=0, noise=0.0, faults=SimFaults(stuck=(StuckWheels(0, 1, "left"),))
        )
        result = sim.move(*A1)
        assert result.stalled  # the left wheel never reaches its target
        x, y, th = sim.pose()
        assert th == pytest.approx(100 * PULSE_MM / WHEEL_BASE_MM, rel=0.02)  # turned left
        # the centre moved on a circle about the left wheel
        assert math.hypot(x - 150.0, y - (100.0 + WHEEL_BASE_MM / 2)) == pytest.approx(
            WHEEL_BASE_MM / 2, abs=0.1
        )

    def test_random_stuck_spans_are_seeded(self) -> None:
        def stalls(seed: int) -> list[bool]:
            faults = SimFaults(stuck_rate=0.05, stuck_length=(5, 10))
            sim = KheperaSim("I", seed=seed, faults=faults)
            return [sim.move(*(A1 if k % 2 == 0 else A3)).stalled for k in range(200)]

        first = stalls(3)
        assert first == stalls(3)
        assert first != stalls(4)
        assert 5 <= sum(first) <= 150  # open space: every stall is a stuck span

    def test_noise_bursts_change_the_noise_level(self) -> None:
        sim = KheperaSim("I", seed=0, noise=1.0, faults=SimFaults(noise=(NoiseBurst(1, 2, 40.0),)))
        sim.move(*A1)
        quiet = np.array([sim.proximity() for _ in range(50)])
        sim.move(*A3)
        loud = np.array([sim.proximity() for _ in range(50)])
        assert quiet.std(axis=0).max() < 3.0
        assert loud.std(axis=0).min() > 10.0

    def test_fault_spans_are_validated(self) -> None:
        with pytest.raises(SimulationError, match="start <= stop"):
            StuckWheels(5, 2)
        with pytest.raises(SimulationError, match="'both', 'left' or 'right'"):
            StuckWheels(0, 1, "middle")  # type: ignore[arg-type]
        with pytest.raises(SimulationError, match="stuck_rate"):
            SimFaults(stuck_rate=1.5)
        with pytest.raises(SimulationError, match="stuck_length"):
            SimFaults(stuck_length=(0, 3))
        with pytest.raises(SimulationError, match="noise level"):
            NoiseBurst(0, 1, -1.0)


# --- 1. the infrared sensors ---------------------------------------------------------
class TestInfrared:
    def test_readings_decrease_monotonically_with_distance_to_a_wall(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        gaps = np.arange(0.0, 140.0, 2.0)
        fronts = []
        for gap in gaps:
            facing_wall(sim, float(gap))
            fronts.append(sim.proximity()[2:4])
        front = np.array(fronts)
        assert (np.diff(front, axis=0) <= 0).all()
        mid = (gaps > 12) & (gaps < 110)
        assert (np.diff(front[mid], axis=0) < 0).all()  # strictly, in the table's range
        assert tuple(front[0]) == (IR_MAX, IR_MAX)  # touching: saturated
        assert tuple(front[-1]) == (round(IR_AMBIENT), round(IR_AMBIENT))  # out of range

    def test_rear_sensors_see_behind(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        sim.set_pose(BODY_RADIUS_MM + 15.0, 100.0, 0.0)  # back to the left wall
        readings = sim.proximity()
        assert readings[6] == readings[7] > 400
        assert readings[2] == readings[3] == round(IR_AMBIENT)

    def test_response_follows_the_table(self) -> None:
        for d, v in IR_TABLE:
            assert ir_value(d) == v
        assert ir_value(math.inf) == IR_AMBIENT == ir_value(IR_RANGE_MM + 1)
        d = np.linspace(8.0, IR_RANGE_MM, 300)
        v = np.array([ir_value(x) for x in d])
        assert (np.diff(v) < 0).all()

    def test_array_rays_agree_with_pymunk_queries(self) -> None:
        box = Movable.box(40, 25, position=(250.0, 150.0), angle=0.4)
        arena = Arena(
            "mixed",
            boundary=((0, 0), (400, 0), (400, 300), (0, 300)),
            start=(100.0, 100.0, 0.0),
            walls=(((300, 40), (340, 120), (360, 60)),),
            movables=(box,),
        )
        sim = KheperaSim(arena, seed=0)
        rng = np.random.default_rng(5)
        compared = 0
        for _ in range(300):
            x, y = rng.uniform(36, 364), rng.uniform(36, 264)
            try:
                sim.set_pose(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
            except SimulationError:
                continue
            a = sim.ray_distances()
            b = sim.ray_distances(method="pymunk")
            np.testing.assert_array_equal(np.isinf(a), np.isinf(b))
            np.testing.assert_allclose(a[np.isfinite(a)], b[np.isfinite(b)], atol=1e-6)
            compared += int(np.isfinite(a).sum())
        assert compared > 300

    def test_noise_is_gaussian_and_clipped(self) -> None:
        sim = KheperaSim("I", seed=0, noise=NOISE_SD)
        readings = np.array([sim.proximity() for _ in range(400)])
        clean = np.array(sim.proximity(noiseless=True))
        assert np.abs(readings.mean(axis=0) - clean).max() < 1.0
        assert readings.std(axis=0) == pytest.approx(np.full(8, NOISE_SD), abs=0.6)
        loud = KheperaSim("I", seed=0, noise=5000.0)
        values = np.array([loud.proximity() for _ in range(50)])
        assert values.min() == 0 and values.max() == IR_MAX

    def test_the_robot_does_not_see_itself(self) -> None:
        sim = KheperaSim(rectangle(2000, 2000, name="big"), seed=0, noise=0.0)
        assert np.isinf(sim.ray_distances()).all()
        assert sim.proximity() == (round(IR_AMBIENT),) * 8


# --- 2. determinism -----------------------------------------------------------------
def _run(arena: str, seed: int, n: int = 150) -> list[tuple[object, ...]]:
    faults = SimFaults(stuck_rate=0.02, stuck_length=(3, 8))
    sim = KheperaSim(arena, seed=seed, faults=faults)
    rng = np.random.default_rng(seed)
    out: list[tuple[object, ...]] = []
    for _ in range(n):
        result = sim.move(*ACTIONS_2D[int(rng.integers(6))])
        out.append((result, sim.state()))
    return out


class TestDeterminism:
    @pytest.mark.parametrize("arena", ["II", "box"])
    def test_same_seed_same_run(self, arena: str) -> None:
        assert _run(arena, 7) == _run(arena, 7)

    def test_different_seeds_differ(self) -> None:
        a, b = _run("II", 7), _run("II", 8)
        assert [s for _, s in a] != [s for _, s in b]

    def test_noise_differs_by_seed_for_the_same_motion(self) -> None:
        def readings(seed: int) -> list[tuple[int, ...]]:
            sim = KheperaSim("I", seed=seed)
            return [sim.move(*A1).wheels + sim.proximity() for _ in range(5)]

        assert readings(1) == readings(1)
        assert readings(1) != readings(2)


# --- 3. never leaves the arena ------------------------------------------------------------
class TestContainment:
    @pytest.mark.parametrize(
        ("arena", "actions", "n"),
        [
            ("I", ACTIONS_1D, 1000),
            ("I", ACTIONS_2D, 1500),
            ("II", ACTIONS_1D, 1000),
            ("II", ACTIONS_2D, 1500),
            ("box", ACTIONS_2D, 1000),
        ],
    )
    def test_random_full_speed_run_stays_inside(
        self, arena: str, actions: tuple[tuple[int, int], ...], n: int
    ) -> None:
        sim = KheperaSim(arena, seed=11)
        rng = np.random.default_rng(11)
        margin = BODY_RADIUS_MM - 0.5
        stalls = 0
        for _ in range(n):
            stalls += sim.move(*actions[int(rng.integers(len(actions)))]).stalled
            x, y, _ = sim.pose()
            assert sim.arena.contains((x, y), margin=margin), (x, y)
        for outline in sim.object_outlines():
            for vertex in outline:
                assert sim.arena.contains(tuple(vertex), margin=-0.5)
        assert stalls > 0  # the run did reach the walls
        path = sim.trajectory
        assert path.shape == (n + 1, 3)


# --- the firmware-level controls ------------------------------------------------------
class TestFirmwareControls:
    def test_set_targets_then_step_until_on_target(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        sim.set_targets(200, -200)
        assert sim.mode == "position" and not sim.on_target()
        steps = 0
        while not sim.on_target():
            steps += sim.step(0.01)
            assert steps < 200
        assert sim.wheels() == (200, -200)
        assert sim.targets() == (200.0, -200.0)
        assert sim.speeds() == pytest.approx((0.0, 0.0), abs=1e-6)

    def test_speed_limit_holds(self) -> None:
        sim = KheperaSim(rectangle(3000, 400, name="long", start=(100, 200, 0)), seed=0)
        sim.set_targets(20000, 20000)
        top = 0.0
        for _ in range(300):
            sim.step(sim.dt)
            top = max(top, *map(abs, sim.speeds()))
        assert top == pytest.approx(sim.speed_limit, rel=1e-6)

    def test_step_carries_the_remainder(self) -> None:
        sim = KheperaSim("I")
        assert [sim.step(0.004) for _ in range(5)] == [0, 0, 1, 0, 1]
        assert sim.time == pytest.approx(0.02)
        with pytest.raises(SimulationError, match="seconds"):
            sim.step(-1.0)

    def test_speed_mode_and_stop(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        sim.set_speeds(-500, 500)
        assert sim.mode == "speed" and not sim.on_target()
        sim.step(0.3)
        assert sim.speeds() == pytest.approx((-500.0, 500.0))
        heading = sim.pose()[2]
        assert heading > 0  # counterclockwise
        sim.stop()
        sim.step(0.1)
        assert sim.speeds() == pytest.approx((0.0, 0.0), abs=1e-6)
        left, right = sim.wheels()
        assert left == -right
        assert heading == pytest.approx(2 * right * PULSE_MM / WHEEL_BASE_MM, rel=0.05)

    def test_set_counters_holds_the_wheels(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        pose = sim.pose()
        sim.set_counters(1234, -77)
        sim.step(0.5)
        assert sim.wheels() == (1234, -77)
        assert sim.pose() == pytest.approx(pose)

    def test_command_counter_counts_position_commands(self) -> None:
        sim = KheperaSim("I")
        sim.move(*A1)
        sim.set_targets(0, 0)
        sim.set_speeds(0, 0)
        assert sim.commands == 2


# --- options and errors -----------------------------------------------------------------
class TestErrors:
    def test_errors_are_in_the_hierarchy(self) -> None:
        assert issubclass(SimulationError, RobotError)
        assert issubclass(ArenaError, RobotError)
        assert issubclass(RobotError, ReversibilityError)

    def test_unknown_arena_lists_the_known_ones(self) -> None:
        with pytest.raises(ArenaError, match=r"unknown arena 'V'; known arenas: 'I', 'II', 'box'"):
            KheperaSim("V")

    @pytest.mark.parametrize("value", [1.5, "100", None, True])
    def test_move_takes_integers(self, value: object) -> None:
        sim = KheperaSim("I")
        with pytest.raises(SimulationError, match="integer number of pulses"):
            sim.move(value, 100)  # type: ignore[arg-type]

    def test_numpy_integers_are_integers(self) -> None:
        sim = KheperaSim("I")
        assert sim.move(np.int64(100), np.int32(100)).wheels == (100, 100)

    @pytest.mark.parametrize(
        ("option", "value"),
        [("dt", 0.0), ("speed_limit", -1.0), ("motor_force", math.nan), ("noise", -1.0)],
    )
    def test_bad_options(self, option: str, value: float) -> None:
        with pytest.raises(SimulationError, match=option):
            KheperaSim("I", **{option: value})  # type: ignore[arg-type]

    def test_set_pose_outside_the_arena(self) -> None:
        sim = KheperaSim("I")
        with pytest.raises(SimulationError, match="does not fit"):
            sim.set_pose(10.0, 100.0, 0.0)

    def test_unknown_ray_method(self) -> None:
        with pytest.raises(SimulationError, match="'arrays' or 'pymunk'"):
            KheperaSim("I").ray_distances(method="grid")  # type: ignore[arg-type]

    def test_user_arena_by_object_and_registry(self, monkeypatch: pytest.MonkeyPatch) -> None:
        from robot import arenas

        mine = rectangle(150, 150, name="mine")
        monkeypatch.setitem(arenas.ARENAS, "mine", mine)
        assert KheperaSim("mine").arena is mine is get_arena("mine")


class TestBoundedCommands:
    """Non-finite or out-of-range commands are errors, and no call runs unbounded."""

    @pytest.mark.parametrize(
        "call",
        [
            lambda sim: sim.set_speeds(math.nan, 0),
            lambda sim: sim.set_speeds(0, math.inf),
            lambda sim: sim.set_speeds(10**6, 0),
            lambda sim: sim.set_targets(math.nan, math.nan),
            lambda sim: sim.set_targets(2**40, 0),
            lambda sim: sim.set_counters(0, -math.inf),
            lambda sim: sim.move(10**12, 0),
            lambda sim: sim.step(1e9),
            lambda sim: sim.step(math.nan),
            lambda sim: sim.step(-1.0),
        ],
    )
    def test_refused_and_the_state_is_unchanged(self, call: Any) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        before = (sim.pose(), sim.wheels(), sim.targets(), sim.mode, sim.proximity())
        with pytest.raises(SimulationError, match="must"):
            call(sim)
        assert (sim.pose(), sim.wheels(), sim.targets(), sim.mode, sim.proximity()) == before

    @pytest.mark.parametrize(
        "call", [lambda sim: sim.set_speeds("1", 0), lambda sim: sim.step("1")]
    )
    def test_a_wrong_type_is_also_a_type_error(self, call: Any) -> None:
        with pytest.raises(SimulationTypeError):
            call(KheperaSim("I"))
        assert issubclass(SimulationTypeError, TypeError)

    def test_the_largest_move_is_allowed_and_ends(self) -> None:
        sim = KheperaSim("I", seed=0, noise=0.0)
        assert sim.move(
            MAX_MOVE_PULSES, MAX_MOVE_PULSES
        ).stalled  # into the wall, then it times out
        with pytest.raises(SimulationError, match="must lie in"):
            sim.move(MAX_MOVE_PULSES + 1, 0)

    @pytest.mark.parametrize("dt", [1e-9, 0.5, math.inf])
    def test_a_time_step_out_of_range(self, dt: float) -> None:
        with pytest.raises(SimulationError, match="dt must"):
            KheperaSim("I", dt=dt)

    @pytest.mark.parametrize(("seed", "kind"), [(-1, SimulationError), (1.5, TypeError),
                                                  ("7", TypeError), (True, TypeError)])  # fmt: skip
    def test_bad_seeds(self, seed: object, kind: type[Exception]) -> None:
        with pytest.raises(kind, match="seed must be a non-negative integer"):
            KheperaSim("I", seed=seed)  # type: ignore[arg-type]


# --- pictures ------------------------------------------------------------------------
class TestPictures:
    def test_png_of_a_run(self, tmp_path: object) -> None:
        from pathlib import Path

        from robot.pictures import picture, save_picture

        sim = KheperaSim("box", seed=0)
        for action in (A2, A2, A2, A4, A5):
            sim.move(*action)
        out = save_picture(sim, Path(str(tmp_path)) / "run.png")
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        ax = picture(sim).axes[0]
        # eight rays, the trajectory, the start marker and the heading line
        assert len(ax.lines) == 8 + 3
        assert ax.get_title() == "arena box, 5 commands"
