"""``tmarl/Highway-v0``: one agent on the two-lane highway, as a Gymnasium env."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

from controllers.errors import ConfigError
from sumo_nets.highway.config import HighwayConfig
from sumo_nets.highway.task import HighwayTask
from sumo_nets.hosting import HostedTask


class HighwayEnv(gym.Env):
    """Actions: 0 accelerate, 1 decelerate, 2 shift lane, 3 do nothing. ``info`` holds the physical quantities."""

    metadata = {"render_modes": []}

    def __init__(self, config: HighwayConfig | None = None, **overrides: Any) -> None:
        cfg = replace(config or HighwayConfig(), **overrides)
        if cfg.num_agents != 1:
            raise ConfigError(
                "num_agents",
                f"HighwayEnv has exactly 1 agent (got {cfg.num_agents}); use the highway_multi ParallelEnv",
            )
        self.task = HostedTask(HighwayTask, cfg)
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        obs, infos = self.task.reset(self.np_random)
        return obs[0], infos[0]

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        obs, rewards, terminated, truncated, infos = self.task.step([action])
        return obs[0], float(rewards[0]), terminated, truncated, infos[0]

    def state(self) -> np.ndarray:
        return self.task.global_state()

    def close(self) -> None:
        self.task.close()
