"""``env=ring_multi``: the ring with ``env.num_avs`` AVs (default 3) as a PettingZoo ParallelEnv.

Everything but the env is the ring's (``ring.py``): the same protocol, metrics, plots, recording
and replay. Every controller drives each AV with its own copy; all AVs share the team reward.
"""

from __future__ import annotations

from typing import Any

from controllers.errors import ConfigError
from experiments.tasks import register
from experiments.tasks.base import per_agent
from experiments.tasks.ring import RING_CONTROLLERS, RingEnvSchema, RingTask, check_ring
from experiments.tasks.untrained import untrained_controller
from marl import caps
from sumo_nets.ring import RingParallelEnv
from sumo_nets.ring.config import DISCRETE_ACTION_KINDS

CONTROLLERS = {
    **{name: per_agent(spec) for name, spec in RING_CONTROLLERS.items()},
    "untrained": untrained_controller(),  # a multi-agent learner's network drives every AV itself
}


class RingMultiTask(RingTask):
    name = "ring_multi"
    schema = RingEnvSchema
    controllers = CONTROLLERS
    benchmark = ""  # the ring's benchmark times the one-AV env (experiments.bench env=ring)

    def check(self, cfg: RingEnvSchema) -> None:
        check_ring(cfg)
        if cfg.residual != "none":
            raise ConfigError("residual", f"env=ring_multi has no residual action; use env=ring (got {cfg.residual!r})")

    def make_env(self, cfg: RingEnvSchema, **overrides: Any) -> Any:
        return RingParallelEnv(self.ring_config(cfg, **overrides))

    def offers(self, cfg: RingEnvSchema) -> frozenset[str]:
        discrete = {caps.DISCRETE_ACTIONS} if cfg.action in DISCRETE_ACTION_KINDS else set()
        return frozenset({caps.SEVERAL_AGENTS, caps.GLOBAL_STATE, *discrete})


TASK = register(RingMultiTask())
