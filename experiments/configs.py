"""Turn a composed config into checked objects: the task and its env config, the algorithm, the controller.

Every check raises ConfigError with the full dotted key, so the CLI refuses bad input in one
line, before any simulation starts. Which algorithm may train on which task is decided by
matching what the algorithm needs (``marl.LEARNERS``) with what the task's config offers
(``Task.offers``); no list of names decides it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hydra import compose
from omegaconf import DictConfig, OmegaConf

from controllers import Policy
from controllers.errors import ConfigError
from experiments import learned, tasks
from experiments.cli import user_overrides
from experiments.schema import ProtocolSchema, refuse_non_finite
from experiments.tasks import Task
from marl import LEARNERS, caps

Compose = Callable[[str, list[str]], DictConfig]  # (config name, overrides) -> the composed config


def plain_compose(config_name: str, overrides: list[str]) -> DictConfig:
    return compose(config_name, overrides=overrides)


def memoised_compose() -> Compose:
    """Hydra's compose, once per distinct call. A study's check composes the same configs for many rows,
    and each compose takes about 0.15 s. What it returns is shared between callers: read it, never write it."""
    seen: dict[tuple[str, tuple[str, ...]], DictConfig] = {}

    def composed(config_name: str, overrides: list[str]) -> DictConfig:
        key = (config_name, tuple(overrides))
        if key not in seen:
            seen[key] = compose(config_name, overrides=list(overrides))
        return seen[key]

    return composed


def seeds(values: Any, key: str) -> list[int]:
    values = [values] if isinstance(values, int) else list(values)
    if not values or min(values) < 0:
        raise ConfigError(key, f"needs seeds >= 0 (got {values})")
    return values


def env_config(node: DictConfig | Any) -> tuple[Task, Any]:
    """The task named by the env config, and the config as that task's checked dataclass."""
    name = node.name if isinstance(node, DictConfig) else node.name
    task = tasks.get(name)
    return task, task.config(node)


def protocol_config(node: DictConfig, task: Task | None = None, env_cfg: Any = None, key: str = "protocol") -> Any:
    p: ProtocolSchema = OmegaConf.to_object(node)
    refuse_non_finite(p, key)
    if task is not None:
        task.check_protocol(p, env_cfg, key)
    if p.override_s < 0:
        raise ConfigError(f"{key}.override_s", f"must be >= 0 (got {p.override_s})")
    if not 0 < p.window_s <= p.control_s:
        raise ConfigError(f"{key}.window_s", f"must be in (0, control_s={p.control_s}] (got {p.window_s})")
    return p


def scored_env(cfg: DictConfig, key: str = "checkpoint") -> tuple[Task, Any, dict[str, Any] | None]:
    """The task and env config a policy is scored on, and the checkpoint's payload when ``cfg[key]`` names one.

    A checkpoint brings its training env config; the command line's env overrides go on top and
    are refused where they change the policy's spaces (``experiments.learned``)."""
    path = cfg.get(key)
    if not path:
        task, env_cfg = env_config(cfg.env)
        return task, env_cfg, None
    payload = learned.read(path, key)
    task = tasks.get(learned.trained_env_name(payload), key=key)
    overrides = user_overrides()
    env_cfg = task.config(learned.checkpoint_env(payload, task.schema, overrides, key))
    learned.check_overrides(payload, task.identity(env_cfg), overrides, key)
    return task, env_cfg, payload


# -- controllers ---------------------------------------------------------------------------------


def all_controllers() -> dict[str, Any]:
    """Every controller of every task: name -> its spec (a name is one controller everywhere)."""
    return {name: spec for task in tasks.load().values() for name, spec in task.controllers.items()}


def controller_config(node: DictConfig, task: Task, env_cfg: Any, key: str = "controller") -> Any:
    if not task.controllers:
        raise ConfigError("controller", f"env={task.name} has no controllers: give checkpoint=PATH")
    cfg = OmegaConf.to_object(node)
    known = all_controllers()
    if cfg.name not in known or type(cfg) is not known[cfg.name].schema:
        raise ConfigError(
            f"{key}.name",
            f"must name its own group option, one of {', '.join(known)}"
            f" (got {cfg.name!r}); pick another controller with controller=NAME",
        )
    if cfg.name not in task.controllers:
        raise ConfigError(
            "controller",
            f"env={task.name} is driven by controller={', controller='.join(task.controllers)} (got {cfg.name})",
        )
    refuse_non_finite(cfg, key)
    validate = getattr(cfg, "validate", None)
    if validate is not None:
        validate(key)
    spec = task.controllers[cfg.name]
    if spec.check is not None:
        spec.check(cfg, env_cfg, key)
    return cfg


def controller_env(task: Task, controller_cfg: Any, env_cfg: Any) -> Any:
    """The env config a controller drives: the env's, with the action-space variant the controller needs."""
    from experiments.tasks.base import with_overrides

    return with_overrides(env_cfg, task.controllers[controller_cfg.name].env_overrides)


def make_controller(task: Task, controller_cfg: Any, env_cfg: Any) -> Policy:
    return task.controllers[controller_cfg.name].make(controller_cfg, env_cfg)


# -- algorithms ----------------------------------------------------------------------------------


def compatible_algos(task: Task, env_cfg: Any) -> list[str]:
    offered = task.offers(env_cfg) | {c for c in task.hints}
    return [name for name, spec in LEARNERS.items() if spec.needs <= offered and task.requires <= spec.needs]


def tasks_offering(capability: str) -> list[str]:
    """The tasks whose default config offers ``capability`` (or can, by a hinted setting)."""
    return [name for name, task in tasks.load().items() if capability in task.offers(task.schema()) | set(task.hints)]


def check_match(algo: str, task: Task, env_cfg: Any) -> None:
    """Refuse an algorithm the task cannot train, naming the key to change and what would work."""
    needs, offered = LEARNERS[algo].needs, task.offers(env_cfg)
    missing = needs - offered
    if caps.SEVERAL_AGENTS in missing:
        raise ConfigError(
            "env", f"algo={algo} trains several agents: use env={', env='.join(tasks_offering(caps.SEVERAL_AGENTS))}"
        )
    if caps.ONE_AGENT in missing:
        others = [a for a in compatible_algos(task, env_cfg) if caps.SEVERAL_AGENTS in LEARNERS[a].needs]
        raise ConfigError("algo", f"env={task.name} has several agents: use algo={', algo='.join(others)} (got {algo})")
    if caps.MODEL in missing:
        raise ConfigError("algo", f"algo={algo} solves a known model: env={', env='.join(tasks_offering(caps.MODEL))}")
    if not task.requires <= needs:
        fits = ", algo=".join(compatible_algos(task, env_cfg))
        what = " and ".join(sorted(task.requires))
        raise ConfigError("algo", f"env={task.name} is solved on its model ({what}): algo={fits}")
    if caps.DISCRETE_OBSERVATIONS in missing:
        where = ", env=".join(tasks_offering(caps.DISCRETE_OBSERVATIONS))
        raise ConfigError("algo", f"algo={algo} needs a discrete state space: env={where}")
    for capability in sorted(missing):
        key, setting = task.hints.get(capability, ("algo", ""))
        how = f": set {setting}" if setting else f" (env={task.name} has none)"
        raise ConfigError(key, f"algo={algo} needs {capability}{how}")


def algo_config(node: DictConfig, task: Task, env_cfg: Any, key: str = "algo") -> Any:
    cfg = OmegaConf.to_object(node)
    if cfg.name not in LEARNERS or type(cfg) is not LEARNERS[cfg.name].config:
        raise ConfigError(
            f"{key}.name",
            f"must name its own group option, one of {', '.join(LEARNERS)}"
            f" (got {cfg.name!r}); pick another algorithm with algo=NAME",
        )
    refuse_non_finite(cfg, key)
    cfg.validate(key)
    check_match(cfg.name, task, env_cfg)
    if getattr(cfg, "critic_state", False) and caps.GLOBAL_STATE not in task.offers(env_cfg):
        raise ConfigError(f"{key}.critic_state", f"needs the env's global state(); env={task.name} has none")
    if caps.DISCRETE_ACTIONS in task.offers(env_cfg):
        for option in ("init_action", "final_log_std"):
            if getattr(cfg, option, None) is not None:
                raise ConfigError(f"{key}.{option}", f"is for continuous actions; env={task.name} has discrete actions")
    return cfg


def collector_config(node: DictConfig) -> Any:
    cfg = OmegaConf.to_object(node)
    refuse_non_finite(cfg, "collector")
    cfg.validate("collector")
    return cfg


def schemas() -> tuple[dict[str, type], dict[str, type], dict[str, type]]:
    """The structured configs of every env, controller and algo option, for ``experiments.cli.run``."""
    envs = {name: task.schema for name, task in tasks.load().items()}
    controllers = {name: spec.schema for name, spec in all_controllers().items()}
    algos = {name: spec.config for name, spec in LEARNERS.items()}
    return envs, controllers, algos
