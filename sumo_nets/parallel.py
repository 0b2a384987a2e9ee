"""What the traffic ParallelEnvs share: a task stepped for all agents at once, and the step checks."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv


def require_actions(agents: list[str], actions: dict[str, Any]) -> None:
    """Refuse a step after the episode's end, or one that leaves an agent without an action."""
    if not agents:
        raise RuntimeError("step() after the episode ended: call reset() first")
    missing = [a for a in agents if a not in actions]
    if missing:
        raise ValueError(f"actions: missing an action for {', '.join(missing)}")


class TaskParallelEnv(ParallelEnv):
    """A ParallelEnv over a task whose ``reset(rng)`` and ``step(actions)`` take and give per-agent lists.

    The task has ``observation_space``, ``action_space`` and ``state_space`` (shared by every agent),
    ``global_state()`` and ``close()``. An episode ends for every agent at once. Subclasses say how
    the task's reward and infos become per-agent dicts.
    """

    def __init__(self, task: Any, agents: list[str]) -> None:
        self.task = task
        self.possible_agents = list(agents)
        self.agents: list[str] = []
        self._rng = np.random.default_rng()
        self.state_space = task.state_space

    def observation_space(self, agent: str) -> spaces.Space:
        return self.task.observation_space

    def action_space(self, agent: str) -> spaces.Space:
        return self.task.action_space

    def _rewards(self, agents: list[str], reward: Any) -> dict[str, float]:
        raise NotImplementedError

    def _infos(self, agents: list[str], infos: list[dict], rewards: np.ndarray) -> dict[str, dict]:
        return dict(zip(agents, infos))

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        obs, infos = self.task.reset(self._rng)
        self.agents = list(self.possible_agents)
        return dict(zip(self.agents, obs)), self._infos(self.agents, infos, np.zeros(len(self.agents)))

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        require_actions(self.agents, actions)
        obs, reward, terminated, truncated, infos = self.task.step([actions[a] for a in self.agents])
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (
            dict(zip(agents, obs)),
            self._rewards(agents, reward),
            {a: terminated for a in agents},
            {a: truncated for a in agents},
            self._infos(agents, infos, np.broadcast_to(np.asarray(reward, dtype=float), (len(agents),))),
        )

    def state(self) -> np.ndarray:
        return self.task.global_state()

    def close(self) -> None:
        self.task.close()
