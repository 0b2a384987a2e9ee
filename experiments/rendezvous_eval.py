"""The rendezvous tasks for learners and for scoring: the model behind algo=fuzzy_q / wolf_phc, and metrics.

- ``agent_model``: ``robots.rendezvous.RendezvousModel`` as ``marl.AgentModel`` (2 robots, the env's
  cores and forces), so that ``marl`` learns on it without knowing the task.
- ``rendezvous_metrics``: a policy in the pymunk env from the env's start s0 (``s0_*``) and from one
  random start per seed (positions uniform in the arena, speeds uniform in +-1 m/s): success (both
  arrived), the arrival-time difference (s, over the episodes where both arrived), the farther robot's
  final distance to the origin (m), the time taken (s) and the return.
- ``grid_metrics``: a one-robot policy of ``env=rendezvous_grid`` (a Q-table over cells) on both
  robots at once, synchronised to arrive together, from s0's positions scaled onto the court and from
  random cells, with the same metrics.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from controllers import Policy
from marl import AgentModel, LearnedPolicy
from marl.fuzzy import RolloutSynchroniser
from robots.rendezvous import (
    RUN1_START,
    GridModel,
    RendezvousConfig,
    RendezvousEnv,
    RendezvousGridEnv,
    RendezvousModel,
    run_episode,
)

RANDOM_SPEED = 1.0  # m/s: random starts draw each velocity component in +-this


def agent_model(config: RendezvousConfig) -> AgentModel:
    model = RendezvousModel(config)
    return AgentModel(
        transition=model.robot_transition,
        vector_transition=model.robot_force_transition,
        action_vectors=model.forces,
        cores=[config.position_cores, config.position_cores, config.velocity_cores, config.velocity_cores],
        arrived=model.in_goal,
        n_agents=2,
        continuous=config.action == "force",
        horizon=config.max_steps,
    )


def random_start(config: RendezvousConfig, seed: int) -> np.ndarray:
    bx, by = config.bounds  # type: ignore[misc]
    v = min(RANDOM_SPEED, config.velocity_bound)
    high = np.array([bx, by, v, v, bx, by, v, v])
    return np.random.default_rng(seed).uniform(-high, high)


EPISODE_KEYS = ("success", "arrival_time_difference_s", "final_distance_max_m", "time_s", "return")


def summarise(runs: list[dict[str, Any]]) -> dict[str, float]:
    gaps = [r["arrival_time_difference_s"] for r in runs if r["success"]]
    return {
        "success_rate": float(np.mean([r["success"] for r in runs])),
        "arrival_time_difference_s": float(np.mean(gaps)) if gaps else float("nan"),
        "final_distance_max_m": float(np.mean([r["final_distance_max_m"] for r in runs])),
        "time_s": float(np.mean([r["time_s"] for r in runs])),
        "return": float(np.mean([r["return"] for r in runs])),
    }


def with_s0(first: dict[str, Any], runs: list[dict[str, Any]]) -> dict[str, Any]:
    s0 = {f"s0_{k}": float(first[k]) for k in EPISODE_KEYS}
    return {**summarise(runs), **s0, "episodes": len(runs)}


def rendezvous_metrics(env: RendezvousEnv, policy: Policy, seeds: list[int]) -> dict[str, Any]:
    """Every episode's start is given to ``env.reset``, so ``env.random_start`` does not matter."""

    def act(obs: np.ndarray) -> Any:
        return policy.act(obs, None)

    policy.reset()
    first = run_episode(env, act, start=np.array(env.config.start))
    runs = []
    for seed in seeds:
        policy.reset()
        runs.append(run_episode(env, act, start=random_start(env.config, seed)))
    return with_s0(first, runs)


# -- the grid world -----------------------------------------------------------------------------


def cell_policy(env: RendezvousGridEnv, policy: Policy) -> Any:
    """Batch cells (B, 2) -> moves (B,) from a one-robot policy of the grid env (a network sees one-hot cells)."""
    model = env.model

    def base(cells: np.ndarray) -> np.ndarray:
        indices = model.index(cells)
        if isinstance(policy, LearnedPolicy):
            return np.array(
                [policy.act(spaces.flatten(env.observation_space, int(i)).astype(np.float32)) for i in indices]
            )
        return np.array([policy.act(int(i)) for i in indices])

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
