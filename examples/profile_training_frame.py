"""Where one training frame's time goes, part by part, for one learner on one task.

    python examples/profile_training_frame.py --algo ppo --env ring
    python examples/profile_training_frame.py --algo dqn --env ring --steps 3000
    python examples/profile_training_frame.py --algo shared_ppo --env ring_multi

It times, in this process, each layer a collector worker goes through per frame: the task's own
env step, TorchRL's wrapper, the episode-statistics transforms, the collector's step-and-reset,
the policy forward, the whole in-process collector, and the learner's update per frame. The
train config is the one ``experiments.train env=ENV algo=ALGO`` composes (tuned files included);
extra ``key=value`` arguments override it. docs/performance.md has the numbers it printed.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import torch
from hydra import compose, initialize_config_module
from torchrl.collectors import Collector

from experiments import configs, schema
from marl import CollectorConfig, make_learner
from marl.collect import WithEpisodeStats


def per_call_us(call: Callable[[], object], count: int) -> float:
    start = time.perf_counter()
    for _ in range(count):
        call()
    return 1e6 * (time.perf_counter() - start) / count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("--env", default="ring")
    parser.add_argument("--steps", type=int, default=2000, help="timed calls per part")
    parser.add_argument("overrides", nargs="*", help="train-config overrides, e.g. env.warmup_s=75")
    args = parser.parse_args()
    schema.register(*configs.schemas())
    with initialize_config_module("experiments.conf", version_base="1.3"):
        cfg = compose("train", overrides=[f"algo={args.algo}", f"env={args.env}", *args.overrides])
    task, env_cfg = configs.env_config(cfg.env)
    algo_cfg = configs.algo_config(cfg.algo, task, env_cfg)
    learner = make_learner(task.env_source(env_cfg), algo_cfg, CollectorConfig(), seed=0)
    policy = learner._collection_policy()
    parts: dict[str, float] = {}

    bare = learner.source.make()
    td = policy(bare.reset())
    if hasattr(bare, "_env") and not learner.source.multi_agent:
        raw = bare._env
        action = raw.action_space.sample()
        parts["task env step (Gymnasium, no info)"] = per_call_us(lambda: raw.step(action), args.steps)
    parts["TorchRL wrapper step"] = per_call_us(lambda: bare.step(td.clone(False)), args.steps)
    bare.close()

    env = WithEpisodeStats(learner.source.make, learner._env_transforms())()
    td = policy(env.reset())
    parts["+ episode-statistics transforms"] = per_call_us(lambda: env.step(td.clone(False)), args.steps)
    parts["step_and_maybe_reset"] = per_call_us(lambda: env.step_and_maybe_reset(td.clone(False)), args.steps)
    with torch.no_grad():
        parts["policy forward (collection policy)"] = per_call_us(lambda: policy(td.clone(False)), args.steps)

    batch_frames = min(learner._frames_per_batch(), args.steps)
    collector = Collector(env, policy, frames_per_batch=batch_frames, total_frames=-1)
    batches = iter(collector)
    batch = next(batches)
    start = time.perf_counter()
    batch = next(batches)
    parts["in-process collector, whole frame"] = 1e6 * (time.perf_counter() - start) / batch.numel()
    start = time.perf_counter()
    learner._learn(batch)
    parts["learner update, per frame"] = 1e6 * (time.perf_counter() - start) / batch.numel()
    collector.shutdown()

    print(f"{args.algo} on env={args.env}, {args.steps} calls per part, torch threads {torch.get_num_threads()}:")
    for name, micros in parts.items():
        print(f"  {name:<40} {micros:8.0f} us")


if __name__ == "__main__":
    main()
