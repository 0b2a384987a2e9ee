"""Score a controller, or a trained checkpoint, on any task, the way the task scores every policy.

    python -m experiments.evaluate env=ring controller=follower_stopper seed=0 hydra.run.dir=DIR
    python -m experiments.evaluate checkpoint=RUN/checkpoints/last.pt hydra.run.dir=DIR
    python -m experiments.evaluate checkpoint=RUN/checkpoints/best.pt env.backend=highway_env
    python -m experiments.evaluate env=highway controller=highway_rules episodes=10

A checkpoint brings the env config it was trained on: give no env overrides, or only those that
leave its observation and action spaces as they were (another backend, ring length, traffic).
Writes DIR/metrics.json, the task's plots, the resolved config (DIR/.hydra) and, with
record=true, DIR/episode.mcap (experiments.recording; experiments.replay rebuilds the plots from it).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from controllers import Policy
from controllers.errors import ConfigError
from experiments import configs, learned
from experiments.cli import output_dir, run
from experiments.recording import run as recording_run
from experiments.tasks import Task


def check(cfg: DictConfig) -> None:
    task, env_cfg, _ = configs.scored_env(cfg)
    configs.seeds(cfg.seed, "seed")
    if not cfg.checkpoint:
        controller = configs.controller_config(cfg.controller, task, env_cfg)
        env_cfg = configs.controller_env(task, controller, env_cfg)
    configs.protocol_config(cfg.protocol, task, env_cfg)
    if cfg.episodes is not None and cfg.episodes < 1:
        raise ConfigError("episodes", f"must be >= 1 (got {cfg.episodes})")
    if cfg.record and not task.recordable:
        raise ConfigError("record", f"env={task.name} is not recorded (the traffic and robot envs are)")


def policy_of(cfg: DictConfig, task: Task, env_cfg: Any, payload: dict[str, Any] | None) -> tuple[Policy, str, Any]:
    """The policy to score, its label, and the env config it drives (a controller's action variant)."""
    if payload is not None:
        policy, algo = learned.policy_from_checkpoint(
            payload, task.env_source(env_cfg), lambda p: task.learner_policy(p, env_cfg)
        )
        return policy, f"{algo} ({Path(cfg.checkpoint).name})", env_cfg
    controller = configs.controller_config(cfg.controller, task, env_cfg)
    env_cfg = configs.controller_env(task, controller, env_cfg)
    return configs.make_controller(task, controller, env_cfg), controller.name, env_cfg


def evaluate(
    task: Task,
    env_cfg: Any,
    policy: Policy,
    label: str,
    seeds: list[int],
    protocol: Any,
    folder: Path,
    make_plots: bool = True,
    recorder: Any = None,
) -> tuple[dict[str, Any], list[str]]:
    """Score ``policy``; write metrics.json, the env config it ran and the task's plots into ``folder``.

    Returns the metrics and the plots' file names."""
    scored, trajectory = task.score(env_cfg, policy, seeds, protocol, recorder)
    metrics = {"env": task.name, "controller": label, "seed": seeds[0], **scored}
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    (folder / "env_config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(env_cfg)))
    written = []
    if make_plots and trajectory is not None:
        written = task.plots(trajectory, folder, f"{task.name}, {label}, seed {seeds[-1]}")
    return metrics, written


def job(cfg: DictConfig) -> None:
    folder = output_dir()
    task, env_cfg, payload = configs.scored_env(cfg)
    protocol = configs.protocol_config(cfg.protocol, task, env_cfg)
    policy, label, env_cfg = policy_of(cfg, task, env_cfg, payload)
    seeds = task.evaluation_seeds(cfg.seed, cfg.episodes)
    recorder = None
    if cfg.record:
        resolved = OmegaConf.to_container(cfg, resolve=True) | {
            "env": OmegaConf.to_container(OmegaConf.structured(env_cfg))
        }
        meta = {"env": task.name, "controller": label, "seed": cfg.seed} | task.run_metadata(env_cfg, protocol)
        recorder = recording_run.start(folder, OmegaConf.create(resolved), meta)
    print(task.describe_evaluation(env_cfg, label, seeds, protocol))
    try:
        metrics, written = evaluate(task, env_cfg, policy, label, seeds, protocol, folder, cfg.plots, recorder)
        if recorder is not None and recording_run.finish(recorder, metrics) == 0:
            print(
                f"note: the scoring of env={task.name} steps no recorded env: episode.mcap holds metadata and metrics"
            )
    finally:
        if recorder is not None:
            recorder.close()  # a failed run still leaves a readable file; finish() already closed a good one
    report(metrics, folder, written + ([recording_run.FILE_NAME] if cfg.record else []))


def report(metrics: dict[str, Any], folder: Path, written: list[str]) -> None:
    width = max(len(k) for k in metrics)
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}" if isinstance(value, float) else f"  {key:<{width}}  {value}")
    print(f"wrote {folder}/metrics.json" + "".join(f", {name}" for name in written))


def main() -> None:
    run("evaluate", check, job, configs.schemas())


if __name__ == "__main__":
    main()
