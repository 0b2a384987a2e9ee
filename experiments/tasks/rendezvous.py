"""``env=rendezvous``: seed 000's two force-driven robots that must reach the origin at the same time, in
minimum time, solved on the task's known model by fuzzy Q-iteration or WoLF-PHC.

- ``agent_model``: ``robots.rendezvous.RendezvousModel`` as ``marl.AgentModel`` (2 robots, the env's
  cores and forces), so that ``marl`` learns on it without knowing the task.
- ``rendezvous_metrics``: a policy in the pymunk env from the env's start s0 (``s0_*``) and from one
  random start per seed (positions uniform in the arena, speeds uniform in +-1 m/s): success (both
  arrived), the arrival-time difference (s, over the episodes where both arrived), the farther robot's
  final distance to the origin (m), the time taken (s) and the return.

``docs/tasks/rendezvous.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from controllers import Policy
from experiments.recording import foxglove as fg
from experiments.recording.robots import Pose, RobotTap
from experiments.tasks import register
from experiments.tasks.base import Scored, Task
from marl import AgentModel, caps
from robots.rendezvous import RendezvousConfig, RendezvousEnv, RendezvousModel, run_episode


@dataclass
class RendezvousEnvSchema:
    """robots.rendezvous.RendezvousEnv's main keys: two force-driven robots reach the origin together."""

    name: str = "rendezvous"
    step_s: float = 0.4
    mass: float = 1.0  # kg
    damping: float = 1.0  # N s/m
    goal_radius: float = 0.1  # m
    goal_speed: float = 0.2  # m/s
    sync_penalty: float = 1.0  # extra cost per step while only one robot has arrived
    max_steps: int = 200
    random_start: bool = False
    start: list[float] = field(default_factory=lambda: [-4.0, -6.0, -2.0, 2.0, 5.0, 3.0, 2.0, -1.0])
    position_cores: list[float] = field(default_factory=lambda: [-6.0, -3.0, -0.3, -0.1, 0.0, 0.1, 0.3, 3.0, 6.0])
    velocity_cores: list[float] = field(default_factory=lambda: [-3.0, -1.0, 0.0, 1.0, 3.0])
    # force: each robot's (fx, fy) in N, so a fuzzy policy can interpolate forces (the seed's);
    # index: one of the 25 discrete forces per robot
    action: str = "force"


LISTS = ("start", "position_cores", "velocity_cores")


class RendezvousTask(Task):
    name = "rendezvous"
    schema = RendezvousEnvSchema
    requires = frozenset({caps.MODEL})  # solved on its model: only the learners that need one train here
    benchmark = "fuzzy Q-iteration's time per iteration on the model"

    def robot_config(self, cfg: RendezvousEnvSchema) -> RendezvousConfig:
        values = self.fields(cfg)
        return RendezvousConfig(**{k: tuple(v) if k in LISTS else v for k, v in values.items()})  # validates itself

    def check(self, cfg: RendezvousEnvSchema) -> None:
        self.robot_config(cfg)

    def make_env(self, cfg: RendezvousEnvSchema, **overrides: Any) -> Any:
        return RendezvousEnv(self.robot_config(cfg))

    def offers(self, cfg: RendezvousEnvSchema) -> frozenset[str]:
        discrete = {caps.DISCRETE_ACTIONS} if cfg.action == "index" else set()
        return frozenset({caps.ONE_AGENT, caps.MODEL, *discrete})

    def details(self, cfg: RendezvousEnvSchema) -> dict[str, Any]:
        # What the fuzzy parameters mean: a table for other cores or dynamics is refused.
        keys = ("step_s", "mass", "damping", "goal_radius", "goal_speed", "position_cores", "velocity_cores")
        return {k: getattr(cfg, k) for k in keys}

    def model(self, cfg: RendezvousEnvSchema) -> AgentModel:
        return agent_model(self.robot_config(cfg))

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        env = self.recorded(self.make_env(cfg), recorder)
        try:
            return rendezvous_metrics(env, policy, seeds), None
        finally:
            env.close()

    def tap(self, env: Any, recorder: Any) -> Any:
        return RendezvousTap(recorder)

    def bench(self, cfg: DictConfig, env_cfg: RendezvousEnvSchema, folder: Path) -> dict[str, Any]:
        print("timing fuzzy Q-iteration on the rendezvous (triangular cores, gamma 0.96, xi 0.05) ...")
        result = bench_fuzzy_q(self.robot_config(env_cfg))
        print(
            f"  {result['iterations']} iterations over {result['cores']} cores x {result['actions']} actions: "
            f"{result['ms_per_iteration']:.1f} ms per iteration, {result['training_s']:.2f} s with the model sampling"
        )
        return result


def cores(config: RendezvousConfig) -> list[tuple[float, ...]]:
    """The per-robot partition's cores: x, y, vx, vy."""
    return [config.position_cores, config.position_cores, config.velocity_cores, config.velocity_cores]


def agent_model(config: RendezvousConfig) -> AgentModel:
    model = RendezvousModel(config)
    return AgentModel(
        transition=model.robot_transition,
        vector_transition=model.robot_force_transition,
        action_vectors=model.forces,
        cores=cores(config),
        arrived=model.in_goal,
        n_agents=2,
        continuous=config.action == "force",
        horizon=config.max_steps,
    )


def bench_fuzzy_q(config: RendezvousConfig) -> dict[str, Any]:
    """Fuzzy Q-iteration on the rendezvous model (seed 000's Run 1: triangular cores, gamma 0.96, xi 0.05)."""
    from marl.fuzzy import TriangularPartition, fuzzy_q_iteration

    model = RendezvousModel(config)
    partition = TriangularPartition(cores(config))
    result = fuzzy_q_iteration(partition, model.n_actions, model.robot_transition, 0.96, 0.05)
    return {
        "cores": int(partition.n_cores),
        "actions": int(model.n_actions),
        "iterations": int(result.iterations),
        "ms_per_iteration": 1e3 * result.iteration_time_s / max(result.iterations, 1),
        "setup_s": result.setup_time_s,
        "training_s": result.setup_time_s + result.iteration_time_s,
    }


RANDOM_SPEED = 1.0  # m/s: random starts draw each velocity component in +-this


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
    first = run_episode(env, policy, start=np.array(env.config.start))
    runs = [run_episode(env, policy, start=random_start(env.config, seed)) for seed in seeds]
    return with_s0(first, runs)


class RendezvousTap(RobotTap):
    robot_size = (0.3, 0.3, 0.2)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["steps"] * env.unwrapped.config.step_s)

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        out = {}
        for k, ((x, y), (vx, vy)) in enumerate(zip(info["positions"], info["velocities"])):
            out[f"robot_{k}"] = (x, y, float(np.arctan2(vy, vx)) if vx or vy else 0.0)
        return out

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        radius = env.unwrapped.config.goal_radius
        return [fg.entity(ns, "goal", cubes=[fg.cube(0.0, 0.0, 0.0, (2 * radius, 2 * radius, 0.01), fg.GREEN)])]


TASK = register(RendezvousTask())
