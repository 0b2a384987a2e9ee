"""A task's study: the reproduction of a source paper's table, ``python -m experiments.table env=<task>``.

    python -m experiments.table                    # env=ring: Table 4.10 (table=quick: tiny budgets)
    python -m experiments.table env=warehouse      # or line_follower, rendezvous, consensus
    python -m experiments.table hydra.run.dir=DIR  # rerun into DIR: finished training runs are reused

Which study runs, and its parameters (``study.*``), come from conf/study/<env>.yaml; the study
itself is the module it names (``experiments/studies/``), loaded by name, so nothing imports a
study. A study module has ``check(cfg)`` and ``run(cfg, folder)``.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs
from experiments.cli import output_dir, run

STUDIES = Path(__file__).parent / "conf" / "study"


def study(cfg: DictConfig) -> ModuleType:
    if cfg.study is None or "module" not in cfg.study:
        have = sorted(p.stem for p in STUDIES.glob("*.yaml"))
        raise ConfigError("env", f"env={cfg.env.name} has no study; the studies are for env={', env='.join(have)}")
    try:
        return importlib.import_module(str(cfg.study.module))
    except ModuleNotFoundError as error:
        raise ConfigError("study.module", f"no such module ({error.name})") from None


def check(cfg: DictConfig) -> None:
    configs.env_config(cfg.env)
    study(cfg).check(cfg)


def job(cfg: DictConfig) -> None:
    study(cfg).run(cfg, output_dir())


def main() -> None:
    run("table", check, job, configs.schemas())


if __name__ == "__main__":
    main()
