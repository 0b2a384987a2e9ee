"""Score a controller, or a trained checkpoint, on seed 004's ring protocol or on the highway.

    python -m experiments.evaluate env=ring controller=follower_stopper seed=0 hydra.run.dir=DIR
    python -m experiments.evaluate env=ring checkpoint=RUN/checkpoints/last.pt hydra.run.dir=DIR
    python -m experiments.evaluate env=highway controller=highway_rules episodes=10
    python -m experiments.evaluate env=highway env.backend=highway_env checkpoint=RUN/checkpoints/best.pt
    python -m experiments.evaluate env=consensus controller=consensus_protocol controller.q_table=RUN/last.pt

Writes DIR/metrics.json, the plots (ring: space_time.png and velocity.png; highway:
space_time.png of the last episode), the resolved config (DIR/.hydra) and, with record=true,
DIR/episode.mcap (experiments.recording; experiments.replay rebuilds the plots from it). A checkpoint is
scored on exactly the protocol a controller is; the highway over ``episodes`` seeds from
``seed``, with the same metrics on either backend; env=cartpole by mean return.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from controllers import Policy
from experiments import build, plots, tasks, transfer
from experiments.cli import output_dir, run
from experiments.learned import load_checkpoint, policy_from_checkpoint
from experiments.recording import Recorder
from experiments.recording import run as recording_run
from experiments.schema import ProtocolSchema
from sumo_nets.errors import ConfigError


def check(cfg: DictConfig) -> None:
    env = build.env_config(cfg.env)
    build.protocol_config(cfg.protocol, env)
    build.seeds(cfg.seed, "seed")
    if cfg.checkpoint:
        load_checkpoint(cfg.checkpoint, env)
    else:
        controller = build.controller_config(cfg.controller, env)
        if controller.name == "consensus_protocol":
            transfer.avoidance_table(controller.q_table, env)
    if cfg.episodes < 1:
        raise ConfigError("episodes", f"must be >= 1 (got {cfg.episodes})")
    if cfg.record and env.name == "cartpole":
        raise ConfigError("record", "env=cartpole is not recorded (the traffic and robot envs are)")


def evaluate_policy(
    env_cfg: Any,
    policy: Policy,
    label: str,
    protocol: ProtocolSchema,
    seed: int,
    folder: Path,
    make_plots: bool = True,
    recorder: Recorder | None = None,
) -> dict[str, Any]:
    """Run the ring protocol once and write metrics.json and the plots into ``folder`` (and ``recorder``)."""
    metrics, trajectory, sumocfg = tasks.ring_episode(env_cfg, policy, seed, protocol, recorder)
    metrics = {"env": env_cfg.name, "controller": label, "seed": seed, **metrics, "sumocfg": sumocfg}
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if make_plots:
        title = f"{env_cfg.name}, {label}, L={trajectory.length:g} m, seed {seed}"
        plots.space_time(trajectory, folder / "space_time.png", f"space-time diagram: {title}")
        plots.velocity(trajectory, folder / "velocity.png", f"velocities: {title} (AVs red)")
    return metrics


def evaluate_controller(
    env_node: DictConfig,
    controller_node: DictConfig,
    protocol_node: DictConfig,
    seed: int,
    folder: Path,
    make_plots: bool = True,
) -> dict[str, Any]:
    env_cfg = build.env_config(env_node)
    controller_cfg = build.controller_config(controller_node, env_cfg)
    policy = build.make_controller(controller_cfg, env_cfg)
    protocol = build.protocol_config(protocol_node)
    return evaluate_policy(env_cfg, policy, controller_cfg.name, protocol, seed, folder, make_plots)


def job(cfg: DictConfig) -> None:
    folder = output_dir()
    env_cfg = build.env_config(cfg.env)
    protocol = build.protocol_config(cfg.protocol)
    if cfg.checkpoint:
        policy, algo = policy_from_checkpoint(cfg.checkpoint, env_cfg)
        label = f"{algo} ({Path(cfg.checkpoint).name})"
    else:
        controller_cfg = build.controller_config(cfg.controller, env_cfg)
        if controller_cfg.name == "consensus_protocol":  # its avoidance table is a checkpoint of another task
            policy, label = transfer.consensus_protocol(controller_cfg, env_cfg), controller_cfg.name
        else:
            policy, label = build.make_controller(controller_cfg, env_cfg), controller_cfg.name
    recorder = None
    if cfg.record:
        recorder = recording_run.start(folder, cfg, recording_run.describe(env_cfg, protocol, label, cfg.seed))
    try:
        metrics = _evaluate(cfg, env_cfg, policy, label, protocol, folder, recorder)
    finally:
        if recorder is not None:
            recorder.close()  # a failed run still leaves a readable file; finish() already closed a good one
    _report(cfg, env_cfg, folder, metrics)


def _evaluate(
    cfg: DictConfig,
    env_cfg: Any,
    policy: Policy,
    label: str,
    protocol: ProtocolSchema,
    folder: Path,
    recorder: Recorder | None,
) -> dict[str, Any]:
    if build.is_ring(env_cfg):
        print(
            f"evaluating {label} on {env_cfg.name}: IDM for {protocol.override_s:g} s, "
            f"then the policy for {protocol.control_s:g} s"
        )
        metrics = evaluate_policy(env_cfg, policy, label, protocol, cfg.seed, folder, cfg.plots, recorder)
    else:
        where = f" ({env_cfg.backend} backend, {env_cfg.traffic} traffic)" if build.is_highway(env_cfg) else ""
        over = "from every free cell" if build.is_warehouse(env_cfg) else f"over {cfg.episodes} episodes"
        print(f"evaluating {label} on {env_cfg.name}{where} {over}")
        seeds = [cfg.seed + k for k in range(cfg.episodes)]
        scored, trajectory = tasks.score(env_cfg, policy, seeds, protocol, recorder)
        metrics = {"env": env_cfg.name, "controller": label, "seed": cfg.seed, **scored}
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
        if cfg.plots and build.is_highway(env_cfg):
            title = f"{env_cfg.name} ({env_cfg.backend}, {env_cfg.traffic}), {label}, seed {seeds[-1]}"
            plots.highway_space_time(trajectory, folder / "space_time.png", title)
    if recorder is not None and recording_run.finish(recorder, metrics) == 0:
        print(f"note: the scoring of env={env_cfg.name} steps no recorded env: episode.mcap holds metadata and metrics")
    return metrics


def _report(cfg: DictConfig, env_cfg: Any, folder: Path, metrics: dict[str, Any]) -> None:
    width = max(len(k) for k in metrics)
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}" if isinstance(value, float) else f"  {key:<{width}}  {value}")
    plotted = ""
    if cfg.plots and build.is_ring(env_cfg):
        plotted = ", space_time.png, velocity.png"
    elif cfg.plots and build.is_highway(env_cfg):
        plotted = ", space_time.png"
    if cfg.record:
        plotted += f", {recording_run.FILE_NAME}"
    print(f"wrote {folder}/metrics.json{plotted}")


def main() -> None:
    run("evaluate", check, job)


if __name__ == "__main__":
    main()
