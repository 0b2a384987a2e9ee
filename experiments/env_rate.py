"""A training env's own frames/s: stepped with random actions, resets included, in one process,
or in several processes at once (what this machine gives that many workers that only step).

``experiments.bench_train`` sets every learner's rate beside these: the first is the rate a
learner is measured against, the second the most that several workers can reach on this machine.
"""

from __future__ import annotations

import multiprocessing
import queue
import time
from collections.abc import Callable
from typing import Any

from omegaconf import DictConfig, OmegaConf
from pettingzoo import ParallelEnv

from experiments import configs


def env_frames_per_second(
    env_node: DictConfig | Any, seconds: float, seed: int, ready: Callable[[], None] | None = None
) -> float:
    """The training env itself (``env_node``: a train config's ``env``, or its dataclass), stepped
    with random actions, resets included, in this process; ``ready`` is called once the env is
    built, just before the clock starts."""
    task, env_cfg = configs.env_config(env_node)
    env = task.make_env(env_cfg, **task.learner_env_overrides)
    several = isinstance(env, ParallelEnv)
    try:
        if ready is not None:
            ready()
        frames, episode = 0, 0
        start = time.perf_counter()
        env.reset(seed=seed)
        spaces = {a: env.action_space(a) for a in env.possible_agents} if several else {None: env.action_space}
        for k, space in enumerate(spaces.values()):
            space.seed(seed + k)
        while frames == 0 or time.perf_counter() - start < seconds:
            if several:
                _, _, terminated, truncated, _ = env.step({a: s.sample() for a, s in spaces.items()})
                done = any(terminated.values()) or any(truncated.values())
            else:
                _, _, term, trunc, _ = env.step(spaces[None].sample())
                done = term or trunc
            frames += 1
            if done:
                episode += 1
                env.reset(seed=seed + episode)
        return frames / (time.perf_counter() - start)
    finally:
        env.close()


_START_S = 120.0  # for every process to import, build its env and reach the start line


def _timed_in_child(env_cfg: Any, seconds: float, seed: int, barrier: Any, results: Any) -> None:
    results.put(env_frames_per_second(env_cfg, seconds, seed, ready=lambda: barrier.wait(timeout=_START_S)))


def env_frames_per_second_at_once(env_node: DictConfig | Any, processes: int, seconds: float, seed: int) -> list[float]:
    """Each rate of ``processes`` processes stepping their own copy of the env over the same
    seconds (process k with seed + k). They are spawned, so nothing is shared but the moment
    they start at; libsumo runs one simulation per process, so these are separate SUMOs."""
    env_cfg = OmegaConf.to_object(env_node) if isinstance(env_node, DictConfig) else env_node
    context = multiprocessing.get_context("spawn")
    barrier, results = context.Barrier(processes), context.Queue()
    children = [
        context.Process(target=_timed_in_child, args=(env_cfg, seconds, seed + k, barrier, results), daemon=True)
        for k in range(processes)
    ]
    for child in children:
        child.start()
    rates: list[float] = []
    deadline = time.monotonic() + _START_S + seconds + 60
    try:
        while len(rates) < processes:
            try:
                rates.append(results.get(timeout=1.0))
            except queue.Empty:
                failed = [child.exitcode for child in children if child.exitcode not in (None, 0)]
                if failed or time.monotonic() > deadline:
                    raise RuntimeError(f"an env process failed or hung (exit codes {failed})") from None
    finally:
        for child in children:
            child.join(timeout=10)
            if child.is_alive():
                child.kill()
    return rates
