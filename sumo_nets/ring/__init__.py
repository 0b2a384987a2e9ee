"""The single-lane ring road (seed 004, chapter 4)."""

from sumo_nets.ring.config import HumanDriverConfig, RingConfig, validate
from sumo_nets.ring.env import RingEnv
from sumo_nets.ring.parallel_env import RingParallelEnv, parallel_env
from sumo_nets.ring.simulation import RingSimulation, RingState
from sumo_nets.ring.vector_env import RingVectorEnv

__all__ = [
    "HumanDriverConfig",
    "RingConfig",
    "RingEnv",
    "RingParallelEnv",
    "RingSimulation",
    "RingState",
    "RingVectorEnv",
    "parallel_env",
    "validate",
]
