"""The highway with ``num_agents`` learning vehicles as a PettingZoo ParallelEnv: ``agent_0``, ``agent_1``, ...

Each agent gets its own reward theta . phi; ``info["team_reward"]`` is their mean. A collision
of any agent ends the episode for all, as one collision ends it in the seed's single-agent task.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from sumo_nets.highway.config import HighwayConfig
from sumo_nets.highway.task import HighwayTask
from sumo_nets.hosting import HostedTask
from sumo_nets.parallel import TaskParallelEnv


class HighwayParallelEnv(TaskParallelEnv):
    metadata = {"render_modes": [], "name": "highway_multi_v0"}

    def __init__(self, config: HighwayConfig | None = None, **overrides: Any) -> None:
        cfg = replace(config or HighwayConfig(num_agents=3), **overrides)
        task = HostedTask(HighwayTask, cfg)
        super().__init__(task, list(task.agents))

    def _rewards(self, agents: list[str], reward: Any) -> dict[str, float]:
        return {a: float(r) for a, r in zip(agents, reward)}

    def _infos(self, agents: list[str], infos: list[dict], rewards: np.ndarray) -> dict[str, dict]:
        team = float(np.mean(rewards))
        return {a: {**info, "team_reward": team} for a, info in zip(agents, infos)}


def parallel_env(config: HighwayConfig | None = None, **overrides: Any) -> HighwayParallelEnv:
    """PettingZoo-style factory: ``sumo_nets.highway_multi.parallel_env(num_agents=3)``."""
    return HighwayParallelEnv(config, **overrides)
