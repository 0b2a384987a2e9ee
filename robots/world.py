"""A top-down pymunk world: static geometry, floor lines, robots and contact counting.

Units are SI throughout: metres, seconds, kilograms, radians. There is no gravity; the floor is
the x-y plane seen from above, headings are counter-clockwise from +x.

Floor lines (the tape a line follower reads) are *not* pymunk shapes. They are stored here as
polylines with a width and read only by cameras (``robots.sensors.LineCamera``), so they can
never collide with anything nor show up in a proximity query.

Collision filtering uses pymunk categories: robots are in ``ROBOT_CATEGORY``, static geometry
in ``STATIC_CATEGORY`` and any sensor (non-solid) shape someone adds should be put in
``SENSOR_CATEGORY`` so proximity rays skip it. Each robot also gets its own filter group so
its rays pass through its own body.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pymunk

from controllers.errors import ConfigError

ROBOT_COLLISION_TYPE = 1
STATIC_COLLISION_TYPE = 2

ROBOT_CATEGORY = 0b001
STATIC_CATEGORY = 0b010
SENSOR_CATEGORY = 0b100

ROBOT_KIND = "robot"
OTHER_KIND = "other"


@dataclass(frozen=True)
class WorldConfig:
    """Physics settings.

    ``dt`` is the time one ``World.step()`` advances (s); it is split into ``substeps`` equal
    pymunk steps, and robots refresh their drive command before each one. ``collision_slop``
    is the overlap pymunk tolerates (m): its default of 0.1 is meant for pixels, far too loose
    for a 35 mm robot.
    """

    dt: float = 0.05
    substeps: int = 5
    iterations: int = 10
    collision_slop: float = 0.0005
    friction: float = 0.5

    def __post_init__(self) -> None:
        if not self.dt > 0:
            raise ConfigError("dt", f"must be > 0 s, got {self.dt}")
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ConfigError("substeps", f"must be an integer >= 1, got {self.substeps}")
        if int(self.iterations) != self.iterations or self.iterations < 1:
            raise ConfigError("iterations", f"must be an integer >= 1, got {self.iterations}")
        if not self.collision_slop >= 0:
            raise ConfigError("collision_slop", f"must be >= 0 m, got {self.collision_slop}")
        if not self.friction >= 0:
            raise ConfigError("friction", f"must be >= 0, got {self.friction}")


@dataclass(frozen=True)
class FloorLine:
    """A painted line on the floor: an (N, 2) polyline in metres and its width in metres."""

    points: np.ndarray
    width: float
    closed: bool = False

    def segments(self) -> tuple[np.ndarray, np.ndarray]:
        """The segment start and end points, each (M, 2)."""
        pts = np.vstack([self.points, self.points[:1]]) if self.closed else self.points
        return pts[:-1], pts[1:]


@dataclass(frozen=True)
class FloorSegments:
    """All floor-line segments as flat arrays, for vectorised rendering.

    ``start``/``end`` are (M, 2), ``half_width`` is (M,), and ``lo``/``hi`` are each segment's
    axis-aligned bounding box (M, 2) already grown by its half width.
    """

    start: np.ndarray
    end: np.ndarray
    half_width: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


class Actuated(Protocol):
    """What the world needs from a robot: a name, its solid shape, and a per-substep hook."""

    name: str
    shape: pymunk.Shape

    def before_substep(self, dt: float) -> None: ...


class World:
    """A pymunk ``Space`` with no gravity, stepped at a fixed ``dt`` in ``substeps``.

    Nothing in the physics is random, so two worlds built and driven the same way give
    identical poses. ``rng`` is the one source of randomness for anything living in the world
    (sensor noise, start poses); pass a seeded Generator for reproducible runs.

    ``contacts[robot][kind]`` counts contact *begins* (each new touch once) between a robot and
    shapes of that kind since ``reset_contacts()``: ``"wall"``, ``"shelf"`` or any kind given
    to ``add_wall``/``add_box``, ``"robot"`` for another robot, ``"other"`` for shapes the
    world did not make. ``touching[robot][kind]`` is how many such shapes it touches now.
    """

    def __init__(self, config: WorldConfig | None = None, rng: np.random.Generator | None = None) -> None:
        self.config = config or WorldConfig()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.iterations = int(self.config.iterations)
        self.space.collision_slop = self.config.collision_slop
        self.time = 0.0
        self.steps = 0
        self.robots: dict[str, Actuated] = {}
        self.contacts: dict[str, Counter[str]] = {}
        self.touching: dict[str, Counter[str]] = {}
        self.floor_lines: list[FloorLine] = []
        self._floor_cache: FloorSegments | None = None
        self._kinds: dict[pymunk.Shape, str] = {}
        self._robot_of: dict[pymunk.Shape, str] = {}
        self._next_group = 1
        self.space.on_collision(ROBOT_COLLISION_TYPE, None, begin=self._on_begin, separate=self._on_separate)

    # -- static geometry -------------------------------------------------------------------

    def add_wall(
        self, a: Sequence[float], b: Sequence[float], radius: float = 0.01, kind: str = "wall"
    ) -> pymunk.Segment:
        """A static segment from ``a`` to ``b`` (m) with rounded ends of ``radius`` (m)."""
        if not radius >= 0:
            raise ConfigError("radius", f"wall radius must be >= 0 m, got {radius}")
        shape = pymunk.Segment(self.space.static_body, tuple(a), tuple(b), radius)
        return self._add_static(shape, kind)

    def add_box(
        self, center: Sequence[float], size: Sequence[float], angle: float = 0.0, kind: str = "shelf"
    ) -> pymunk.Poly:
        """A static rectangle of ``size`` = (width, height) m centred on ``center``, rotated by ``angle`` rad."""
        w, h = float(size[0]), float(size[1])
        if not (w > 0 and h > 0):
            raise ConfigError("size", f"box sides must be > 0 m, got {tuple(size)}")
        corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2.0
        c, s = np.cos(angle), np.sin(angle)
        world_corners = corners @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=float)
        shape = pymunk.Poly(self.space.static_body, [tuple(p) for p in world_corners])
        return self._add_static(shape, kind)

    def _add_static(self, shape: pymunk.Shape, kind: str) -> pymunk.Shape:
        shape.collision_type = STATIC_COLLISION_TYPE
        shape.filter = pymunk.ShapeFilter(categories=STATIC_CATEGORY)
        shape.friction = self.config.friction
        self._kinds[shape] = kind
        self.space.add(shape)
        return shape

    def kind_of(self, shape: pymunk.Shape) -> str:
        """The kind string of a shape: its static kind, ``"robot"``, or ``"other"``."""
        if shape in self._robot_of:
            return ROBOT_KIND
        return self._kinds.get(shape, OTHER_KIND)

    # -- floor lines -----------------------------------------------------------------------

    def add_floor_line(
        self, points: Sequence[Sequence[float]] | np.ndarray, width: float, closed: bool = False
    ) -> None:
        """Paint a polyline of (N >= 2, 2) points (m) and ``width`` (m) on the floor; closed joins last to first."""
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
            raise ConfigError("points", f"a floor line needs an (N >= 2, 2) array, got shape {pts.shape}")
        if not width > 0:
            raise ConfigError("width", f"floor line width must be > 0 m, got {width}")
        self.floor_lines.append(FloorLine(pts.copy(), float(width), closed))
        self._floor_cache = None

    def clear_floor_lines(self) -> None:
        self.floor_lines.clear()
        self._floor_cache = None

    def floor_segments(self) -> FloorSegments:
        """Every floor-line segment as flat arrays, built once and cached until the lines change."""
        if self._floor_cache is None:
            starts, ends, half = [], [], []
            for line in self.floor_lines:
                a, b = line.segments()
                starts.append(a)
                ends.append(b)
                half.append(np.full(len(a), line.width / 2.0))
            start = np.concatenate(starts) if starts else np.zeros((0, 2))
            end = np.concatenate(ends) if ends else np.zeros((0, 2))
            hw = np.concatenate(half) if half else np.zeros(0)
            lo = np.minimum(start, end) - hw[:, None]
            hi = np.maximum(start, end) + hw[:, None]
            self._floor_cache = FloorSegments(start, end, hw, lo, hi)
        return self._floor_cache

    # -- robots ----------------------------------------------------------------------------

    def attach(self, robot: Actuated) -> int:
        """Register a robot (before its body and shape go into ``space``); returns its filter group."""
        if robot.name in self.robots:
            raise ConfigError("name", f"a robot named {robot.name!r} is already in the world")
        self.robots[robot.name] = robot
        self.contacts[robot.name] = Counter()
        self.touching[robot.name] = Counter()
        self._robot_of[robot.shape] = robot.name
        robot.shape.collision_type = ROBOT_COLLISION_TYPE
        group = self._next_group
        self._next_group += 1
        return group

    def reset_contacts(self) -> None:
        """Zero the contact counts (what is touching now is kept)."""
        for counter in self.contacts.values():
            counter.clear()

    def _on_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        # With only a (ROBOT, wildcard) handler pymunk calls it once per robot in a robot-robot
        # touch, each time with that robot's shape first, so counting shapes[0] counts both.
        own, other = arbiter.shapes
        name = self._robot_of.get(own)
        if name is not None:
            kind = self.kind_of(other)
            self.contacts[name][kind] += 1
            self.touching[name][kind] += 1

    def _on_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        own, other = arbiter.shapes
        name = self._robot_of.get(own)
        if name is not None:
            kind = self.kind_of(other)
            if self.touching[name][kind] > 0:
                self.touching[name][kind] -= 1

    # -- time ------------------------------------------------------------------------------

    def step(self) -> None:
        """Advance by ``config.dt`` seconds: ``substeps`` pymunk steps, each after a drive update."""
        h = self.config.dt / self.config.substeps
        robots = list(self.robots.values())
        for _ in range(int(self.config.substeps)):
            for robot in robots:
                robot.before_substep(h)
            self.space.step(h)
        self.steps += 1
        self.time = self.steps * self.config.dt
