"""Vector envs over the ring: several rings stepped as a batch.

    .venv/bin/python examples/gymnasium_vector_ring.py --envs 4 --mode rings --steps 200

``rings`` is tmarl's ``RingVectorEnv``: every ring in this process's one SUMO simulation, one
``simulationStep`` for all of them (the fastest; the rings reset together). The other two are
Gymnasium's vector envs over ``tmarl/Ring-v0``: ``sync`` keeps every env in this process, the
first ring on libsumo here and the others in worker processes (``sumo_nets.hosting``);
``async`` gives each env a process of its own, as Gymnasium's ``AsyncVectorEnv`` always does.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import sumo_nets  # noqa: F401  (registers tmarl/Ring-v0)
from sumo_nets.ring import RingVectorEnv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--mode", choices=("rings", "sync", "async"), default="rings")
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    if args.mode == "rings":
        envs = RingVectorEnv(args.envs, warmup_s=10.0)
    else:
        envs = gym.make_vec("tmarl/Ring-v0", num_envs=args.envs, vectorization_mode=args.mode, warmup_s=10.0)
    obs, info = envs.reset(seed=0)
    envs.action_space.seed(0)
    start, total = time.perf_counter(), np.zeros(args.envs)
    for _ in range(args.steps):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
        total += reward
    rate = args.steps * args.envs / (time.perf_counter() - start)
    print(f"{args.envs} rings ({args.mode}): {args.steps} steps each, {rate:.0f} env steps/s")
    print(f"returns {np.round(total, 1)}")
    envs.close()


if __name__ == "__main__":
    main()
