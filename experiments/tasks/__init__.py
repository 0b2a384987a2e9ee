"""The task registry: the one place the entry points find a task by its name.

Every module in this package that defines a task registers it on import; ``load()`` imports
them all, and then any further task modules named in the ``TMARL_TASKS`` environment variable
(comma-separated module paths) or installed under the ``tmarl.tasks`` entry-point group. A new
task is therefore one module (here, or in a package of your own) plus its env yaml: see
docs/extending.md.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import pkgutil
from typing import Any

from controllers.errors import ConfigError
from experiments.tasks.base import ControllerSpec, Scored, Task

TASKS: dict[str, Task] = {}
ENV_VARIABLE = "TMARL_TASKS"
ENTRY_POINTS = "tmarl.tasks"
_HELPERS = ("base",)
_loaded = False


def register(task: Task) -> Task:
    """Add ``task`` under its ``name``; a second task of the same name is an error."""
    if task.name in TASKS and type(TASKS[task.name]) is not type(task):
        raise ValueError(
            f"task {task.name!r} is registered twice ({type(TASKS[task.name]).__name__}, {type(task).__name__})"
        )
    TASKS[task.name] = task
    return task


def load() -> dict[str, Task]:
    """Import every task module (built-in, ``TMARL_TASKS``, entry points) once; return the registry."""
    global _loaded
    if not _loaded:
        for module in pkgutil.iter_modules(__path__):
            if not module.name.startswith("_") and module.name not in _HELPERS:
                importlib.import_module(f"{__name__}.{module.name}")
        for name in filter(None, (n.strip() for n in os.environ.get(ENV_VARIABLE, "").split(","))):
            importlib.import_module(name)
        for entry in importlib.metadata.entry_points(group=ENTRY_POINTS):
            entry.load()
        _loaded = True
    return TASKS


def get(name: str, key: str = "env.name") -> Task:
    """The task called ``name``; ConfigError at ``key`` listing the tasks there are."""
    tasks = load()
    if name not in tasks:
        raise ConfigError(key, f"must be one of {', '.join(sorted(tasks))} (got {name!r})")
    return tasks[name]


def task_of(cfg: Any) -> Task:
    """The task an env config (a schema dataclass, or a node with ``name``) belongs to."""
    return get(cfg.name)


def make_env(cfg: Any, **overrides: Any) -> Any:
    """The env of an env config: ``make_env(RingEnvSchema(length=230))`` (for scripts, notebooks and tests)."""
    return task_of(cfg).make_env(cfg, **overrides)


def env_source(cfg: Any) -> Any:
    """What a learner gets for an env config (``marl.EnvSource``)."""
    return task_of(cfg).env_source(cfg)


def identity(cfg: Any) -> dict[str, Any]:
    """The identity a checkpoint of this env config carries."""
    return task_of(cfg).identity(cfg)


__all__ = [
    "ControllerSpec",
    "ENV_VARIABLE",
    "Scored",
    "TASKS",
    "Task",
    "env_source",
    "get",
    "identity",
    "load",
    "make_env",
    "register",
    "task_of",
]
