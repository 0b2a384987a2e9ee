"""What a learner knows of its task: a picklable factory of TorchRL envs and the specs it has."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from torchrl.data import Categorical, TensorSpec
from torchrl.envs import EnvBase

EnvMaker = Callable[[], EnvBase]


@dataclass
class EnvSource:
    """``make`` builds one env (in a worker process); the specs are read once from a probe."""

    make: EnvMaker
    observation_shape: tuple[int, ...]
    action_spec: TensorSpec
    name: str
    details: dict = field(default_factory=dict)  # what else the observations depend on (scales, ...)

    @classmethod
    def probe(cls, make: EnvMaker, name: str, details: dict | None = None) -> EnvSource:
        env = make()
        try:
            obs_shape = tuple(env.observation_spec["observation"].shape)
            action_spec = env.action_spec.clone()
        finally:
            env.close()
        return cls(make, obs_shape, action_spec, name, dict(details or {}))

    @property
    def discrete(self) -> bool:
        return isinstance(self.action_spec, Categorical)

    def identity(self) -> dict:
        """What a checkpoint must match to be loaded against this env."""
        if self.discrete:
            actions = f"{self.action_spec.n} discrete actions"
        else:
            low, high = self.action_spec.space.low, self.action_spec.space.high
            actions = f"continuous {tuple(self.action_spec.shape)} in [{low.min().item():g}, {high.max().item():g}]"
        return {
            "env": self.name,
            "observation_shape": list(self.observation_shape),
            "actions": actions,
            "details": self.details,
        }
