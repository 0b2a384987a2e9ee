"""Throughput of the traffic envs.

    python -m experiments.bench env=ring       # RingEnv against a bare libsumo loop
    python -m experiments.bench env=highway    # SUMO against the highway-env backend (experiments/bench_highway.py)
    python -m experiments.bench env=warehouse  # tabular Q-learning: wall time to the shortest path from every cell
    python -m experiments.bench env=line_follower  # env steps/s at the camera resolution (bench_robots.py)
    python -m experiments.bench env=rendezvous     # fuzzy Q-iteration: wall time per iteration
    python -m experiments.bench env=consensus      # the two-robot consensus env's steps/s
    python -m experiments.bench env=ring record=true  # what an MCAP recording costs (bench_recording.py)

For the ring:
Both loops run in this process on the same scenario files: 22 vehicles, and for every human
every step SUMO's IDM speed (getFollowSpeed) plus Gaussian noise, commanded with setSpeed. The
bare loop has none of the env's work (observations, reward, info, the AV fail-safe). Both
first run ``warmup_steps`` untimed steps; the AV holds its speed (acceleration 0) throughout.
"""

from __future__ import annotations

import json
import math
import time

import libsumo
import numpy as np
from omegaconf import DictConfig

from experiments import bench_highway, bench_recording, bench_robots, build
from experiments.cli import output_dir, run
from sumo_nets.errors import ConfigError
from sumo_nets.highway import HighwayConfig
from sumo_nets.ring import RingConfig, RingEnv

BENCHED = ("ring", "highway", "warehouse", "line_follower", "rendezvous", "consensus")


def check(cfg: DictConfig) -> None:
    env = build.env_config(cfg.env)
    if env.name not in BENCHED:
        raise ConfigError("env", f"the benchmark runs env={', env='.join(BENCHED)} (got {env.name})")
    if cfg.steps < 1 or cfg.warmup_steps < 0:
        raise ConfigError("steps", f"steps must be >= 1 and warmup_steps >= 0 (got {cfg.steps}, {cfg.warmup_steps})")
    if cfg.record and env.name != "ring":
        raise ConfigError("record", f"the recording benchmark runs env=ring (got {env.name})")
    if cfg.repeats < 1:
        raise ConfigError("repeats", f"must be >= 1 (got {cfg.repeats})")
    build.protocol_config(cfg.protocol, env)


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


def highway_job(cfg: DictConfig) -> None:
    env_cfg = build.env_config(cfg.env)
    road = HighwayConfig(**{k: v for k, v in vars(env_cfg).items() if k not in ("name", "backend")})
    print(
        f"timing {cfg.steps} steps of env=highway ({road.traffic} traffic, {road.num_vehicles} vehicles, "
        f"{road.step_length:g} s steps) on each backend, rule-based driver ..."
    )
    sumo = bench_highway.bench_backend(road, "sumo", cfg.steps, cfg.seed)
    hwe = bench_highway.bench_backend(road, "highway_env", cfg.steps, cfg.seed)
    stock_steps = max(10, cfg.steps // 200)
    stock = bench_highway.bench_stock_highway_env(stock_steps, cfg.seed)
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
    (output_dir() / "bench.json").write_text(json.dumps(result, indent=2) + "\n")


def robots_job(cfg: DictConfig) -> None:
    env_cfg = build.env_config(cfg.env)
    if build.is_warehouse(env_cfg):
        print("timing tabular Q-learning on the warehouse (seed 001's settings, 10,000 episodes) ...")
        result = bench_robots.bench_warehouse(env_cfg, cfg.seed)
        print(
            f"  100% optimal paths after {result['episodes_to_full']} episodes: {result['wall_s_to_full']:.3f} s "
            f"(target <= 1 s; the seed: about 2 s on Colab)"
        )
        print(f"  all {result['episodes']} episodes ({result['frames']} steps): {result['wall_s']:.2f} s")
    elif env_cfg.name == "rendezvous":
        print("timing fuzzy Q-iteration on the rendezvous (triangular cores, gamma 0.96, xi 0.05) ...")
        result = bench_robots.bench_rendezvous(env_cfg)
        print(
            f"  {result['iterations']} iterations over {result['cores']} cores x {result['actions']} actions: "
            f"{result['ms_per_iteration']:.1f} ms per iteration, {result['training_s']:.2f} s with the model sampling"
        )
    elif env_cfg.name == "consensus":
        print(f"timing {cfg.steps} steps of env=consensus (random actions) ...")
        result = bench_robots.bench_consensus(env_cfg, cfg.steps, cfg.seed)
        print(f"  ConsensusEnv   {result['steps_per_s']:9.0f} steps/s  ({result['robots']} robots)")
    else:
        print(f"timing {cfg.steps} steps of env=line_follower ({env_cfg.track}, PID) ...")
        result = bench_robots.bench_line_follower(env_cfg, cfg.steps, cfg.seed)
        print(f"  LineFollowerEnv   {result['steps_per_s']:9.0f} steps/s  (camera {result['camera']} px)")
    (output_dir() / "bench.json").write_text(json.dumps(result, indent=2) + "\n")


def recording_job(cfg: DictConfig) -> None:
    env_cfg = build.env_config(cfg.env)
    protocol = build.protocol_config(cfg.protocol, env_cfg)
    total = protocol.override_s + protocol.control_s
    print(f"timing a {total:g} s ring evaluation (follower_stopper) with and without recording, {cfg.repeats}x each")
    result = bench_recording.bench_recording(env_cfg, protocol, cfg.seed, output_dir(), cfg.repeats)
    bench_recording.report(result)
    (output_dir() / "bench.json").write_text(json.dumps(result, indent=2) + "\n")


def job(cfg: DictConfig) -> None:
    if cfg.record:
        recording_job(cfg)
        return
    if cfg.env.name == "highway":
        highway_job(cfg)
        return
    if cfg.env.name in ("warehouse", "line_follower", "rendezvous", "consensus"):
        robots_job(cfg)
        return
    env_cfg = build.env_config(cfg.env)
    ring = RingConfig(**{k: v for k, v in vars(env_cfg).items() if k != "name"})
    print(f"timing {cfg.steps} steps of each loop on the {ring.length:g} m ring with {ring.num_vehicles} vehicles ...")
    env_rate = bench_env(ring, cfg.steps, cfg.warmup_steps, cfg.seed)
    bare_rate = bench_bare(ring, cfg.steps, cfg.warmup_steps, cfg.seed)
    result = {
        "env_steps_per_s": env_rate,
        "bare_libsumo_steps_per_s": bare_rate,
        "ratio": env_rate / bare_rate,
        "target_ratio": 0.5,
        "steps": cfg.steps,
    }
    print(f"  RingEnv.step           {env_rate:9.0f} steps/s")
    print(f"  bare libsumo loop      {bare_rate:9.0f} steps/s")
    print(f"  ratio env / bare       {result['ratio']:9.2f}   (target >= 0.5)")
    (output_dir() / "bench.json").write_text(json.dumps(result, indent=2) + "\n")


def main() -> None:
    run("bench", check, job)


if __name__ == "__main__":
    main()
