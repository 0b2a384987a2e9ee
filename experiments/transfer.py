"""Seed 003's transfer learning: an avoidance Q-table learnt by one robot, used by every robot of the team.

``avoidance_table`` loads an ``algo=q_table`` checkpoint of ``env=obstacle_avoidance`` (refusing one
of another task or algorithm), ``consensus_protocol`` hands a copy of it to each robot of
``env=consensus`` inside the seed's protocol (``robots.consensus.ConsensusProtocol``).
"""

from __future__ import annotations

import numpy as np

from experiments.learned import learner_from_checkpoint, load_checkpoint
from experiments.schema import ConsensusEnvSchema, ConsensusProtocolSchema, ObstacleAvoidanceEnvSchema
from robots.consensus import ConsensusProtocol, transfer


def avoidance_env_for(env_cfg: ConsensusEnvSchema) -> ObstacleAvoidanceEnvSchema:
    """The sub-task in arenas like the team's (size, obstacle count)."""
    return ObstacleAvoidanceEnvSchema(size=env_cfg.size, num_obstacles=env_cfg.num_obstacles)


def avoidance_table(path: str, env_cfg: ConsensusEnvSchema, key: str = "controller.q_table") -> np.ndarray:
    """The Q-table (4^8, 6) of an algo=q_table checkpoint trained on env=obstacle_avoidance."""
    avoidance = avoidance_env_for(env_cfg)
    payload = load_checkpoint(path, avoidance, key=key, algo="q_table")
    return learner_from_checkpoint(payload, avoidance).q


def consensus_protocol(cfg: ConsensusProtocolSchema, env_cfg: ConsensusEnvSchema) -> ConsensusProtocol:
    q = avoidance_table(str(cfg.q_table), env_cfg)
    agents = [f"robot_{k}" for k in range(env_cfg.robots)]  # ConsensusEnv's agent names
    tables = dict(zip(agents, transfer(q, env_cfg.robots)))
    return ConsensusProtocol(tables, meet_distance=env_cfg.meet_distance, commit_side=cfg.commit_side)
