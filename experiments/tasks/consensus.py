"""``env=consensus``: seed 003's two e-pucks that meet, then drive together to a destination, round obstacles.

Two ways to drive it: the seed's protocol (``controller=consensus_protocol``), whose avoidance
turns come from a Q-table learnt on ``env=obstacle_avoidance`` and transferred to every robot; or
a multi-agent learner end to end (``algo=shared_ppo`` ...). Both are scored on random layouts,
one per seed. ``docs/tasks/consensus.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from controllers import Policy
from controllers.errors import ConfigError
from experiments import learned
from experiments.recording.robots import Pose, RobotTap, write_scan
from experiments.tasks import register
from experiments.tasks.base import ControllerSpec, Scored, Task
from experiments.tasks.obstacle_avoidance import EPUCK_BOX, ObstacleAvoidanceEnvSchema, arena_entities
from experiments.tasks.obstacle_avoidance import TASK as AVOIDANCE
from marl import caps
from robots import consensus
from robots.consensus import ADDITIONS, ConsensusEnv, ConsensusProtocol, run_protocol_episode, transfer


@dataclass
class ConsensusEnvSchema:
    """robots.consensus.ConsensusEnv's main keys: two e-pucks meet, then drive together to a destination."""

    name: str = "consensus"
    size: float = 10.0  # m, the square arena's side
    num_obstacles: int = 3
    robots: int = 2
    max_steps: int = 3000  # of control_dt
    control_dt: float = 0.1  # s
    meet_distance: float = 0.2  # m: consensus
    goal_radius: float = 0.3  # m around the destination
    action: str = "move"  # move: six discrete moves per robot; wheels: (left, right) wheel speeds, rad/s


@dataclass
class ConsensusProtocolSchema:
    """Seed 003's consensus protocol (robots.consensus.ConsensusProtocol) with a transferred avoidance Q-table."""

    name: str = "consensus_protocol"
    q_table: str | None = None  # an algo=q_table checkpoint trained on env=obstacle_avoidance (required)
    # The additions to the seed's protocol (robots/consensus/protocol.py); all false: the seed's protocol alone.
    commit_side: bool = True  # a detour keeps the side of its first turn; False: every turn the table's greedy one
    formation_slots: bool = True  # after consensus each robot heads for its own slot beside the destination
    leader_slowdown: bool = True  # a robot ahead of the others slows down until they catch up
    regroup: bool = True  # consensus latches until the team spreads beyond 0.5 m; False: re-meet beyond meet_distance
    fallback_turn: bool = True  # an unlearnt table row turns away from the nearest reading; False: its first turn


# -- seed 003's transfer: the avoidance table of one robot, a copy for every robot -----------------


def avoidance_env_for(env_cfg: ConsensusEnvSchema) -> ObstacleAvoidanceEnvSchema:
    """The sub-task in arenas like the team's (size, obstacle count)."""
    return ObstacleAvoidanceEnvSchema(size=env_cfg.size, num_obstacles=env_cfg.num_obstacles)


def avoidance_table(path: str, env_cfg: ConsensusEnvSchema, key: str = "controller.q_table") -> np.ndarray:
    """The Q-table (4^8, 6) of an algo=q_table checkpoint trained on env=obstacle_avoidance."""
    avoidance = avoidance_env_for(env_cfg)
    payload = learned.load_checkpoint(path, AVOIDANCE.identity(avoidance), key=key, algo="q_table")
    return learned.learner_from_checkpoint(payload, AVOIDANCE.env_source(avoidance)).q


def check_protocol_table(cfg: ConsensusProtocolSchema, env_cfg: ConsensusEnvSchema, key: str) -> None:
    if not cfg.q_table:
        raise ConfigError(
            f"{key}.q_table",
            "needs an algo=q_table checkpoint of env=obstacle_avoidance "
            "(python -m experiments.train env=obstacle_avoidance algo=q_table)",
        )
    avoidance_table(str(cfg.q_table), env_cfg, key=f"{key}.q_table")


def consensus_protocol(cfg: ConsensusProtocolSchema, env_cfg: ConsensusEnvSchema) -> ConsensusProtocol:
    q = avoidance_table(str(cfg.q_table), env_cfg)
    agents = [f"robot_{k}" for k in range(env_cfg.robots)]  # ConsensusEnv's agent names
    tables = dict(zip(agents, transfer(q, env_cfg.robots)))
    return ConsensusProtocol(tables, meet_distance=env_cfg.meet_distance, **protocol_flags(cfg))


def protocol_flags(cfg: Any) -> dict[str, bool]:
    """The protocol's on/off keys (the seed's additions and the fallback turn) as ``cfg`` has them."""
    return {key: bool(getattr(cfg, key)) for key in (*ADDITIONS, "fallback_turn")}


class ConsensusTask(Task):
    name = "consensus"
    schema = ConsensusEnvSchema
    controllers = {
        "consensus_protocol": ControllerSpec(
            ConsensusProtocolSchema, consensus_protocol, {"action": "wheels"}, check_protocol_table
        )
    }
    benchmark = "the two-robot env's steps/s under random moves"

    def robot_config(self, cfg: ConsensusEnvSchema) -> consensus.ConsensusConfig:
        arena = consensus.ArenaConfig(size=cfg.size, num_obstacles=cfg.num_obstacles, robots=cfg.robots)
        keys = ("max_steps", "control_dt", "meet_distance", "goal_radius", "action")
        return consensus.ConsensusConfig(arena=arena, **{k: getattr(cfg, k) for k in keys})  # validates itself

    def check(self, cfg: ConsensusEnvSchema) -> None:
        self.robot_config(cfg)

    def make_env(self, cfg: ConsensusEnvSchema, **overrides: Any) -> Any:
        return ConsensusEnv(self.robot_config(cfg))

    def offers(self, cfg: ConsensusEnvSchema) -> frozenset[str]:
        discrete = {caps.DISCRETE_ACTIONS} if cfg.action == "move" else set()
        return frozenset({caps.SEVERAL_AGENTS, caps.GLOBAL_STATE, *discrete})

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        """One random layout per seed."""
        env = self.recorded(self.make_env(cfg), recorder)
        try:
            return summarise([team_episode(env, policy, seed) for seed in seeds]), None
        finally:
            env.close()

    def tap(self, env: Any, recorder: Any) -> Any:
        return ConsensusTap(recorder)

    def bench(self, cfg: DictConfig, env_cfg: ConsensusEnvSchema, folder: Path) -> dict[str, Any]:
        print(f"timing {cfg.steps} steps of env=consensus (random actions) ...")
        result = bench_consensus(self.make_env(replace(env_cfg, action="move")), env_cfg.robots, cfg.steps, cfg.seed)
        print(f"  ConsensusEnv   {result['steps_per_s']:9.0f} steps/s  ({result['robots']} robots)")
        return result


def team_episode(env: Any, policy: Policy, seed: int, watch: Any = None) -> dict[str, Any]:
    """One episode of a team policy (the protocol, or a learner: dicts in, dicts out) on the layout of ``seed``."""
    return run_protocol_episode(env, policy, seed, watch)


def summarise(runs: list[dict[str, Any]], missing: float | None = float("nan")) -> dict[str, Any]:
    """Means over layouts of a consensus policy's or the protocol's episodes (``run_team_episode``'s metrics).

    A mean over no episodes (no success, no consensus) is ``missing``."""

    def mean(key: str) -> float | None:
        kept = [r[key] for r in runs if r[key] is not None]
        return float(np.mean(kept)) if kept else missing

    return {
        "return": float(np.mean([r["return"] for r in runs])),
        "success_rate": float(np.mean([r["success"] for r in runs])),
        "successes": int(sum(r["success"] for r in runs)),
        "collisions": int(sum(r["collisions"] for r in runs)),
        "episodes_with_collisions": int(sum(r["collisions"] > 0 for r in runs)),
        "time_to_destination": mean("time_to_destination"),
        "mean_inter_robot_distance_after_consensus": mean("mean_inter_robot_distance_after_consensus"),
        "consensus_time": mean("consensus_time"),
        "consensus_reached": int(sum(r["consensus_time"] is not None for r in runs)),
        "episodes": len(runs),
    }


def bench_consensus(env: ConsensusEnv, robots: int, steps: int, seed: int) -> dict[str, Any]:
    """ConsensusEnv steps/s with uniformly random discrete actions for both robots, resets included."""
    rng = np.random.default_rng(seed)
    try:
        env.reset(seed=seed)
        episodes = 0
        start = time.perf_counter()
        for _ in range(steps):
            env.step({agent: int(rng.integers(env.action_space(agent).n)) for agent in env.agents})
            if not env.agents:
                episodes += 1
                env.reset(seed=seed + episodes)
        wall = time.perf_counter() - start
    finally:
        env.close()
    return {"steps_per_s": steps / wall, "episodes": episodes, "robots": robots}


class ConsensusTap(RobotTap):
    """Poses from the arena's robots; each robot's rays from its info's readings (no second, noisy read)."""

    robot_size = EPUCK_BOX

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(env.unwrapped.time)

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        arena = env.unwrapped.arena
        return {agent: robot.pose for agent, robot in zip(env.unwrapped.possible_agents, arena.robots)}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        return arena_entities(env.unwrapped.arena, ns)

    def extra(self, env: Any, info: dict[str, Any], ns: int) -> None:
        arena = env.unwrapped.arena
        for agent, robot, sensors in zip(env.unwrapped.possible_agents, arena.robots, arena.sensors):
            if agent in info:
                write_scan(self.recorder, f"/robots/{agent}/scan", ns, robot.pose, sensors, info[agent]["readings"])


TASK = register(ConsensusTask())
