"""What one VDN or QMIX gradient step costs, and how much of it the GRU alone takes.

    python examples/profile_value_decomposition_update.py --algo vdn
    python examples/profile_value_decomposition_update.py --algo qmix --threads 2

It fills the learner's replay buffer from a few in-process collector batches on the benchmark
row's env (3 AVs, discrete speed offsets, a decision every 0.5 s), then times gradient steps
(sample, loss, backward, Adam) and prints cProfile's heaviest calls. Last, a bare ``nn.GRU`` of
the learner's shape (64 in, 64 hidden, sequences of ``seq_len``) forward and backward with a
second, gradient-free forward (the target network) at 1x, 2x and 4x the learner's batch of
agent sequences: the floor of the step. docs/performance.md has the numbers it printed.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import torch
from hydra import compose, initialize_config_module
from torch import nn
from torchrl.collectors import Collector

from experiments import configs, schema
from marl import CollectorConfig, make_learner
from marl.collect import WithEpisodeStats

ROW_ENV = [
    "env=ring_multi",
    "env.action=discrete_speed_offset",
    "env.discrete_levels=5",
    "env.observe_speed_average_s=10",
    "env.action_repeat=5",
    "env.observe_density=true",
    "env.warmup_s=5",
]


def ms_per_call(call: object, count: int) -> float:
    start = time.perf_counter()
    for _ in range(count):
        call()
    return 1e3 * (time.perf_counter() - start) / count


def bare_gru_ms(rows: int, seq_len: int, count: int) -> float:
    encoder, gru, head = nn.Linear(20, 64), nn.GRU(64, 64, batch_first=True), nn.Linear(64, 5)
    x, h = torch.randn(rows, seq_len, 20), torch.zeros(1, rows, 64)

    def step() -> None:
        out, _ = gru(torch.relu(encoder(x)), h)
        with torch.no_grad():
            gru(torch.relu(encoder(x)), h)
        head(out).sum().backward()

    step()
    return ms_per_call(step, count)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", default="vdn", choices=["vdn", "qmix"])
    parser.add_argument("--steps", type=int, default=50, help="timed gradient steps")
    parser.add_argument("--threads", type=int, default=1, help="torch threads in this process")
    parser.add_argument("--batches", type=int, default=6, help="collector batches of 1000 frames in the buffer (>= 2)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    schema.register(*configs.schemas())
    overrides = [f"algo={args.algo}", *ROW_ENV, "algo.value_estimator=td_lambda", "algo.reward_center=true"]
    with initialize_config_module("experiments.conf", version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    task, env_cfg = configs.env_config(cfg.env)
    algo_cfg = configs.algo_config(cfg.algo, task, env_cfg)
    learner = make_learner(task.env_source(env_cfg), algo_cfg, CollectorConfig(), seed=0)
    env = WithEpisodeStats(learner.source.make, learner._env_transforms())()
    collector = Collector(env, learner._collection_policy(), frames_per_batch=1000, total_frames=-1)
    batches = iter(collector)
    for _ in range(max(2, args.batches)):  # a sample needs 4 x batch_size x seq_len frames in the buffer
        learner._learn(next(batches))
    collector.shutdown()
    a = learner.cfg

    def gradient_step() -> None:
        sample = learner.buffer.sample().reshape(a.batch_size, a.seq_len)
        with learner.net.sequence_mode():
            learner._q_step(learner.loss(sample)["loss"])

    gradient_step()
    step_ms = ms_per_call(gradient_step, args.steps)
    print(f"{args.algo}: {step_ms:.1f} ms per gradient step ({a.batch_size} sequences of {a.seq_len} frames, ", end="")
    print(f"{learner.source.n_agents} agents, torch threads {torch.get_num_threads()})")
    print(f"  at one step per {a.train_every} frames: {1e3 * step_ms / a.train_every:.0f} us of update per frame")
    profile = cProfile.Profile()
    profile.enable()
    for _ in range(args.steps):
        gradient_step()
    profile.disable()
    pstats.Stats(profile).sort_stats("tottime").print_stats(8)
    rows = a.batch_size * learner.source.n_agents
    for scale in (1, 2, 4):
        print(f"bare GRU, {scale * rows} sequences: {bare_gru_ms(scale * rows, a.seq_len, args.steps):.1f} ms")


if __name__ == "__main__":
    main()
