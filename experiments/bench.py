"""Throughput of a task: ``python -m experiments.bench env=<task>`` asks the task to time itself.

    python -m experiments.bench env=ring          # RingEnv against a bare libsumo loop
    python -m experiments.bench env=ring record=true  # what an MCAP recording costs an evaluation
    python -m experiments.bench env=highway       # SUMO against the highway-env backend
    python -m experiments.bench env=warehouse     # tabular Q-learning: wall time to every shortest path

What each task measures is its ``benchmark`` line (``experiments/tasks/``). Writes DIR/bench.json.
"""

from __future__ import annotations

import json

from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs, tasks
from experiments.cli import output_dir, run


def benchmarked() -> list[str]:
    return [name for name, task in tasks.load().items() if task.benchmark]


def check(cfg: DictConfig) -> None:
    task, env = configs.env_config(cfg.env)
    configs.seeds(cfg.seed, "seed")
    if not task.benchmark:
        raise ConfigError(
            "env", f"env={task.name} has no benchmark; the benchmark runs env={', env='.join(benchmarked())}"
        )
    if cfg.steps < 1 or cfg.warmup_steps < 0:
        raise ConfigError("steps", f"steps must be >= 1 and warmup_steps >= 0 (got {cfg.steps}, {cfg.warmup_steps})")
    if cfg.repeats < 1:
        raise ConfigError("repeats", f"must be >= 1 (got {cfg.repeats})")
    task.check_bench(cfg, env)
    configs.protocol_config(cfg.protocol, task, env)


def job(cfg: DictConfig) -> None:
    task, env_cfg = configs.env_config(cfg.env)
    result = task.bench(cfg, env_cfg, output_dir())
    (output_dir() / "bench.json").write_text(json.dumps(result, indent=2) + "\n")


def main() -> None:
    run("bench", check, job, configs.schemas())


if __name__ == "__main__":
    main()
