"""The warehouse in pymunk: a robot follows BFS paths through the shelves without touching one."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from controllers.errors import ConfigError
from robots.drive import EPUCK
from robots.warehouse import (
    SHELF,
    FollowerConfig,
    PhysicalWarehouse,
    default_map,
    free_cells,
    generate_layout,
    parse_map,
    shortest_path,
    warehouse_robot,
)
from robots.warehouse.physical import polyline_distance, shelf_rectangles

MAX_DEVIATION = 0.3  # cells


@pytest.fixture(scope="module")
def warehouse() -> PhysicalWarehouse:
    return PhysicalWarehouse(default_map())


def assert_followed(result, cell_size: float = 1.0) -> None:
    assert result.reached_goal, result
    assert result.shelf_contacts == 0 and result.wall_contacts == 0, result
    assert result.max_deviation < MAX_DEVIATION * cell_size, result


@pytest.mark.parametrize("start", [(13, 15), (24, 15)])
def test_robot_drives_the_shortest_path_to_the_goal_without_touching_a_shelf(
    warehouse: PhysicalWarehouse, start: tuple[int, int]
) -> None:
    path = shortest_path(warehouse.grid, start)
    result = warehouse.follow_path(path)
    assert_followed(result)
    assert result.path == path
    end = warehouse.cell_center(path[-1])
    assert math.dist(result.trajectory[-1, :2], end) <= warehouse.follower.goal_tolerance
    # Cruising at 0.8 cells/s: no faster than the path allows, and not much slower.
    assert (len(path) - 1) / 0.8 < result.time_s < (len(path) - 1) / 0.8 + 5.0


def test_robot_drives_the_reverse_path_from_the_goal(warehouse: PhysicalWarehouse) -> None:
    path = shortest_path(warehouse.grid, (24, 15))[::-1]
    result = warehouse.follow_path(path)
    assert_followed(result)
    start_x, start_y, heading = result.trajectory[0]
    assert (start_x, start_y) == warehouse.cell_center(warehouse.grid.goal)
    assert heading == pytest.approx(-math.pi / 2)  # the first move from the goal is down


def test_longest_path_and_its_wall_time(warehouse: PhysicalWarehouse) -> None:
    path = shortest_path(warehouse.grid, (24, 1))
    assert len(path) == 37
    began = time.perf_counter()
    result = warehouse.follow_path(path)
    wall = time.perf_counter() - began
    assert_followed(result)
    print(f"longest path: {len(path) - 1} moves, {result.time_s:.2f} s simulated in {wall:.3f} s wall")
    assert wall < 5.0


@pytest.mark.parametrize("seed", [3, 11])
def test_generated_layouts_from_random_free_cells(seed: int) -> None:
    rng = np.random.default_rng(seed)
    grid = parse_map(generate_layout(rng))
    warehouse = PhysicalWarehouse(grid)
    cells = free_cells(grid)
    for index in rng.choice(len(cells), size=4, replace=False):
        assert_followed(warehouse.follow_path(shortest_path(grid, cells[index])))


def test_other_cell_sizes_and_robots_scale() -> None:
    grid = default_map()
    path = shortest_path(grid, (13, 15))
    metre = PhysicalWarehouse(grid).follow_path(path)
    small = PhysicalWarehouse(grid, cell_size=0.1).follow_path(path)
    assert_followed(small, 0.1)
    assert small.time_s == pytest.approx(metre.time_s, abs=0.2)
    assert_followed(PhysicalWarehouse(grid, cell_size=0.1, robot=EPUCK).follow_path(path), 0.1)


def test_same_inputs_same_result(warehouse: PhysicalWarehouse) -> None:
    path = shortest_path(warehouse.grid, (13, 15))
    first, second = warehouse.follow_path(path), warehouse.follow_path(path)
    assert first.time_s == second.time_s
    assert np.array_equal(first.trajectory, second.trajectory)


def test_turns_round_and_single_cell_paths(warehouse: PhysicalWarehouse) -> None:
    there_and_back = [(1, 13), (1, 14), (1, 15), (1, 14), (1, 13), (0, 13)]
    assert_followed(warehouse.follow_path(there_and_back))
    single = warehouse.follow_path([(0, 13)])
    assert single.reached_goal and single.time_s == 0.0 and single.trajectory.shape == (1, 3)


def test_time_limit_leaves_the_goal_unreached(warehouse: PhysicalWarehouse) -> None:
    result = warehouse.follow_path(shortest_path(warehouse.grid, (24, 1)), max_time_s=2.0)
    assert not result.reached_goal and result.time_s == pytest.approx(2.0)


@pytest.mark.parametrize(
    ("path", "message"),
    [
        ([], "non-empty"),
        ([(1, 13), (1, 15)], "not one move"),
        ([(1, 12), (2, 13)], "not one move"),
        ([(1, 13), (1, 13)], "not one move"),
        ([(1, 2), (2, 2), (3, 2)], "cell 1: (2, 2) is a shelf"),
        ([(1, 13), (-1, 13)], "cell 1"),
        ([(1, 13), "ab"], "cell 1"),
    ],
)
def test_bad_paths_are_refused(warehouse: PhysicalWarehouse, path: list, message: str) -> None:
    with pytest.raises(ConfigError, match="path") as info:
        warehouse.follow_path(path)
    assert info.value.key == "path" and message in info.value.problem and "\n" not in str(info.value)


def test_bad_settings_are_refused() -> None:
    grid = default_map()
    with pytest.raises(ConfigError, match="robot"):
        PhysicalWarehouse(grid, cell_size=0.5, robot=warehouse_robot(1.0))  # 0.6 m wide
    with pytest.raises(ConfigError, match="cell_size"):
        PhysicalWarehouse(grid, cell_size=0.0)
    with pytest.raises(ConfigError, match="grid"):
        PhysicalWarehouse("#G#")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="cruise"):
        FollowerConfig(cruise=1.5)


def test_driving_into_a_shelf_is_counted_and_blocked(warehouse: PhysicalWarehouse) -> None:
    x, y = warehouse.cell_center((1, 5))  # row 0 above it is shelved; its lower face is at y = 25
    robot = warehouse.reset((x, y, math.pi / 2))
    top = robot.params.max_wheel_speed
    robot.set_wheel_speeds(top, top)
    for _ in range(round(3.0 / warehouse.world.config.dt)):
        warehouse.world.step()
    assert warehouse.world.contacts["robot"]["shelf"] >= 1
    assert warehouse.world.touching["robot"]["shelf"] >= 1
    assert robot.pose[1] < 25.0 - robot.params.radius + 0.01
    assert robot.pose[0] == pytest.approx(x, abs=0.01)


def test_shelf_boxes_cover_exactly_the_shelf_cells() -> None:
    grid = parse_map(generate_layout(5))
    covered = np.zeros(grid.cells.shape, dtype=int)
    for row0, col0, row1, col1 in shelf_rectangles(grid):
        covered[row0 : row1 + 1, col0 : col1 + 1] += 1
    assert np.array_equal(covered, (grid.cells == SHELF).astype(int))


def test_polyline_distance() -> None:
    vertices = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    points = np.array([[1.0, 0.5], [3.0, 1.0], [-1.0, 0.0], [2.0, 3.0]])
    assert polyline_distance(points, vertices) == pytest.approx([0.5, 1.0, 1.0, 1.0])
    assert polyline_distance(points[:1], vertices[:1]) == pytest.approx([math.hypot(1.0, 0.5)])
