"""Learners built for a task, and trained policies loaded back from checkpoints."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from experiments import tasks
from marl import LEARNERS, CollectorConfig, LearnedPolicy, Learner, make_learner
from marl import checkpoint as ckpt
from sumo_nets.errors import ConfigError


def load_checkpoint(path: str, env_cfg: Any, key: str = "checkpoint", algo: str | None = None) -> dict[str, Any]:
    """Load and check a checkpoint against this env (and algo); ConfigError names ``key`` on a mismatch."""
    try:
        payload = ckpt.load(Path(path))
        ckpt.check_matches(payload, tasks.env_source(env_cfg).identity(), algo)
    except ckpt.CheckpointMismatch as error:
        raise ConfigError(key, str(error)) from None
    return payload


def learner_from_checkpoint(payload: dict[str, Any], env_cfg: Any) -> Learner:
    _, config_class = LEARNERS[payload["algo"]]
    learner = make_learner(tasks.env_source(env_cfg), config_class(**payload["algo_config"]), CollectorConfig(), 0)
    learner.load_state_dict(payload["learner"])
    return learner


def policy_from_checkpoint(path: str, env_cfg: Any) -> tuple[LearnedPolicy, str]:
    payload = load_checkpoint(path, env_cfg)
    return learner_from_checkpoint(payload, env_cfg).policy(), payload["algo"]
