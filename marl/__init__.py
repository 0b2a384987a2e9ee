"""Learners behind one API (marl.learner.Learner): on TorchRL, tabular Q-learning, and fuzzy Q-iteration and
WoLF-PHC on a task's known model. Knows no task."""

from __future__ import annotations

from typing import Any, NamedTuple

from marl import capabilities as caps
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
from marl.learner import LearnedPolicy, Learner, MultiAgentLearnedPolicy, StopTraining
from marl.mappo import MultiAgentPPOLearner
from marl.model import AgentModel
from marl.ppo import PPOLearner
from marl.q_table import QTableLearner
from marl.value_decomposition import ValueDecompositionLearner


class LearnerSpec(NamedTuple):
    """An algorithm: its learner class, its config dataclass, and what it needs of a task."""

    learner: type[Learner]
    config: type
    needs: frozenset[str]


_Q = frozenset({caps.ONE_AGENT, caps.DISCRETE_ACTIONS})
_TEAM_Q = frozenset({caps.SEVERAL_AGENTS, caps.DISCRETE_ACTIONS})

LEARNERS: dict[str, LearnerSpec] = {
    "dqn": LearnerSpec(DQNLearner, DQNConfig, _Q),
    "double_dqn": LearnerSpec(DQNLearner, DQNConfig, _Q),
    "dueling_dqn": LearnerSpec(DQNLearner, DQNConfig, _Q),
    "ppo": LearnerSpec(PPOLearner, PPOConfig, frozenset({caps.ONE_AGENT})),
    "shared_ppo": LearnerSpec(MultiAgentPPOLearner, MultiAgentPPOConfig, frozenset({caps.SEVERAL_AGENTS})),
    "independent_ppo": LearnerSpec(MultiAgentPPOLearner, MultiAgentPPOConfig, frozenset({caps.SEVERAL_AGENTS})),
    "vdn": LearnerSpec(ValueDecompositionLearner, ValueDecompositionConfig, _TEAM_Q),
    "qmix": LearnerSpec(ValueDecompositionLearner, ValueDecompositionConfig, _TEAM_Q | {caps.GLOBAL_STATE}),
    "q_table": LearnerSpec(QTableLearner, QTableConfig, _Q | {caps.DISCRETE_OBSERVATIONS}),
    "fuzzy_q": LearnerSpec(FuzzyQLearner, FuzzyQConfig, frozenset({caps.MODEL})),
    "wolf_phc": LearnerSpec(WoLFPHCLearner, WoLFPHCConfig, frozenset({caps.MODEL})),
}


def make_learner(source: EnvSource, cfg: Any, collector: CollectorConfig, seed: int) -> Learner:
    if cfg.name not in LEARNERS:
        raise ValueError(f"algo: unknown {cfg.name!r}; choose from {', '.join(LEARNERS)}")
    return LEARNERS[cfg.name].learner(source, cfg, collector, seed)


__all__ = [
    "AgentModel",
    "caps",
    "CollectorConfig",
    "DQNConfig",
    "EnvSource",
    "FuzzyQConfig",
    "LEARNERS",
    "LearnedPolicy",
    "Learner",
    "LearnerSpec",
    "MultiAgentLearnedPolicy",
    "MultiAgentPPOConfig",
    "PPOConfig",
    "QTableConfig",
    "StopTraining",
    "ValueDecompositionConfig",
    "WoLFPHCConfig",
    "make_learner",
    "pettingzoo_env",
]
