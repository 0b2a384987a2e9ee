"""Scoring on the two consensus tasks: the avoidance sub-task, and the team driven by the seed's protocol."""

from __future__ import annotations

from typing import Any

import numpy as np

from controllers import Policy
from robots.consensus import ConsensusEnv, ConsensusProtocol, ObstacleAvoidanceEnv, run_protocol_episode


def avoidance_metrics(env: ObstacleAvoidanceEnv, policy: Policy, seeds: list[int]) -> dict[str, Any]:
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


def summarise(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Means over layouts of a consensus policy's or the protocol's episodes."""
    times = [r["time_to_destination"] for r in runs if r["time_to_destination"] is not None]
    after = [r["mean_inter_robot_distance_after_consensus"] for r in runs]
    after = [d for d in after if d is not None]
    return {
        "return": float(np.mean([r["return"] for r in runs])),
        "success_rate": float(np.mean([r["success"] for r in runs])),
        "collisions": int(sum(r["collisions"] for r in runs)),
        "time_to_destination": float(np.mean(times)) if times else float("nan"),
        "mean_inter_robot_distance_after_consensus": float(np.mean(after)) if after else float("nan"),
        "episodes": len(runs),
    }


def protocol_metrics(env: ConsensusEnv, protocol: ConsensusProtocol, seeds: list[int]) -> dict[str, Any]:
    """The seed's protocol on one random layout per seed."""
    return summarise([run_protocol_episode(env, protocol, seed) for seed in seeds])
