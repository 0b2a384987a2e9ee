"""Checkpoints as the entry points use them: checked against an env, and self-describing.

A checkpoint holds the resolved training config, so ``checkpoint_env`` rebuilds the env it was
trained on: the user passes no env overrides. One given on the command line still wins, and is
refused in one line where it changes what the policy sees or does (its observation or action
space, or a value the observations depend on). The task's parts (its schema, its identity) are
passed in: this module knows no task.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

from controllers.errors import ConfigError
from marl import LEARNERS, CollectorConfig, EnvSource, LearnedPolicy, Learner, make_learner
from marl import checkpoint as ckpt

Identity = dict[str, Any]


def read(path: str, key: str = "checkpoint") -> dict[str, Any]:
    """The checkpoint's payload; a missing, truncated or foreign file is a ConfigError at ``key``."""
    try:
        return ckpt.load(Path(path))
    except ckpt.CheckpointMismatch as error:
        raise ConfigError(key, str(error)) from None


def check(payload: dict[str, Any], identity: Identity, key: str = "checkpoint", algo: str | None = None) -> None:
    try:
        ckpt.check_matches(payload, identity, algo)
    except ckpt.CheckpointMismatch as error:
        raise ConfigError(key, str(error)) from None


def load_checkpoint(path: str, identity: Identity, key: str = "checkpoint", algo: str | None = None) -> dict[str, Any]:
    """Load and check a checkpoint against this env's identity (and algo); ConfigError names ``key`` on a mismatch."""
    payload = read(path, key)
    check(payload, identity, key, algo)
    return payload


def trained_env_name(payload: dict[str, Any]) -> str:
    return str(payload["env"]["env"])


def env_overrides(overrides: list[str]) -> tuple[str | None, dict[str, Any]]:
    """From command-line overrides: the ``env=`` group choice (or None), and every ``env.<key>=value``."""
    group, values = None, {}
    for override in OverridesParser.create().parse_overrides(overrides):
        key = override.key_or_group
        if key == "env":
            group = str(override.value())
        elif key.startswith("env.") and not override.is_delete():
            values[key.removeprefix("env.")] = override.value()
    return group, values


def checkpoint_env(payload: dict[str, Any], schema: type, overrides: list[str], key: str = "checkpoint") -> DictConfig:
    """The env config the checkpoint was trained on, with the command line's ``env.*`` overrides on top."""
    trained = trained_env_name(payload)
    group, values = env_overrides(overrides)
    if group is not None and group != trained:
        raise ConfigError(
            "env", f"the checkpoint was trained on env={trained} (got env={group}); leave env= out, it comes with it"
        )
    saved = payload.get("config", {}).get("env")
    if saved is None:
        raise ConfigError(key, "the checkpoint holds no training config to rebuild its env from")
    node = OmegaConf.merge(OmegaConf.structured(schema), saved)
    for name, value in values.items():
        OmegaConf.update(node, name, value, merge=True)
    return node


def check_overrides(payload: dict[str, Any], identity: Identity, overrides: list[str], key: str = "checkpoint") -> None:
    """Refuse command-line env overrides that change the checkpoint's spaces, naming them; then the rest."""
    try:
        ckpt.check_matches(payload, identity)
    except ckpt.CheckpointMismatch as error:
        _, values = env_overrides(overrides)
        if values:
            keys = ", ".join(f"env.{k}" for k in values)
            raise ConfigError(keys, f"changes what the checkpoint's policy sees or does: {error}") from None
        raise ConfigError(key, str(error)) from None


def learner_from_checkpoint(payload: dict[str, Any], source: EnvSource) -> Learner:
    config_class = LEARNERS[payload["algo"]].config
    learner = make_learner(source, config_class(**payload["algo_config"]), CollectorConfig(), 0)
    learner.load_state_dict(payload["learner"])
    return learner


def policy_from_checkpoint(
    payload: dict[str, Any], source: EnvSource, adapt: Callable[[Any], Any] = lambda policy: policy
) -> tuple[LearnedPolicy, str]:
    """The checkpoint's greedy policy (``adapt`` fits it to the scoring code's observations) and its algo."""
    return adapt(learner_from_checkpoint(payload, source).policy()), payload["algo"]
