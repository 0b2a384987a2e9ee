"""Seed 003's obstacle-avoidance sub-task, learnt by one e-puck, as a Gymnasium environment.

An episode is one *threshold event*. ``reset`` builds an arena (a fresh random layout per reset
unless the config fixes it) and places the robot in front of a random obstacle or wall, facing
it at an incidence of up to ``max_incidence_deg`` and close enough that the obstacle threshold
holds. Each ``step`` executes one of the six turns (``robots.consensus.turns.Maneuver``: spin in
place by 35°, 55° or 100° left or right, then drive ``forward_distance`` straight ahead — the
robot's forward wander between decisions). The reward is the seed's: +1 when the threshold no
longer holds after the action, which ends the episode (terminated), −1 while it still holds.
After ``max_actions`` actions without clearing, the episode is truncated.

Observation ``MultiDiscrete([4] * 8)``: each sensor's level index (25 → 0, 50 → 1, 75 → 2,
100 → 3). ``info`` carries the physical quantities: raw ``readings``, discretised ``levels``,
``pose`` (x m, y m, heading rad), ``collisions`` (contact begins with anything this episode,
counted by the physics; the rays alone could miss a touch between them), ``touching`` (any
reading over 100, the seed's collision test), ``blocked``, ``actions`` taken and ``time`` (s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from controllers.errors import ConfigError
from robots.consensus.arena import Arena, ArenaConfig, build_arena
from robots.consensus.turns import (
    LEVELS,
    NUM_ACTIONS,
    NUM_SENSORS,
    Maneuver,
    check_threshold,
    level_index,
    threshold_holds,
)
from robots.drive import DifferentialDriveRobot
from robots.sensors import discretise_proximity

_MAX_PLACEMENT_TRIES = 500


@dataclass(frozen=True)
class AvoidanceConfig:
    """The sub-task's settings. Lengths in m, angles in degrees, times in s.

    ``arena`` must hold one robot; its start pose is replaced at every reset. ``start_gap`` is
    the range of the distance along the heading from the body to the faced surface, and
    ``wall_fraction`` the chance the faced surface is an arena wall rather than an obstacle box.
    ``fixed_layout`` keeps the layout drawn at the first reset instead of drawing one per reset.
    """

    arena: ArenaConfig = field(default_factory=lambda: ArenaConfig(robots=1))
    threshold: int = 75
    forward_distance: float = 0.1
    max_actions: int = 8
    max_incidence_deg: float = 70.0
    start_gap: tuple[float, float] = (0.005, 0.06)
    wall_fraction: float = 0.25
    fixed_layout: bool = False

    def __post_init__(self) -> None:
        check_threshold(self.threshold)
        if self.arena.robots != 1:
            raise ConfigError("arena.robots", f"the avoidance sub-task drives one robot, got {self.arena.robots}")
        if not (isinstance(self.forward_distance, int | float) and 0 <= self.forward_distance <= 1.0):
            raise ConfigError("forward_distance", f"must be in [0, 1] m, got {self.forward_distance!r}")
        if isinstance(self.max_actions, bool) or not isinstance(self.max_actions, int) or self.max_actions < 1:
            raise ConfigError("max_actions", f"must be an integer >= 1, got {self.max_actions!r}")
        if not 0 <= self.max_incidence_deg < 90:
            raise ConfigError("max_incidence_deg", f"must be in [0, 90), got {self.max_incidence_deg!r}")
        lo, hi = self.start_gap
        if not 0 <= lo <= hi:
            raise ConfigError("start_gap", f"must be a (min, max) pair with 0 <= min <= max m, got {self.start_gap!r}")
        if not 0 <= self.wall_fraction <= 1:
            raise ConfigError("wall_fraction", f"must be in [0, 1], got {self.wall_fraction!r}")


class ObstacleAvoidanceEnv(gym.Env):
    """One e-puck learning which turn clears the obstacle threshold; see the module docstring."""

    metadata = {"render_modes": []}

    def __init__(self, config: AvoidanceConfig | None = None) -> None:
        self.config = config or AvoidanceConfig()
        self.observation_space = spaces.MultiDiscrete([len(LEVELS)] * NUM_SENSORS)
        self.action_space = spaces.Discrete(NUM_ACTIONS)
        self.arena: Arena | None = None
        self._layout: ArenaConfig | None = None
        self._actions = 0
        self._readings = np.zeros(NUM_SENSORS)

    @property
    def robot(self) -> DifferentialDriveRobot:
        assert self.arena is not None, "call reset() first"
        return self.arena.robots[0]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        if self._layout is None or not self.config.fixed_layout or seed is not None:
            self.arena = build_arena(self.config.arena, self.np_random)
            self._layout = replace(self.config.arena, obstacles=self.arena.obstacles.tolist())
        else:
            # Same layout, fresh world: pymunk's joints keep warm-start impulses between episodes.
            self.arena = build_arena(self._layout, self.np_random)
        self._place_blocked()
        self.arena.world.reset_contacts()
        self._actions = 0
        self._readings = self.arena.readings(0)
        return level_index(self._readings), self._info(blocked=True)

    def _place_blocked(self) -> None:
        arena, c = self.arena, self.config
        assert arena is not None
        rng = self.np_random
        radius = arena.config.robot.radius
        for _ in range(_MAX_PLACEMENT_TRIES):
            point, normal = self._surface_point(rng)
            heading = math.atan2(-normal[1], -normal[0]) + math.radians(rng.uniform(-1, 1) * c.max_incidence_deg)
            gap = rng.uniform(*c.start_gap)
            centre = point - (radius + gap) * np.array([math.cos(heading), math.sin(heading)])
            if arena.clearance(centre) < radius + 0.001:
                continue
            self.robot.reset((float(centre[0]), float(centre[1]), math.remainder(heading, math.tau)))
            if threshold_holds(arena.readings(0), c.threshold):
                return
        raise ConfigError("start_gap", "could not place the robot where the obstacle threshold holds")

    def _surface_point(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """A uniform point on a random obstacle's outline (or, sometimes, a wall) and its outward normal."""
        arena = self.arena
        assert arena is not None
        size = arena.size
        if len(arena.obstacles) == 0 or rng.random() < self.config.wall_fraction:
            side, t = int(rng.integers(4)), rng.uniform(0.1, size - 0.1)
            points = ((t, 0.0), (size, t), (t, size), (0.0, t))
            normals = ((0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (1.0, 0.0))
            return np.array(points[side]), np.array(normals[side])
        x, y, w, h = arena.obstacles[int(rng.integers(len(arena.obstacles)))]
        t = rng.uniform(0.0, 2 * (w + h))
        if t < w:
            return np.array([x - w / 2 + t, y - h / 2]), np.array([0.0, -1.0])
        t -= w
        if t < h:
            return np.array([x + w / 2, y - h / 2 + t]), np.array([1.0, 0.0])
        t -= h
        if t < w:
            return np.array([x + w / 2 - t, y + h / 2]), np.array([0.0, 1.0])
        return np.array([x - w / 2, y + h / 2 - (t - w)]), np.array([-1.0, 0.0])

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Execute one turn-then-drive action; +1 and the end if the threshold cleared, else −1."""
        if self.arena is None:
            raise RuntimeError("step() before reset()")
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action.item()
        if isinstance(action, bool) or not isinstance(action, int | np.integer) or not 0 <= action < NUM_ACTIONS:
            raise ValueError(f"action: must be an integer in [0, {NUM_ACTIONS - 1}], got {action!r}")
        world, robot = self.arena.world, self.robot
        maneuver = Maneuver(int(action), robot.heading, robot.params, world.config.dt, self.config.forward_distance)
        sensors = self.arena.sensors[0]
        while (wheels := maneuver.command(*robot.pose, readings=sensors.read().readings)) is not None:
            robot.set_wheel_speeds(*wheels)
            world.step()
        robot.set_wheel_speeds(0.0, 0.0)
        self._actions += 1
        self._readings = self.arena.readings(0)
        blocked = threshold_holds(self._readings, self.config.threshold)
        truncated = blocked and self._actions >= self.config.max_actions
        return level_index(self._readings), (-1.0 if blocked else 1.0), not blocked, truncated, self._info(blocked)

    def _info(self, blocked: bool) -> dict[str, Any]:
        assert self.arena is not None
        return {
            "readings": self._readings.copy(),
            "levels": discretise_proximity(self._readings),
            "pose": self.robot.pose,
            "collisions": int(sum(self.arena.world.contacts[self.robot.name].values())),
            "touching": bool(np.any(self._readings > 100.0)),
            "blocked": blocked,
            "actions": self._actions,
            "time": self.arena.world.time,
        }
