"""``controller=untrained``: a learner's initial network, the baseline a trained row must beat.

The network is the one ``experiments.train env=<this env> algo=<algo>`` would start from (its
tuned config), initialised with ``init_seed``; report several initialisations, not one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from controllers import Policy
from controllers.errors import ConfigError
from experiments.tasks.base import ControllerSpec
from marl import LEARNERS, CollectorConfig, make_learner


@dataclass
class UntrainedSchema:
    name: str = "untrained"
    algo: str = "ppo"  # the learner whose initial network drives, with its tuned config for this env
    init_seed: int = 0  # the initialisation
    overrides: list[str] = field(default_factory=list)  # train overrides of the run it stands for (env.*, algo.*)


def untrained_controller() -> ControllerSpec:
    """The spec: the initial networks of learners on the env it drives."""

    def check(cfg: UntrainedSchema, env_cfg: Any, key: str) -> None:
        if cfg.algo not in LEARNERS:
            raise ConfigError(f"{key}.algo", f"must be one of {', '.join(LEARNERS)} (got {cfg.algo!r})")
        if cfg.init_seed < 0:
            raise ConfigError(f"{key}.init_seed", f"must be >= 0 (got {cfg.init_seed})")

    def make(cfg: UntrainedSchema, env_cfg: Any) -> Policy:
        from hydra import compose

        from experiments import configs, tasks  # both read the registry, so not at import time

        task = tasks.get(env_cfg.name)
        train_cfg = compose("train", overrides=[f"env={task.name}", f"algo={cfg.algo}", *cfg.overrides])
        algo = configs.algo_config(train_cfg.algo, task, env_cfg, key="controller.algo")
        learner = make_learner(task.env_source(env_cfg), algo, CollectorConfig(), cfg.init_seed)
        return learner.policy()

    return ControllerSpec(UntrainedSchema, make, check=check)
