"""Seed 003's two-robot consensus with Q-learnt obstacle avoidance, on e-pucks in a pymunk arena.

- ``arena``: the 10 m × 10 m walled floor with box obstacles, robots with proximity, GPS, compass.
- ``turns``: the discretised state, the six turns and their execution (shared by the two below).
- ``avoidance_env``: the avoidance sub-task for one robot (Gymnasium ``tmarl/ObstacleAvoidance-v0``).
- ``protocol``: the consensus controller driven by a learnt Q-table.
- ``env``: the N-robot task as a PettingZoo ParallelEnv, and an episode runner for the protocol.
- ``qtable_io``: saving, loading and transferring Q-tables.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from robots.consensus.arena import OBSTACLE_KIND, WALL_KIND, Arena, ArenaConfig, build_arena
from robots.consensus.avoidance_env import AvoidanceConfig, ObstacleAvoidanceEnv
from robots.consensus.env import ConsensusConfig, ConsensusEnv, run_protocol_episode, run_team_episode
from robots.consensus.protocol import ADDITIONS, SEED_PROTOCOL, ConsensusProtocol
from robots.consensus.qtable_io import load_q_table, save_q_table, transfer
from robots.consensus.turns import (
    ACTION_NAMES,
    LEVELS,
    NUM_ACTIONS,
    NUM_STATES,
    TURN_DEGREES,
    Maneuver,
    level_index,
    state_index,
    threshold_holds,
)

__all__ = [
    "ACTION_NAMES",
    "LEVELS",
    "NUM_ACTIONS",
    "NUM_STATES",
    "OBSTACLE_KIND",
    "TURN_DEGREES",
    "WALL_KIND",
    "Arena",
    "ArenaConfig",
    "AvoidanceConfig",
    "ConsensusConfig",
    "ConsensusEnv",
    "ADDITIONS",
    "ConsensusProtocol",
    "SEED_PROTOCOL",
    "Maneuver",
    "ObstacleAvoidanceEnv",
    "build_arena",
    "level_index",
    "load_q_table",
    "run_protocol_episode",
    "run_team_episode",
    "save_q_table",
    "state_index",
    "threshold_holds",
    "transfer",
]

if "tmarl/ObstacleAvoidance-v0" not in registry:
    register(id="tmarl/ObstacleAvoidance-v0", entry_point="robots.consensus.avoidance_env:ObstacleAvoidanceEnv")
