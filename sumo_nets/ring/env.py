"""``tmarl/Ring-v0``: the ring road with one AV, as a Gymnasium env."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

from sumo_nets.hosting import HostedTask
from sumo_nets.ring.config import RingConfig
from sumo_nets.ring.simulation import RingSimulation
from sumo_nets.ring.task import RingTask


class RingEnv(gym.Env):
    """One AV among IDM humans. ``info`` holds the physical quantities; ``state()`` the global state."""

    metadata = {"render_modes": []}

    def __init__(self, config: RingConfig | None = None, **overrides: Any) -> None:
        cfg = replace(config or RingConfig(), **overrides)
        if cfg.num_avs != 1:
            raise ValueError(f"num_avs: RingEnv has exactly 1 AV (got {cfg.num_avs}); use the ring_multi ParallelEnv")
        self.task = HostedTask(RingTask, cfg)
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space

    @property
    def simulation(self) -> RingSimulation:
        return self.task.sim

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        obs, infos = self.task.reset(self.np_random)
        return obs[0], infos[0]

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        obs, reward, terminated, truncated, infos = self.task.step([action])
        return obs[0], reward, terminated, truncated, infos[0]

    def state(self) -> np.ndarray:
        return self.task.global_state()

    def close(self) -> None:
        self.task.close()
