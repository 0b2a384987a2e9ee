"""A Gymnasium VectorEnv (autoreset disabled) as a Stable-Baselines3 VecEnv, so SB3 can train on a
task's own batched env (the ring's ``RingVectorEnv``: several rings in one simulation) exactly as
tmarl's learners do. Needs the ``[sb3]`` extra; nothing else imports it.

SB3 resets an env the moment it is done and reports the last observation of the finished
episode in ``infos[i]["terminal_observation"]``; this adapter does that with the vector env's
``reset_mask``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices


class SB3VectorEnv(VecEnv):
    def __init__(self, env: Any) -> None:
        self.env = env
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        seed = self._seeds[0]
        obs, _ = self.env.reset(seed=None if seed is None else list(self._seeds))
        self._reset_seeds()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rewards, terminated, truncated, _ = self.env.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            for i in np.flatnonzero(dones):
                infos[i] = {
                    "terminal_observation": obs[i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                }
            fresh, _ = self.env.reset(options={"reset_mask": dones})
            obs = np.where(dones.reshape(-1, *([1] * (obs.ndim - 1))), fresh, obs)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.env, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"{attr_name}: the sub-envs of one vector env cannot be set one by one")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any):
        raise AttributeError(f"{method_name}: the sub-envs of one vector env have no methods of their own")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
