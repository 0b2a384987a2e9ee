"""``env=rendezvous_grid``: seed 000's grid world for the rendezvous, one robot, one cell per move, for
tabular Q-learning; the learnt one-robot table drives both robots, synchronised to arrive together.

``grid_metrics``: from s0's positions scaled onto the court and from random cells, the rendezvous'
metrics (``rendezvous.with_s0``). ``docs/tasks/rendezvous.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers import Policy
from experiments.recording import foxglove as fg
from experiments.recording.robots import Pose, RobotTap
from experiments.tasks import register
from experiments.tasks.base import Scored, Task
from experiments.tasks.rendezvous import with_s0
from marl import caps
from marl.fuzzy import RolloutSynchroniser
from robots import rendezvous
from robots.rendezvous import RUN1_START, GridModel, RendezvousConfig, RendezvousGridEnv


@dataclass
class RendezvousGridEnvSchema:
    """robots.rendezvous.RendezvousGridEnv: seed 000's grid world, one robot, one cell per move (algo=q_table)."""

    name: str = "rendezvous_grid"
    court: list[float] = field(default_factory=lambda: [1.05, 1.2])  # m, half extents
    cells: list[int] = field(default_factory=lambda: [7, 8])  # the seed's 7 x 8 (30 cm); or 42 x 48 (5 cm)
    step_s: float = 0.4  # s per move
    max_steps: int = 100


class RendezvousGridTask(Task):
    name = "rendezvous_grid"
    schema = RendezvousGridEnvSchema

    def robot_config(self, cfg: RendezvousGridEnvSchema) -> rendezvous.RendezvousGridConfig:
        return rendezvous.RendezvousGridConfig(
            court=tuple(cfg.court), cells=tuple(cfg.cells), step_s=cfg.step_s, max_steps=cfg.max_steps
        )

    def check(self, cfg: RendezvousGridEnvSchema) -> None:
        self.robot_config(cfg)

    def make_env(self, cfg: RendezvousGridEnvSchema, **overrides: Any) -> Any:
        return RendezvousGridEnv(self.robot_config(cfg))

    def offers(self, cfg: Any) -> frozenset[str]:
        return frozenset({caps.ONE_AGENT, caps.DISCRETE_ACTIONS, caps.DISCRETE_OBSERVATIONS})

    def details(self, cfg: RendezvousGridEnvSchema) -> dict[str, Any]:
        return {"court": list(cfg.court), "cells": list(cfg.cells)}

    def describe_evaluation(self, cfg: Any, label: str, seeds: list[int], protocol: Any) -> str:
        return f"evaluating {label} on both robots of {self.name}, from s0 and {len(seeds)} random starts"

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        """Both robots on roll-outs of the grid's model: the recorder gets no steps (it says so)."""
        env = self.make_env(cfg)
        try:
            return grid_metrics(env, policy, seeds), None
        finally:
            env.close()

    def tap(self, env: Any, recorder: Any) -> Any:
        return RendezvousGridTap(recorder)


def cell_policy(env: RendezvousGridEnv, policy: Policy) -> Any:
    """Batch cells (B, 2) -> moves (B,) from a one-robot policy of the grid env (observations: cell indices)."""
    model = env.model

    def base(cells: np.ndarray) -> np.ndarray:
        return np.array([policy.act(int(i), None) for i in model.index(cells)])

    return base


def grid_episode(env: RendezvousGridEnv, base: Any, starts: np.ndarray) -> dict[str, Any]:
    """Both robots from start positions (2, 2) m, synchronised, one move per step."""
    model: GridModel = env.model
    config = env.config
    sync = RolloutSynchroniser([base, base], [model.transition] * 2, [np.arange(model.n_actions)] * 2, config.max_steps)
    cells = [model.cell_of(s).astype(float) for s in starts]
    arrived: list[int | None] = [0 if model.in_goal(c)[0] else None for c in cells]
    steps, total = 0, 0.0
    while None in arrived and steps < config.max_steps:
        steps += 1
        actions = sync(cells, active=[a is None for a in arrived])
        for i in range(2):
            if arrived[i] is None:
                nxt, _, terminal = model.transition(cells[i][None], np.atleast_1d(actions[i]))
                cells[i] = nxt[0]
                arrived[i] = steps if terminal[0] else None
        total -= 1.0 + float((arrived[0] is None) != (arrived[1] is None))
    times = [float("nan") if a is None else a * config.step_s for a in arrived]
    distances = [float(np.hypot(*model.centre(c)[0])) for c in cells]
    return {
        "success": None not in arrived,
        "arrival_time_difference_s": abs(times[0] - times[1]),
        "final_distance_max_m": max(distances),
        "time_s": steps * config.step_s,
        "return": total,
    }


def court_s0(env: RendezvousGridEnv) -> np.ndarray:
    """Run 1's start positions, scaled from the +-6 m arena onto the court, (2, 2)."""
    s0 = np.array(RUN1_START)[[0, 1, 4, 5]].reshape(2, 2)
    return s0 * np.array(env.config.court) / RendezvousConfig().bounds


def grid_metrics(env: RendezvousGridEnv, policy: Policy, seeds: list[int]) -> dict[str, Any]:
    base = cell_policy(env, policy)
    first = grid_episode(env, base, court_s0(env))
    half = np.array(env.config.court)
    runs = [grid_episode(env, base, np.random.default_rng(s).uniform(-half, half, size=(2, 2))) for s in seeds]
    return with_s0(first, runs)


class RendezvousGridTap(RobotTap):
    """seed 000's grid world: the robot at its cell's centre, a move every ``step_s``."""

    robot_size = (0.15, 0.15, 0.1)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["steps"] * env.unwrapped.config.step_s)

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        x, y = info["position"]
        return {"robot": (x, y, 0.0)}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        hx, hy = env.unwrapped.config.court
        court = fg.line_strip([(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)], fg.DARK, 0.02, loop=True)
        return [fg.entity(ns, "court", lines=[court])]


TASK = register(RendezvousGridTask())
