"""``env=warehouse``: seed 001's warehouse robot, tabular Q-learning of the shortest path to the packaging area.

A policy is scored by its greedy path from every free cell against the breadth-first-search
shortest path (deterministic: the seeds do not matter). ``experiments.path`` shows one path and
drives a pymunk robot along it. ``docs/tasks/warehouse.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from controllers import Policy
from controllers.errors import ConfigError
from experiments.plots import plt
from experiments.recording import foxglove as fg
from experiments.recording.robots import Pose, RobotTap
from experiments.tasks import register
from experiments.tasks.base import Scored, Task
from marl import caps
from robots import warehouse
from robots.warehouse import PhysicalWarehouse, WarehouseEnv, free_cells, render_ascii, shortest_path_length

Cell = tuple[int, int]


@dataclass
class WarehouseEnvSchema(warehouse.WarehouseConfig):
    name: str = "warehouse"


def greedy_path(env: Any, policy: Policy, start: Cell) -> tuple[list[Cell], float, bool]:
    """The cells the policy visits from ``start`` until a terminal cell or the step cap; its return; goal reached?

    A greedy policy is a function of the cell, so a path that comes back to a cell loops until the
    step cap: it stops there, with the return the rest of the loop would have added (an aisle's
    reward per step left)."""
    policy.reset()
    obs, info = env.reset(options={"start": start})
    config = env.unwrapped.config
    cells, total, done = [tuple(info["cell"])], 0.0, False
    seen = {cells[0]}
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
        cell = tuple(info["cell"])
        cells.append(cell)
        total += float(reward)
        done = terminated or truncated
        if not done and cell in seen:
            return cells, total + config.aisle_reward * (config.max_steps - int(info["steps"])), False
        seen.add(cell)
    return cells, total, bool(info["reached_goal"])


def warehouse_metrics(env: Any, policy: Policy) -> dict[str, Any]:
    """The greedy policy from every free cell: the fraction whose path is a BFS shortest path, and more."""
    grid = env.unwrapped.grid
    optimal, reached, excess, returns = 0, 0, [], []
    for start in free_cells(grid):
        cells, total, at_goal = greedy_path(env, policy, start)
        returns.append(total)
        if at_goal:
            reached += 1
            extra = (len(cells) - 1) - shortest_path_length(grid, start)
            excess.append(extra)
            optimal += extra == 0
    n = len(free_cells(grid))
    return {
        "optimal_path_fraction": optimal / n,
        "success_rate": reached / n,
        "mean_excess_steps": float(np.mean(excess)) if excess else float("nan"),
        "return": float(np.mean(returns)),
        "start_cells": n,
    }


class WarehouseTask(Task):
    name = "warehouse"
    schema = WarehouseEnvSchema
    benchmark = "tabular Q-learning's wall time to the shortest path from every free cell"
    has_paths = True
    solvable = True

    def solved(self, env: Any, policy: Policy) -> bool:
        """Every free cell's greedy path is a breadth-first-search shortest path."""
        return warehouse_metrics(env, policy)["optimal_path_fraction"] == 1.0

    def check(self, cfg: WarehouseEnvSchema) -> None:
        warehouse.validate(self.robot_config(cfg))

    def robot_config(self, cfg: WarehouseEnvSchema) -> warehouse.WarehouseConfig:
        return warehouse.WarehouseConfig(**self.fields(cfg))

    def make_env(self, cfg: WarehouseEnvSchema, **overrides: Any) -> Any:
        return WarehouseEnv(self.robot_config(cfg))

    def offers(self, cfg: Any) -> frozenset[str]:
        return frozenset({caps.ONE_AGENT, caps.DISCRETE_ACTIONS, caps.DISCRETE_OBSERVATIONS})

    def describe_evaluation(self, cfg: Any, label: str, seeds: list[int], protocol: Any) -> str:
        return f"evaluating {label} on {self.name} from every free cell"

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        env = self.recorded(self.make_env(cfg), recorder)
        try:
            return warehouse_metrics(env, policy), None
        finally:
            env.close()

    def tap(self, env: Any, recorder: Any) -> Any:
        return WarehouseTap(recorder)

    # -- paths (experiments.path) ---------------------------------------------------------------

    def check_start(self, cfg: WarehouseEnvSchema, start: list[int]) -> None:
        env = self.make_env(cfg)
        grid = env.grid
        env.close()
        cell = tuple(start)
        if len(cell) != 2 or not grid.in_bounds(cell) or grid.kind(cell) != 1:
            raise ConfigError(
                "start",
                f"must be [row, col] of a free aisle cell of the {grid.rows} x {grid.cols} map (got {list(start)})",
            )

    def path(
        self, cfg: WarehouseEnvSchema, policy: Policy, algo: str, start: list[int], physical: bool, folder: Path
    ) -> dict[str, Any]:
        """The greedy path from ``start`` and its reverse, a robot driving both; path.png, path.txt."""
        env = self.make_env(cfg)
        try:
            grid = env.grid
            cells, _, at_goal = greedy_path(env, policy, tuple(start))
        finally:
            env.close()
        shortest = shortest_path_length(grid, tuple(start))
        moves = len(cells) - 1
        verdict = (
            "the shortest"
            if at_goal and moves == shortest
            else "NOT the shortest"
            if at_goal
            else "never reaches the goal"
        )
        print(f"{algo} from {tuple(start)}: {moves} moves, BFS shortest {shortest}: {verdict}")
        print("path:    " + " -> ".join(f"({r},{c})" for r, c in cells))
        reverse = cells[::-1]
        print("reverse: " + " -> ".join(f"({r},{c})" for r, c in reverse))
        text = render_ascii(grid, cells)
        print(text)
        record: dict[str, Any] = {"start": list(start), "moves": moves, "shortest": shortest, "reached_goal": at_goal}
        record["path"] = [list(c) for c in cells]
        drives = {}
        if physical and at_goal:
            floor = PhysicalWarehouse(grid)
            for name, route in (("to_goal", cells), ("from_goal", reverse)):
                drives[name] = drive(floor, route)
                d = drives[name]
                print(
                    f"robot {name.replace('_', ' ')}: {'reached the end' if d['reached'] else 'did NOT reach the end'} "
                    f"in {d['time_s']} s simulated, {d['shelf_contacts']} shelf contacts, "
                    f"max {d['max_deviation_m']} m off the cell centres"
                )
            record["robot"] = {k: {kk: v for kk, v in d.items() if kk != "trajectory"} for k, d in drives.items()}
        (folder / "path.txt").write_text(text + "\n")
        track = drives["to_goal"]["trajectory"] if "to_goal" in drives else None
        title = f"{algo}: {moves} moves from {tuple(start)} (BFS {shortest})"
        warehouse_path(grid, cells, track, folder / "path.png", title)
        return record

    # -- benchmark ------------------------------------------------------------------------------

    def bench(self, cfg: DictConfig, env_cfg: WarehouseEnvSchema, folder: Path) -> dict[str, Any]:
        from experiments.tasks.warehouse_training import train_once

        print("timing tabular Q-learning on the warehouse (seed 001's settings, 10,000 episodes) ...")
        result = {k: v for k, v in train_once(self, env_cfg, cfg.seed, check_every=100).items() if k != "curve"}
        print(
            f"  100% optimal paths after {result['episodes_to_full']} episodes: {result['wall_s_to_full']:.3f} s "
            f"(target <= 1 s; the seed: about 2 s on Colab)"
        )
        print(f"  all {result['episodes']} episodes ({result['frames']} steps): {result['wall_s']:.2f} s")
        return result


def drive(floor: PhysicalWarehouse, path: list[Cell]) -> dict[str, Any]:
    result = floor.follow_path(path)
    return {
        "reached": result.reached_goal,
        "time_s": round(result.time_s, 2),
        "shelf_contacts": result.shelf_contacts,
        "max_deviation_m": round(result.max_deviation, 4),
        "trajectory": result.trajectory,
    }


def warehouse_path(grid: Any, cells: list[tuple[int, int]], track: np.ndarray | None, path: Path, title: str) -> None:
    """The grid (shelves dark, goal green), a path of cells (red) and a robot's track over it (blue)."""
    kinds = np.asarray(grid.cells)
    image = np.ones((*kinds.shape, 3))
    image[kinds == 0] = (0.15, 0.15, 0.15)
    image[kinds == 2] = (0.2, 0.7, 0.3)
    fig, ax = plt.subplots(figsize=(6.5, 6.5), dpi=120)
    ax.imshow(image, origin="upper", interpolation="nearest")
    rows, cols = zip(*cells)
    ax.plot(cols, rows, color="red", linewidth=2.5, label="greedy path")
    ax.plot(cols[0], rows[0], "o", color="red")
    if track is not None:
        # Physical coordinates (x = col + 0.5, y = rows - row - 0.5, in cells) back to grid ones.
        ax.plot(track[:, 0] - 0.5, grid.rows - track[:, 1] - 0.5, color="tab:blue", linewidth=1, label="robot")
    ax.set(title=title, xticks=range(0, grid.cols, 5), yticks=range(0, grid.rows, 5))
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


class WarehouseTap(RobotTap):
    """Cells are 1 m: a cell (row, col) is at x = col + 0.5, y = rows - row - 0.5, as ``warehouse_path`` reads it."""

    robot_size = (0.6, 0.6, 0.3)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["steps"])  # one move a second

    def _xy(self, env: Any, cell: tuple[int, int]) -> tuple[float, float]:
        return cell[1] + 0.5, env.unwrapped.grid.rows - cell[0] - 0.5

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        x, y = self._xy(env, tuple(info["cell"]))
        return {"robot": (x, y, 0.0)}

    def reset(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self._path = [self._xy(env, tuple(info["cell"]))]
        super().reset(env, info, ns)

    def step(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self._path.append(self._xy(env, tuple(info["cell"])))
        super().step(env, info, ns)

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        grid = env.unwrapped.grid
        kinds = np.asarray(grid.cells)
        cubes = []
        for (row, col), kind in np.ndenumerate(kinds):
            if kind in (0, 2):  # a shelf, the goal
                x, y = self._xy(env, (row, col))
                cubes.append(
                    fg.cube(x, y, 0.0, (1.0, 1.0, 1.0 if kind == 0 else 0.05), fg.DARK if kind == 0 else fg.GREEN)
                )
        return [fg.entity(ns, "grid", cubes=cubes)]

    def entities(self, env: Any, info: dict[str, Any], ns: int, boxes: list) -> list[dict[str, Any]]:
        path = fg.line_strip(self._path, fg.RED, 0.15)
        return [fg.entity(ns, "robots", cubes=boxes), fg.entity(ns, "path", lines=[path])]


TASK = register(WarehouseTask())
