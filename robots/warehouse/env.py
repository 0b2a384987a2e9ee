"""``tmarl/Warehouse-v0``: seed 001's warehouse robot on a grid, as a Gymnasium env (pure numpy).

The agent starts on a free aisle cell (random, or ``start``) and moves up, right, down or left one
cell a step. Entering an aisle cell gives ``aisle_reward`` (-1); entering a shelf gives
``shelf_reward`` (-100) and entering the goal ``goal_reward`` (+100), both ending the episode
(terminated), with the agent on that cell. A move off the grid leaves the agent where it is and
costs ``aisle_reward`` like a free move: the seed does not say, and this keeps every action legal
in every cell while gaining the learner nothing (the default layout is walled by shelves, so
there it never happens). After ``max_steps`` steps without a terminal cell the episode is
truncated (the seed has no cap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from operator import index as as_index
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from controllers.errors import ConfigError
from robots.reset_options import start_option
from robots.warehouse.cells import ACTIONS, AISLE, GOAL, KIND_NAMES, MOVES, SHELF, Cell
from robots.warehouse.layout import (
    DEFAULT_COLS,
    DEFAULT_MAP,
    DEFAULT_ROWS,
    GridMap,
    free_cells,
    map_text,
    parse_map,
    render_ascii,
)

ACTION_HELP = ", ".join(f"{i} {name}" for i, name in enumerate(ACTIONS))


@dataclass
class WarehouseConfig:
    """Parameters of the warehouse task. Defaults follow seed 001 (SPEC, warehouse)."""

    map: str | None = None  # the layout as text, or a text file's path (robots.warehouse.layout); None: DEFAULT_MAP
    rows: int = DEFAULT_ROWS  # the map must have exactly this many rows ...
    cols: int = DEFAULT_COLS  # ... and this many cells in each
    max_steps: int = 1000  # steps before an episode is truncated; the seed has no cap
    shelf_reward: float = -100.0
    aisle_reward: float = -1.0
    goal_reward: float = 100.0
    start: list[int] | None = None  # [row, col] of a fixed start aisle cell; None: a random one each reset


def validate(cfg: WarehouseConfig) -> GridMap:
    """Raise ConfigError naming the first bad key; return the layout ``cfg`` describes."""
    for key in ("rows", "cols", "max_steps"):
        value = getattr(cfg, key)
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise ConfigError(key, f"must be an integer >= 1, got {value!r}")
    for key in ("shelf_reward", "aisle_reward", "goal_reward"):
        value = getattr(cfg, key)
        if isinstance(value, bool) or not isinstance(value, int | float | np.number) or not math.isfinite(value):
            raise ConfigError(key, f"must be a finite number, got {value!r}")
    if cfg.map is None and (cfg.rows, cfg.cols) != (DEFAULT_ROWS, DEFAULT_COLS):
        raise ConfigError(
            "map",
            f"the default layout is {DEFAULT_ROWS} x {DEFAULT_COLS}; give a {cfg.rows} x {cfg.cols} map "
            f"for rows={cfg.rows}, cols={cfg.cols}",
        )
    grid = parse_map(DEFAULT_MAP if cfg.map is None else map_text(cfg.map), cfg.rows, cfg.cols)
    if cfg.start is not None:
        grid.require_cell(cfg.start, "start")
    return grid


def check_action(action: Any) -> int:
    """``action`` as an int in [0, 3]; ValueError with a one-line ``action: ...`` message otherwise."""
    try:
        if isinstance(action, bool | np.bool_):
            raise TypeError
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action.item()
        value = as_index(action)
    except TypeError:
        value = -1
    if not 0 <= value < len(MOVES):
        raise ValueError(f"action: must be an integer in [0, 3] ({ACTION_HELP}), got {action!r}")
    return value


class WarehouseEnv(gym.Env):
    """Actions: 0 up, 1 right, 2 down, 3 left. Observation: the cell's state number ``row * cols + col``.

    ``info`` holds the physical quantities: ``cell`` (row, col), ``kind`` (aisle, shelf or goal),
    ``steps``, ``reached_goal``, ``hit_shelf``, ``off_grid`` (the move would have left the grid)
    and ``goal_distance`` (BFS moves from ``cell`` to the goal; -1 on a shelf).
    ``reset(options={"start": (row, col)})`` starts this episode on the given aisle cell.
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, config: WarehouseConfig | None = None, render_mode: str | None = None, **overrides: Any) -> None:
        self.config = replace(config or WarehouseConfig(), **overrides)
        self.grid = validate(self.config)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError("render_mode", f"must be None or 'ansi', got {render_mode!r}")
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(self.grid.n_states)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.free_cells = free_cells(self.grid)
        self._rewards = np.empty(len(KIND_NAMES))
        self._rewards[[SHELF, AISLE, GOAL]] = (
            self.config.shelf_reward,
            self.config.aisle_reward,
            self.config.goal_reward,
        )
        self._cell: Cell | None = None
        self._steps = 0
        self._over = False

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[int, dict]:
        super().reset(seed=seed)
        start = start_option(options)
        if start is None:
            start = self.config.start
        if start is None:
            self._cell = self.free_cells[int(self.np_random.integers(len(self.free_cells)))]
        else:
            self._cell = self.grid.require_cell(start, "start")
        self._steps = 0
        self._over = False
        return self.grid.index(self._cell), self._info(off_grid=False)

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict]:
        move = check_action(action)
        if self._cell is None or self._over:
            raise RuntimeError("step: the episode is over (or never began); call reset() first")
        dr, dc = MOVES[move]
        target = (self._cell[0] + dr, self._cell[1] + dc)
        off_grid = not self.grid.in_bounds(target)
        if not off_grid:
            self._cell = target
        kind = self.grid.kind(self._cell)
        reward = float(self._rewards[AISLE if off_grid else kind])
        self._steps += 1
        terminated = kind != AISLE
        truncated = not terminated and self._steps >= self.config.max_steps
        self._over = terminated or truncated
        return self.grid.index(self._cell), reward, terminated, truncated, self._info(off_grid)

    def render(self) -> str | None:
        """``ansi``: the map as text with the agent's cell marked ``A``."""
        if self.render_mode != "ansi":
            return None
        return render_ascii(self.grid, agent=self._cell)

    @property
    def cell(self) -> Cell | None:
        """The agent's (row, col); None before the first reset."""
        return self._cell

    def _info(self, off_grid: bool) -> dict:
        assert self._cell is not None
        kind = self.grid.kind(self._cell)
        return {
            "cell": self._cell,
            "kind": int(kind),  # SHELF, AISLE or GOAL; its name is KIND_NAMES[kind]
            "steps": self._steps,
            "reached_goal": kind == GOAL,
            "hit_shelf": kind == SHELF,
            "off_grid": off_grid,
            "goal_distance": int(self.grid.distances[self._cell]),
        }
