"""Score a controller on seed 004's ring protocol.

    python -m experiments.evaluate env=ring controller=follower_stopper seed=0 hydra.run.dir=DIR

Writes DIR/metrics.json, DIR/space_time.png, DIR/velocity.png and the resolved config (DIR/.hydra).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from experiments import build, plots
from experiments.cli import output_dir, run
from experiments.protocol import protocol_overrides, ring_metrics, run_episode


def check(cfg: DictConfig) -> None:
    env = build.env_config(cfg.env)
    build.protocol_config(cfg.protocol)
    build.controller_config(cfg.controller, env)


def evaluate_controller(
    env_node: DictConfig,
    controller_node: DictConfig,
    protocol_node: DictConfig,
    seed: int,
    folder: Path,
    make_plots: bool = True,
) -> dict[str, Any]:
    """Run the protocol once and write metrics.json and the plots into ``folder``."""
    env_cfg = build.env_config(env_node)
    protocol = build.protocol_config(protocol_node)
    controller_cfg = build.controller_config(controller_node, env_cfg)
    env = build.make_env(env_cfg, **protocol_overrides(protocol.override_s, protocol.control_s))
    try:
        trajectory = run_episode(env, build.make_controller(controller_cfg, env_cfg), seed)
        sumocfg = env.simulation.files(trajectory.length).sumocfg  # for sumo-gui; already built
    finally:
        env.close()
    metrics = ring_metrics(trajectory, protocol.window_s, build.env_idm_params(env_cfg), env_cfg.human.length)
    metrics = {"env": env_cfg.name, "controller": controller_cfg.name, "seed": seed, **metrics, "sumocfg": str(sumocfg)}
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if make_plots:
        label = f"{env_cfg.name}, {controller_cfg.name}, L={trajectory.length:g} m, seed {seed}"
        plots.space_time(trajectory, folder / "space_time.png", f"space-time diagram: {label}")
        plots.velocity(trajectory, folder / "velocity.png", f"velocities: {label} (AVs red)")
    return metrics


def job(cfg: DictConfig) -> None:
    folder = output_dir()
    print(
        f"evaluating {cfg.controller.name} on {cfg.env.name}: IDM for {cfg.protocol.override_s:g} s, "
        f"then the controller for {cfg.protocol.control_s:g} s"
    )
    metrics = evaluate_controller(cfg.env, cfg.controller, cfg.protocol, cfg.seed, folder, cfg.plots)
    width = max(len(k) for k in metrics)
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}" if isinstance(value, float) else f"  {key:<{width}}  {value}")
    print(f"wrote {folder}/metrics.json" + (", space_time.png, velocity.png" if cfg.plots else ""))


def main() -> None:
    run("evaluate", check, job)


if __name__ == "__main__":
    main()
