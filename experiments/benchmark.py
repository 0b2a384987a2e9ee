"""A task's benchmark: every controller and learned policy across its range of worlds, with the trivial rows.

    python -m experiments.benchmark env=ring                     # conf/benchmark/ring.yaml
    python -m experiments.benchmark env=ring hydra.run.dir=DIR   # rerun into DIR: finished runs are reused
    python -m experiments.benchmark env=ring hydra.run.dir=DIR study.report_only=true   # its report, rewritten

Which benchmark runs, and its parameters (``study.*``), come from conf/benchmark/<env>.yaml; it
is the module that names (``experiments/studies/``), run as ``experiments.table`` runs a study.
"""

from __future__ import annotations

import sys

from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs
from experiments.cli import output_dir, run
from experiments.table import STUDIES, study


def check(cfg: DictConfig) -> None:
    configs.env_config(cfg.env)
    if cfg.study is None or "module" not in cfg.study:
        have = sorted(p.stem for p in (STUDIES.parent / "benchmark").glob("*.yaml"))
        raise ConfigError(
            "env", f"env={cfg.env.name} has no benchmark; the benchmarks are for env={', env='.join(have)}"
        )
    study(cfg).check(cfg)


def job(cfg: DictConfig) -> None:
    study(cfg).run(cfg, output_dir())


TRUE = ("true", "yes", "on", "1")  # what OmegaConf reads as a true bool


def rewrites_report(args: list[str]) -> bool:
    """Whether the command line asks for ``study.report_only=true``."""
    return any(a.partition("=")[0] == "study.report_only" and a.partition("=")[2].lower() in TRUE for a in args)


def main() -> None:
    if rewrites_report(sys.argv[1:]):  # DIR/.hydra keeps the config its runs were made with
        sys.argv.append("hydra.output_subdir=null")
    run("benchmark", check, job, configs.schemas())


if __name__ == "__main__":
    main()
