"""``experiments.bench env=ring``: RingEnv's steps/s against a bare libsumo loop doing the same simulation work.

Both loops run in this process on the same scenario files: 22 vehicles, and for every human
every step SUMO's IDM speed (getFollowSpeed) plus Gaussian noise, commanded with setSpeed. The
bare loop has none of the env's work (observations, reward, info, the AV fail-safe). Both
first run ``warmup_steps`` untimed steps; the AV holds its speed (acceleration 0) throughout.
"""

from __future__ import annotations

import math
import time
from typing import Any

import libsumo
import numpy as np
from omegaconf import DictConfig

from sumo_nets.ring import RingConfig, RingEnv

TARGET_RATIO = 0.5


def bench_env(ring: RingConfig, steps: int, warmup_steps: int, seed: int) -> float:
    env = RingEnv(ring)
    try:
        env.reset(seed=seed)
        action = np.zeros(1, dtype=np.float32)
        for _ in range(warmup_steps):
            env.step(action)
        start = time.perf_counter()
        for _ in range(steps):
            env.step(action)
        return steps / (time.perf_counter() - start)
    finally:
        env.close()


def bench_bare(ring: RingConfig, steps: int, warmup_steps: int, seed: int) -> float:
    """A hand-written libsumo loop: the same vehicles, IDM plus noise, nothing else."""
    probe = RingEnv(ring)  # only to build the very same scenario files and vehicle ids
    files, ids, av = probe.simulation.files(ring.length), list(probe.simulation.ids), "av_0"
    probe.close()
    libsumo.start(["sumo", "-c", str(files.sumocfg), "--no-step-log", "true", "--no-warnings", "true"])
    try:
        libsumo.simulationStep()
        vehicle = libsumo.vehicle
        for vid in ids:
            vehicle.setSpeedMode(vid, 32)
        rng = np.random.default_rng(seed)
        n, dt = len(ids), ring.step_length
        noise_std = ring.noise * math.sqrt(dt)
        leader = [ids[(i + 1) % n] for i in range(n)]
        start_pos = np.arange(n) * (ring.length / n)
        start = 0.0
        for step in range(warmup_steps + steps):
            if step == warmup_steps:
                start = time.perf_counter()
            speed = {vid: vehicle.getSpeed(vid) for vid in ids}
            odometer = np.array([vehicle.getDistance(vid) for vid in ids])
            pos = (start_pos + odometer) % ring.length
            gaps = (np.roll(pos, -1) - pos) % ring.length - ring.human.length
            noise = rng.normal(0.0, noise_std, n)
            for i, vid in enumerate(ids):
                if vid == av:
                    vehicle.setSpeed(vid, speed[vid])
                    continue
                v = vehicle.getFollowSpeed(
                    vid, speed[vid], gaps[i] - ring.human.s0, speed[leader[i]], ring.human.decel, leader[i]
                )
                vehicle.setSpeed(vid, max(0.0, v + noise[i] * dt))
            libsumo.simulationStep()
        return steps / (time.perf_counter() - start)
    finally:
        libsumo.close()


def run(ring: RingConfig, cfg: DictConfig) -> dict[str, Any]:
    print(f"timing {cfg.steps} steps of each loop on the {ring.length:g} m ring with {ring.num_vehicles} vehicles ...")
    env_rate = bench_env(ring, cfg.steps, cfg.warmup_steps, cfg.seed)
    bare_rate = bench_bare(ring, cfg.steps, cfg.warmup_steps, cfg.seed)
    result = {
        "env_steps_per_s": env_rate,
        "bare_libsumo_steps_per_s": bare_rate,
        "ratio": env_rate / bare_rate,
        "target_ratio": TARGET_RATIO,
        "steps": cfg.steps,
    }
    print(f"  RingEnv.step           {env_rate:9.0f} steps/s")
    print(f"  bare libsumo loop      {bare_rate:9.0f} steps/s")
    print(f"  ratio env / bare       {result['ratio']:9.2f}   (target >= {TARGET_RATIO})")
    return result
