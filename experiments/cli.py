"""Run an entry point under Hydra, refusing bad config in one line, before any simulation.

Before Hydra starts the job, the overrides are composed once with Hydra's compose API and
checked (types, unknown keys, unknown options, ranges). Any problem prints a single
``error: <key>: <what it allows>`` line and exits with status 2; no traceback reaches the user.
"""

from __future__ import annotations

import dataclasses
import logging
import re
import signal
import sys
from collections.abc import Callable, Mapping
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException, MissingConfigException
from omegaconf import DictConfig
from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException

from controllers.errors import ConfigError
from experiments import schema

CONFIG_ERRORS = (ConfigError,)

Check = Callable[[DictConfig], object]
Schemas = tuple[Mapping[str, type], Mapping[str, type], Mapping[str, type]]  # env, controller, algo options


def _omegaconf_cause(error: BaseException) -> OmegaConfBaseException | None:
    while error is not None:
        if isinstance(error, OmegaConfBaseException) and getattr(error, "full_key", None):
            return error
        error = error.__cause__ or error.__context__
    return None


def describe(error: BaseException) -> str:
    """One line naming the key at fault and what it allows."""
    if isinstance(error, CONFIG_ERRORS):
        return str(error)
    if isinstance(error, MissingConfigException) and error.options:
        found = re.search(r"Could not find '([^']+)'", str(error))
        missing = found.group(1) if found else str(error.missing_cfg_file)
        group, _, option = missing.rpartition("/")
        options = sorted(o for o in error.options if not o.endswith("_schema"))
        return f"{group}={option}: unknown option; choose from {', '.join(options)}"
    cause = _omegaconf_cause(error)
    if cause is not None:
        key = cause.full_key
        if isinstance(cause, (ConfigKeyError, ConfigAttributeError)) and dataclasses.is_dataclass(cause.object_type):
            allowed = ", ".join(f.name for f in dataclasses.fields(cause.object_type))
            return f"{key}: unknown key; allowed here: {allowed}"
        return f"{key}: {str(cause.msg).splitlines()[0]}"
    return " ".join(str(error).split())


MULTIRUN = ("-m", "--multirun")


def _user_overrides(args: list[str]) -> list[str] | None:
    """The overrides to pre-check, or None when Hydra should handle the command line alone.

    Hydra's own keys are left to Hydra, but ``hydra.searchpath``: it adds config folders (a task of
    your own, docs/extending.md), which the check must see too. A sweep (``-m``) is pre-checked on
    its first combination, so a typo stops it before any job is launched."""
    flags = [a for a in args if a.startswith("-")]
    if any(flag not in MULTIRUN for flag in flags):  # --help, --cfg, ...: Hydra's business
        return None
    kept = [a for a in args if not a.startswith("-")]
    kept = [a for a in kept if not a.lstrip("+~").startswith("hydra") or a.lstrip("+~").startswith("hydra.searchpath")]
    return first_combination(kept) if flags else kept


def first_combination(overrides: list[str]) -> list[str]:
    """A sweep's overrides with each swept key at its first value (``seed=0,1,2`` -> ``seed=0``).

    A search space the launcher samples (Optuna's ``interval``, ``tag``) is left to the sweep."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    out = []
    for text, override in zip(overrides, OverridesParser.create().parse_overrides(overrides)):
        if not override.is_sweep_override():
            out.append(text)
        elif override.is_discrete_sweep():
            first = next(iter(override.sweep_string_iterator()))
            out.append(f"{override.get_key_element()}={first}")
    return out


_PRECHECKED: list[str] = []


def user_overrides() -> list[str]:
    """This run's command-line overrides: the job's inside Hydra (a sweep's per job), else the pre-checked ones."""
    if HydraConfig.initialized():
        return list(HydraConfig.get().overrides.task)
    return list(_PRECHECKED)


def precheck(config_name: str, overrides: list[str], check: Check) -> str | None:
    from hydra import compose, initialize_config_module

    try:
        with initialize_config_module("experiments.conf", version_base="1.3"):
            check(compose(config_name, overrides=overrides))
    except (HydraException, OmegaConfBaseException, *CONFIG_ERRORS) as error:
        return describe(error)
    return None


def refusal(config_name: str, check: Check, args: list[str]) -> str | None:
    """What the command line ``args`` are refused for, in one line, before Hydra starts a job; None: nothing."""
    overrides = _user_overrides(args)
    _PRECHECKED[:] = overrides or []
    return None if overrides is None else precheck(config_name, overrides, check)


def output_dir() -> Path:
    return Path(HydraConfig.get().runtime.output_dir)


def exit_on_sigterm() -> None:
    """SIGTERM unwinds as an exit, so that cleanup runs: subprocess_train stops the runs it launched."""
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))


def run(config_name: str, check: Check, job: Callable[[DictConfig], object], schemas: Schemas) -> None:
    """Entry point body: pre-check, then ``job(cfg)`` inside Hydra's run dir.

    ``schemas`` are the options' structured configs (``experiments.configs.schemas()``). What
    ``job`` returns is the run's objective for a Hydra sweeper (Optuna's, say)."""
    schema.register(*schemas)
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    exit_on_sigterm()
    problem = refusal(config_name, check, sys.argv[1:])
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(2)

    @hydra.main(config_path="conf", config_name=config_name, version_base="1.3")
    def main(cfg: DictConfig) -> object:
        try:
            check(cfg)
            return job(cfg)
        except CONFIG_ERRORS as error:
            print(f"error: {error}", file=sys.stderr)
            sys.exit(2)

    main()
