"""``env=obstacle_avoidance``: seed 003's avoidance sub-task, one e-puck learning which of six turns clears
an obstacle (tabular Q-learning). The table it learns is what ``env=consensus``'s protocol transfers
to every robot (``controller=consensus_protocol controller.q_table=CHECKPOINT``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers import Policy
from experiments.recording import foxglove as fg
from experiments.recording.robots import Pose, RobotTap, write_scan
from experiments.tasks import register
from experiments.tasks.base import Scored, Task
from marl import caps
from robots import consensus

EPUCK_BOX = (0.074, 0.074, 0.05)  # an e-puck, m


@dataclass
class ObstacleAvoidanceEnvSchema:
    """robots.consensus.ObstacleAvoidanceEnv: seed 003's avoidance sub-task, one e-puck, 6 turns."""

    name: str = "obstacle_avoidance"
    size: float = 10.0  # m, the square arena's side
    num_obstacles: int = 3
    threshold: int = 75  # proximity reading (higher = closer) at which an obstacle must be avoided
    max_actions: int = 8  # turns per episode before it is truncated


class ObstacleAvoidanceTask(Task):
    name = "obstacle_avoidance"
    schema = ObstacleAvoidanceEnvSchema

    def robot_config(self, cfg: ObstacleAvoidanceEnvSchema) -> consensus.AvoidanceConfig:
        arena = consensus.ArenaConfig(size=cfg.size, num_obstacles=cfg.num_obstacles, robots=1)
        return consensus.AvoidanceConfig(arena=arena, threshold=cfg.threshold, max_actions=cfg.max_actions)

    def check(self, cfg: ObstacleAvoidanceEnvSchema) -> None:
        self.robot_config(cfg)  # validates itself

    def make_env(self, cfg: ObstacleAvoidanceEnvSchema, **overrides: Any) -> Any:
        return consensus.ObstacleAvoidanceEnv(self.robot_config(cfg))

    def offers(self, cfg: Any) -> frozenset[str]:
        return frozenset({caps.ONE_AGENT, caps.DISCRETE_ACTIONS, caps.DISCRETE_OBSERVATIONS})

    def details(self, cfg: ObstacleAvoidanceEnvSchema) -> dict[str, Any]:
        return {"threshold": cfg.threshold}

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        env = self.recorded(self.make_env(cfg), recorder)
        try:
            return avoidance_metrics(env, policy, seeds), None
        finally:
            env.close()

    def tap(self, env: Any, recorder: Any) -> Any:
        return AvoidanceTap(recorder)


def avoidance_metrics(env: Any, policy: Policy, seeds: list[int]) -> dict[str, Any]:
    """One threshold event per seed: how often the greedy turns clear it, in how many turns, touching nothing."""
    runs = []
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        policy.reset()
        total, done, cleared = 0.0, False, False
        while not done:
            obs, reward, cleared, truncated, info = env.step(policy.act(obs, info))
            total += float(reward)
            done = cleared or truncated
        runs.append({"cleared": cleared, "turns": info["actions"], "collisions": info["collisions"], "return": total})
    cleared_turns = [r["turns"] for r in runs if r["cleared"]]
    return {
        "return": float(np.mean([r["return"] for r in runs])),
        "clear_rate": float(np.mean([r["cleared"] for r in runs])),
        "turns_to_clear": float(np.mean(cleared_turns)) if cleared_turns else float("nan"),
        "collisions": int(sum(r["collisions"] for r in runs)),
        "episodes": len(runs),
    }


def arena_entities(arena: Any, ns: int) -> list[dict[str, Any]]:
    """seed 003's floor: the walls, the box obstacles and the destination (if any)."""
    boxes = [fg.cube(x, y, 0.0, (w, h, 0.2), fg.DARK) for x, y, w, h in arena.obstacles.tolist()]
    size = arena.size
    walls = fg.line_strip([(0, 0), (size, 0), (size, size), (0, size)], fg.DARK, 0.05, loop=True)
    destination = getattr(arena, "destination", None)
    if destination is not None:
        dx, dy = np.asarray(destination, dtype=float).tolist()
        boxes.append(fg.cube(dx, dy, 0.0, (0.3, 0.3, 0.01), fg.GREEN))
    return [fg.entity(ns, "arena", cubes=boxes, lines=[walls])]


class AvoidanceTap(RobotTap):
    """seed 003's avoidance sub-task: one e-puck; a step is a whole turn, so its time is the world's."""

    robot_size = EPUCK_BOX

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["time"])

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        return {"robot": tuple(info["pose"])}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        return arena_entities(env.unwrapped.arena, ns)

    def extra(self, env: Any, info: dict[str, Any], ns: int) -> None:
        sensors = env.unwrapped.arena.sensors[0]
        write_scan(self.recorder, "/robots/robot/scan", ns, tuple(info["pose"]), sensors, info["readings"])


TASK = register(ObstacleAvoidanceTask())
