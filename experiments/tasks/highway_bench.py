"""Throughput of env=highway on SUMO against the highway-env backend, on the same scenario.

Both run the same episodes (same seeds, so the same traffic) under the rule-based driver,
with resets between episodes counted in the time. For reference, it also times highway-env's
own ``highway-v0`` at its defaults (4 lanes, 50 vehicles, 15 Hz simulation, one decision per
simulated second, random actions), the figure people usually quote for highway-env. The three
alternate ``repeats`` times and each reports its best run: this machine's wall clock moves by a
third from one minute to the next, and a ratio of two single runs moved with it.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

import numpy as np
from omegaconf import DictConfig

from controllers import HighwayRules
from sumo_nets.highway import HighwayConfig, HighwayEnv
from sumo_nets.highway.config import min_length


def bench_backend(cfg: HighwayConfig, backend: str, steps: int, seed: int) -> dict[str, float]:
    env = HighwayEnv(replace(cfg, backend=backend))
    policy = HighwayRules(dt=cfg.step_length, max_speed=cfg.max_speed)
    try:
        episode = 0
        policy.reset()
        obs, info = env.reset(seed=seed)
        start = time.perf_counter()
        for _ in range(steps):
            obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
            if terminated or truncated:
                episode += 1
                policy.reset()
                obs, info = env.reset(seed=seed + episode)
        wall = time.perf_counter() - start
    finally:
        env.close()
    return {"steps_per_s": steps / wall, "simulated_s_per_s": steps * cfg.step_length / wall, "episodes": episode}


def bench_stock_highway_env(steps: int, seed: int) -> dict[str, Any]:
    import gymnasium as gym
    import highway_env  # noqa: F401  (registers highway-v0)

    env = gym.make("highway-v0")
    rng = np.random.default_rng(seed)
    try:
        env.reset(seed=seed)
        config = env.unwrapped.config
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
            if terminated or truncated:
                env.reset()
        wall = time.perf_counter() - start
    finally:
        env.close()
    decision_s = 1.0 / config["policy_frequency"]
    return {
        "steps_per_s": steps / wall,
        "simulated_s_per_s": steps * decision_s / wall,
        "lanes": config["lanes_count"],
        "vehicles": config["vehicles_count"],
    }


def stock_steps(cfg: DictConfig) -> int:
    """highway-v0 steps per timed run: at 3-5 steps/s, 50 steps (the default) take 10-15 s,
    long enough that one slow second on this machine does not move the reference much."""
    return max(10, cfg.steps // 100)


def best_of(runs: list[dict[str, Any]]) -> dict[str, Any]:
    return max(runs, key=lambda timed: timed["steps_per_s"])


def run(road: HighwayConfig, cfg: DictConfig) -> dict[str, Any]:
    reference = stock_steps(cfg)
    print(
        f"timing {cfg.steps} steps of env=highway ({road.traffic} traffic, {road.num_vehicles} vehicles, "
        f"{road.step_length:g} s steps) on each backend, rule-based driver, and {reference} steps of highway-v0; "
        f"best of {cfg.repeats} alternating runs ..."
    )
    sumo_runs, hwe_runs, stock_runs = [], [], []
    for k in range(cfg.repeats):
        sumo_runs.append(bench_backend(road, "sumo", cfg.steps, cfg.seed))
        hwe_runs.append(bench_backend(road, "highway_env", cfg.steps, cfg.seed))
        stock_runs.append(bench_stock_highway_env(reference, cfg.seed))
        print(
            f"  run {k + 1}/{cfg.repeats}: SUMO {sumo_runs[-1]['steps_per_s']:.0f}, highway-env backend "
            f"{hwe_runs[-1]['steps_per_s']:.0f}, highway-v0 {stock_runs[-1]['steps_per_s']:.1f} steps/s",
            flush=True,
        )
    sumo, hwe, stock = best_of(sumo_runs), best_of(hwe_runs), best_of(stock_runs)
    result = {
        "sumo": sumo,
        "highway_env": hwe,
        "stock_highway_v0": stock,
        "runs_steps_per_s": {
            "sumo": [timed["steps_per_s"] for timed in sumo_runs],
            "highway_env": [timed["steps_per_s"] for timed in hwe_runs],
            "stock_highway_v0": [timed["steps_per_s"] for timed in stock_runs],
        },
        "ratio_sumo_over_highway_env": sumo["steps_per_s"] / hwe["steps_per_s"],
        "ratio_sumo_over_highway_v0_simulated_s": sumo["simulated_s_per_s"] / stock["simulated_s_per_s"],
    }
    print(
        f"  SUMO backend           {sumo['steps_per_s']:9.0f} steps/s  ({sumo['simulated_s_per_s']:7.0f} simulated s/s)"
    )
    print(
        f"  highway-env backend    {hwe['steps_per_s']:9.0f} steps/s  ({hwe['simulated_s_per_s']:7.0f} simulated s/s)"
    )
    print(f"  ratio SUMO / highway-env {result['ratio_sumo_over_highway_env']:7.1f}")
    print(
        f"  highway-env's own highway-v0 at its defaults ({stock['lanes']} lanes, {stock['vehicles']} vehicles, "
        f"1 s decisions): {stock['steps_per_s']:.1f} steps/s ({stock['simulated_s_per_s']:.1f} simulated s/s)"
    )
    print(f"  ratio SUMO / highway-v0, simulated s per wall s: {result['ratio_sumo_over_highway_v0_simulated_s']:.0f}x")
    return result


def scaling(road: HighwayConfig, cfg: DictConfig, vehicles: list[int]) -> list[dict[str, Any]]:
    """Both backends at each vehicle count (the road lengthened where the vehicles need it), and
    highway-v0 at its own defaults as one reference point; every point the best of ``repeats`` runs."""
    rows = []
    for n in vehicles:
        sized = replace(road, num_vehicles=n)
        sized = replace(sized, length=max(road.length, float(math.ceil(min_length(sized) / 100) * 100)))
        steps = max(100, cfg.steps * max(road.num_vehicles, 1) // max(n, 1))
        for backend, label in (("sumo", "SUMO backend"), ("highway_env", "highway-env backend")):
            timed = best_of([bench_backend(sized, backend, steps, cfg.seed) for _ in range(cfg.repeats)])
            rows.append({"series": label, "vehicles": n, "steps": steps} | timed)
            print(f"  {label:<20} {n:4d} vehicles  {timed['steps_per_s']:9.0f} steps/s", flush=True)
    stock = best_of([bench_stock_highway_env(stock_steps(cfg), cfg.seed) for _ in range(cfg.repeats)])
    rows.append({"series": "highway-v0 (its defaults, 1 s steps)"} | stock)
    print(f"  highway-v0            {stock['vehicles']:4d} vehicles  {stock['steps_per_s']:9.1f} steps/s")
    return rows
