"""Throughput of env=highway on SUMO against the highway-env backend, on the same scenario.

Both run the same episodes (same seeds, so the same traffic) under the rule-based driver,
with resets between episodes counted in the time. For reference, it also times highway-env's
own ``highway-v0`` at its defaults (4 lanes, 50 vehicles, 15 Hz simulation, one decision per
simulated second, random actions), the figure people usually quote for highway-env.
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


def run(road: HighwayConfig, cfg: DictConfig) -> dict[str, Any]:
    print(
        f"timing {cfg.steps} steps of env=highway ({road.traffic} traffic, {road.num_vehicles} vehicles, "
        f"{road.step_length:g} s steps) on each backend, rule-based driver ..."
    )
    sumo = bench_backend(road, "sumo", cfg.steps, cfg.seed)
    hwe = bench_backend(road, "highway_env", cfg.steps, cfg.seed)
    stock_steps = max(10, cfg.steps // 200)
    stock = bench_stock_highway_env(stock_steps, cfg.seed)
    result = {"sumo": sumo, "highway_env": hwe, "ratio_sumo_over_highway_env": sumo["steps_per_s"] / hwe["steps_per_s"]}
    result["stock_highway_v0"] = stock
    print(
        f"  SUMO backend           {sumo['steps_per_s']:9.0f} steps/s  ({sumo['simulated_s_per_s']:7.0f} simulated s/s)"
    )
    print(
        f"  highway-env backend    {hwe['steps_per_s']:9.0f} steps/s  ({hwe['simulated_s_per_s']:7.0f} simulated s/s)"
    )
    print(f"  ratio SUMO / highway-env {result['ratio_sumo_over_highway_env']:7.1f}")
    print(
        f"  for reference, highway-env's own highway-v0 at its defaults ({stock['lanes']} lanes, "
        f"{stock['vehicles']} vehicles, 1 s decisions, {stock_steps} steps): {stock['steps_per_s']:.1f} steps/s"
    )
    return result


def scaling(road: HighwayConfig, cfg: DictConfig, vehicles: list[int]) -> list[dict[str, Any]]:
    """Both backends at each vehicle count (the road lengthened where the vehicles need it), and
    highway-v0 at its own defaults as one reference point."""
    rows = []
    for n in vehicles:
        sized = replace(road, num_vehicles=n)
        sized = replace(sized, length=max(road.length, float(math.ceil(min_length(sized) / 100) * 100)))
        steps = max(100, cfg.steps * max(road.num_vehicles, 1) // max(n, 1))
        for backend, label in (("sumo", "SUMO backend"), ("highway_env", "highway-env backend")):
            timed = bench_backend(sized, backend, steps, cfg.seed)
            rows.append({"series": label, "vehicles": n, "steps": steps} | timed)
            print(f"  {label:<20} {n:4d} vehicles  {timed['steps_per_s']:9.0f} steps/s", flush=True)
    stock = bench_stock_highway_env(max(10, cfg.steps // 200), cfg.seed)
    rows.append({"series": "highway-v0 (its defaults, 1 s steps)"} | stock)
    print(f"  highway-v0            {stock['vehicles']:4d} vehicles  {stock['steps_per_s']:9.1f} steps/s")
    return rows
