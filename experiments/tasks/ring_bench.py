"""``experiments.bench env=ring``: RingEnv's steps/s against a bare libsumo loop doing the same simulation work.

All loops run on the same scenario files: 22 vehicles, and for every human every step SUMO's IDM
speed (getFollowSpeed) plus Gaussian noise, commanded with setSpeed. The bare loop has none of
the env's work (observations, reward, info, the AV fail-safe). Each first runs ``warmup_steps``
untimed steps; the AV holds its speed (acceleration 0) throughout. Also timed:

- a second RingEnv in the same process, while the first holds libsumo: it runs in a worker
  process (``sumo_nets.hosting``);
- the bare loop over TraCI with a labelled connection, the other way to hold several simulations
  in one process (fewer steps: it is slow);
- ``RingVectorEnv`` with ``vector_rings`` rings in one simulation, in ring-steps/s (its batch's
  steps/s times the rings), what a learner's worker with ``collector.envs_per_worker`` steps.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import libsumo
import numpy as np
from omegaconf import DictConfig

from sumo_nets.ring import RingConfig, RingEnv, RingVectorEnv
from sumo_nets.sumo_home import sumo_binary

TARGET_RATIO = 0.8  # the env within 25 % of a loop that does only the simulation's work
TRACI_STEPS = 500  # TraCI makes a socket round trip per call: a short run tells its rate


def steps_per_second(step: Callable[[], Any], steps: int, warmup_steps: int) -> float:
    """``step()``'s rate over ``steps`` calls, after ``warmup_steps`` untimed ones."""
    for _ in range(warmup_steps):
        step()
    start = time.perf_counter()
    for _ in range(steps):
        step()
    return steps / (time.perf_counter() - start)


def bench_env(ring: RingConfig, steps: int, warmup_steps: int, seed: int, second: bool = False) -> float:
    """RingEnv.step's rate; with ``second``, of a second env while a first one holds this process's libsumo."""
    holder = RingEnv(ring) if second else None
    if holder is not None:
        holder.reset(seed=seed)
    env = RingEnv(ring)
    try:
        env.reset(seed=seed)
        if second and not env.task.remote:
            raise RuntimeError("the second RingEnv did not go to a worker process")
        action = np.zeros(1, dtype=np.float32)
        return steps_per_second(lambda: env.step(action), steps, warmup_steps)
    finally:
        env.close()
        if holder is not None:
            holder.close()


def bench_rings(ring: RingConfig, rings: int, steps: int, warmup_steps: int, seed: int) -> float:
    """RingVectorEnv.step's rate in batch steps/s: ``rings`` rings in one simulation, training's envs (no info)."""
    horizon_s = (warmup_steps + steps + 1) * ring.action_repeat * ring.step_length  # no episode end while timed
    env = RingVectorEnv(rings, replace(ring, step_info=False, horizon_s=horizon_s, length_range=None))
    try:
        env.reset(seed=seed)
        actions = np.zeros((rings, 1), dtype=np.float32)
        return steps_per_second(lambda: env.step(actions), steps, warmup_steps)
    finally:
        env.close()


def bench_bare(ring: RingConfig, steps: int, warmup_steps: int, seed: int, traci_label: str | None = None) -> float:
    """A hand-written loop: the same vehicles, IDM plus noise, nothing else; on libsumo, or over a
    TraCI connection labelled ``traci_label``."""
    probe = RingEnv(ring)  # only to build the very same scenario files and vehicle ids
    files, ids, av = probe.simulation.files(ring.length), list(probe.simulation.ids), "av_0"
    probe.close()
    args = ["-c", str(files.sumocfg), "--no-step-log", "true", "--no-warnings", "true"]
    if traci_label is None:
        libsumo.start(["sumo", *args])
        sim: Any = libsumo
    else:
        import traci

        traci.start([str(sumo_binary("sumo")), *args], label=traci_label)
        sim = traci.getConnection(traci_label)
    try:
        sim.simulationStep()
        vehicle = sim.vehicle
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
            sim.simulationStep()
        return steps / (time.perf_counter() - start)
    finally:
        sim.close()


def run(ring: RingConfig, cfg: DictConfig) -> dict[str, Any]:
    print(
        f"timing {cfg.steps} steps of each loop on the {ring.length:g} m ring with {ring.num_vehicles} vehicles, "
        f"best of {cfg.repeats} alternating runs ..."
    )
    # Alternating runs, each loop's best: on a shared machine one run's rate can swing by a fifth.
    runs: dict[str, list[float]] = {"env": [], "no_info": [], "bare": []}
    for _ in range(cfg.repeats):
        runs["env"].append(bench_env(ring, cfg.steps, cfg.warmup_steps, cfg.seed))
        runs["no_info"].append(bench_env(replace(ring, step_info=False), cfg.steps, cfg.warmup_steps, cfg.seed))
        runs["bare"].append(bench_bare(ring, cfg.steps, cfg.warmup_steps, cfg.seed))
    env_rate, no_info_rate, bare_rate = (max(runs[k]) for k in ("env", "no_info", "bare"))
    second_rate = bench_env(ring, cfg.steps, cfg.warmup_steps, cfg.seed, second=True)
    rings = cfg.vector_rings
    batch_steps = max(1, cfg.steps // rings)
    rings_rate = rings * bench_rings(ring, rings, batch_steps, min(cfg.warmup_steps, batch_steps), cfg.seed)
    traci_steps = max(1, min(cfg.steps, TRACI_STEPS))
    traci_rate = bench_bare(ring, traci_steps, min(cfg.warmup_steps, TRACI_STEPS), cfg.seed, traci_label="bench")
    result = {
        "env_steps_per_s": env_rate,
        "env_no_info_steps_per_s": no_info_rate,
        "second_env_steps_per_s": second_rate,
        "vector_rings": rings,
        "vector_ring_steps_per_s": rings_rate,
        "bare_libsumo_steps_per_s": bare_rate,
        "bare_traci_steps_per_s": traci_rate,
        "ratio": env_rate / bare_rate,
        "target_ratio": TARGET_RATIO,
        "steps": cfg.steps,
        "runs": runs,
        "traci_steps": traci_steps,
    }
    print(f"  RingEnv.step, the first simulation   {env_rate:9.0f} steps/s  (libsumo, this process)")
    print(f"  RingEnv.step, no info (training)     {no_info_rate:9.0f} steps/s")
    print(f"  RingEnv.step, a second one           {second_rate:9.0f} steps/s  (libsumo in a worker process)")
    print(f"  RingVectorEnv.step, {rings:2d} rings          {rings_rate:9.0f} ring-steps/s  (one simulation, no info)")
    print(f"  bare libsumo loop                    {bare_rate:9.0f} steps/s")
    print(f"  bare loop over TraCI ({traci_steps} steps)    {traci_rate:9.0f} steps/s  (a labelled connection)")
    print(f"  ratio first env / bare libsumo       {result['ratio']:9.2f}   (target >= {TARGET_RATIO})")
    return result


def scaling(ring: RingConfig, cfg: DictConfig, vehicles: list[int]) -> list[dict[str, Any]]:
    """RingEnv (with and without step info) and the bare loop at each vehicle count, the ring
    lengthened in proportion so that the density stays the configured one; and, where the count
    is a multiple of the configured one, as many rings of the configured size in one simulation
    (RingVectorEnv; its steps/s are whole-simulation steps, all rings at once)."""
    rows = []
    for n in vehicles:
        sized = replace(ring, num_vehicles=n, length=ring.length * n / ring.num_vehicles, length_range=None)
        steps = max(200, cfg.steps * ring.num_vehicles // n)
        warmup = min(cfg.warmup_steps, steps)
        timed = {
            "RingEnv.step": bench_env(sized, steps, warmup, cfg.seed),
            "RingEnv.step, no info (training)": bench_env(replace(sized, step_info=False), steps, warmup, cfg.seed),
            "bare libsumo loop": bench_bare(sized, steps, warmup, cfg.seed),
        }
        if n % ring.num_vehicles == 0:
            rings = n // ring.num_vehicles
            timed[f"RingVectorEnv, rings of {ring.num_vehicles}"] = bench_rings(ring, rings, steps, warmup, cfg.seed)
        for label, rate in timed.items():
            rows.append(
                {
                    "series": label,
                    "vehicles": n,
                    "length_m": sized.length,
                    "steps": steps,
                    "steps_per_s": rate,
                    "simulated_s_per_s": rate * ring.step_length,
                }
            )
            print(f"  {label:<40} {n:4d} vehicles  {rate:9.0f} steps/s", flush=True)
    return rows
