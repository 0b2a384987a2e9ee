"""The warehouse env's transitions as tables, for planners that are given the model (value iteration).

``transition_tables`` mirrors ``WarehouseEnv.step`` exactly (a test steps the env through every
state and action to keep them equal); the step cap ``max_steps`` is left out, as a planner with
an unbounded horizon would.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.warehouse.cells import AISLE, GOAL, MOVES, SHELF
from robots.warehouse.env import WarehouseConfig, validate


@dataclass(frozen=True)
class TransitionTables:
    next_state: np.ndarray  # (states, actions) int: the state an action leads to
    reward: np.ndarray  # (states, actions) float: the reward for it
    terminal: np.ndarray  # (states,) bool: entering this state ends the episode (a shelf or the goal)


def transition_tables(config: WarehouseConfig) -> TransitionTables:
    """Every state's transition under every action (states are ``row * cols + col``, as the env's)."""
    grid = validate(config)
    kind_reward = np.empty(3)
    kind_reward[[SHELF, AISLE, GOAL]] = config.shelf_reward, config.aisle_reward, config.goal_reward
    rows, cols = np.divmod(np.arange(grid.n_states), grid.cols)
    next_state = np.empty((grid.n_states, len(MOVES)), dtype=np.int64)
    reward = np.empty((grid.n_states, len(MOVES)))
    for action, (dr, dc) in enumerate(MOVES):
        r, c = rows + dr, cols + dc
        inside = (r >= 0) & (r < grid.rows) & (c >= 0) & (c < grid.cols)
        target = np.where(inside, r * grid.cols + c, rows * grid.cols + cols)
        next_state[:, action] = target
        reward[:, action] = np.where(inside, kind_reward[grid.cells.reshape(-1)[target]], config.aisle_reward)
    return TransitionTables(next_state, reward, grid.cells.reshape(-1) != AISLE)
