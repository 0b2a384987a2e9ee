"""How the robot tasks are scored: the warehouse by its greedy paths, the line follower by its laps.

Metrics come from ``info`` and the task's geometry (BFS distances, the track), never from the
learned observation.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from controllers import Policy
from experiments.consensus_eval import summarise as summarise_consensus
from robots.consensus import run_team_episode
from robots.line_follower import LineFollowerEnv, run_episode
from robots.warehouse import WarehouseEnv, free_cells, shortest_path_length

Cell = tuple[int, int]


def greedy_path(env: WarehouseEnv, policy: Policy, start: Cell) -> tuple[list[Cell], float, bool]:
    """The cells the policy visits from ``start`` until a terminal cell or the step cap; its return; goal reached?"""
    policy.reset()
    obs, info = env.reset(options={"start": start})
    cells, total, done = [tuple(info["cell"])], 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
        cells.append(tuple(info["cell"]))
        total += float(reward)
        done = terminated or truncated
    return cells, total, bool(info["reached_goal"])


def warehouse_metrics(env: WarehouseEnv, policy: Policy) -> dict[str, Any]:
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


def line_follower_metrics(env: LineFollowerEnv, policy: Policy, seeds: list[int]) -> dict[str, Any]:
    """Episodes from the perturbed start pose: mean |offset|, laps completed (success), lap time."""
    runs = [run_episode(env, policy, seed) for seed in seeds]
    laps = [r["lap_time"] for r in runs if r["lap_complete"]]
    return {
        "return": float(np.mean([r["return"] for r in runs])),
        "mean_abs_offset": float(np.nanmean([r["mean_abs_offset"] for r in runs])),
        "success_rate": float(np.mean([r["lap_complete"] for r in runs])),
        "lap_time": float(np.mean(laps)) if laps else float("nan"),
        "line_lost_rate": float(np.mean([r["line_lost"] for r in runs])),
        "mean_distance_to_line": float(np.mean([r["mean_distance_to_line"] for r in runs])),
        "episodes": len(runs),
    }


def consensus_episode(env: Any, policy: Policy, seed: int, watch: Any = None) -> dict[str, Any]:
    """One episode of a consensus policy with discrete actions (dicts in, dicts out), metrics as the protocol's."""
    policy.reset()
    return run_team_episode(env, lambda obs, infos: env.step(policy.act(obs, infos)), seed, watch)


def consensus_metrics(env: Any, policy: Policy, seeds: list[int]) -> dict[str, Any]:
    return summarise_consensus([consensus_episode(env, policy, seed) for seed in seeds])
