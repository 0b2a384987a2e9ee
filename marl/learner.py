"""The one learner API every algorithm implements, traffic and robots alike.

learner = make_learner(source, algo_cfg, collector_cfg, seed)
learner.train(frames, callbacks=[...])   # callbacks(learner, stats) after every batch
policy = learner.policy()                # act(obs, info) -> action, reset()
learner.state_dict() / learner.load_state_dict(state)
"""

from __future__ import annotations

import random
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule
from torchrl.envs.utils import ExplorationType, set_exploration_type

from controllers.errors import ConfigError
from marl.collect import make_collector
from marl.config import CollectorConfig
from marl.envs import GROUP, EnvSource

Callback = Callable[["Learner", dict[str, float]], None]


class StopTraining(Exception):  # noqa: N818 (a signal, not an error)
    """Raised by a callback to end ``train`` early (a task solved, say); the learner keeps what it learnt."""


class LearnedPolicy:
    """A trained actor with a controller's call shape: numpy observation in, env action out."""

    def __init__(self, actor: TensorDictModule, discrete: bool) -> None:
        self.actor = actor
        self.discrete = discrete

    def act(self, obs: Any, info: dict | None = None) -> Any:
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            td = TensorDict({"observation": torch.as_tensor(np.asarray(obs), dtype=torch.float32)}, batch_size=[])
            action = self.actor(td)["action"]
        return int(action.item()) if self.discrete else action.numpy()

    def reset(self) -> None:
        pass


class MultiAgentLearnedPolicy:
    """A trained multi-agent actor as a PettingZoo policy: a dict of observations in, a dict of actions out.

    ``memory`` holds what a recurrent actor carries from step to step (its hidden state, the
    last action), as the zeros it starts each episode with; the actor writes the next values
    under ``("next", key)``, as it does inside a collector.
    """

    def __init__(
        self, actor: TensorDictModule, agents: list[str], discrete: bool, memory: dict[Any, torch.Tensor] | None = None
    ) -> None:
        self.actor, self.agents, self.discrete = actor, list(agents), discrete
        self.initial_memory = dict(memory or {})
        self.reset()

    def reset(self) -> None:
        self.memory = {key: value.clone() for key, value in self.initial_memory.items()}
        self.is_init = True

    def act(self, obs: dict[str, Any], info: dict | None = None) -> dict[str, Any]:
        missing = [agent for agent in self.agents if agent not in obs]
        if missing:
            raise ValueError(f"observation: no entry for {', '.join(missing)}; the policy was trained on {self.agents}")
        stacked = torch.as_tensor(np.stack([np.asarray(obs[agent]) for agent in self.agents]), dtype=torch.float32)
        td = TensorDict({(GROUP, "observation"): stacked, "is_init": torch.tensor([self.is_init])}, batch_size=[])
        for key, value in self.memory.items():
            td.set(key, value)
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            td = self.actor(td)
        for key in self.memory:
            self.memory[key] = td.get(("next", *key))
        self.is_init = False
        actions = td.get((GROUP, "action"))
        if self.discrete:
            return {agent: int(actions[k].item()) for k, agent in enumerate(self.agents)}
        return {agent: actions[k].numpy() for k, agent in enumerate(self.agents)}


def rng_state() -> dict[str, Any]:
    return {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()}


def set_rng_state(state: dict[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])
    random.setstate(state["python"])


class Learner(ABC):
    """The API: built from an ``EnvSource`` and a config; ``train``, ``policy``, ``state_dict``."""

    # Learns from batches that older weights collected, so a worker may collect during the update.
    off_policy: bool = False

    @classmethod
    def check_collector(cls, name: str, collector: CollectorConfig) -> None:
        if collector.overlap and not cls.off_policy:
            raise ConfigError(
                "collector.overlap",
                f"only for the off-policy learners (dqn, double_dqn, dueling_dqn, vdn, qmix); algo={name} is not one",
            )

    def __init__(self, source: EnvSource, cfg: Any, collector: CollectorConfig, seed: int) -> None:
        cfg.validate()
        collector.validate()
        self.check_collector(cfg.name, collector)
        self.source, self.cfg, self.collector_cfg, self.seed = source, cfg, collector, seed
        self.frames_done = 0
        self.updates_done = 0
        torch.manual_seed(seed)
        np.random.seed(seed % 2**32)
        random.seed(seed)
        self._build()

    @abstractmethod
    def _build(self) -> None:
        """Networks, loss, optimiser (or table) and the rest, from ``self.source`` and ``self.cfg``."""

    @abstractmethod
    def train(self, frames: int, callbacks: Sequence[Callback] = ()) -> None:
        """Learn from ``frames`` more env steps, calling ``callback(learner, stats)`` as it goes."""

    @abstractmethod
    def policy(self) -> Any:
        """The greedy policy, with a controller's call shape: ``act(obs, info)``, ``reset()``."""

    def summary(self) -> dict[str, float]:
        """How training went, beyond the frames (iterations to converge, say); the run adds it to metrics.json."""
        return {}

    @abstractmethod
    def _state(self) -> dict[str, Any]: ...

    @abstractmethod
    def _load_state(self, state: dict[str, Any]) -> None: ...

    def state_dict(self) -> dict[str, Any]:
        return {
            "frames_done": self.frames_done,
            "updates_done": self.updates_done,
            "rng": rng_state(),
            **self._state(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.frames_done = int(state["frames_done"])
        self.updates_done = int(state["updates_done"])
        self._load_state(state)
        set_rng_state(state["rng"])


class TorchRLLearner(Learner):
    """A learner trained from a TorchRL collector's batches: every learner but the tabular one."""

    def __init__(self, source: EnvSource, cfg: Any, collector: CollectorConfig, seed: int) -> None:
        envs = collector.workers * collector.envs_per_worker
        if cfg.frames_per_batch % envs:
            raise ValueError(
                f"algo.frames_per_batch: must be a multiple of collector.workers x envs_per_worker = {envs} "
                f"(got {cfg.frames_per_batch})"
            )
        super().__init__(source, cfg, collector, seed)

    # -- what each algorithm provides ---------------------------------------------------------

    @abstractmethod
    def _collection_policy(self) -> TensorDictModule:
        """The exploring policy the collector runs."""

    @abstractmethod
    def _greedy_actor(self) -> TensorDictModule:
        """The deterministic actor behind ``policy()``."""

    @abstractmethod
    def _learn(self, batch: TensorDictBase) -> dict[str, float]:
        """Update from one collected batch; return scalars to log."""

    def _frames_per_batch(self) -> int:
        return self.cfg.frames_per_batch

    def _init_random_frames(self) -> int:
        return 0

    def _env_transforms(self) -> Callable[[], list] | None:
        """A picklable factory of extra TorchRL transforms the training envs need (recurrent state, ...)."""
        return None

    def _policy_memory(self) -> dict[Any, torch.Tensor]:
        """What a recurrent multi-agent actor carries between steps, as its zeros at an episode start."""
        return {}

    # -- the API ------------------------------------------------------------------------------

    def train(self, frames: int, callbacks: Sequence[Callback] = ()) -> None:
        """Collect and learn from ``frames`` more frames (rounded up to whole batches)."""
        per_batch = self._frames_per_batch()
        total = -(-frames // per_batch) * per_batch
        policy = self._collection_policy()
        collector = make_collector(
            self.source.make,
            self.source.make_vector,
            self._env_transforms(),
            policy,
            self.collector_cfg,
            per_batch,
            total,
            seed=self.seed + self.frames_done,  # a resumed run continues on fresh episodes
            init_random_frames=self._init_random_frames(),
        )
        try:
            for batch in collector:
                self.frames_done += batch.numel()  # before learning: a Ctrl-C mid-update keeps the count
                stats = self._learn(batch)
                if not self.collector_cfg.overlap:  # overlapped, the collector sends them between batches
                    collector.update_policy_weights_(policy)
                stats.update(episode_stats(batch, self.source.multi_agent))
                stats["frames"] = float(self.frames_done)
                for callback in callbacks:
                    callback(self, stats)
        except StopTraining:
            pass
        finally:
            collector.shutdown()

    def policy(self) -> LearnedPolicy | MultiAgentLearnedPolicy:
        if self.source.multi_agent:
            return MultiAgentLearnedPolicy(
                self._greedy_actor(), self.source.agents, self.source.discrete, self._policy_memory()
            )
        return LearnedPolicy(self._greedy_actor(), self.source.discrete)

    def load_state_dict(self, state: dict[str, Any]) -> None:
        super().load_state_dict(state)
        for group in self.optimizer.param_groups:  # a resumed run may ask for another lr
            group["lr"] = self.cfg.lr


def episode_stats(batch: TensorDictBase, multi_agent: bool = False) -> dict[str, float]:
    """Mean return (over agents, for several), length and count of the episodes that ended in this batch (if any)."""
    done = batch["next", "done"].squeeze(-1)
    if not done.any():
        return {}
    if multi_agent:
        returns = batch["next", GROUP, "episode_reward"].mean(dim=(-2, -1))[done]
    else:
        returns = batch["next", "episode_reward"].squeeze(-1)[done]
    lengths = batch["next", "step_count"].squeeze(-1)[done].float()
    stats = {
        "episode_return": returns.mean().item(),
        "episode_length": lengths.mean().item(),
        "episodes": float(done.sum().item()),
    }
    if ("next", "terminated") in batch.keys(include_nested=True):
        # Episodes that ended in a terminal state rather than at the time limit (the highway: a collision).
        stats["episodes_terminated"] = float(batch["next", "terminated"].squeeze(-1)[done].sum().item())
    return stats
