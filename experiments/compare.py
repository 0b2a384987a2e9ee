"""The main job: several controllers on the same ring, seed and protocol, side by side.

    python -m experiments.compare                  # IDM only vs FollowerStopper on the 260 m ring
    python -m experiments.compare +controller@controllers.pi_saturation=pi_saturation env.length=230

Each controller gets a folder (metrics.json, space_time.png, velocity.png); the table is
printed and written to comparison.md and comparison.json.
"""

from __future__ import annotations

import json

from omegaconf import DictConfig

from experiments import build
from experiments.cli import output_dir, run
from experiments.evaluate import evaluate_controller
from sumo_nets.errors import ConfigError

COLUMNS = ("saturated_velocity", "speed_std", "mean_speed", "av_mean_abs_accel", "collisions", "equilibrium_speed")


def check(cfg: DictConfig) -> None:
    env = build.env_config(cfg.env)
    build.protocol_config(cfg.protocol, env)
    build.seeds(cfg.seed, "seed")
    if not cfg.controllers:
        raise ConfigError("controllers", "needs at least one controller, e.g. +controller@controllers.idm=idm")
    for name, node in cfg.controllers.items():
        build.controller_config(node, env, key=f"controllers.{name}")


def table(rows: dict[str, dict]) -> str:
    header = "| metric | " + " | ".join(rows) + " |"
    lines = [header, "|" + "---|" * (len(rows) + 1)]
    for column in COLUMNS:
        cells = [f"{m[column]:.3f}" if isinstance(m[column], float) else str(m[column]) for m in rows.values()]
        lines.append(f"| {column} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def job(cfg: DictConfig) -> None:
    folder = output_dir()
    rows = {}
    for name, node in cfg.controllers.items():
        print(
            f"[{len(rows) + 1}/{len(cfg.controllers)}] {name}: IDM for {cfg.protocol.override_s:g} s, "
            f"then {name} for {cfg.protocol.control_s:g} s on {cfg.env.name} (L={cfg.env.length:g} m)"
        )
        rows[name] = evaluate_controller(cfg.env, node, cfg.protocol, cfg.seed, folder / name, cfg.plots)
    text = table(rows)
    print(text)
    (folder / "comparison.md").write_text(text + "\n")
    (folder / "comparison.json").write_text(json.dumps(rows, indent=2) + "\n")
    print(f"wrote {folder}/comparison.md and, per controller, metrics.json, space_time.png, velocity.png")


def main() -> None:
    run("compare", check, job)


if __name__ == "__main__":
    main()
