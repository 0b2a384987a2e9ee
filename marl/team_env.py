"""A batch of team envs as one TorchRL env, laid out as ``pettingzoo_env`` lays out one ParallelEnv.

The source is a Gymnasium VectorEnv (autoreset disabled) whose every sub-env is a team: its
observation has an agent dimension, shape (agents, features), its action is one per agent, its
reward is the team's, and ``state()`` gives each sub-env's global state. The ring's
``RingVectorEnv`` with several AVs is one: several rings in one simulation. Its TorchRL env has
batch size (envs,), every agent in the group ``agents`` and the state at the root, so a
several-agent learner trains on it as on a TorchRL ``ParallelEnv`` of ParallelEnvs, without
PettingZoo's per-agent dicts in every step.

The sub-envs reset together, and only together: the source ends all their episodes at once.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from marl.envs import GROUP


def _agent_action_spec(space: spaces.Space, shape: tuple[int, ...]) -> Any:
    if isinstance(space, spaces.Discrete):
        return Categorical(int(space.n), shape=shape, dtype=torch.int64)
    if isinstance(space, spaces.Box):
        return _box_spec(space, shape)
    raise ValueError(f"env: a team env's agents need Discrete or Box actions (got {type(space).__name__})")


def _box_spec(space: spaces.Box, shape: tuple[int, ...]) -> Bounded:
    low = torch.as_tensor(space.low, dtype=torch.float32).expand(*shape, *space.shape)
    high = torch.as_tensor(space.high, dtype=torch.float32).expand(*shape, *space.shape)
    return Bounded(low, high, shape=(*shape, *space.shape), dtype=torch.float32)


class TeamVectorEnv(EnvBase):
    """``envs``: the vector env of teams; it has ``num_envs``, ``num_agents``, ``agent_observation_space``,
    ``agent_action_space``, ``state_space`` (of one sub-env), ``state()`` and ``close()``."""

    def __init__(self, envs: Any, agents: list[str]) -> None:
        if len(agents) != envs.num_agents:
            raise ValueError(f"agents: one name per agent ({envs.num_agents}), got {len(agents)}")
        batch = (envs.num_envs,)
        super().__init__(batch_size=torch.Size(batch), device="cpu")
        self.envs = envs
        self.group_map = {GROUP: list(agents)}
        group = (*batch, envs.num_agents)
        self.observation_spec = Composite(
            {
                GROUP: Composite({"observation": _box_spec(envs.agent_observation_space, group)}, shape=group),
                "state": _box_spec(envs.state_space, batch),
            },
            shape=batch,
        )
        self.action_spec = Composite(
            {GROUP: Composite({"action": _agent_action_spec(envs.agent_action_space, group)}, shape=group)},
            shape=batch,
        )
        self.reward_spec = Composite(
            {GROUP: Composite({"reward": Unbounded(shape=(*group, 1), dtype=torch.float32)}, shape=group)},
            shape=batch,
        )
        flags = ("done", "terminated", "truncated")
        self.done_spec = Composite(
            {
                **{flag: Categorical(2, shape=(*batch, 1), dtype=torch.bool) for flag in flags},
                GROUP: Composite(
                    {flag: Categorical(2, shape=(*group, 1), dtype=torch.bool) for flag in flags}, shape=group
                ),
            },
            shape=batch,
        )
        self._seed: int | None = None

    def _set_seed(self, seed: int | None) -> None:
        self._seed = seed

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        if tensordict is not None:
            mask = tensordict.get("_reset", None)
            if mask is not None and not mask.all():
                raise RuntimeError("_reset: the team envs reset together, and only when all are done")
        obs, _ = self.envs.reset(seed=self._seed)
        self._seed = None  # later resets continue each sub-env's generator
        return self._output(obs, None)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        actions = tensordict.get((GROUP, "action")).numpy()
        obs, rewards, terminated, truncated, _ = self.envs.step(actions)
        return self._output(obs, (rewards, terminated, truncated))

    def _output(self, obs: np.ndarray, outcome: tuple[np.ndarray, np.ndarray, np.ndarray] | None) -> TensorDictBase:
        envs, agents = self.batch_size[0], self.envs.num_agents
        # a source with one agent per team may leave the agent dimension out, as RingVectorEnv does
        observation = torch.as_tensor(obs, dtype=torch.float32).reshape(envs, agents, -1)
        group: dict[str, torch.Tensor] = {"observation": observation}
        if outcome is None:
            flags = {flag: torch.zeros(envs, 1, dtype=torch.bool) for flag in ("done", "terminated", "truncated")}
        else:
            rewards, terminated, truncated = outcome
            reward = torch.as_tensor(rewards, dtype=torch.float32).reshape(envs, 1, 1).expand(envs, agents, 1)
            group["reward"] = reward.clone()
            terminated_t = torch.as_tensor(terminated, dtype=torch.bool).reshape(envs, 1)
            truncated_t = torch.as_tensor(truncated, dtype=torch.bool).reshape(envs, 1)
            flags = {"done": terminated_t | truncated_t, "terminated": terminated_t, "truncated": truncated_t}
        for flag, value in flags.items():
            group[flag] = value.reshape(envs, 1, 1).expand(envs, agents, 1).clone()
        out = {
            GROUP: TensorDict(group, batch_size=(envs, agents)),
            "state": torch.as_tensor(self.envs.state(), dtype=torch.float32),
            **flags,
        }
        return TensorDict(out, batch_size=self.batch_size)

    def close(self, *, raise_if_closed: bool = True) -> None:
        self.envs.close()
        super().close(raise_if_closed=raise_if_closed)
