"""``RingVectorEnv``: several rings in one libsumo simulation, as a Gymnasium VectorEnv.

libsumo runs one simulation per process, so a batch of ``RingEnv`` needs a process per env.
Here the batch is one SUMO network holding ``num_envs`` rings that share no road: one
``simulationStep`` advances them all, and a learner's policy, wrappers and collector run once
per batch instead of once per ring. Ring i, reset with seed s + i, follows exactly the
trajectory a ``RingEnv`` (or, with several AVs, a ``RingParallelEnv``) reset with seed s + i
follows.

With one AV per ring a sub-env is ``RingEnv``'s MDP. With ``num_avs`` > 1 it is the ring's team:
its observation stacks the AVs' observations, shape (num_avs, features), its action is one per
AV, its reward is the team's, and ``state()`` gives each ring's global state.

The rings share one clock, so they reset together: their episodes have the same length, and a
crash in one ring ends the other rings' episodes at that step as truncated. The autoreset mode
is ``DISABLED``: the caller resets, with every ring done. There are no per-step infos.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils.seeding import np_random
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sumo_nets.ring.config import RingConfig
from sumo_nets.ring.task import RingTask


def team_space(space: spaces.Space, agents: int) -> spaces.Space:
    """One agent's space repeated for ``agents`` agents."""
    if agents == 1:
        return space
    if isinstance(space, spaces.Discrete):
        return spaces.MultiDiscrete([int(space.n)] * agents)
    return spaces.Box(np.stack([space.low] * agents), np.stack([space.high] * agents), dtype=space.dtype)


class RingVectorEnv(VectorEnv):
    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.DISABLED}

    def __init__(self, num_envs: int, config: RingConfig | None = None, **overrides: Any) -> None:
        cfg = replace(config or RingConfig(), **overrides)
        if num_envs < 1:
            raise ValueError(f"num_envs: must be >= 1 (got {num_envs})")
        self.num_envs = num_envs
        self.num_agents = cfg.num_avs
        self.autoreset_mode = AutoresetMode.DISABLED
        self.task = RingTask(cfg, rings=num_envs)
        self.agent_observation_space = self.task.observation_space
        self.agent_action_space = self.task.action_space
        self.state_space = self.task.state_space  # of one ring
        self.single_observation_space = team_space(self.agent_observation_space, self.num_agents)
        self.single_action_space = team_space(self.agent_action_space, self.num_agents)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._obs_shape = (num_envs, *self.single_observation_space.shape)
        self._rngs: list[np.random.Generator] | None = None
        self._done = True

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        mask = (options or {}).get("reset_mask")
        if mask is not None and not np.all(mask):
            raise ValueError("reset_mask: RingVectorEnv's rings share one clock and reset together; mask them all")
        if seed is not None or self._rngs is None:
            seeds = (
                seed if isinstance(seed, list) else [None if seed is None else seed + i for i in range(self.num_envs)]
            )
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: one per ring ({self.num_envs}), got {len(seeds)}")
            self._rngs = [np_random(s)[0] for s in seeds]
        obs, _ = self.task.reset_rings(self._rngs)
        self._done = False
        return obs.reshape(self._obs_shape), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        if self._done:
            raise RuntimeError("step: the rings' episodes are over (or never began); call reset() first")
        actions = np.asarray(actions)
        if len(actions) != self.num_envs:
            raise ValueError(f"action: one per ring ({self.num_envs}), got {len(actions)}")
        per_av = list(actions.reshape(self.num_envs * self.num_agents, -1)) if self.num_agents > 1 else list(actions)
        obs, rewards, terminated, truncated, _ = self.task.step_rings(per_av)
        self._done = bool(np.all(terminated | truncated))
        return obs.reshape(self._obs_shape), rewards, terminated, truncated, {}

    def state(self) -> np.ndarray:
        """Each ring's global state (``RingEnv.state``), shape (num_envs, 2 * num_vehicles)."""
        return self.task.ring_states()

    @property
    def lengths(self) -> list[float]:
        """The rings' lengths in this episode, m."""
        return list(self.task.sim.lengths)

    def close_extras(self, **kwargs: Any) -> None:
        self.task.close()
