"""Arenas: the declarative descriptions, their validation and the registry."""

from __future__ import annotations

import math

import pytest

from robot.arenas import (
    ARENA_II_SIDE_MM,
    ARENAS,
    Arena,
    Movable,
    box_arena,
    get_arena,
    rectangle,
    triangle,
)
from robot.constants import BODY_RADIUS_MM
from robot.errors import ArenaError
from robot.sim import KheperaSim

SQUARE = ((0.0, 0.0), (200.0, 0.0), (200.0, 200.0), (0.0, 200.0))


class TestRegistry:
    def test_the_papers_arenas_and_a_box(self) -> None:
        assert set(ARENAS) >= {"I", "II", "box"}
        assert len(ARENAS["I"].boundary) == 4
        assert len(ARENAS["II"].boundary) == 3
        assert len(ARENAS["box"].movables) == 1
        for name, arena in ARENAS.items():
            assert arena.name == name
            assert get_arena(name) is arena

    def test_get_arena_passes_arenas_through(self) -> None:
        arena = rectangle(150, 120, name="small")
        assert get_arena(arena) is arena

    @pytest.mark.parametrize("name", ["III", "", 3, None])
    def test_unknown_name_lists_the_known_ones(self, name: object) -> None:
        with pytest.raises(ArenaError, match=r"unknown arena .*; known arenas: 'I', 'II', 'box'"):
            get_arena(name)  # type: ignore[arg-type]

    def test_unknown_name_is_a_value_error(self) -> None:
        with pytest.raises(ValueError, match="unknown arena"):
            get_arena("nowhere")


class TestShapes:
    def test_triangle_is_only_slightly_larger_than_the_robot(self) -> None:
        arena = triangle()
        inradius = ARENA_II_SIDE_MM / (2 * math.sqrt(3))
        spare = inradius - BODY_RADIUS_MM
        assert 0 < spare < BODY_RADIUS_MM  # the robot fits, with less than its radius to spare
        assert arena.contains((0.0, 0.0), margin=BODY_RADIUS_MM)
        assert arena.contains((-spare + 0.5, 0.0), margin=BODY_RADIUS_MM)
        assert not arena.contains((-spare - 0.5, 0.0), margin=BODY_RADIUS_MM)  # towards an edge

    def test_triangle_is_equilateral(self) -> None:
        b = triangle(150).boundary
        sides = [math.dist(b[i], b[(i + 1) % 3]) for i in range(3)]
        assert sides == pytest.approx([150.0] * 3)

    def test_rectangle_starts_in_the_middle_facing_the_long_side(self) -> None:
        arena = rectangle(500, 250)
        assert arena.start == (250.0, 125.0, 0.0)
        assert arena.bounds() == (0.0, 0.0, 500.0, 250.0)

    def test_box_arena_puts_the_box_ahead(self) -> None:
        arena = box_arena()
        x, y, heading = arena.start
        (bx, by) = arena.movables[0].position
        assert heading == 0.0 and by == y and bx > x + BODY_RADIUS_MM

    def test_sizes_are_parameters(self) -> None:
        assert rectangle(600, 400).bounds() == (0.0, 0.0, 600.0, 400.0)
        assert box_arena(500, 300).bounds()[2] == 500.0

    def test_segments_are_the_boundary_then_the_walls(self) -> None:
        arena = Arena("walled", SQUARE, (50, 50, 0), walls=(((100, 100), (150, 100), (150, 150)),))
        segs = arena.segments()
        assert len(segs) == 4 + 2
        assert segs[4] == ((100.0, 100.0), (150.0, 100.0))

    def test_contains_respects_the_margin_and_inner_walls(self) -> None:
        arena = Arena("walled", SQUARE, (50, 50, 0), walls=(((100, 0), (100, 120)),))
        assert arena.contains((50, 50), margin=35)
        assert not arena.contains((80, 50), margin=35)  # 20 mm from the inner wall
        assert not arena.contains((250, 50))  # outside
        assert arena.contains((100, 150), margin=30)  # past the inner wall's end

    def test_a_nonconvex_boundary(self) -> None:
        ell = ((0, 0), (300, 0), (300, 100), (100, 100), (100, 300), (0, 300))
        arena = Arena("L", ell, (50, 50, 0))
        assert arena.contains((50, 250), margin=35)
        assert not arena.contains((200, 200))


class TestValidation:
    def test_boundary_must_be_a_polygon(self) -> None:
        with pytest.raises(ArenaError, match="at least 3 points"):
            Arena("line", ((0, 0), (100, 0)), (50, 0, 0))
        with pytest.raises(ArenaError, match="enclosing an area"):
            Arena("flat", ((0, 0), (100, 0), (200, 0)), (50, 0, 0))

    def test_points_must_be_pairs_of_finite_numbers(self) -> None:
        with pytest.raises(ArenaError, match=r"must be a point \(x, y\)"):
            Arena("bad", ((0, 0, 0), (100, 0), (0, 100)), (10, 10, 0))  # type: ignore[arg-type]
        with pytest.raises(ArenaError, match="finite"):
            Arena("bad", ((0, 0), (math.inf, 0), (0, 100)), (10, 10, 0))

    def test_robot_must_fit_at_the_start(self) -> None:
        with pytest.raises(ArenaError, match="does not fit at the start"):
            Arena("tight", SQUARE, (20, 100, 0))
        with pytest.raises(ArenaError, match="does not fit"):
            triangle(100)

    def test_start_must_be_a_pose(self) -> None:
        with pytest.raises(ArenaError, match=r"pose \(x, y, heading\)"):
            Arena("nopose", SQUARE, (100, 100))  # type: ignore[arg-type]

    def test_walls_need_two_points(self) -> None:
        with pytest.raises(ArenaError, match="at least two points"):
            Arena("w", SQUARE, (100, 100, 0), walls=(((10, 10),),))

    def test_movables_are_checked(self) -> None:
        with pytest.raises(ArenaError, match="at least 3 vertices"):
            Movable(((0, 0), (1, 0)), (50, 50))
        with pytest.raises(ArenaError, match="mass must be positive"):
            Movable.box(10, position=(50, 50), mass=0.0)
        with pytest.raises(ArenaError, match="floor friction"):
            Movable.box(10, position=(50, 50), friction=-0.1)

    def test_arenas_are_frozen_values(self) -> None:
        a, b = rectangle(), rectangle()
        assert a == b and hash(a) == hash(b)
        with pytest.raises(AttributeError):
            a.name = "other"  # type: ignore[misc]


class TestMovable:
    def test_world_vertices_rotate_about_the_position(self) -> None:
        box = Movable.box(20, 10, position=(100, 100), angle=math.pi / 2)
        got = box.world_vertices()
        assert got[0] == pytest.approx((105.0, 90.0))
        assert got[2] == pytest.approx((95.0, 110.0))


class TestInTheSimulator:
    def test_an_inner_wall_stops_the_robot(self) -> None:
        arena = Arena(
            "corridor",
            ((0, 0), (400, 0), (400, 200), (0, 200)),
            (100, 100, 0),
            walls=(((150, 20), (150, 180)),),
        )
        sim = KheperaSim(arena, seed=0, noise=0.0)
        assert sim.move(300, 300).stalled  # the front is 15 mm from the wall, not 24
        assert sim.pose()[0] == pytest.approx(150 - BODY_RADIUS_MM, abs=0.3)

    def test_a_user_triangle_with_a_box(self) -> None:
        box = Movable.box(20, position=(25.0, 0.0), mass=10.0)  # 20 mm ahead
        arena = Arena("tri-box", triangle(300).boundary, (-40.0, 0.0, 0.0), movables=(box,))
        sim = KheperaSim(arena, seed=0, noise=0.0)
        result = sim.move(300, 300)
        assert result.pushed and not result.stalled


class TestLayering:
    def test_the_light_modules_do_not_load_pymunk(self) -> None:
        import subprocess
        import sys

        code = (
            "import sys, robot, robot.interface, robot.arenas, robot.constants, robot.errors; "
            "print('pymunk' in sys.modules)"
        )
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        )
        assert out.stdout.strip() == "False"


class TestClearance:
    def test_clearance_is_the_distance_to_the_nearest_wall(self) -> None:
        arena = Arena("walled", SQUARE, (50, 50, 0), walls=(((100, 0), (100, 120)),))
        assert arena.clearance((50, 50)) == pytest.approx(50.0)
        assert arena.clearance((90, 150)) == pytest.approx(math.hypot(10, 30))
        assert arena.clearance((-3, 50)) == pytest.approx(-3.0)
