"""A task's known deterministic model, for the model-based learners (``marl.fuzzy``).

The task (built in ``experiments``) describes n identical agents whose joint observation is
their states side by side, ``obs.reshape(n_agents, state_dim)``. Each agent's model takes
action indices; ``vector_transition`` takes the same actions as vectors (``action_vectors[a]``)
or any vector in between, for policies that interpolate actions. The env takes one action per
agent: indices (n_agents,) or, when ``continuous``, vectors (n_agents, k).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

Transition = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class AgentModel:
    """One agent's model, shared by ``n_agents`` agents; see the module docstring."""

    transition: Transition  # states (B, d), action indices (B,) -> next (B, d), reward (B,), terminal (B,)
    vector_transition: Transition  # the same with action vectors (B, k)
    action_vectors: np.ndarray  # (n_actions, k): each discrete action as a vector (a force, say)
    cores: Sequence[Sequence[float]]  # the fuzzy partition's cores, one list per state dimension
    arrived: Callable[[np.ndarray], np.ndarray]  # states (B, d) -> (B,) bool: in the absorbing goal
    n_agents: int
    continuous: bool  # the env takes action vectors, else indices
    horizon: int  # steps in an episode: how far a synchroniser's rollouts look

    @property
    def n_actions(self) -> int:
        return int(len(self.action_vectors))

    @property
    def state_dim(self) -> int:
        return len(self.cores)

    def agent_states(self, obs: np.ndarray) -> np.ndarray:
        """The joint observation as (n_agents, state_dim)."""
        flat = np.asarray(obs, dtype=float).reshape(-1)
        if flat.size != self.n_agents * self.state_dim:
            raise ValueError(
                f"observation: expected {self.n_agents} agents x {self.state_dim} values, got {flat.size} values"
            )
        return flat.reshape(self.n_agents, self.state_dim)
