"""The greedy path of a trained policy from a start cell to the goal, and a robot driving it.

    python -m experiments.path checkpoint=RUN/checkpoints/last.pt start=[13,15]

For the tasks with paths (``Task.has_paths``): prints the path to the goal and its reverse, each
next to the shortest one, drives a pymunk robot along both (``physical``), and writes
DIR/path.png, DIR/path.txt and DIR/path.json. The checkpoint brings its env config.
"""

from __future__ import annotations

import json

from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs, learned, tasks
from experiments.cli import output_dir, run


def check(cfg: DictConfig) -> None:
    if not cfg.checkpoint:
        raise ConfigError("checkpoint", "needs a trained policy: checkpoint=RUN/checkpoints/last.pt")
    task, env_cfg, _ = configs.scored_env(cfg)
    if not task.has_paths:
        with_paths = [name for name, t in tasks.load().items() if t.has_paths]
        raise ConfigError("checkpoint", f"paths are planned on env={', env='.join(with_paths)} (got env={task.name})")
    task.check_start(env_cfg, list(cfg.start))


def job(cfg: DictConfig) -> None:
    folder = output_dir()
    task, env_cfg, payload = configs.scored_env(cfg)
    policy, algo = learned.policy_from_checkpoint(
        payload, task.env_source(env_cfg), lambda p: task.learner_policy(p, env_cfg)
    )
    record = task.path(env_cfg, policy, algo, list(cfg.start), cfg.physical, folder)
    (folder / "path.json").write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {folder}/path.png, path.txt, path.json")


def main() -> None:
    run("path", check, job, configs.schemas())


if __name__ == "__main__":
    main()
