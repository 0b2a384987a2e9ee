"""The main job: several controllers on the same task, seed and protocol, side by side.

    python -m experiments.compare                  # IDM only vs FollowerStopper on the 260 m ring
    python -m experiments.compare +controller@controllers.pi_saturation=pi_saturation env.length=230

Each controller gets a folder (metrics.json and the task's plots); the table of the task's
headline metrics is printed and written to comparison.md and comparison.json.
"""

from __future__ import annotations

import json
from typing import Any

from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs
from experiments.cli import output_dir, run
from experiments.evaluate import evaluate


def check(cfg: DictConfig) -> None:
    task, env = configs.env_config(cfg.env)
    configs.protocol_config(cfg.protocol, task, env)
    configs.seeds(cfg.seed, "seed")
    if not cfg.controllers:
        raise ConfigError("controllers", "needs at least one controller, e.g. +controller@controllers.idm=idm")
    for name, node in cfg.controllers.items():
        configs.controller_config(node, task, env, key=f"controllers.{name}")


def table(rows: dict[str, dict], columns: tuple[str, ...]) -> str:
    header = "| metric | " + " | ".join(rows) + " |"
    lines = [header, "|" + "---|" * (len(rows) + 1)]
    for column in columns:
        cells = [f"{m[column]:.3f}" if isinstance(m[column], float) else str(m[column]) for m in rows.values()]
        lines.append(f"| {column} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def headline(task: Any, rows: dict[str, dict]) -> tuple[str, ...]:
    """The task's headline metrics, or every number the rows share."""
    if task.compare_columns:
        return task.compare_columns
    first = next(iter(rows.values()))
    return tuple(k for k, v in first.items() if isinstance(v, int | float) and not isinstance(v, bool) and k != "seed")


def job(cfg: DictConfig) -> None:
    folder = output_dir()
    task, env_cfg = configs.env_config(cfg.env)
    protocol = configs.protocol_config(cfg.protocol, task, env_cfg)
    seeds = task.evaluation_seeds(cfg.seed, None)
    rows, plots = {}, []
    for name, node in cfg.controllers.items():
        controller = configs.controller_config(node, task, env_cfg, key=f"controllers.{name}")
        driven = configs.controller_env(task, controller, env_cfg)
        policy = configs.make_controller(task, controller, driven)
        what = task.describe_evaluation(driven, name, seeds, protocol)
        print(f"[{len(rows) + 1}/{len(cfg.controllers)}] {name}: {what}")
        rows[name], plots = evaluate(task, driven, policy, controller.name, seeds, protocol, folder / name, cfg.plots)
    text = table(rows, headline(task, rows))
    print(text)
    (folder / "comparison.md").write_text(text + "\n")
    (folder / "comparison.json").write_text(json.dumps(rows, indent=2) + "\n")
    print(f"wrote {folder}/comparison.md and, per controller, metrics.json" + "".join(f", {p}" for p in plots))


def main() -> None:
    run("compare", check, job, configs.schemas())


if __name__ == "__main__":
    main()
