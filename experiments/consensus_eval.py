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


def summarise(runs: list[dict[str, Any]], missing: float | None = float("nan")) -> dict[str, Any]:
    """Means over layouts of a consensus policy's or the protocol's episodes (``run_team_episode``'s metrics).

    A mean over no episodes (no success, no consensus) is ``missing``."""

    def mean(key: str) -> float | None:
        kept = [r[key] for r in runs if r[key] is not None]
        return float(np.mean(kept)) if kept else missing

    return {
        "return": float(np.mean([r["return"] for r in runs])),
        "success_rate": float(np.mean([r["success"] for r in runs])),
        "successes": int(sum(r["success"] for r in runs)),
        "collisions": int(sum(r["collisions"] for r in runs)),
        "episodes_with_collisions": int(sum(r["collisions"] > 0 for r in runs)),
        "time_to_destination": mean("time_to_destination"),
        "mean_inter_robot_distance_after_consensus": mean("mean_inter_robot_distance_after_consensus"),
        "consensus_time": mean("consensus_time"),
        "consensus_reached": int(sum(r["consensus_time"] is not None for r in runs)),
        "episodes": len(runs),
    }


def protocol_metrics(env: ConsensusEnv, protocol: ConsensusProtocol, seeds: list[int]) -> dict[str, Any]:
    """The seed's protocol on one random layout per seed."""
    return summarise([run_protocol_episode(env, protocol, seed) for seed in seeds])
