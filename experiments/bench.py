"""Throughput of a task: ``python -m experiments.bench env=<task>`` asks the task to time itself.

    python -m experiments.bench env=ring          # RingEnv against a bare libsumo loop
    python -m experiments.bench env=ring record=true  # what an MCAP recording costs an evaluation
    python -m experiments.bench env=highway       # SUMO against the highway-env backend
    python -m experiments.bench env=warehouse     # tabular Q-learning: wall time to every shortest path
    python -m experiments.bench env=ring scaling=true      # steps/s against vehicle count: scaling.png
    python -m experiments.bench env=highway scaling=true 'vehicles=[6,50,200]'

What each task measures is its ``benchmark`` line (``experiments/tasks/``). Writes DIR/bench.json
(with scaling=true: DIR/scaling.json, scaling.png, and the table printed as Markdown).
"""

from __future__ import annotations

import json
from pathlib import Path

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
    if cfg.vector_rings < 1:
        raise ConfigError("vector_rings", f"must be >= 1 (got {cfg.vector_rings})")
    if cfg.scaling:
        if not task.scaling_vehicles:
            with_sweep = [name for name, t in tasks.load().items() if t.scaling_vehicles]
            raise ConfigError(
                "scaling", f"env={task.name} has no vehicle-count sweep; it runs on env={', env='.join(with_sweep)}"
            )
        if cfg.vehicles is not None and (not cfg.vehicles or min(cfg.vehicles) < 1):
            raise ConfigError("vehicles", f"must be a list of vehicle counts >= 1 (got {list(cfg.vehicles)})")
        return
    task.check_bench(cfg, env)
    configs.protocol_config(cfg.protocol, task, env)


def job(cfg: DictConfig) -> None:
    task, env_cfg = configs.env_config(cfg.env)
    if cfg.scaling:
        scaling(task, cfg, env_cfg)
        return
    result = task.bench(cfg, env_cfg, output_dir())
    (output_dir() / "bench.json").write_text(json.dumps(result, indent=2) + "\n")


def scaling(task: tasks.Task, cfg: DictConfig, env_cfg: object) -> None:
    vehicles = list(cfg.vehicles) if cfg.vehicles is not None else list(task.scaling_vehicles)
    rows = task.bench_scaling(cfg, env_cfg, vehicles)
    print("\n| timed | vehicles | steps/s | simulated s per wall s |\n|---|---|---|---|")
    for row in rows:
        print(f"| {row['series']} | {row['vehicles']} | {row['steps_per_s']:.0f} | {row['simulated_s_per_s']:.0f} |")
    (output_dir() / "scaling.json").write_text(json.dumps(rows, indent=2) + "\n")
    scaling_figure(rows, output_dir() / "scaling.png", f"env={task.name}: cost against vehicle count")
    print(f"wrote {output_dir() / 'scaling.json'}, scaling.png")


def scaling_figure(rows: list[dict], path: Path, title: str) -> None:
    """Steps/s and simulated s per wall s against vehicle count, one line per timed series, log-log."""
    from experiments.plots import plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), dpi=120)
    series = dict.fromkeys(row["series"] for row in rows)
    for ax, key, label in zip(axes, ("steps_per_s", "simulated_s_per_s"), ("steps/s", "simulated s per wall s")):
        for name in series:
            points = sorted((row["vehicles"], row[key]) for row in rows if row["series"] == name)
            marker = "*" if len(points) == 1 else "o"
            ax.plot(*zip(*points), marker=marker, markersize=9 if marker == "*" else 4, label=name)
        ax.set(xscale="log", yscale="log", xlabel="vehicles", ylabel=label)
        counts = sorted({row["vehicles"] for row in rows})
        ax.set_xticks(counts, [str(c) for c in counts])
        ax.minorticks_off()
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main() -> None:
    run("bench", check, job, configs.schemas())


if __name__ == "__main__":
    main()
