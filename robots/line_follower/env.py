"""Seed 002's line-following task as a Gymnasium environment, plus an episode runner for its metrics.

One ``step`` is one camera frame: the wheel command is held for ``1 / control_hz`` s of physics
(split into ``substeps`` pymunk steps), then the camera renders the floor and the perception
pipeline turns the image into the line's offset in [−1, 1] and the discrete state
``int((offset + 1) / (2 / num_states))``; a lost line is the extra state ``num_states``.

Reward is ``1 − 2|offset|``, or ``LOST_REWARD`` (−10) when the line is lost, which ends the
episode. A lap ends it too: the robot centre crossing the start line once it has travelled at
least ``lap_fraction`` of the track's length along the line, so leaving the start or passing the
figure eight's crossing never counts. Reaching ``max_lap_s`` truncates the episode.

Actions come in two variants (``action``): ``index`` (the default), ``Discrete(num_actions)`` on
the seed's map ``p = a / (num_actions − 1) · 2 − 1``, left wheel ``base − turn·p``, right
``base + turn·p``; or ``wheels``, a ``Box`` of (left, right) wheel speeds in rad/s, clipped to
the robot's limit, for continuous controllers such as PID.

``info`` carries the physical quantities (offset, pose, time, lap progress, the ground-truth
distance to the line), so hand-written controllers never need the camera or the physics. It
holds finite numbers only: while the line is lost ``offset`` is 0 and ``line_lost`` True;
``lap_time`` is 0 until ``lap_complete``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from controllers.errors import ConfigError
from robots.drive import EPUCK, PIONEER_P3DX, DifferentialDriveRobot, DriveParams
from robots.line_follower.perception import (
    PerceptionConfig,
    action_to_wheel_speeds,
    check_table_size,
    line_offset,
    offset_to_state,
)
from robots.line_follower.tracks import TRACK_NAMES, Track, make_track
from robots.sensors import EPUCK_CAMERA, P3DX_CAMERA, LineCamera, LineCameraConfig
from robots.world import World, WorldConfig

LOST_REWARD = -10.0
ACTIONS = ("index", "wheels")

# Robot preset name -> (drive parameters, the camera footprint sized for it).
ROBOTS: dict[str, tuple[DriveParams, LineCameraConfig]] = {
    "p3dx": (PIONEER_P3DX, P3DX_CAMERA),
    "epuck": (EPUCK, EPUCK_CAMERA),
}


@dataclass(frozen=True)
class LineFollowerConfig:
    """The task's settings, SI units (wheel speeds in rad/s).

    ``base_speed`` 3.0 rad/s drives the Pioneer at 0.29 m/s: a lap of the default 1.5 m circle in
    about 32 s, as the seed's 32–36 s. ``turn_speed`` scales the steering part of the action map:
    at 1.5 rad/s the figure eight's 1 m lobes need p = 1/3, one notch off centre of the 7 actions,
    the tightest action turns on a 0.33 m radius, and 3 to 9 actions all lap every track.
    ``max_lap_s`` None means three times the lap at ``base_speed`` along the line. The start pose
    is the track's, moved uniformly by up to ``start_noise_pos`` m in x and y and
    ``start_noise_heading`` rad in heading. ``camera_noise`` is the pixel noise std (grey levels)
    and overrides ``camera.noise_std``; ``camera`` None takes the robot preset's footprint.
    """

    track: str = "circle"
    num_states: int = 7
    num_actions: int = 7
    robot: str = "p3dx"
    base_speed: float = 3.0
    turn_speed: float = 1.5
    control_hz: float = 30.0
    substeps: int = 5
    max_lap_s: float | None = None
    lap_fraction: float = 0.75
    start_noise_pos: float = 0.03
    start_noise_heading: float = 0.1
    camera_noise: float = 0.0
    action: str = "index"  # index: the seed's discrete actions; wheels: (left, right) wheel speeds, rad/s
    camera: LineCameraConfig | None = None
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)

    def __post_init__(self) -> None:
        validate(self)


def _require(key: str, ok: bool, allowed: str, value: object) -> None:
    if not ok:
        raise ConfigError(key, f"must be {allowed}, got {value!r}")


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def validate(cfg: LineFollowerConfig) -> LineFollowerConfig:
    """Check every field; raises ``ConfigError`` naming the first bad key. Returns ``cfg``."""
    check_table_size("num_states", cfg.num_states)
    check_table_size("num_actions", cfg.num_actions)
    if cfg.track not in TRACK_NAMES:
        raise ConfigError("track", f"unknown track {cfg.track!r}; choose one of {', '.join(TRACK_NAMES)}")
    if cfg.action not in ACTIONS:
        raise ConfigError("action", f"must be one of {', '.join(ACTIONS)} (got {cfg.action!r})")
    if cfg.robot not in ROBOTS:
        raise ConfigError("robot", f"unknown robot {cfg.robot!r}; choose one of {', '.join(ROBOTS)}")
    for key in ("base_speed", "turn_speed", "control_hz"):
        value = getattr(cfg, key)
        _require(key, _is_number(value) and value > 0, "a finite number > 0", value)
    s = cfg.substeps
    _require("substeps", isinstance(s, int) and not isinstance(s, bool) and s >= 1, "an integer >= 1", s)
    m = cfg.max_lap_s
    _require("max_lap_s", m is None or (_is_number(m) and m > 0), "None or a number > 0 (s)", m)
    f = cfg.lap_fraction
    _require("lap_fraction", _is_number(f) and 0 < f < 1, "in (0, 1)", f)
    for key in ("start_noise_pos", "start_noise_heading", "camera_noise"):
        value = getattr(cfg, key)
        _require(key, _is_number(value) and value >= 0, "a finite number >= 0", value)
    return cfg


class LineFollowerEnv(gym.Env):
    """A Pioneer (or e-puck) following a floor line with a forward camera; see the module docstring.

    Observation ``Discrete(num_states + 1)``, the last index meaning the line is lost; action
    ``Discrete(num_actions)``, or (``action="wheels"``) a ``Box`` of two wheel speeds in rad/s.
    ``last_image`` is the latest camera frame (uint8, H × W) and ``render()`` returns it as RGB
    when ``render_mode="rgb_array"``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, config: LineFollowerConfig | None = None, render_mode: str | None = None) -> None:
        self.config = validate(config or LineFollowerConfig())
        c = self.config
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                "render_mode", f"must be None or one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": c.control_hz}
        self.params, preset_camera = ROBOTS[c.robot]
        track = make_track(c.track)
        # The lap sensor sees the robot's body, not just its centre: a robot running a little to
        # one side of the line (as a look-ahead camera makes it on curves) still trips it.
        half = max(track.start_line_half_length, self.params.radius)
        self.track: Track = Track(track.name, track.points, track.width, start_line_half_length=half)
        self.camera_config = replace(c.camera or preset_camera, noise_std=float(c.camera_noise))
        self.dt = 1.0 / c.control_hz
        self.nominal_lap_s = self.track.length / (self.params.wheel_radius * c.base_speed)
        self.max_episode_s = c.max_lap_s if c.max_lap_s is not None else 3.0 * self.nominal_lap_s
        self.observation_space = spaces.Discrete(c.num_states + 1)
        if c.action == "wheels":
            limit = self.params.max_wheel_speed
            self.action_space: spaces.Space = spaces.Box(-limit, limit, shape=(2,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(c.num_actions)
        self._world_config = WorldConfig(dt=self.dt, substeps=c.substeps)
        self._build(self.track.start_pose)
        self.last_image = self.camera.render()

    def _build(self, pose: tuple[float, float, float]) -> None:
        # A fresh world per episode: pymunk's joints carry warm-start impulses that would leak between episodes.
        self.world = World(self._world_config, rng=self.np_random)
        self.track.add_to(self.world)
        self.robot = DifferentialDriveRobot(self.world, "robot", self.params, pose)
        self.camera = LineCamera(self.robot, self.camera_config)
        self._steps = 0
        self._arc = self.track.arc_position(pose[:2])
        self._travelled = 0.0
        self._lap_time: float | None = None

    @property
    def time(self) -> float:
        """Seconds since the episode began."""
        return self._steps * self.dt

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        c = self.config
        x, y, heading = self.track.start_pose
        dx, dy = self.np_random.uniform(-c.start_noise_pos, c.start_noise_pos, 2)
        dh = self.np_random.uniform(-c.start_noise_heading, c.start_noise_heading)
        self._build((x + float(dx), y + float(dy), math.remainder(heading + float(dh), math.tau)))
        offset = self._observe()
        return offset_to_state(offset, c.num_states), self._info(offset, lap_complete=False)

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
        """Drive one frame: the discrete ``action``'s wheel speeds, or (``action="wheels"``) the given ones."""
        if self.config.action == "wheels":
            return self._wheels(action)
        n = self.config.num_actions
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action.item()
        if isinstance(action, bool) or not isinstance(action, int | np.integer) or not 0 <= action < n:
            raise ValueError(f"action: must be an integer in [0, {n - 1}], got {action!r}")
        left, right = action_to_wheel_speeds(int(action), n, self.config.base_speed, self.config.turn_speed)
        return self._advance(left, right)

    def _wheels(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
        """Drive one frame with (left, right) wheel speeds in rad/s, clipped to the robot's limit."""
        try:
            wheels = np.asarray(action, dtype=float)
        except (TypeError, ValueError):
            wheels = np.full(1, np.nan)
        if wheels.shape != (2,) or not np.all(np.isfinite(wheels)):
            raise ValueError(f"action: must be two finite wheel speeds (left, right) in rad/s, got {action!r}")
        return self._advance(float(wheels[0]), float(wheels[1]))

    def _advance(self, left: float, right: float) -> tuple[int, float, bool, bool, dict[str, Any]]:
        c = self.config
        before = self.robot.position
        self.robot.set_wheel_speeds(left, right)
        self.world.step()
        self._steps += 1
        after = self.robot.position
        arc = self.track.arc_position(after, hint=self._arc)
        self._travelled += self.track.progress(self._arc, arc)
        self._arc = arc
        offset = self._observe()
        lost = offset is None
        lap = self._travelled >= c.lap_fraction * self.track.length and self.track.crossed_start_line(before, after)
        if lap:
            self._lap_time = self.time
        reward = LOST_REWARD if offset is None else 1.0 - 2.0 * abs(offset)
        terminated = lost or lap
        truncated = not terminated and self.time >= self.max_episode_s - 1e-9
        return offset_to_state(offset, c.num_states), reward, terminated, truncated, self._info(offset, lap)

    def _observe(self) -> float | None:
        rng = self.np_random if self.camera_config.noise_std > 0 else None
        self.last_image = self.camera.render(rng)
        return line_offset(self.last_image, self.config.perception)

    def _point_at(self, arc: float) -> np.ndarray:
        t = self.track
        seg = min(int(np.searchsorted(t.cumulative, arc, side="right")) - 1, len(t.seg_length) - 1)
        frac = (arc - t.cumulative[seg]) / max(t.seg_length[seg], 1e-18)
        return t.seg_start[seg] + frac * (t.seg_end[seg] - t.seg_start[seg])

    def distance_to_line(self) -> float:
        """Ground-truth distance (m) from the robot centre to the line, on the branch being travelled."""
        return float(np.hypot(*(np.asarray(self.robot.position) - self._point_at(self._arc))))

    def _info(self, offset: float | None, lap_complete: bool) -> dict[str, Any]:
        return {
            "offset": 0.0 if offset is None else offset,  # info holds finite numbers: see line_lost
            "line_lost": offset is None,
            "state": offset_to_state(offset, self.config.num_states),
            "pose": self.robot.pose,
            "wheel_speeds": self.robot.wheel_speeds,
            "time": self.time,
            "arc_position": self._arc,
            "progress": self._travelled / self.track.length,
            "lap_complete": lap_complete,
            "lap_time": self._lap_time if lap_complete and self._lap_time is not None else 0.0,  # see lap_complete
            "distance_to_line": self.distance_to_line(),
        }

    def render(self) -> np.ndarray | None:
        """The camera frame as an RGB (H, W, 3) uint8 array in ``rgb_array`` mode, else None."""
        if self.render_mode != "rgb_array":
            return None
        return np.repeat(self.last_image[:, :, None], 3, axis=2)


class LinePolicy(Protocol):
    """A policy for ``run_episode``: ``act`` returns the env's action (an index, or wheel speeds on ``wheels``)."""

    def act(self, obs: Any, info: dict[str, Any]) -> Any: ...

    def reset(self) -> None: ...


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if values else float("nan")


def run_episode(env: LineFollowerEnv, policy: LinePolicy, seed: int | None = None) -> dict[str, Any]:
    """Run one episode and return its metrics.

    ``mean_abs_offset`` is over the frames where the line is seen (NaN if none),
    ``mean_distance_to_line``/``max_distance_to_line`` (m) over every frame after the start;
    ``lap_time`` (s) is None without a lap (``info`` has 0 there, and ``lap_complete`` False).
    Also ``steps``, ``line_lost``, ``truncated``, ``return`` (summed reward) and ``progress``
    (laps travelled).
    """
    obs, info = env.reset(seed=seed)
    policy.reset()
    offsets: list[float] = []
    distances: list[float] = []
    total, steps = 0.0, 0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
        steps += 1
        total += reward
        distances.append(info["distance_to_line"])
        if not info["line_lost"]:
            offsets.append(abs(info["offset"]))
    return {
        "mean_abs_offset": _mean(offsets),
        "lap_complete": bool(info["lap_complete"]),
        "lap_time": info["lap_time"] if info["lap_complete"] else None,
        "steps": steps,
        "line_lost": bool(info["line_lost"]),
        "truncated": bool(truncated),
        "return": total,
        "progress": info["progress"],
        "mean_distance_to_line": _mean(distances),
        "max_distance_to_line": max(distances, default=float("nan")),
    }
