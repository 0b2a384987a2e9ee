"""Fuzzy reinforcement learning with a known model (seed 000): pure numpy, knows no task.

- ``membership``: triangular and Gaussian fuzzy partitions of a box (sparse memberships).
- ``fuzzy_q``: fuzzy Q-iteration (Busoniu et al.) and its greedy / interpolated-action policies.
- ``wolf_phc``: WoLF policy hill-climbing (Bowling & Veloso) over the same fuzzy features.
- ``grid_q``: crisp grid Q-iteration and Q-learning, and the seed's one-cell-move grid world.
- ``coordination``: a rollout synchroniser that makes independent minimum-time agents arrive together.

Every algorithm takes the model as ``transition(states (B, d), actions (B,)) -> (next, reward, terminal)``.
"""

from __future__ import annotations

from marl.fuzzy.coordination import RolloutSynchroniser, arrival_steps
from marl.fuzzy.fuzzy_q import FuzzyQ, GreedyBackup, fuzzy_q_iteration, sample_model
from marl.fuzzy.grid_q import GridQ, UniformGrid, grid_q_iteration, grid_q_learning, one_cell_moves
from marl.fuzzy.membership import GaussianPartition, Partition, TriangularPartition, validate_cores
from marl.fuzzy.wolf_phc import FuzzyWoLFPHC, WoLFConfig, train_wolf_phc, wolf_fuzzy_q_iteration

__all__ = [
    "FuzzyQ",
    "FuzzyWoLFPHC",
    "GaussianPartition",
    "GreedyBackup",
    "GridQ",
    "Partition",
    "RolloutSynchroniser",
    "TriangularPartition",
    "UniformGrid",
    "WoLFConfig",
    "arrival_steps",
    "fuzzy_q_iteration",
    "grid_q_iteration",
    "grid_q_learning",
    "one_cell_moves",
    "sample_model",
    "train_wolf_phc",
    "validate_cores",
    "wolf_fuzzy_q_iteration",
]
