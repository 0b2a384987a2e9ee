"""Learning curves of several algorithms over several seeds, on any task.

    python -m experiments.curves                      # the default: Figs 3.3 and 3.4 of the thesis behind seed 004
    python -m experiments.curves env=cartpole algos=[dqn,ppo] seeds=[0,1]
    python -m experiments.curves hydra.run.dir=DIR    # rerun into DIR: finished runs of the same settings are reused

Each (algorithm, seed) trains with ``python -m experiments.train`` in its own process: one
Hydra sweep over the seeds per algorithm, on Hydra's joblib launcher, ``parallel`` at a time.
The training logs give, against training frames:

- the average reward: the mean return of the last ``smooth_episodes`` training episodes
  (exploration included, as Stable Baselines logs it);
- the terminations: training episodes that ended by termination (a collision on the highway), cumulated.

``expected_order`` (best first) is an ordering from a source to check the results against, when
the run trains all of its algorithms (conf/curves.yaml has the thesis' Dueling > Double > vanilla DQN).

Mean and spread over the seeds are drawn per algorithm. The greedy policy of each run is
also scored on ``eval_seeds``. Writes DIR/average_reward.png, DIR/collisions.png,
DIR/results.md, DIR/results.json and DIR/runs/<algo>/seed<k>/.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose
from omegaconf import DictConfig, OmegaConf

from controllers.errors import ConfigError
from experiments import configs, plots, subprocess_train
from experiments.cli import output_dir, run

GRID_POINTS = 50  # frames at which the curves are compared across seeds


def train_overrides(cfg: DictConfig, algo: str) -> list[str]:
    return [
        f"env={cfg.env.name}",
        f"algo={algo}",
        f"frames={cfg.frames}",
        f"final_eval_seeds=[{','.join(str(s) for s in cfg.eval_seeds)}]",
        *cfg.overrides,
    ]


def check(cfg: DictConfig) -> None:
    if not cfg.algos:
        raise ConfigError("algos", "needs at least one algorithm")
    configs.seeds(cfg.seeds, "seeds")
    configs.seeds(cfg.eval_seeds, "eval_seeds")
    for key in ("frames", "parallel", "smooth_episodes"):
        if cfg[key] < 1:
            raise ConfigError(key, f"must be >= 1 (got {cfg[key]})")
    for algo in cfg.algos:
        train_cfg = compose("train", overrides=train_overrides(cfg, algo))
        task, env = configs.env_config(train_cfg.env)
        configs.algo_config(train_cfg.algo, task, env)
        configs.collector_config(train_cfg.collector)


def read_scalar(run_folder: Path, name: str) -> tuple[np.ndarray, np.ndarray]:
    """A training scalar's (frames, values) from the run's CSV log; empty when never logged."""
    paths = list((run_folder / "logs").rglob(f"scalars/train/{name}.csv"))
    if not paths:
        return np.zeros(0), np.zeros(0)
    with open(paths[0]) as f:
        rows = [(float(a), float(b)) for a, b in csv.reader(f)]
    frames, values = (np.array(c) for c in zip(*rows)) if rows else (np.zeros(0), np.zeros(0))
    return frames, values


def run_curves(run_folder: Path, grid: np.ndarray, smooth: int) -> dict[str, np.ndarray]:
    """This run's average reward (last ``smooth`` episodes) and cumulative collisions on ``grid``."""
    frames, returns = read_scalar(run_folder, "episode_return")
    _, counts = read_scalar(run_folder, "episodes")
    term_frames, terminated = read_scalar(run_folder, "episodes_terminated")
    # Per batch: the mean return of the episodes that ended in it and how many did; expand to episodes.
    episode_frames = np.repeat(frames, counts.astype(int))
    episode_returns = np.repeat(returns, counts.astype(int))
    average = np.full(len(grid), np.nan)
    for k, at in enumerate(grid):
        done = episode_returns[episode_frames <= at]
        if done.size:
            average[k] = done[-smooth:].mean()
    cumulative = np.cumsum(terminated)
    collisions = np.array([cumulative[term_frames <= at][-1] if (term_frames <= at).any() else 0.0 for at in grid])
    return {"average_reward": average, "collisions": collisions, "episodes": float(counts.sum())}


def summarise(values: list[float]) -> tuple[float, float]:
    return float(np.mean(values)), float(np.std(values))


def ordering(results: dict[str, dict[str, Any]], key: str, higher_is_better: bool) -> list[str]:
    return sorted(results, key=lambda a: results[a][key][0], reverse=higher_is_better)


def markdown(results: dict[str, dict[str, Any]], cfg: DictConfig) -> str:
    lines = [
        f"{', '.join(cfg.algos)} on env={cfg.env.name} ({cfg.frames} frames, seeds {list(cfg.seeds)}; mean ± std over "
        f"seeds). Training columns from the training episodes (exploration included); greedy columns from "
        f"the final policy on evaluation seeds {list(cfg.eval_seeds)}.",
        "",
        "| algorithm | average reward, last "
        f"{cfg.smooth_episodes} training episodes | training collisions | training episodes | greedy return | "
        "greedy collision rate | vehicles passed (greedy) |",
        "|---|---|---|---|---|---|---|",
    ]
    for algo, r in results.items():
        lines.append(
            f"| {algo} | {r['final_average_reward'][0]:.1f} ± {r['final_average_reward'][1]:.1f} | "
            f"{r['training_collisions'][0]:.1f} ± {r['training_collisions'][1]:.1f} | "
            f"{r['training_episodes'][0]:.0f} | {r['greedy_return'][0]:.1f} ± {r['greedy_return'][1]:.1f} | "
            f"{r['greedy_collision_rate'][0]:.2f} ± {r['greedy_collision_rate'][1]:.2f} | "
            f"{r['greedy_passed'][0]:.2f} of {r['to_pass']:.0f} |"
        )
    by_reward = ordering(results, "final_average_reward", True)
    by_collisions = ordering(results, "training_collisions", False)
    lines += [
        "",
        f"Ordering by average reward: {' > '.join(by_reward)}.",
        f"Ordering by training collisions (fewest first): {' > '.join(by_collisions)}.",
    ]
    expected = list(cfg.expected_order)
    if expected and set(expected) <= set(results):  # a run of other algorithms is not checked against it
        holds = [a for a in by_reward if a in expected] == expected
        holds_c = [a for a in by_collisions if a in expected] == expected
        lines.append(
            f"{cfg.expected_order_source or 'The expected'} ordering ({' > '.join(expected)}) "
            f"{'holds' if holds else 'does not hold'} in average reward and "
            f"{'holds' if holds_c else 'does not hold'} in collisions."
        )
    return "\n".join(lines) + "\n"


def job(cfg: DictConfig) -> None:
    folder = output_dir()
    started = time.perf_counter()

    def log(text: str) -> None:
        print(f"[{time.perf_counter() - started:7.0f} s] {text}", flush=True)

    log(f"{len(cfg.algos)} algorithms x {len(cfg.seeds)} seeds, {cfg.frames} frames each, {cfg.parallel} at a time")
    for algo in cfg.algos:  # one Hydra sweep over the seeds per algorithm, on the joblib launcher
        runs = folder / "runs" / algo
        for seed in cfg.seeds:
            run = runs / f"seed{seed}"
            if subprocess_train.reusable(run, [*train_overrides(cfg, algo), f"seed={seed}"], "algos"):
                log(f"{algo} seed {seed}: reusing {run}")
        t0 = time.perf_counter()
        for seed in subprocess_train.sweep(runs, train_overrides(cfg, algo), list(cfg.seeds), cfg.parallel, algo):
            metrics = json.loads((runs / f"seed{seed}" / "metrics.json").read_text())
            log(
                f"{algo} seed {seed}: greedy return {metrics['return']:.1f}, "
                f"collision rate {metrics.get('collision_rate', float('nan')):.2f} ({time.perf_counter() - t0:.0f} s)"
            )

    grid = np.linspace(0, cfg.frames, GRID_POINTS + 1)[1:]
    curves: dict[str, list[dict[str, np.ndarray]]] = {}
    results: dict[str, dict[str, Any]] = {}
    for algo in cfg.algos:
        per_seed, finals = [], []
        for seed in cfg.seeds:
            run_folder = folder / "runs" / algo / f"seed{seed}"
            per_seed.append(run_curves(run_folder, grid, cfg.smooth_episodes))
            finals.append(json.loads((run_folder / "metrics.json").read_text()))
        curves[algo] = per_seed
        results[algo] = {
            "final_average_reward": summarise([c["average_reward"][-1] for c in per_seed]),
            "training_collisions": summarise([c["collisions"][-1] for c in per_seed]),
            "training_episodes": summarise([c["episodes"] for c in per_seed]),
            "greedy_return": summarise([m["return"] for m in finals]),
            "greedy_collision_rate": summarise([m.get("collision_rate", 0.0) for m in finals]),
            "greedy_passed": summarise([m.get("passed", 0.0) for m in finals]),
            "to_pass": float(np.mean([m.get("to_pass", 0.0) for m in finals])),
        }
    title = f"env={cfg.env.name}, {len(cfg.seeds)} seeds (mean ± std)"
    plots.seed_curves(grid, curves, "average_reward", folder / "average_reward.png", "average reward", title)
    plots.seed_curves(grid, curves, "collisions", folder / "collisions.png", "collisions (cumulative)", title)
    text = markdown(results, cfg)
    print(text)
    (folder / "results.md").write_text(text)
    serialisable = {
        "results": results,
        "grid": grid.tolist(),
        "curves": {a: [{k: np.asarray(v).tolist() for k, v in c.items()} for c in cs] for a, cs in curves.items()},
    }
    (folder / "results.json").write_text(json.dumps(serialisable, indent=1) + "\n")
    (folder / "curves_config.yaml").write_text(OmegaConf.to_yaml(cfg))
    log(f"wrote {folder}/average_reward.png, collisions.png, results.md, results.json")


def main() -> None:
    run("curves", check, job, configs.schemas())


if __name__ == "__main__":
    main()
