"""Seed 000's grid world for the rendezvous: positions only, one cell per move, a Q-table per robot.

The court (``court`` half extents, m; the seed's 7 x 8 cells of 30 cm by default) is split into
``cells`` equal cells. A robot's state is its cell; each step (``step_s``) it stays or moves to
one of the 8 neighbouring cells (clamped to the court). The goal is the set of cells whose
closed box contains the origin (one cell when a dimension has an odd cell count, two when the
origin lies on a boundary); a robot that reaches one stops there. Reward -1 per step,
terminated on reaching the goal, truncated after ``max_steps``.

``RendezvousGridEnv`` (``tmarl/RendezvousGrid-v0``) is one robot, for tabular learners: the
observation is the flat cell index (``Discrete(nx * ny)``), the action one of 9 moves, and a
reset starts from a uniformly random non-goal cell (or ``options={"start": (x, y)}`` in m).
``GridModel`` is the same world vectorised over cell coordinates, for rolling both robots out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from controllers.errors import ConfigError
from robots.reset_options import start_option

MOVES = np.array([(0, 0)] + [(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if (dx, dy) != (0, 0)])


@dataclass(frozen=True)
class RendezvousGridConfig:
    court: tuple[float, float] = (1.05, 1.2)  # m, half extents
    cells: tuple[int, int] = (7, 8)
    step_s: float = 0.4
    max_steps: int = 100

    def __post_init__(self) -> None:
        court = tuple(self.court)
        if len(court) != 2 or not all(isinstance(c, int | float) and np.isfinite(c) and c > 0 for c in court):
            raise ConfigError("court", f"must be two half extents > 0 (m), got {self.court!r}")
        cells = tuple(self.cells)
        if len(cells) != 2 or not all(isinstance(c, int) and not isinstance(c, bool) and c >= 1 for c in cells):
            raise ConfigError("cells", f"must be two integers >= 1 (cells along x and y), got {self.cells!r}")
        if not (isinstance(self.step_s, int | float) and self.step_s > 0):
            raise ConfigError("step_s", f"must be > 0 s, got {self.step_s!r}")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ConfigError("max_steps", f"must be an integer >= 1, got {self.max_steps!r}")
        object.__setattr__(self, "court", (float(court[0]), float(court[1])))
        object.__setattr__(self, "cells", (int(cells[0]), int(cells[1])))


class GridModel:
    """The grid world over integer cell coordinates (B, 2): moves, the goal, positions."""

    def __init__(self, config: RendezvousGridConfig) -> None:
        self.config = config
        self.shape = np.array(config.cells)
        self.half = np.array(config.court)
        self.width = 2 * self.half / self.shape
        # Goal cells per axis: the closed cell contains 0 (to rounding).
        self._goal_axis = []
        for n, half, width in zip(config.cells, self.half, self.width):
            edges, tol = -half + np.arange(n + 1) * width, 1e-9 * width
            self._goal_axis.append((edges[:-1] <= tol) & (edges[1:] >= -tol))
        self.n_cells = int(np.prod(self.shape))
        self.n_actions = len(MOVES)
        every_cell = np.stack(np.divmod(np.arange(self.n_cells), self.shape[1]), axis=1)
        self.start_indices = np.flatnonzero(~self.in_goal(every_cell))  # the cells a random start may draw

    def in_goal(self, cells: np.ndarray) -> np.ndarray:
        c = np.atleast_2d(np.asarray(cells)).astype(np.intp)
        return self._goal_axis[0][c[:, 0]] & self._goal_axis[1][c[:, 1]]

    def move(self, cells: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Cells after one move each; a robot in the goal stays."""
        c = np.atleast_2d(np.asarray(cells)).astype(np.intp)
        new = np.clip(c + MOVES[np.asarray(actions, dtype=np.intp).reshape(-1)], 0, self.shape - 1)
        return np.where(self.in_goal(c)[:, None], c, new)

    def transition(self, cells: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(next cells (B, 2), reward (B,), terminal (B,)): -1 per step until the goal, 0 in it."""
        c = np.atleast_2d(np.asarray(cells)).astype(np.intp)
        docked = self.in_goal(c)
        new = self.move(c, actions)
        return new.astype(float), np.where(docked, 0.0, -1.0), docked | self.in_goal(new)

    def index(self, cells: np.ndarray) -> np.ndarray:
        c = np.atleast_2d(np.asarray(cells)).astype(np.intp)
        return c[:, 0] * self.shape[1] + c[:, 1]

    def cell_of_index(self, index: int) -> np.ndarray:
        return np.array(divmod(int(index), int(self.shape[1])))

    def cell_of(self, position: Sequence[float]) -> np.ndarray:
        """The cell (2,) holding a position in m (clamped to the court)."""
        p = np.asarray(position, dtype=float)
        return np.clip(np.floor((p + self.half) / self.width).astype(np.intp), 0, self.shape - 1)

    def centre(self, cells: np.ndarray) -> np.ndarray:
        """Cell centres in m, (B, 2)."""
        return -self.half + (np.atleast_2d(np.asarray(cells)) + 0.5) * self.width


class RendezvousGridEnv(gym.Env):
    """One robot on the grid world (see the module docstring)."""

    metadata = {"render_modes": []}

    def __init__(self, config: RendezvousGridConfig | None = None) -> None:
        self.config = config or RendezvousGridConfig()
        self.model = GridModel(self.config)
        self.observation_space = spaces.Discrete(self.model.n_cells)
        self.action_space = spaces.Discrete(self.model.n_actions)
        self._cell = np.zeros(2, dtype=np.intp)
        self._steps = 0
        self._over = True

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[int, dict]:
        super().reset(seed=seed)
        start = start_option(options)
        if start is not None:
            self._cell = self.model.cell_of(start)
        else:
            self._cell = self.model.cell_of_index(int(self.np_random.choice(self.model.start_indices)))
        self._steps = 0
        self._over = bool(self.model.in_goal(self._cell)[0])
        return int(self.model.index(self._cell)[0]), self._info()

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict]:
        if self._over:
            raise RuntimeError("step: the episode is over (or never began); call reset() first")
        if not self.action_space.contains(action):
            raise ValueError(f"action: must be a move index in [0, {self.model.n_actions - 1}], got {action!r}")
        nxt, reward, terminal = self.model.transition(self._cell[None], np.array([int(action)]))
        self._cell = nxt[0].astype(np.intp)
        self._steps += 1
        terminated = bool(terminal[0])
        truncated = not terminated and self._steps >= self.config.max_steps
        self._over = terminated or truncated
        return int(self.model.index(self._cell)[0]), float(reward[0]), terminated, truncated, self._info()

    def _info(self) -> dict[str, Any]:
        position = self.model.centre(self._cell)[0]
        return {
            "cell": tuple(int(c) for c in self._cell),
            "position": tuple(float(p) for p in position),
            "distance": float(np.hypot(*position)),
            "arrived": bool(self.model.in_goal(self._cell)[0]),
            "steps": self._steps,
        }
