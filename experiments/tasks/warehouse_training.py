"""Tabular Q-learning on the warehouse with the optimal-path fraction checked as it trains (checks untimed).

Shared by ``experiments.bench env=warehouse`` and the warehouse study.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

from experiments.tasks.warehouse import warehouse_metrics
from marl import CollectorConfig, QTableConfig, StopTraining, make_learner


class OptimalityChecks:
    """A training callback: the optimal-path fraction every block of episodes, its own time kept apart;
    with ``stop``, training ends at the first check where every free cell's greedy path is a shortest one."""

    def __init__(self, env: Any, stop: bool = False) -> None:
        self.env, self.stop = env, stop
        self.points: list[tuple[int, float]] = []
        self.check_s = 0.0
        self.first_full: tuple[int, float] | None = None  # (episodes, training wall s) at 100%
        self.started = time.perf_counter()

    def __call__(self, learner: Any, stats: dict[str, float]) -> None:
        at = time.perf_counter()
        fraction = warehouse_metrics(self.env, learner.policy())["optimal_path_fraction"]
        self.check_s += time.perf_counter() - at
        self.points.append((learner.episodes_done, fraction))
        if fraction == 1.0 and self.first_full is None:
            self.first_full = (learner.episodes_done, self.training_s())
            if self.stop:
                raise StopTraining

    def training_s(self) -> float:
        return time.perf_counter() - self.started - self.check_s


def train_once(
    task: Any, env_cfg: Any, seed: int, check_every: int, algo: QTableConfig | None = None, stop_at_full: bool = False
) -> dict[str, Any]:
    """One Q-learning run (seed 001's settings unless ``algo``), checked against BFS every ``check_every``
    episodes (``algo.log_every`` is set to it); with ``stop_at_full`` it ends once every path is a shortest one."""
    algo = replace(algo or QTableConfig(), log_every=check_every)
    learner = make_learner(task.env_source(env_cfg), algo, CollectorConfig(), seed)
    checks = OptimalityChecks(task.make_env(env_cfg), stop=stop_at_full)
    learner.train(10**9, [checks])
    wall = checks.training_s()
    final = warehouse_metrics(checks.env, learner.policy())
    checks.env.close()
    learner.close()
    return {
        "seed": seed,
        "episodes": learner.episodes_done,
        "frames": learner.frames_done,
        "wall_s": wall,
        "final_optimal_fraction": final["optimal_path_fraction"],
        "episodes_to_full": checks.first_full[0] if checks.first_full else None,
        "wall_s_to_full": checks.first_full[1] if checks.first_full else None,
        "curve": checks.points,
        "start_cells": final["start_cells"],
    }
