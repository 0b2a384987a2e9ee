"""Episodes on the highway and the metrics they report, identical for the SUMO and highway-env backends.

Metrics come from ``info`` (the physical quantities), never from the learned observation, so a
policy can be compared across simulators: ``env.backend=sumo`` against ``env.backend=highway_env``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv

from controllers import Policy


@dataclass
class HighwayTrajectory:
    """Every step of one episode: the vehicles on the road (their number may change) and the agents' ids."""

    step_length: float
    times: list[float] = field(default_factory=list)
    ids: list[np.ndarray] = field(default_factory=list)  # each vehicle's number in the episode
    x: list[np.ndarray] = field(default_factory=list)
    lane: list[np.ndarray] = field(default_factory=list)  # 1 right, 2 left
    speed: list[np.ndarray] = field(default_factory=list)
    is_agent: list[np.ndarray] = field(default_factory=list)

    def record(self, info: dict[str, Any]) -> None:
        self.times.append(info["time"])
        self.ids.append(info["vehicle_index"])
        self.x.append(info["vehicle_x"])
        self.lane.append(info["vehicle_lane"])
        self.speed.append(info["vehicle_speed"])
        self.is_agent.append(info["vehicle_is_agent"])


def run_highway_episode(env: Any, policy: Policy, seed: int) -> tuple[dict[str, Any], HighwayTrajectory]:
    """One episode of a highway env (Gymnasium or PettingZoo) under ``policy``: its metrics and trajectory."""
    multi = isinstance(env, ParallelEnv)
    trajectory = HighwayTrajectory(env.task.cfg.step_length)
    policy.reset()
    obs, info = env.reset(seed=seed)
    infos = info if multi else {"agent_0": info}
    agents = list(infos)
    trajectory.record(infos[agents[0]])
    returns = dict.fromkeys(agents, 0.0)
    speeds, lanes_changed = [], dict.fromkeys(agents, 0)
    last_lane = {a: infos[a]["lane"] for a in agents}
    done, steps, terminated = False, 0, False
    while not done:
        obs, reward, term, trunc, info = env.step(policy.act(obs, info))
        steps += 1
        if multi:
            infos, rewards = info, reward
            terminated, done = any(term.values()), not env.agents
        else:
            infos, rewards = {"agent_0": info}, {"agent_0": reward}
            terminated, done = term, term or trunc
        for a in agents:
            returns[a] += float(rewards[a])
            lanes_changed[a] += infos[a]["lane"] != last_lane[a]
            last_lane[a] = infos[a]["lane"]
        speeds.append([infos[a]["speed"] for a in agents])
        trajectory.record(infos[agents[0]])
    final = [infos[a] for a in agents]
    metrics = {
        "return": float(np.mean(list(returns.values()))),
        "collision": float(terminated and any(i["collision"] for i in final)),
        "steps": steps,
        "passed": float(np.mean([i["passed"] for i in final])),
        "to_pass": float(np.mean([i["to_pass"] for i in final])),
        "all_passed": float(all(i["passed"] == i["to_pass"] for i in final)),
        "mean_speed": float(np.mean(speeds)),
        "agent_lane_changes": float(np.mean(list(lanes_changed.values()))),
        "env_lane_changes": int(final[0]["env_lane_changes"]),
    }
    return metrics, trajectory


def mean_highway_metrics(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Averages over episodes, with the spread of the return and the collision count."""
    returns = [r["return"] for r in runs]
    return {
        "return": float(np.mean(returns)),
        "return_std": float(np.std(returns)),
        "collision_rate": float(np.mean([r["collision"] for r in runs])),
        "collisions": int(sum(r["collision"] for r in runs)),
        "passed": float(np.mean([r["passed"] for r in runs])),
        "to_pass": float(np.mean([r["to_pass"] for r in runs])),
        "all_passed_rate": float(np.mean([r["all_passed"] for r in runs])),
        "mean_speed": float(np.mean([r["mean_speed"] for r in runs])),
        "episode_steps": float(np.mean([r["steps"] for r in runs])),
        "agent_lane_changes": float(np.mean([r["agent_lane_changes"] for r in runs])),
        "env_lane_changes": int(sum(r["env_lane_changes"] for r in runs)),
        "episodes": len(runs),
    }


METRIC_DOC = {
    "return": "sum of theta . phi over the episode (mean over agents)",
    "collision_rate": "fraction of episodes that ended in a collision",
    "passed": "environment vehicles the agent had passed at the episode's end (of to_pass ahead at reset)",
    "all_passed_rate": "fraction of episodes in which every agent passed every vehicle",
    "mean_speed": "the agents' mean speed, m/s",
    "env_lane_changes": "lane changes by environment vehicles (always 0: they never change lane)",
}
