"""SUMO networks and the traffic environments built on them, all driven through libsumo.

Importing the package registers the Gymnasium ids:

- ``tmarl/Ring-v0``: the 22-vehicle ring with one AV (``sumo_nets.ring.RingEnv``).
- ``tmarl/Highway-v0``: the two-lane highway with one agent (``sumo_nets.highway.HighwayEnv``).

The PettingZoo factories for many agents are ``sumo_nets.ring_multi.parallel_env`` and
``sumo_nets.highway_multi.parallel_env``. ``sumo_nets.ring.RingVectorEnv`` is a Gymnasium
VectorEnv of several rings in one simulation.
"""

from gymnasium.envs.registration import register, registry

if "tmarl/Ring-v0" not in registry:
    register(id="tmarl/Ring-v0", entry_point="sumo_nets.ring.env:RingEnv")
if "tmarl/Highway-v0" not in registry:
    register(id="tmarl/Highway-v0", entry_point="sumo_nets.highway.env:HighwayEnv")
