"""``env=highway_multi``: the highway with ``env.num_agents`` agents (default 3) as a PettingZoo ParallelEnv.

Per-agent rewards, the team reward in ``info``, ``state()`` for mixers and centralised critics.
Scoring, plots, recording and replay are the highway's (``highway.py``); the rule-based driver
drives each agent with its own copy.
"""

from __future__ import annotations

from typing import Any

from experiments.tasks import register
from experiments.tasks.base import per_agent
from experiments.tasks.highway import HIGHWAY_CONTROLLERS, HighwayEnvSchema, HighwayTask, check_highway
from marl import caps
from sumo_nets import highway


class HighwayMultiTask(HighwayTask):
    name = "highway_multi"
    schema = HighwayEnvSchema
    controllers = {name: per_agent(spec) for name, spec in HIGHWAY_CONTROLLERS.items()}
    benchmark = ""  # the highway's benchmark times the one-agent env (experiments.bench env=highway)

    def check(self, cfg: HighwayEnvSchema) -> None:
        check_highway(cfg)

    def make_env(self, cfg: HighwayEnvSchema, **overrides: Any) -> Any:
        return highway.HighwayParallelEnv(self.road(cfg, **overrides))

    def offers(self, cfg: HighwayEnvSchema) -> frozenset[str]:
        return frozenset({caps.SEVERAL_AGENTS, caps.DISCRETE_ACTIONS, caps.GLOBAL_STATE})


TASK = register(HighwayMultiTask())
