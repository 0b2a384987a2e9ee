"""``env.residual=<controller>``: the learner's action is added to a controller's acceleration.

Residual policy learning (Silver et al. 2018, Johannink et al. 2019): the learner's action u is
in [-1, 1] and the AV applies clip(base + ``env.residual_gain`` * u, ±max_accel), where the base
controller (with its default parameters) runs every SUMO step and the learner decides u every
``env.action_repeat`` steps. PI with saturation tracks its speed command within one step
(a = (v_cmd - v) / step_length), so an added acceleration g * u moves the AV's speed by only
g * u * step_length: a gain of 1 / step_length (10 m/s^2) makes u a speed offset of up to 1 m/s.
An untrained residual near 0 drives as the controller does, so the learner starts from the
controller's level, and the table's trivial row for it is the controller itself.

The controller reads the AV's speed, its leader's speed and the gap from the observation, not
from ``info``, so that training envs (which build no info) drive it the same as evaluation's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

from controllers import Policy
from sumo_nets.ring import RingConfig, RingEnv, RingSimulation


class ResidualRingEnv(gym.Wrapper):
    """The one-AV ``RingEnv`` of ``cfg`` whose action is a residual on ``make_base()``'s acceleration.

    The inner env steps once per SUMO step; this wrapper holds each residual for
    ``cfg.action_repeat`` of them, and its reward is their mean, as ``action_repeat`` does."""

    def __init__(self, cfg: RingConfig, make_base: Callable[[], Policy], gain: float = 1.0) -> None:
        if cfg.action != "continuous":
            raise ValueError(f"env.residual needs env.action=continuous (got {cfg.action!r})")
        super().__init__(RingEnv(replace(cfg, action_repeat=1)))
        self._cfg, self._make_base, self._repeat, self._gain = cfg, make_base, cfg.action_repeat, gain
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._base: Policy | None = None  # built afresh at each reset
        self._obs: np.ndarray | None = None

    @property
    def simulation(self) -> RingSimulation:  # what the ring protocol and the recorder read
        return self.env.unwrapped.simulation

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        obs, info = self.env.reset(seed=seed, options=options)
        self._base = self._make_base()
        self._base.reset()
        self._obs = obs
        return obs, info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._obs is None or self._base is None:
            raise RuntimeError("step before reset")
        bound = self._cfg.max_accel
        residual = np.asarray(action, dtype=float).reshape(-1)
        if residual.size != 1 or not np.isfinite(residual[0]) or abs(residual[0]) > 1 + 1e-6:
            raise ValueError(f"action: the residual must be one number in [-1, 1], got {action!r}")
        added = self._gain * float(residual[0])
        total, steps = 0.0, 0
        obs, terminated, truncated, info = self._obs, False, False, {}
        for _ in range(self._repeat):
            base = float(np.asarray(self._base.act(obs, self._reading(obs))).reshape(-1)[0])
            applied = min(bound, max(-bound, base + added))
            obs, reward, terminated, truncated, info = self.env.step(np.array([applied], dtype=np.float32))
            total += float(reward)
            steps += 1
            if terminated or truncated:
                break
        self._obs = obs
        return obs, total / steps, terminated, truncated, info

    def _reading(self, obs: np.ndarray) -> dict[str, float]:
        """The controller's inputs, from the observation's first three features."""
        speed_scale, gap_scale = self._cfg.obs_speed_scale, self._cfg.obs_gap_scale
        speed = float(obs[0]) * speed_scale
        return {"speed": speed, "leader_speed": speed + float(obs[1]) * speed_scale, "gap": float(obs[2]) * gap_scale}
