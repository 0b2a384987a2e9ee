"""PettingZoo entry point for the multi-AV ring: ``from sumo_nets import ring_multi; ring_multi.parallel_env()``."""

from sumo_nets.ring.parallel_env import RingParallelEnv, parallel_env

__all__ = ["RingParallelEnv", "parallel_env"]
