"""Learners behind one API (marl.learner.Learner): on TorchRL, tabular Q-learning, and fuzzy Q-iteration and
WoLF-PHC on a task's known model. Knows no task."""

from __future__ import annotations

from typing import Any

from marl.config import (
    CollectorConfig,
    DQNConfig,
    FuzzyQConfig,
    MultiAgentPPOConfig,
    PPOConfig,
    QTableConfig,
    ValueDecompositionConfig,
    WoLFPHCConfig,
)
from marl.dqn import DQNLearner
from marl.envs import EnvSource, pettingzoo_env
from marl.fuzzy.learners import FuzzyQLearner, WoLFPHCLearner
from marl.learner import LearnedPolicy, Learner, MultiAgentLearnedPolicy
from marl.mappo import MultiAgentPPOLearner
from marl.model import AgentModel
from marl.ppo import PPOLearner
from marl.q_table import QTableLearner
from marl.value_decomposition import ValueDecompositionLearner

LEARNERS: dict[str, tuple[type[Learner], type]] = {
    "dqn": (DQNLearner, DQNConfig),
    "double_dqn": (DQNLearner, DQNConfig),
    "dueling_dqn": (DQNLearner, DQNConfig),
    "ppo": (PPOLearner, PPOConfig),
    "shared_ppo": (MultiAgentPPOLearner, MultiAgentPPOConfig),
    "independent_ppo": (MultiAgentPPOLearner, MultiAgentPPOConfig),
    "vdn": (ValueDecompositionLearner, ValueDecompositionConfig),
    "qmix": (ValueDecompositionLearner, ValueDecompositionConfig),
    "q_table": (QTableLearner, QTableConfig),
    "fuzzy_q": (FuzzyQLearner, FuzzyQConfig),
    "wolf_phc": (WoLFPHCLearner, WoLFPHCConfig),
}
MODEL_BASED = ("fuzzy_q", "wolf_phc")
MULTI_AGENT = ("shared_ppo", "independent_ppo", "vdn", "qmix")


def make_learner(source: EnvSource, cfg: Any, collector: CollectorConfig, seed: int) -> Learner:
    if cfg.name not in LEARNERS:
        raise ValueError(f"algo: unknown {cfg.name!r}; choose from {', '.join(LEARNERS)}")
    learner_class, _ = LEARNERS[cfg.name]
    return learner_class(source, cfg, collector, seed)


__all__ = [
    "AgentModel",
    "CollectorConfig",
    "DQNConfig",
    "EnvSource",
    "FuzzyQConfig",
    "LEARNERS",
    "LearnedPolicy",
    "Learner",
    "MODEL_BASED",
    "MULTI_AGENT",
    "MultiAgentLearnedPolicy",
    "MultiAgentPPOConfig",
    "PPOConfig",
    "QTableConfig",
    "ValueDecompositionConfig",
    "WoLFPHCConfig",
    "make_learner",
    "pettingzoo_env",
]
