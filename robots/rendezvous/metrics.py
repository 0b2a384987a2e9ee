"""Rollout metrics of the rendezvous: arrival times, final distances, time taken, success."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from robots.rendezvous.env import RendezvousEnv


class Policy(Protocol):
    """The controller call shape: ``act(obs, info)`` gives the env's action (force indices, or forces)."""

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> Any: ...

    def reset(self) -> None: ...


def run_episode(env: RendezvousEnv, policy: Policy, seed: int | None = None, start: np.ndarray | None = None) -> dict:
    """Run ``policy`` for one episode; its actions are of the env's ``action`` kind (indices or forces).

    Returns ``arrival_time_s`` (per robot, NaN if it never arrived), ``arrival_time_difference_s``
    (NaN unless both arrived), ``final_distance_m`` (per robot) and ``final_distance_max_m``,
    ``time_s`` (steps taken times T), ``steps``, ``return``, ``success`` (both arrived) and
    ``path``, the (steps + 1, 8) states visited.
    """
    obs, info = env.reset(seed=seed, options=None if start is None else {"start": start})
    policy.reset()
    total, done = 0.0, info["arrived"][0] and info["arrived"][1]
    path = [env.state]
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
        total += reward
        path.append(env.state)
        done = terminated or truncated
    step_s = env.config.step_s
    arrival = [a * step_s if a >= 0 else float("nan") for a in info["arrival_step"]]
    return {
        "arrival_time_s": arrival,
        "arrival_time_difference_s": abs(arrival[0] - arrival[1]),
        "final_distance_m": list(info["distance"]),
        "final_distance_max_m": max(info["distance"]),
        "time_s": info["steps"] * step_s,
        "steps": info["steps"],
        "return": total,
        "success": bool(all(info["arrived"])),
        "path": np.array(path),
    }
