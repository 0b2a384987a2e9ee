"""What a learner knows of its task: a picklable factory of TorchRL envs and the specs it has.

Single-agent envs have ``observation`` and ``action`` at the root. Multi-agent envs (any
PettingZoo ParallelEnv whose agents share their spaces, wrapped by ``pettingzoo_env``) put
every agent in one group, ``agents``, so each key has an agent dimension, and the env's
``state()``, when it has one, at the root as ``state``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pettingzoo import ParallelEnv
from pettingzoo.utils import BaseParallelWrapper
from torchrl.data import Categorical, TensorSpec
from torchrl.envs import EnvBase, PettingZooWrapper

from marl.model import AgentModel

EnvMaker = Callable[[], EnvBase]
GROUP = "agents"


class WithoutInfos(BaseParallelWrapper):
    """The same env with empty per-agent info dicts.

    TorchRL would turn every info entry into a tensor in the replay buffers, which no learner
    reads, and cannot for entries of changing length or text (the highway's vehicle lists).
    """

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        obs, _ = self.env.reset(seed=seed, options=options)
        return obs, {agent: {} for agent in obs}

    def step(self, actions: dict) -> tuple[dict, dict, dict, dict, dict]:
        obs, rewards, terminated, truncated, _ = self.env.step(actions)
        return obs, rewards, terminated, truncated, {agent: {} for agent in obs}


def pettingzoo_env(env: Any) -> EnvBase:
    """A PettingZoo ParallelEnv as a TorchRL env with all agents in the one group ``agents``."""
    agents = list(env.possible_agents)
    first = agents[0]
    for agent in agents[1:]:
        if env.observation_space(agent) != env.observation_space(first) or env.action_space(agent) != env.action_space(
            first
        ):
            raise ValueError(f"env: agents must share their spaces; {agent} differs from {first}")
    has_state = type(env).state is not ParallelEnv.state  # the base class's state() raises NotImplementedError
    with warnings.catch_warnings():
        # TorchRL warns on any PettingZoo but 1.24.3; the pinned 1.27 is what the tests run.
        warnings.filterwarnings("ignore", message="PettingZoo in TorchRL is tested", category=UserWarning)
        wrapped = PettingZooWrapper(
            WithoutInfos(env),
            group_map={GROUP: agents},
            categorical_actions=True,
            return_state=has_state,
            use_mask=False,
            device="cpu",
        )
    return wrapped


@dataclass
class EnvSource:
    """``make`` builds one env (in a worker process); the specs are read once from a probe.

    For multi-agent envs ``observation_shape`` and ``action_spec`` are per agent, and
    ``agents`` names them in the order of the agent dimension.
    """

    make: EnvMaker
    observation_shape: tuple[int, ...]
    action_spec: TensorSpec
    name: str
    agents: list[str] = field(default_factory=list)  # empty for a single-agent env
    state_shape: tuple[int, ...] | None = None  # the global state of a multi-agent env, if it has one
    # The task's own (Gymnasium) env, for learners that step it directly rather than through
    # TorchRL (tabular Q-learning); None where the task has none.
    make_raw: Callable[[], Any] | None = None
    # The task's known model, for model-based learners (marl.fuzzy); None where it has none.
    model: AgentModel | None = None
    # ``make_vector(k)``: k of these envs as one batched TorchRL env, each in its own process,
    # stepped together (collector.envs_per_worker); None: TorchRL's ParallelEnv of ``make``.
    make_vector: Callable[[int], EnvBase] | None = None

    @classmethod
    def probe(
        cls,
        make: EnvMaker,
        name: str,
        make_raw: Callable[[], Any] | None = None,
        model: AgentModel | None = None,
        make_vector: Callable[[int], EnvBase] | None = None,
    ) -> EnvSource:
        env = make()
        try:
            if GROUP in env.observation_spec.keys():
                group_spec = env.observation_spec[GROUP]
                agents = list(env.group_map[GROUP]) if hasattr(env, "group_map") else []
                obs_shape = tuple(group_spec["observation"].shape[1:])
                action_spec = env.full_action_spec[GROUP, "action"].clone()
                n = action_spec.shape[0]
                agents = agents or [f"agent_{k}" for k in range(n)]
                state = env.observation_spec.get("state", None)
                return cls(
                    make,
                    obs_shape,
                    action_spec[0],
                    name,
                    agents,
                    tuple(state.shape) if state is not None else None,
                    make_raw,
                    model,
                )
            obs_shape = tuple(env.observation_spec["observation"].shape)
            action_spec = env.action_spec.clone()
        finally:
            env.close()
        return cls(make, obs_shape, action_spec, name, make_raw=make_raw, model=model, make_vector=make_vector)

    @property
    def discrete(self) -> bool:
        return isinstance(self.action_spec, Categorical)

    @property
    def multi_agent(self) -> bool:
        return bool(self.agents)

    @property
    def n_agents(self) -> int:
        return len(self.agents) or 1

    def group_action_spec(self) -> TensorSpec:
        """The action spec of the whole group: the per-agent spec with an agent dimension in front."""
        return self.action_spec.expand(self.n_agents, *self.action_spec.shape)

    def actions_text(self) -> str:
        """The action spec in words, for error messages: "3 discrete actions", "continuous (1,) in [-1, 1]"."""
        if self.discrete:
            return f"{self.action_spec.n} discrete actions"
        low, high = self.action_spec.space.low, self.action_spec.space.high
        return f"continuous {tuple(self.action_spec.shape)} in [{low.min().item():g}, {high.max().item():g}]"
