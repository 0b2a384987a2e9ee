"""Learners on TorchRL behind one API (marl.learner.Learner). Knows no task."""

from __future__ import annotations

from typing import Any

from marl.config import CollectorConfig, DQNConfig, PPOConfig
from marl.dqn import DQNLearner
from marl.envs import EnvSource
from marl.learner import LearnedPolicy, Learner
from marl.ppo import PPOLearner

LEARNERS: dict[str, tuple[type[Learner], type]] = {
    "dqn": (DQNLearner, DQNConfig),
    "double_dqn": (DQNLearner, DQNConfig),
    "dueling_dqn": (DQNLearner, DQNConfig),
    "ppo": (PPOLearner, PPOConfig),
}


def make_learner(source: EnvSource, cfg: Any, collector: CollectorConfig, seed: int) -> Learner:
    if cfg.name not in LEARNERS:
        raise ValueError(f"algo: unknown {cfg.name!r}; choose from {', '.join(LEARNERS)}")
    learner_class, _ = LEARNERS[cfg.name]
    return learner_class(source, cfg, collector, seed)


__all__ = [
    "CollectorConfig",
    "DQNConfig",
    "EnvSource",
    "LEARNERS",
    "LearnedPolicy",
    "Learner",
    "PPOConfig",
    "make_learner",
]
