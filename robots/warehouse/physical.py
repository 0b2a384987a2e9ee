"""The warehouse grid as a pymunk world, and a waypoint controller that drives a planned path in it.

A plan is only useful if a robot can follow it. ``PhysicalWarehouse`` turns a ``GridMap`` into
static geometry (every shelf cell solid, the grid's outline walled) and ``follow_path`` drives a
differential-drive robot through the centres of a path's cells, counting every shelf it touches.

Coordinates: cell (row, col) is the square of side ``cell_size`` (m) centred on
x = (col + 0.5)·cell_size, y = (rows − row − 0.5)·cell_size, so the grid's "up" (row − 1) is +y
and "right" (col + 1) is +x. Headings are counter-clockwise from +x, in radians.

The default robot (``warehouse_robot``) is a 0.6-cell-wide disc with a top speed of one cell per
second: in a 1 m aisle that is a 0.6 m, 1 m/s robot with 0.2 m to spare on each side, about a
Pioneer P3-DX grown to a small goods-to-person carrier.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from controllers.errors import ConfigError
from robots.drive import DifferentialDriveRobot, DriveParams
from robots.warehouse.cells import ACTIONS, MOVES, SHELF, Cell
from robots.warehouse.layout import GridMap
from robots.world import World, WorldConfig

ROBOT_NAME = "robot"
SHELF_KIND = "shelf"
WALL_KIND = "wall"

# The heading (rad) of each move in action order: up is +y, right +x, down -y, left -x.
MOVE_HEADINGS = (math.pi / 2, 0.0, -math.pi / 2, math.pi)


def warehouse_robot(cell_size: float = 1.0) -> DriveParams:
    """The default robot for cells of ``cell_size`` m: radius 0.3 cells, top speed 1 cell/s, turning up to 4 rad/s.

    For 1 m cells: a 0.6 m disc of 25 kg on 0.08 m wheels 0.5 m apart, 12.5 rad/s (1 m/s).
    Lengths scale with ``cell_size`` (mass with its square), so a path takes the same time in any unit.
    """
    s = _positive("cell_size", cell_size)
    return DriveParams(
        radius=0.3 * s, mass=25.0 * s * s, wheel_radius=0.08 * s, axle_length=0.5 * s, max_wheel_speed=12.5
    )


@dataclass(frozen=True)
class FollowerConfig:
    """Gains of the waypoint controller. Lengths are in cells (times ``cell_size`` gives metres).

    ``cruise`` and ``creep`` are fractions of the robot's top speed: the speed on straights and the
    slowest it approaches a corner or the goal, ramping down over the last ``slow_down`` cells.
    The robot aims at a point ``lookahead`` cells ahead of its projection on the current leg, turns
    on the spot while its heading error exceeds ``turn_in_place`` (rad), and otherwise steers at
    ``heading_gain`` (rad/s per rad of error, capped at ``max_turn_rate`` rad/s). A corner counts
    as passed within ``corner_radius``, the path as done within ``goal_tolerance`` of its last centre.
    """

    cruise: float = 0.8
    creep: float = 0.15
    slow_down: float = 0.6
    lookahead: float = 0.4
    corner_radius: float = 0.08
    goal_tolerance: float = 0.08
    turn_in_place: float = 0.35
    heading_gain: float = 3.0
    max_turn_rate: float = 2.5

    def __post_init__(self) -> None:
        for key in self.__dataclass_fields__:
            _positive(key, getattr(self, key))
        if not self.creep <= self.cruise <= 1.0:
            raise ConfigError("cruise", f"need 0 < creep <= cruise <= 1, got creep {self.creep}, cruise {self.cruise}")
        if not self.turn_in_place < math.pi / 2:
            raise ConfigError("turn_in_place", f"must be < pi/2 rad, got {self.turn_in_place}")


@dataclass
class FollowResult:
    """How one drive along a path went.

    ``reached_goal``: the robot ended within the tolerance of the last cell centre before the time
    limit; ``time_s``: simulated seconds it drove; ``shelf_contacts``/``wall_contacts``: contact
    begins with shelves / the outline walls; ``max_deviation``: the largest distance (m) of the robot
    centre from the polyline of cell centres; ``trajectory``: (N, 3) poses (x m, y m, heading rad),
    one per control step, the start first; ``path``: the cells driven, as (row, col) tuples.
    """

    reached_goal: bool
    time_s: float
    shelf_contacts: int
    wall_contacts: int
    max_deviation: float
    trajectory: np.ndarray = field(repr=False)
    path: list[Cell] = field(repr=False)


class PhysicalWarehouse:
    """A ``GridMap`` built as a pymunk ``World`` with one differential-drive robot.

    Shelves become static boxes of kind ``"shelf"`` (runs of shelf cells merged into rectangles),
    the grid's outline four walls of kind ``"wall"``. ``robot`` defaults to ``warehouse_robot(cell_size)``
    and must be narrower than a cell. ``world`` and ``robot`` are rebuilt, fresh, by every ``reset``
    and ``follow_path``, so equal calls give equal results.
    """

    def __init__(
        self,
        grid: GridMap,
        cell_size: float = 1.0,
        robot: DriveParams | None = None,
        follower: FollowerConfig | None = None,
        world_config: WorldConfig | None = None,
    ) -> None:
        if not isinstance(grid, GridMap):
            raise ConfigError("grid", f"must be a GridMap (see parse_map), got {type(grid).__name__}")
        self.grid = grid
        self.cell_size = _positive("cell_size", cell_size)
        self.params = robot if robot is not None else warehouse_robot(self.cell_size)
        if not 2.0 * self.params.radius < self.cell_size:
            raise ConfigError(
                "robot",
                f"a robot of radius {self.params.radius} m does not fit a one-cell aisle of {self.cell_size} m",
            )
        self.follower = follower or FollowerConfig()
        self.world_config = world_config or WorldConfig()
        self.boxes = shelf_rectangles(grid)
        self.reset((*self.cell_center(grid.goal), 0.0))

    # -- geometry --------------------------------------------------------------------------

    def cell_center(self, cell: Sequence[int]) -> tuple[float, float]:
        """World (x, y) in m of the centre of ``cell`` = (row, col)."""
        row, col = cell
        return (col + 0.5) * self.cell_size, (self.grid.rows - row - 0.5) * self.cell_size

    def reset(self, pose: tuple[float, float, float]) -> DifferentialDriveRobot:
        """Build a fresh world with the robot at rest at ``pose`` (x m, y m, heading rad); returns the robot."""
        world = World(self.world_config)
        s = self.cell_size
        for row0, col0, row1, col1 in self.boxes:
            center = ((col0 + col1 + 1) * s / 2.0, (2 * self.grid.rows - row0 - row1 - 1) * s / 2.0)
            world.add_box(center, ((col1 - col0 + 1) * s, (row1 - row0 + 1) * s), kind=SHELF_KIND)
        width, height = self.grid.cols * s, self.grid.rows * s
        corners = [(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            world.add_wall(a, b, radius=0.01 * s, kind=WALL_KIND)
        self.world = world
        self.robot = DifferentialDriveRobot(world, ROBOT_NAME, self.params, pose)
        return self.robot

    # -- driving ---------------------------------------------------------------------------

    def follow_path(self, path: Sequence[Sequence[int]], max_time_s: float | None = None) -> FollowResult:
        """Drive the robot from the centre of ``path[0]`` (facing its first move) through every cell centre.

        ``path`` is a list of (row, col) cells, each one move (up, right, down, left) from the last and
        none a shelf; ConfigError("path") otherwise. The drive ends within ``goal_tolerance`` of the last
        centre, or unfinished after ``max_time_s`` simulated seconds (default 10 s plus 3 s per cell).
        """
        cells = check_path(self.grid, path)
        if max_time_s is None:
            max_time_s = 10.0 + 3.0 * len(cells)
        max_time_s = _positive("max_time_s", max_time_s)
        centres = np.array([self.cell_center(cell) for cell in cells])
        legs = centres[_corners(cells)]
        heading = MOVE_HEADINGS[MOVES.index(_move(cells[0], cells[1]))] if len(cells) > 1 else 0.0
        robot = self.reset((*centres[0], heading))
        poses = [robot.pose]
        max_steps = math.ceil(max_time_s / self.world_config.dt - 1e-9)
        leg = 1
        reached = False
        while True:
            leg, done, (v, omega) = self._control(robot.pose, legs, leg)
            if done:
                reached = True
                break
            if self.world.steps >= max_steps:
                break
            robot.set_wheel_speeds(*_wheel_speeds(self.params, v, omega))
            self.world.step()
            poses.append(robot.pose)
        robot.set_wheel_speeds(0.0, 0.0)
        trajectory = np.array(poses, dtype=float)
        contacts = self.world.contacts[ROBOT_NAME]
        return FollowResult(
            reached_goal=reached,
            time_s=self.world.time,
            shelf_contacts=int(contacts[SHELF_KIND]),
            wall_contacts=int(contacts[WALL_KIND]),
            max_deviation=float(polyline_distance(trajectory[:, :2], centres).max()),
            trajectory=trajectory,
            path=cells,
        )

    def _control(
        self, pose: tuple[float, float, float], legs: np.ndarray, leg: int
    ) -> tuple[int, bool, tuple[float, float]]:
        """One control step on leg ``legs[leg-1] -> legs[leg]``: (leg now, path done, (v m/s, omega rad/s))."""
        f, s = self.follower, self.cell_size
        x, y, heading = pose
        here = np.array([x, y])
        last = len(legs) - 1
        while True:
            start, end = legs[leg - 1], legs[leg]
            to_end = float(np.hypot(*(end - here)))
            length = float(np.hypot(*(end - start)))
            along = float(np.dot(here - start, end - start)) / length if length > 0 else 0.0
            if leg == last:
                if to_end <= f.goal_tolerance * s:
                    return leg, True, (0.0, 0.0)
                break
            if to_end > f.corner_radius * s and along < length:
                break
            leg += 1
        ahead = min(max(along, 0.0) + f.lookahead * s, length)
        target = start + (end - start) * (ahead / length if length > 0 else 1.0)
        error = math.remainder(math.atan2(target[1] - y, target[0] - x) - heading, math.tau)
        omega = min(max(f.heading_gain * error, -f.max_turn_rate), f.max_turn_rate)
        if abs(error) > f.turn_in_place:
            return leg, False, (0.0, omega)
        top = self.params.max_linear_speed
        ramp = min(1.0, to_end / (f.slow_down * s))
        speed = top * max(f.creep, f.cruise * ramp) * math.cos(error)
        return leg, False, (speed, omega)


# -- helpers -------------------------------------------------------------------------------


def check_path(grid: GridMap, path: Sequence[Sequence[int]]) -> list[Cell]:
    """``path`` as (row, col) tuples if it is non-empty, free of shelves and contiguous; else ConfigError("path")."""
    if isinstance(path, str | bytes) or not isinstance(path, Sequence) or len(path) == 0:
        raise ConfigError("path", f"must be a non-empty list of (row, col) cells, got {path!r}")
    cells: list[Cell] = []
    for i, cell in enumerate(path):
        try:
            cells.append(grid.require_cell(cell, "path", allow_goal=True))
        except ConfigError as error:
            raise ConfigError("path", f"cell {i}: {error.problem}") from None
    for i, (a, b) in enumerate(zip(cells, cells[1:])):
        if _move(a, b) not in MOVES:
            raise ConfigError("path", f"step {i} from {a} to {b} is not one move ({', '.join(ACTIONS)})")
    return cells


def shelf_rectangles(grid: GridMap) -> list[tuple[int, int, int, int]]:
    """Shelf cells as (row0, col0, row1, col1) rectangles, inclusive: runs along each row, stacked where equal."""
    is_shelf = grid.cells == SHELF
    done: list[tuple[int, int, int, int]] = []
    open_runs: dict[tuple[int, int], int] = {}  # (col0, col1) -> first row
    for row in range(grid.rows + 1):
        runs = set(_runs(is_shelf[row])) if row < grid.rows else set()
        for run in [r for r in open_runs if r not in runs]:
            done.append((open_runs.pop(run), run[0], row - 1, run[1]))
        for run in runs:
            open_runs.setdefault(run, row)
    return sorted(done)


def polyline_distance(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Distance (N,) of each of (N, 2) ``points`` from the polyline through (M >= 1, 2) ``vertices``."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    vertices = np.asarray(vertices, dtype=float).reshape(-1, 2)
    if len(vertices) == 1:
        return np.hypot(*(points - vertices[0]).T)
    a, ab = vertices[:-1], np.diff(vertices, axis=0)
    rel = points[:, None, :] - a[None, :, :]
    t = np.clip((rel * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
    gap = rel - t[..., None] * ab
    return np.sqrt((gap * gap).sum(-1)).min(axis=1)


def _runs(row: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) column of each run of True in a bool row."""
    padded = np.concatenate([[False], row, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def _corners(cells: list[Cell]) -> list[int]:
    """Indices of the path's first and last cell and of every cell where it turns (or reverses)."""
    if len(cells) == 1:
        return [0, 0]
    turns = [i for i in range(1, len(cells) - 1) if _move(cells[i - 1], cells[i]) != _move(cells[i], cells[i + 1])]
    return [0, *turns, len(cells) - 1]


def _move(a: Cell, b: Cell) -> tuple[int, int]:
    return b[0] - a[0], b[1] - a[1]


def _wheel_speeds(params: DriveParams, v: float, omega: float) -> tuple[float, float]:
    """Wheel speeds (rad/s) giving forward speed ``v`` (m/s) and turn rate ``omega`` (rad/s), both scaled to fit."""
    half = omega * params.axle_length / 2.0
    left, right = (v - half) / params.wheel_radius, (v + half) / params.wheel_radius
    scale = max(1.0, abs(left) / params.max_wheel_speed, abs(right) / params.max_wheel_speed)
    return left / scale, right / scale


def _positive(key: str, value: object) -> float:
    try:
        if isinstance(value, bool):
            raise TypeError
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        number = math.nan
    if not (number > 0 and math.isfinite(number)):
        raise ConfigError(key, f"must be a finite number > 0, got {value!r}")
    return number


__all__ = [
    "MOVE_HEADINGS",
    "FollowResult",
    "FollowerConfig",
    "PhysicalWarehouse",
    "check_path",
    "polyline_distance",
    "shelf_rectangles",
    "warehouse_robot",
]
