"""Seed 000's two-robot rendezvous: both robots must reach the origin at the same time, in minimum time.

- ``RendezvousConfig``: the task's parameters (step 0.4 s, arena +-6 m, 25 force actions per
  robot, Run 1's start and fuzzy cores), validated with ``ConfigError``.
- ``RendezvousModel``: the deterministic one-step model (per robot 4-dim, or both 8-dim) that
  model-based learners (``marl.fuzzy``) use; it matches the pymunk env to rounding.
- ``RendezvousEnv`` (``tmarl/Rendezvous-v0``) and ``RendezvousParallelEnv`` (PettingZoo).
- ``RendezvousGridEnv`` (``tmarl/RendezvousGrid-v0``): the seed's grid world, one robot, one cell per
  move, for tabular Q-learning; ``GridModel`` rolls both robots out on it.
- ``run_episode``: arrival-time difference, final distances, time taken, success.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from robots.rendezvous.config import (
    FORCE_LEVELS,
    POSITION_CORES,
    RUN1_START,
    VELOCITY_CORES,
    RendezvousConfig,
    check_cores,
)
from robots.rendezvous.dynamics import RendezvousModel, action_forces, split
from robots.rendezvous.env import RendezvousEnv
from robots.rendezvous.grid_world import MOVES, GridModel, RendezvousGridConfig, RendezvousGridEnv
from robots.rendezvous.metrics import run_episode
from robots.rendezvous.parallel_env import AGENTS, RendezvousParallelEnv, parallel_env

if "tmarl/Rendezvous-v0" not in registry:
    register(id="tmarl/Rendezvous-v0", entry_point="robots.rendezvous.env:RendezvousEnv")
if "tmarl/RendezvousGrid-v0" not in registry:
    register(id="tmarl/RendezvousGrid-v0", entry_point="robots.rendezvous.grid_world:RendezvousGridEnv")

__all__ = [
    "AGENTS",
    "FORCE_LEVELS",
    "GridModel",
    "MOVES",
    "POSITION_CORES",
    "RUN1_START",
    "VELOCITY_CORES",
    "RendezvousConfig",
    "RendezvousEnv",
    "RendezvousGridConfig",
    "RendezvousGridEnv",
    "RendezvousModel",
    "RendezvousParallelEnv",
    "action_forces",
    "check_cores",
    "parallel_env",
    "run_episode",
    "split",
]
