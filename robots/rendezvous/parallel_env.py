"""The rendezvous as a PettingZoo ParallelEnv: ``robot_0`` and ``robot_1``, each ``Discrete(25)``
(or, with ``action="force"``, a ``Box`` (2,) force in N).

``observe="full"`` (default): every robot observes the whole 8-dim state, the fully observed
cooperative stochastic game of the seed. ``observe="own"``: each robot sees only its own
[x, y, vx, vy]. Both robots get the team reward; both terminate (or truncate) together.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from controllers.errors import ConfigError
from robots.rendezvous.config import RendezvousConfig
from robots.rendezvous.env import RendezvousEnv

AGENTS = ("robot_0", "robot_1")


class RendezvousParallelEnv(ParallelEnv):
    metadata = {"render_modes": [], "name": "rendezvous_v0"}

    def __init__(self, config: RendezvousConfig | None = None, observe: str = "full", **overrides: Any) -> None:
        if observe not in ("full", "own"):
            raise ConfigError("observe", f"must be 'full' or 'own', got {observe!r}")
        self.env = RendezvousEnv(replace(config or RendezvousConfig(), **overrides))
        self.observe = observe
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        high = self.env.observation_space.high
        self.state_space = self.env.observation_space
        own = spaces.Box(-high[:4], high[:4], dtype=np.float64)
        self._obs_space = self.env.observation_space if observe == "full" else own
        if self.env.config.action == "force":
            box = self.env.action_space
            self._act_space = spaces.Box(box.low[0], box.high[0], dtype=np.float64)
        else:
            self._act_space = spaces.Discrete(self.env.model.n_actions)

    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Space:
        return self._act_space

    def _split(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        if self.observe == "full":
            return {a: obs.copy() for a in self.possible_agents}
        return {a: obs[4 * i : 4 * i + 4].copy() for i, a in enumerate(self.possible_agents)}

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        # PettingZoo passes arbitrary options around (its API test does); only "start" means something here.
        start = (options or {}).get("start")
        obs, info = self.env.reset(seed=seed, options=None if start is None else {"start": start})
        self.agents = list(self.possible_agents)
        return self._split(obs), {a: dict(info) for a in self.agents}

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset() first")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions: missing an action for {', '.join(missing)}")
        if self.env.config.action == "force":
            joint = np.stack([np.asarray(actions[a], dtype=float) for a in self.agents])
        else:
            joint = np.array([int(actions[a]) for a in self.agents])
        obs, reward, terminated, truncated, info = self.env.step(joint)
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (
            self._split(obs),
            {a: float(reward) for a in agents},
            {a: terminated for a in agents},
            {a: truncated for a in agents},
            {a: dict(info) for a in agents},
        )

    def state(self) -> np.ndarray:
        return self.env.state

    def close(self) -> None:
        self.env.close()


def parallel_env(config: RendezvousConfig | None = None, **overrides: Any) -> RendezvousParallelEnv:
    """PettingZoo-style factory."""
    return RendezvousParallelEnv(config, **overrides)
