"""Seed 001's result regenerated: tabular Q-learning finds the shortest path from every free cell, and how fast.

    python -m experiments.table env=warehouse

For the default layout and for generated ones (``study.generated_layouts``), Q-learning with
the seed's settings (lr 0.9, gamma 0.9, greedy 90% of the time, 10,000 episodes from random
free cells) trains once per seed in ``study.seeds``. Every ``check_every`` episodes the
greedy path from every free cell is compared with the breadth-first-search shortest path; the
checks are not counted in the wall time. Writes DIR/results.md, DIR/results.json and
DIR/optimal_fraction.png.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs
from experiments.plots import plt
from experiments.schema import typed
from experiments.tasks.warehouse import WarehouseEnvSchema
from experiments.tasks.warehouse_training import train_once
from robots.warehouse import generate_layout

SEED_WALL_S = 2.0  # seed 001: about 2 s of training on Colab


@dataclass
class WarehouseStudySchema:
    module: str = "experiments.studies.warehouse"
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2, 3, 4])  # training seeds per layout
    generated_layouts: list[int] = field(default_factory=lambda: [0, 1])  # rng seeds of extra generated layouts
    check_every: int = 100  # episodes between checks of the optimal-path fraction (untimed)


def check(table: DictConfig) -> None:
    cfg = typed(table.study, WarehouseStudySchema, "study")
    configs.seeds(cfg.seeds, "study.seeds")
    if cfg.generated_layouts:
        configs.seeds(cfg.generated_layouts, "study.generated_layouts")
    if cfg.check_every < 1:
        raise ConfigError("study.check_every", f"must be >= 1 episode (got {cfg.check_every})")


def layouts(cfg: WarehouseStudySchema) -> dict[str, str | None]:
    out: dict[str, str | None] = {"default": None}
    for k in cfg.generated_layouts:
        out[f"generated (rng {k})"] = generate_layout(np.random.default_rng(k))
    return out


def summary_row(name: str, runs: list[dict[str, Any]]) -> str:
    full = [r for r in runs if r["episodes_to_full"] is not None]
    finals = [r["final_optimal_fraction"] for r in runs]

    def spread(values: list[float], fmt: str) -> str:
        return f"{np.mean(values):{fmt}} (max {np.max(values):{fmt}})" if values else "—"

    return (
        f"| {name} | {runs[0]['start_cells']} | {len(runs)} | {np.mean(finals):.1%} (min {np.min(finals):.1%}) | "
        f"{len(full)} of {len(runs)} | {spread([r['episodes_to_full'] for r in full], '.0f')} | "
        f"{spread([r['wall_s_to_full'] for r in full], '.3f')} | {spread([r['wall_s'] for r in runs], '.2f')} |"
    )


def plot(results: dict[str, list[dict[str, Any]]], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    for (name, runs), color in zip(results.items(), plt.rcParams["axes.prop_cycle"].by_key()["color"]):
        for k, run in enumerate(runs):
            episodes, fractions = zip(*run["curve"])
            ax.plot(episodes, fractions, color=color, alpha=0.7, linewidth=1, label=name if k == 0 else None)
    ax.set(xlabel="training episodes", ylabel="free cells whose greedy path is shortest", ylim=(0, 1.02))
    ax.set_title("warehouse: tabular Q-learning (seed 001's settings), one line per seed")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def run(table: DictConfig, folder: Path) -> None:
    cfg = typed(table.study, WarehouseStudySchema, "study")
    task, _ = configs.env_config(table.env)
    started = time.perf_counter()
    results: dict[str, list[dict[str, Any]]] = {}
    for name, text in layouts(cfg).items():
        env_cfg = WarehouseEnvSchema(map=text)
        results[name] = []
        for seed in cfg.seeds:
            run = train_once(task, env_cfg, seed, cfg.check_every)
            results[name].append(run)
            reached = (
                f"100% after {run['episodes_to_full']} episodes, {run['wall_s_to_full']:.3f} s"
                if run["episodes_to_full"]
                else "never 100%"
            )
            print(
                f"[{time.perf_counter() - started:6.1f} s] {name}, seed {seed}: {reached}; "
                f"{run['episodes']} episodes in {run['wall_s']:.2f} s, final {run['final_optimal_fraction']:.1%}",
                flush=True,
            )
    lines = [
        "Tabular Q-learning on the warehouse (lr 0.9, gamma 0.9, greedy 90% of the time, 10,000 episodes from random "
        f"free cells). The greedy path from every free cell is checked against BFS every {cfg.check_every} episodes; "
        f"wall times exclude the checks. The seed reports about {SEED_WALL_S:g} s of training on Colab.",
        "",
        "| layout | free cells | seeds | optimal-path fraction after 10,000 episodes | seeds at 100% | "
        "episodes to 100% | wall s to 100% | wall s, 10,000 episodes |",
        "|---|---|---|---|---|---|---|---|",
    ]
    lines += [summary_row(name, runs) for name, runs in results.items()]
    text = "\n".join(lines) + "\n"
    print(text)
    (folder / "results.md").write_text(text)
    (folder / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    plot(results, folder / "optimal_fraction.png")
    print(f"wrote {folder}/results.md, results.json, optimal_fraction.png")
