"""Seed 001 on maps with loops: how often tabular Q-learning finds every free cell's shortest path, and how fast.

    python -m experiments.table env=warehouse

Maps: the default map (loops round every rack block), generated maps with loops
(``study.loop_maps``, ``generate_layout``'s default ``loop_prob``) and generated trees
(``study.tree_maps``, ``loop_prob=0``). On each, Q-learning trains once per seed in
``study.seeds`` with two settings:

- the seed's, as they are: lr 0.9, gamma 0.9, greedy 90% of the time, Q = 0 at the start,
  10,000 episodes from random free cells;
- the chosen ones (``experiments.train env=warehouse algo=q_table``: conf/tuned/warehouse_q_table.yaml):
  the same with Q = 100 at the start, stopped at the first check where every path is a shortest
  one, within the tuned budget.

Every ``check_every`` episodes the greedy path from every free cell is compared with the
breadth-first-search shortest path; wall times leave the checks out. Beside them: value
iteration given the model (the floor: the same answer computed, not learnt), a constant action
and random moves. Writes DIR/results.md, DIR/results.json and DIR/optimal_fraction.png.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose
from hydra.errors import HydraException
from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

from controllers.errors import ConfigError
from experiments import configs
from experiments.cli import describe
from experiments.plots import plt
from experiments.schema import typed
from experiments.tasks.warehouse import WarehouseEnvSchema, warehouse_metrics
from experiments.tasks.warehouse_training import train_once
from marl import QTableConfig
from marl.q_table import QTablePolicy, StateIndex
from marl.value_iteration import value_iteration
from robots.warehouse import ACTIONS, free_cells, generate_layout
from robots.warehouse.layout import independent_loops
from robots.warehouse.model import transition_tables

SEED_WALL_S = 2.0  # seed 001: about 2 s of training on Colab
SEED_SETTINGS = ["algo.init_q=0", "algo.episodes=10000", "stop_when_solved=false"]  # undo the tuned changes


@dataclass
class WarehouseStudySchema:
    module: str = "experiments.studies.warehouse"
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2, 3, 4])  # training seeds per map and setting
    loop_maps: list[int] = field(default_factory=lambda: [100, 101, 102, 103, 104])  # rng seeds: maps with loops
    tree_maps: list[int] = field(default_factory=lambda: [100, 101, 102])  # rng seeds: generated trees
    check_every: int = 100  # episodes between checks of the optimal-path fraction (untimed)
    timing_repeats: int = 20  # value iteration is timed as the median of this many runs
    # exploration settings measured against the chosen one on the maps with loops: name -> train overrides
    exploration: dict[str, list[str]] = field(default_factory=dict)


@dataclass(frozen=True)
class StudyMap:
    name: str
    group: str  # the table row it is summed into
    text: str | None


@dataclass(frozen=True)
class Setting:
    name: str
    algo: QTableConfig
    stop_at_full: bool


def check(table: DictConfig) -> None:
    cfg = typed(table.study, WarehouseStudySchema, "study")
    configs.seeds(cfg.seeds, "study.seeds")
    for key in ("loop_maps", "tree_maps"):
        if getattr(cfg, key):
            configs.seeds(getattr(cfg, key), f"study.{key}")
    if cfg.check_every < 1:
        raise ConfigError("study.check_every", f"must be >= 1 episode (got {cfg.check_every})")
    if cfg.timing_repeats < 1:
        raise ConfigError("study.timing_repeats", f"must be >= 1 (got {cfg.timing_repeats})")
    task, env_cfg = configs.env_config(table.env)
    for name, overrides in cfg.exploration.items():
        try:
            setting(task, env_cfg, name, list(overrides))
        except (ConfigError, HydraException, OmegaConfBaseException) as problem:
            raise ConfigError(f"study.exploration.{name}", describe(problem)) from None


def study_maps(cfg: WarehouseStudySchema) -> list[StudyMap]:
    maps = [StudyMap("default", "default map (loops)", None)]
    maps += [
        StudyMap(f"loops, rng {k}", "generated, with loops", generate_layout(np.random.default_rng(k)))
        for k in cfg.loop_maps
    ]
    maps += [
        StudyMap(f"tree, rng {k}", "generated trees", generate_layout(np.random.default_rng(k), loop_prob=0.0))
        for k in cfg.tree_maps
    ]
    return maps


def setting(task: Any, env_cfg: Any, name: str, overrides: list[str]) -> Setting:
    """``experiments.train env=warehouse algo=q_table`` with ``overrides``, as it would build its learner."""
    train_cfg = compose("train", overrides=["env=warehouse", "algo=q_table", *overrides])
    return Setting(name, configs.algo_config(train_cfg.algo, task, env_cfg), bool(train_cfg.stop_when_solved))


def settings(task: Any, env_cfg: Any) -> list[Setting]:
    """The seed's settings and the chosen (tuned) ones."""
    return [
        setting(task, env_cfg, "seed 001's (Q0 0, 10,000 episodes)", SEED_SETTINGS),
        setting(task, env_cfg, "chosen (Q0 100, to 100%)", []),
    ]


class RandomMoves:
    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, obs: Any, info: Any) -> int:
        return int(self.rng.integers(len(ACTIONS)))

    def reset(self) -> None:
        pass


class ConstantMove:
    def __init__(self, action: int) -> None:
        self.action = action

    def act(self, obs: Any, info: Any) -> int:
        return self.action

    def reset(self) -> None:
        pass


def planned(task: Any, env_cfg: WarehouseEnvSchema, algo: QTableConfig, repeats: int) -> dict[str, Any]:
    """Value iteration on the env's model: its median wall time and its greedy policy's metrics."""
    model = transition_tables(task.robot_config(env_cfg))
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        result = value_iteration(model.next_state, model.reward, model.terminal, algo.gamma)
        times.append(time.perf_counter() - started)
    env = task.make_env(env_cfg)
    metrics = warehouse_metrics(env, QTablePolicy(result.q, StateIndex(env.observation_space)))
    env.close()
    return {"ms": 1e3 * float(np.median(times)), "sweeps": result.sweeps, **metrics}


def trivial(task: Any, env_cfg: WarehouseEnvSchema, seeds: list[int]) -> dict[str, list[float]]:
    env = task.make_env(env_cfg)
    constant = max(warehouse_metrics(env, ConstantMove(a))["optimal_path_fraction"] for a in range(len(ACTIONS)))
    random = [warehouse_metrics(env, RandomMoves(seed))["optimal_path_fraction"] for seed in seeds]
    env.close()
    return {"constant": [constant], "random": random}


def mean_max(values: list[float], fmt: str) -> str:
    return f"{np.mean(values):{fmt}} (max {np.max(values):{fmt}})" if values else "—"


def learnt_row(group: str, setting: str, runs: list[dict[str, Any]], maps: list[dict[str, Any]]) -> str:
    finals = [r["final_optimal_fraction"] for r in runs]
    full = [r for r in runs if r["episodes_to_full"] is not None]
    at_end = sum(f == 1.0 for f in finals)
    return (
        f"| {group} | {setting} | {len(maps)} × {len(runs) // len(maps)} | "
        f"{np.mean([m['free_cells'] for m in maps]):.0f} | {np.mean([m['loops'] for m in maps]):.1f} | "
        f"{np.mean(finals):.1%} (min {np.min(finals):.1%}) | {at_end} of {len(runs)} | "
        f"{mean_max([r['episodes_to_full'] for r in full], ',.0f')} | "
        f"{mean_max([1e3 * r['wall_s_to_full'] for r in full], '.0f')} | "
        f"{np.mean([1e3 * r['wall_s'] for r in runs]):.0f} |"
    )


def other_row(group: str, name: str, fractions: list[float], maps: list[dict[str, Any]], ms: str, note: str) -> str:
    runs = len(fractions)
    return (
        f"| {group} | {name} | {len(maps)} × {runs // len(maps)} | {np.mean([m['free_cells'] for m in maps]):.0f} | "
        f"{np.mean([m['loops'] for m in maps]):.1f} | {np.mean(fractions):.1%} (min {np.min(fractions):.1%}) | "
        f"{sum(f == 1.0 for f in fractions)} of {runs} | {note} | {ms} | {ms} |"
    )


def table_lines(results: dict[str, Any], setting_names: list[str]) -> list[str]:
    lines = [
        "| maps | policy | maps × seeds | free cells | loops | optimal-path fraction, mean (min) | "
        "runs at 100% at the end | episodes to 100%, mean (max) | wall ms to 100%, mean (max) | wall ms per run |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    groups: dict[str, list[dict[str, Any]]] = {}
    for entry in results["maps"]:
        groups.setdefault(entry["group"], []).append(entry)
    for group, maps in groups.items():
        for name in setting_names:
            lines.append(learnt_row(group, name, [r for m in maps for r in m["runs"][name]], maps))
        ms = mean_max([m["value_iteration"]["ms"] for m in maps], ".1f")
        vi = [m["value_iteration"]["optimal_path_fraction"] for m in maps]
        lines.append(other_row(group, "value iteration, model given (the floor)", vi, maps, ms, "— (planned)"))
        for key, name in (("constant", "constant action (best of the 4)"), ("random", "random moves")):
            lines.append(other_row(group, name, [f for m in maps for f in m["trivial"][key]], maps, "—", "—"))
    return lines


def exploration_lines(results: dict[str, Any], chosen_name: str, budget: int) -> list[str]:
    """Each exploration candidate against the chosen setting, on the maps with loops, all trained to 100%."""
    loop_maps = [m for m in results["maps"] if m["loops"] > 0]
    lines = [
        "| setting (trained to 100%, budget " + f"{budget:,} episodes) | runs at 100% | episodes to 100%, mean (max) | "
        "wall ms to 100%, mean (max) |",
        "|---|---|---|---|",
    ]
    names = [*results["exploration"], chosen_name]
    for name in names:
        runs = [r for m in loop_maps for r in (m["exploration"] if name in m["exploration"] else m["runs"])[name]]
        full = [r for r in runs if r["episodes_to_full"] is not None]
        lines.append(
            f"| {name} | {len(full)} of {len(runs)} | {mean_max([r['episodes_to_full'] for r in full], ',.0f')} | "
            f"{mean_max([1e3 * r['wall_s_to_full'] for r in full], '.0f')} |"
        )
    return lines


def per_map_lines(results: dict[str, Any], setting_names: list[str]) -> list[str]:
    seed_name, chosen_name = setting_names
    lines = [
        "| map | free cells | loops | longest shortest path | value iteration ms | seed's settings: final fraction, "
        "mean (min) | chosen: runs at 100% | chosen: wall ms to 100%, max |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for m in results["maps"]:
        seed_runs, chosen_runs = m["runs"][seed_name], m["runs"][chosen_name]
        finals = [r["final_optimal_fraction"] for r in seed_runs]
        full = [1e3 * r["wall_s_to_full"] for r in chosen_runs if r["wall_s_to_full"] is not None]
        lines.append(
            f"| {m['name']} | {m['free_cells']} | {m['loops']} | {m['longest']} | {m['value_iteration']['ms']:.1f} | "
            f"{np.mean(finals):.1%} ({np.min(finals):.1%}) | "
            f"{sum(r['final_optimal_fraction'] == 1.0 for r in chosen_runs)} of {len(chosen_runs)} | "
            f"{f'{max(full):.0f}' if full else '—'} |"
        )
    return lines


def plot(results: dict[str, Any], setting_names: list[str], path: Path) -> None:
    fig, axes = plt.subplots(1, len(setting_names), figsize=(11, 4.2), dpi=120, sharex=True, sharey=True)
    colors = dict(
        zip(dict.fromkeys(m["group"] for m in results["maps"]), plt.rcParams["axes.prop_cycle"].by_key()["color"])
    )
    for ax, name in zip(axes, setting_names):
        labelled: set[str] = set()
        for m in results["maps"]:
            for run in m["runs"][name]:
                episodes, fractions = zip(*run["curve"])
                label = m["group"] if m["group"] not in labelled else None
                labelled.add(m["group"])
                ax.plot(episodes, fractions, color=colors[m["group"]], alpha=0.5, linewidth=1, label=label)
        ax.set(title=name, xlabel="training episodes", ylim=(0, 1.02))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("free cells whose greedy path is shortest")
    axes[0].legend(loc="lower right")
    fig.suptitle("warehouse: tabular Q-learning, one line per map and seed")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def run(table: DictConfig, folder: Path) -> None:
    cfg = typed(table.study, WarehouseStudySchema, "study")
    task, base_env = configs.env_config(table.env)
    chosen = settings(task, base_env)
    names = [s.name for s in chosen]
    candidates = [setting(task, base_env, name, overrides) for name, overrides in cfg.exploration.items()]
    started = time.perf_counter()
    results: dict[str, Any] = {
        "seeds": cfg.seeds,
        "check_every": cfg.check_every,
        "exploration": dict(cfg.exploration),
        "maps": [],
    }
    for study_map in study_maps(cfg):
        env_cfg = replace(base_env, map=study_map.text) if study_map.text is not None else base_env
        grid = task.make_env(env_cfg).grid
        entry: dict[str, Any] = {
            "name": study_map.name,
            "group": study_map.group,
            "free_cells": len(free_cells(grid)),
            "loops": independent_loops(grid),
            "longest": int(grid.distances.max()),
            "value_iteration": planned(task, env_cfg, chosen[0].algo, cfg.timing_repeats),
            "trivial": trivial(task, env_cfg, cfg.seeds),
            "runs": {},
            "exploration": {},
        }
        measured = [(entry["runs"], s) for s in chosen]
        measured += [(entry["exploration"], s) for s in candidates] if entry["loops"] > 0 else []
        for into, setting_ in measured:
            into[setting_.name] = []
            for seed in cfg.seeds:
                run = train_once(task, env_cfg, seed, cfg.check_every, setting_.algo, setting_.stop_at_full)
                into[setting_.name].append(run)
                reached = (
                    f"100% after {run['episodes_to_full']:,} episodes, {run['wall_s_to_full']:.3f} s"
                    if run["episodes_to_full"]
                    else "never 100%"
                )
                print(
                    f"[{time.perf_counter() - started:6.1f} s] {study_map.name}, {setting_.name}, seed {seed}: "
                    f"{reached}; "
                    f"{run['episodes']:,} episodes in {run['wall_s']:.2f} s, final {run['final_optimal_fraction']:.1%}",
                    flush=True,
                )
        results["maps"].append(entry)
    lines = [
        "Tabular Q-learning on warehouse maps (lr 0.9, gamma 0.9, greedy 90% of the time, episodes from random free "
        f"cells), {len(cfg.seeds)} training seeds per map. The seed's settings run 10,000 episodes; the chosen ones "
        f"start Q at 100 and stop at the first check where every path is a shortest one (budget "
        f"{chosen[1].algo.episodes:,} episodes). "
        f"The greedy path from every free cell is checked against BFS every {cfg.check_every} episodes; wall times "
        f"leave the checks out. The seed's map is a figure the text does not give, so every map here is ours (world "
        f"differs from the source); the seed reports about {SEED_WALL_S:g} s of training on Colab.",
        "",
        *table_lines(results, names),
        "",
        *(
            [
                "Choosing the exploration: on the maps with loops (the default and the generated ones), every setting "
                "trained until every path is a shortest one; episodes always start from a random free cell "
                "(exploring starts, as the seed's).",
                "",
                *exploration_lines(results, names[1], chosen[1].algo.episodes),
                "",
            ]
            if candidates
            else []
        ),
        "Per map:",
        "",
        *per_map_lines(results, names),
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    (folder / "results.md").write_text(text)
    (folder / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    plot(results, names, folder / "optimal_fraction.png")
    print(f"wrote {folder}/results.md, results.json, optimal_fraction.png")
