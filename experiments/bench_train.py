"""Training throughput: frames/s of whole training (collection and updates) per algo and worker count.

    python -m experiments.bench_train                      # every algo, 1 and 2 workers
    python -m experiments.bench_train algos=[shared_ppo,independent_ppo,vdn,qmix]  # several-agent algos
    python -m experiments.bench_train algos=[ppo] workers=[1,2,4] frames=60000
    python -m experiments.bench_train algos=[dqn] "overrides=['algo.train_every=1']"  # train-config overrides

Each cell trains a fresh learner for ``frames`` frames after one untimed warm-up batch that
starts the worker processes; its own algo defaults apply (conf/algo + conf/tuned/<env>_<algo>.yaml).
Several-agent algos run on ``multi_agent_env`` (by default the ring with 3 AVs); a frame is one
env step of all agents.
"""

from __future__ import annotations

import json
import time

from hydra import compose
from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs
from experiments.cli import output_dir, run
from marl import LEARNERS, CollectorConfig, caps, make_learner


def check(cfg: DictConfig) -> None:
    configs.env_config(cfg.env)
    configs.seeds(cfg.seed, "seed")
    if cfg.frames < 1 or not cfg.workers or min(cfg.workers) < 1:
        raise ConfigError("workers", f"frames must be >= 1 and workers a list of counts >= 1 (got {list(cfg.workers)})")
    unknown = [a for a in cfg.algos if a not in LEARNERS]
    if unknown:
        raise ConfigError("algos", f"unknown {unknown}; choose from {', '.join(LEARNERS)}")


def train_config(cfg: DictConfig, algo: str) -> DictConfig:
    """The config `experiments.train env=ENV algo=ALGO OVERRIDES` would use; several-agent algos on multi_agent_env."""
    env = cfg.multi_agent_env if caps.SEVERAL_AGENTS in LEARNERS[algo].needs else cfg.env.name
    return compose("train", overrides=[f"algo={algo}", f"env={env}", *cfg.overrides])


def frames_per_second(cfg: DictConfig, workers: int, frames: int, seed: int) -> float:
    task, env_cfg = configs.env_config(cfg.env)
    algo_cfg = configs.algo_config(cfg.algo, task, env_cfg)
    learner = make_learner(task.env_source(env_cfg), algo_cfg, CollectorConfig(workers=workers), seed)
    marks: list[tuple[float, int]] = []
    learner.train(
        frames + algo_cfg.frames_per_batch, [lambda lr, _: marks.append((time.perf_counter(), lr.frames_done))]
    )
    (t0, f0), (t1, f1) = marks[0], marks[-1]  # the first batch pays for starting the workers
    return (f1 - f0) / (t1 - t0)


def job(cfg: DictConfig) -> None:
    rows = {}
    train_cfgs = {algo: train_config(cfg, algo) for algo in cfg.algos}  # inside Hydra: compose needs no init
    for algo, train_cfg in train_cfgs.items():
        rows[algo] = {}
        for workers in cfg.workers:
            fps = frames_per_second(train_cfg, workers, cfg.frames, cfg.seed)
            rows[algo][workers] = fps
            print(f"  {algo:<12} workers={workers}  {fps:8.0f} frames/s", flush=True)
    print("\n| algo | " + " | ".join(f"{w} worker{'s' if w > 1 else ''}" for w in cfg.workers) + " | speed-up |")
    print("|---|" + "---|" * (len(cfg.workers) + 1))
    for algo, cells in rows.items():
        base = cells[cfg.workers[0]]
        speedup = cells[cfg.workers[-1]] / base
        print(f"| {algo} | " + " | ".join(f"{v:.0f}" for v in cells.values()) + f" | {speedup:.2f}x |")
    (output_dir() / "bench_train.json").write_text(json.dumps(rows, indent=2) + "\n")


def main() -> None:
    run("bench_train", check, job, configs.schemas())


if __name__ == "__main__":
    main()
