"""The ring road with ``num_avs`` AVs as a PettingZoo ParallelEnv. Agents are ``av_0``, ``av_1``, ...

All AVs share the team reward (seed eq. 4.1). An episode ends for every agent at once.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from sumo_nets.hosting import HostedTask
from sumo_nets.parallel import TaskParallelEnv
from sumo_nets.ring.config import RingConfig
from sumo_nets.ring.simulation import RingSimulation
from sumo_nets.ring.task import RingTask


class RingParallelEnv(TaskParallelEnv):
    metadata = {"render_modes": [], "name": "ring_multi_v0"}

    def __init__(self, config: RingConfig | None = None, **overrides: Any) -> None:
        cfg = replace(config or RingConfig(num_avs=3), **overrides)
        super().__init__(HostedTask(RingTask, cfg), [f"av_{k}" for k in range(cfg.num_avs)])

    @property
    def simulation(self) -> RingSimulation:
        return self.task.sim

    def _rewards(self, agents: list[str], reward: Any) -> dict[str, float]:
        return {a: reward for a in agents}


def parallel_env(config: RingConfig | None = None, **overrides: Any) -> RingParallelEnv:
    """PettingZoo-style factory: ``sumo_nets.ring_multi.parallel_env(num_avs=3)``."""
    return RingParallelEnv(config, **overrides)
