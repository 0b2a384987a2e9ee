"""``env=line_follower``: seed 002's line-following robot, a camera and tabular Q-learning (or PID, rule-based).

A policy is scored over episodes from a perturbed start pose: mean |offset|, laps completed, lap
time, the ground-truth distance to the line. PID and rule-based drive the robot's wheels
(``env.action=wheels``, set for them); learners take the seed's discrete actions.
``docs/tasks/line_follower.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from controllers import Policy
from controllers.line_following import PIDLineFollower, PIDParams, RuleBasedLineFollower, RuleBasedParams
from experiments.recording import foxglove as fg
from experiments.recording.robots import Pose, RobotTap
from experiments.tasks import register
from experiments.tasks.base import ControllerSpec, Scored, Task, with_overrides
from marl import caps
from robots import line_follower
from robots.line_follower import LineFollowerEnv, run_episode


@dataclass
class LineFollowerEnvSchema:
    """robots.line_follower.LineFollowerConfig's scalar keys (its camera and perception keep their defaults)."""

    name: str = "line_follower"
    track: str = "circle"  # circle, oval or eight
    num_states: int = 7  # odd, >= 3; the lost line is one more state
    num_actions: int = 7  # odd, >= 3
    robot: str = "p3dx"  # p3dx or epuck
    base_speed: float = 3.0  # rad/s of each wheel
    turn_speed: float = 1.5  # rad/s: the steering part of the action map
    control_hz: float = 30.0  # camera frames (and decisions) per second
    substeps: int = 5
    max_lap_s: float | None = None  # None: three times the lap at base_speed
    lap_fraction: float = 0.75  # of the track travelled before the start line counts a lap
    start_noise_pos: float = 0.03  # m, uniform +- in x and y
    start_noise_heading: float = 0.1  # rad, uniform +-
    camera_noise: float = 0.0  # grey levels
    action: str = "index"  # index: the seed's discrete actions; wheels: (left, right) wheel speeds, rad/s


@dataclass
class PIDSchema(PIDParams):
    """PID on the line offset (controllers/line_following.py); the base speed is the env's."""

    name: str = "pid"


@dataclass
class RuleBasedSchema(RuleBasedParams):
    """Three-zone line following (controllers/line_following.py); the base speed is the env's."""

    name: str = "rule_based"


def params(cfg: Any) -> dict[str, Any]:
    return {k: v for k, v in vars(cfg).items() if k != "name"}


def pid(cfg: Any, env: LineFollowerEnvSchema) -> Policy:
    return PIDLineFollower(**params(cfg), dt=1.0 / env.control_hz, base_speed=env.base_speed)


def rule_based(cfg: Any, env: LineFollowerEnvSchema) -> Policy:
    return RuleBasedLineFollower(**params(cfg), base_speed=env.base_speed)


WHEELS = {"action": "wheels"}


class LineFollowerTask(Task):
    name = "line_follower"
    schema = LineFollowerEnvSchema
    controllers = {
        "pid": ControllerSpec(PIDSchema, pid, WHEELS),
        "rule_based": ControllerSpec(RuleBasedSchema, rule_based, WHEELS),
    }
    benchmark = "env steps/s at the camera's resolution, under PID"

    def robot_config(self, cfg: LineFollowerEnvSchema) -> line_follower.LineFollowerConfig:
        return line_follower.LineFollowerConfig(**self.fields(cfg))  # validates itself

    def check(self, cfg: LineFollowerEnvSchema) -> None:
        self.robot_config(cfg)

    def make_env(self, cfg: LineFollowerEnvSchema, **overrides: Any) -> Any:
        return LineFollowerEnv(self.robot_config(cfg))

    def offers(self, cfg: LineFollowerEnvSchema) -> frozenset[str]:
        discrete = {caps.DISCRETE_ACTIONS} if cfg.action == "index" else set()
        return frozenset({caps.ONE_AGENT, caps.DISCRETE_OBSERVATIONS, *discrete})

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        env = self.recorded(self.make_env(cfg), recorder)
        try:
            return line_follower_metrics(env, policy, seeds), None
        finally:
            env.close()

    def tap(self, env: Any, recorder: Any) -> Any:
        return LineFollowerTap(recorder)

    def replay(self, recording: Any, out: Path) -> tuple[dict[str, Any], list[str], bool]:
        """The live run's scoring on the recorded steps, played back; the robot's path."""
        from experiments.recording import rebuild
        from experiments.recording.playback import Replayer

        _, written, _ = super().replay(recording, out)
        env = rebuild.playback(recording, multi=False)
        metrics = line_follower_metrics(env, Replayer(), list(range(len(env._episodes))))
        return rebuild.header(recording) | metrics, written, True

    def bench(self, cfg: DictConfig, env_cfg: LineFollowerEnvSchema, folder: Path) -> dict[str, Any]:
        print(f"timing {cfg.steps} steps of env=line_follower ({env_cfg.track}, PID) ...")
        env = self.make_env(with_overrides(env_cfg, WHEELS))
        result = bench_line_follower(env, env_cfg, cfg.steps, cfg.seed)
        print(f"  LineFollowerEnv   {result['steps_per_s']:9.0f} steps/s  (camera {result['camera']} px)")
        return result


def line_follower_metrics(env: LineFollowerEnv, policy: Policy, seeds: list[int]) -> dict[str, Any]:
    """Episodes from the perturbed start pose: mean |offset|, laps completed (success), lap time."""
    runs = [run_episode(env, policy, seed) for seed in seeds]
    laps = [r["lap_time"] for r in runs if r["lap_complete"]]
    return {
        "return": float(np.mean([r["return"] for r in runs])),
        "mean_abs_offset": float(np.nanmean([r["mean_abs_offset"] for r in runs])),
        "success_rate": float(np.mean([r["lap_complete"] for r in runs])),
        "lap_time": float(np.mean(laps)) if laps else float("nan"),
        "line_lost_rate": float(np.mean([r["line_lost"] for r in runs])),
        "mean_distance_to_line": float(np.mean([r["mean_distance_to_line"] for r in runs])),
        "episodes": len(runs),
    }


def bench_line_follower(env: LineFollowerEnv, env_cfg: Any, steps: int, seed: int) -> dict[str, Any]:
    """Env steps/s under the PID controller (camera render, perception, physics), resets included."""
    policy = PIDLineFollower(dt=1.0 / env_cfg.control_hz, base_speed=env_cfg.base_speed)
    try:
        obs, info = env.reset(seed=seed)
        policy.reset()
        episodes = 0
        start = time.perf_counter()
        for _ in range(steps):
            obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
            if terminated or truncated:
                episodes += 1
                obs, info = env.reset(seed=seed + episodes)
                policy.reset()
        wall = time.perf_counter() - start
        camera = env.camera_config
    finally:
        env.close()
    resolution = f"{camera.width_px}x{camera.height_px}"
    return {"steps_per_s": steps / wall, "episodes": episodes, "camera": resolution, "control_hz": env_cfg.control_hz}


class LineFollowerTap(RobotTap):
    robot_size = (0.4, 0.35, 0.25)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["time"])

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        return {"robot": tuple(info["pose"])}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        track = env.unwrapped.track
        return [fg.entity(ns, "track", lines=[fg.line_strip(track.points, fg.DARK, track.width, loop=True)])]

    def extra(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self.recorder.write("/camera", "foxglove.RawImage", ns, fg.raw_image(ns, env.unwrapped.last_image))


TASK = register(LineFollowerTask())
