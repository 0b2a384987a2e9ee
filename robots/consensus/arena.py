"""Seed 003's floor: a walled square with box obstacles, e-puck robots and a destination.

Coordinates are metres on the floor x-y plane, origin at the arena's lower-left corner, so the
floor is [0, size] × [0, size]. Headings are radians counter-clockwise from +x. An obstacle row
``[x, y, w, h]`` is an axis-aligned box *centred* on (x, y), ``w`` wide along x and ``h`` along y.

Each robot carries the seed's devices: ``ProximitySensors`` (eight e-puck rays), a "GPS" (its
(x, y) position) and a "compass" (its heading), all read off the pymunk body.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from controllers.errors import ConfigError
from robots.drive import EPUCK, DifferentialDriveRobot, DriveParams
from robots.sensors import EPUCK_PROXIMITY, ProximityConfig, ProximitySensors
from robots.world import World, WorldConfig

WALL_KIND = "wall"
OBSTACLE_KIND = "obstacle"

# Tries per random placement before giving up with a ConfigError.
_MAX_TRIES = 2000


@dataclass(frozen=True)
class ArenaConfig:
    """The layout. Lengths in metres, headings in radians.

    ``obstacles`` None draws ``num_obstacles`` boxes with sides uniform in ``obstacle_size``,
    at least ``obstacle_gap`` apart and from the walls (so there is always a way round). An
    explicit ``obstacles`` list of ``[x, y, w, h]`` rows wins over ``num_obstacles``.
    ``starts`` None draws the first robot anywhere clear and each other one at a distance in
    ``start_separation`` from it; ``destination`` None draws a clear point at least
    ``min_destination_distance`` from the starts' centroid. Random points keep ``clearance``
    from every obstacle and wall (robot centre to surface); explicit ones must only keep one
    robot radius.
    """

    size: float = 10.0
    num_obstacles: int = 3
    obstacle_size: tuple[float, float] = (0.5, 1.5)
    obstacle_gap: float = 0.3
    obstacles: list[list[float]] | None = None
    robots: int = 2
    starts: list[list[float]] | None = None
    start_separation: tuple[float, float] = (2.5, 3.5)
    destination: list[float] | None = None
    min_destination_distance: float = 3.0
    clearance: float = 0.3
    robot: DriveParams = EPUCK
    proximity: ProximityConfig = EPUCK_PROXIMITY
    world: WorldConfig = field(default_factory=WorldConfig)

    def __post_init__(self) -> None:
        validate(self)


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _integer(value: object) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool)


def _pair(key: str, value: object, low: float) -> tuple[float, float]:
    if not (isinstance(value, Sequence) and len(value) == 2 and all(_number(v) for v in value)):
        raise ConfigError(key, f"must be a (min, max) pair of numbers, got {value!r}")
    a, b = float(value[0]), float(value[1])
    if not low <= a <= b:
        raise ConfigError(key, f"must satisfy {low} <= min <= max, got {value!r}")
    return a, b


def _rows(key: str, value: object, width: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float) if isinstance(value, Sequence) else None
    if arr is None or arr.ndim != 2 or arr.shape[1] != width or not np.all(np.isfinite(arr)):
        raise ConfigError(key, f"must be a list of {what} rows, got {value!r}")
    return arr


def box_distance(point: Sequence[float], boxes: np.ndarray) -> np.ndarray:
    """Distance (m) from ``point`` to each [x, y, w, h] box's surface; negative inside (depth)."""
    if len(boxes) == 0:
        return np.zeros(0)
    p = np.asarray(point, dtype=float)[:2]
    q = np.abs(p - boxes[:, :2]) - boxes[:, 2:] / 2.0
    outside = np.hypot(np.maximum(q[:, 0], 0.0), np.maximum(q[:, 1], 0.0))
    inside = np.minimum(np.maximum(q[:, 0], q[:, 1]), 0.0)
    return outside + inside


def clearance_at(point: Sequence[float], boxes: np.ndarray, size: float) -> float:
    """Distance (m) from ``point`` to the nearest obstacle surface or wall; negative when inside one."""
    x, y = float(point[0]), float(point[1])
    walls = min(x, y, size - x, size - y)
    return float(min(walls, *box_distance((x, y), boxes))) if len(boxes) else walls


def validate(cfg: ArenaConfig) -> ArenaConfig:
    """Check every field; raises ``ConfigError`` naming the first bad key. Returns ``cfg``."""
    if not (_number(cfg.size) and cfg.size > 0):
        raise ConfigError("size", f"must be a number > 0 (m), got {cfg.size!r}")
    if not _integer(cfg.num_obstacles) or cfg.num_obstacles < 0:
        raise ConfigError("num_obstacles", f"must be an integer >= 0, got {cfg.num_obstacles!r}")
    lo, hi = _pair("obstacle_size", cfg.obstacle_size, 0.0)
    if lo <= 0 or hi >= cfg.size / 2:
        raise ConfigError("obstacle_size", f"sides must be > 0 and < size / 2 ({cfg.size / 2} m), got {(lo, hi)}")
    for key in ("obstacle_gap", "min_destination_distance", "clearance"):
        value = getattr(cfg, key)
        if not (_number(value) and value >= 0):
            raise ConfigError(key, f"must be a number >= 0 (m), got {value!r}")
    if cfg.clearance < cfg.robot.radius:
        raise ConfigError("clearance", f"must be at least the robot radius {cfg.robot.radius} m, got {cfg.clearance}")
    if not _integer(cfg.robots) or cfg.robots < 1:
        raise ConfigError("robots", f"must be an integer >= 1, got {cfg.robots!r}")
    _pair("start_separation", cfg.start_separation, 2.0 * cfg.robot.radius)
    boxes = np.zeros((0, 4))
    if cfg.obstacles is not None:
        boxes = _rows("obstacles", cfg.obstacles, 4, "[x, y, w, h]")
        if np.any(boxes[:, 2:] <= 0):
            raise ConfigError("obstacles", "box sides w and h must be > 0 m")
        low, high = boxes[:, :2] - boxes[:, 2:] / 2, boxes[:, :2] + boxes[:, 2:] / 2
        if np.any(low < 0) or np.any(high > cfg.size):
            raise ConfigError("obstacles", f"every box must lie inside the {cfg.size} m arena")
    radius = cfg.robot.radius
    if cfg.starts is not None:
        starts = _rows("starts", cfg.starts, 3, "[x, y, heading]")
        if len(starts) != cfg.robots:
            raise ConfigError("starts", f"needs one [x, y, heading] row per robot ({cfg.robots}), got {len(starts)}")
        for i, (x, y, _) in enumerate(starts):
            if clearance_at((x, y), boxes, cfg.size) < radius:
                raise ConfigError(
                    "starts", f"robot {i} at ({x}, {y}) is outside the arena or within {radius} m of an obstacle"
                )
            for j in range(i):
                if math.dist(starts[j, :2], (x, y)) < 2 * radius:
                    raise ConfigError("starts", f"robots {j} and {i} overlap")
    if cfg.destination is not None:
        dest = np.asarray(cfg.destination, dtype=float) if isinstance(cfg.destination, Sequence) else None
        if dest is None or dest.shape != (2,) or not np.all(np.isfinite(dest)):
            raise ConfigError("destination", f"must be an [x, y] pair, got {cfg.destination!r}")
        if clearance_at(dest, boxes, cfg.size) < radius:
            raise ConfigError("destination", f"{list(dest)} is outside the arena or within {radius} m of an obstacle")
    return cfg


@dataclass
class Arena:
    """A built arena: the world, its robots with their sensors, and the layout that made it."""

    config: ArenaConfig
    world: World
    robots: list[DifferentialDriveRobot]
    sensors: list[ProximitySensors]
    obstacles: np.ndarray
    starts: np.ndarray
    destination: np.ndarray

    @property
    def size(self) -> float:
        return float(self.config.size)

    def gps(self, i: int) -> np.ndarray:
        """Robot ``i``'s position (x, y), m."""
        return np.array(self.robots[i].position)

    def compass(self, i: int) -> float:
        """Robot ``i``'s heading, rad in (−π, π], counter-clockwise from +x."""
        return self.robots[i].heading

    def readings(self, i: int) -> np.ndarray:
        """Robot ``i``'s eight raw proximity readings (0 … ~102, higher is closer)."""
        return self.sensors[i].read().readings

    def clearance(self, point: Sequence[float]) -> float:
        """Distance (m) from ``point`` to the nearest obstacle or wall surface."""
        return clearance_at(point, self.obstacles, self.size)


def _random_obstacles(cfg: ArenaConfig, rng: np.random.Generator, keep_clear: np.ndarray) -> np.ndarray:
    lo, hi = cfg.obstacle_size
    gap = cfg.obstacle_gap
    boxes = np.zeros((0, 4))
    for _ in range(_MAX_TRIES):
        if len(boxes) == cfg.num_obstacles:
            return boxes
        w, h = rng.uniform(lo, hi, 2)
        box = np.array(
            [rng.uniform(gap + w / 2, cfg.size - gap - w / 2), rng.uniform(gap + h / 2, cfg.size - gap - h / 2), w, h]
        )
        # Two boxes closer than ``gap`` on both axes would leave no passage between them.
        near = np.abs(boxes[:, :2] - box[:2]) < (boxes[:, 2:] + box[2:]) / 2 + gap
        if np.any(np.all(near, axis=1)):
            continue
        if any(box_distance(p, box[None, :])[0] < cfg.clearance for p in keep_clear):
            continue
        boxes = np.vstack([boxes, box])
    raise ConfigError("num_obstacles", f"could not place {cfg.num_obstacles} obstacles in a {cfg.size} m arena")


def _random_point(
    cfg: ArenaConfig, rng: np.random.Generator, boxes: np.ndarray, accept: Callable[[np.ndarray], bool]
) -> np.ndarray:
    c = cfg.clearance
    for _ in range(_MAX_TRIES):
        p = rng.uniform(c, cfg.size - c, 2)
        if clearance_at(p, boxes, cfg.size) >= c and accept(p):
            return p
    raise ConfigError("clearance", f"found no clear point {c} m from every obstacle; loosen the layout")


def _random_starts(cfg: ArenaConfig, rng: np.random.Generator, boxes: np.ndarray) -> np.ndarray:
    lo, hi = cfg.start_separation
    first = _random_point(cfg, rng, boxes, lambda p: True)
    points = [first]
    for _ in range(1, cfg.robots):
        points.append(
            _random_point(
                cfg,
                rng,
                boxes,
                lambda p: lo <= math.dist(p, first) <= hi and all(math.dist(p, q) >= cfg.clearance for q in points),
            )
        )
    headings = rng.uniform(-math.pi, math.pi, cfg.robots)
    return np.column_stack([np.array(points), headings])


def build_arena(cfg: ArenaConfig | None = None, rng: np.random.Generator | None = None) -> Arena:
    """Build the world for ``cfg``; ``rng`` draws whatever the config leaves random (default seed 0)."""
    cfg = cfg or ArenaConfig()
    rng = rng if rng is not None else np.random.default_rng(0)
    fixed = [np.asarray(s, dtype=float)[:2] for s in (cfg.starts or [])]
    if cfg.destination is not None:
        fixed.append(np.asarray(cfg.destination, dtype=float))
    keep_clear = np.array(fixed).reshape(-1, 2)
    if cfg.obstacles is not None:
        boxes = np.asarray(cfg.obstacles, dtype=float).reshape(-1, 4)
    else:
        boxes = _random_obstacles(cfg, rng, keep_clear)
    starts = np.asarray(cfg.starts, dtype=float) if cfg.starts is not None else _random_starts(cfg, rng, boxes)
    if cfg.destination is not None:
        destination = np.asarray(cfg.destination, dtype=float)
    else:
        centroid = starts[:, :2].mean(axis=0)
        destination = _random_point(cfg, rng, boxes, lambda p: math.dist(p, centroid) >= cfg.min_destination_distance)
    world = World(cfg.world, rng=rng)
    # Wall segments run one radius outside the floor, so their surfaces are exactly its edges.
    r, lo, hi = 0.01, -0.01, cfg.size + 0.01
    for a, b in (((lo, lo), (hi, lo)), ((hi, lo), (hi, hi)), ((hi, hi), (lo, hi)), ((lo, hi), (lo, lo))):
        world.add_wall(a, b, radius=r, kind=WALL_KIND)
    for x, y, w, h in boxes:
        world.add_box((x, y), (w, h), kind=OBSTACLE_KIND)
    robots = [
        DifferentialDriveRobot(world, f"robot_{i}", cfg.robot, (float(p[0]), float(p[1]), float(p[2])))
        for i, p in enumerate(starts)
    ]
    sensors = [ProximitySensors(r, cfg.proximity) for r in robots]
    return Arena(cfg, world, robots, sensors, boxes, starts, destination)
