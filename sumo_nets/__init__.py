"""SUMO networks and the traffic environments built on them, all driven through libsumo.

Importing the package registers the Gymnasium ids:

- ``tmarl/Ring-v0``: the 22-vehicle ring with one AV (``sumo_nets.ring.RingEnv``).

The PettingZoo factory for many AVs is ``sumo_nets.ring_multi.parallel_env``.
"""

from gymnasium.envs.registration import register, registry

from sumo_nets.errors import ConfigError

if "tmarl/Ring-v0" not in registry:
    register(id="tmarl/Ring-v0", entry_point="sumo_nets.ring.env:RingEnv", disable_env_checker=True)

__all__ = ["ConfigError"]
