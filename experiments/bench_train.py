"""Training throughput: frames/s of whole training (collection and updates) per algo and worker count,
each beside the env's own rate, measured in the same run, and SB3's PPO on the same env.

    python -m experiments.bench_train                      # every algo: 1 worker, 2 workers, 1 worker x 8 envs
                                                           # (and DQN with that worker overlapped)
    python -m experiments.bench_train algos=[shared_ppo,independent_ppo,vdn,qmix]  # several-agent algos
    python -m experiments.bench_train algos=[ppo] workers=[1,2] seconds=30 sb3=false
    python -m experiments.bench_train algos=[ppo,dqn] 'envs_per_worker=[4,8,16]'   # batched envs per worker
    python -m experiments.bench_train algos=[dqn] "overrides=['algo.train_every=1']"  # train-config overrides

Each cell trains a fresh learner with its algo's defaults (conf/algo + conf/tuned/<env>_<algo>.yaml,
then ``algo_overrides`` and ``overrides``) and times ``seconds`` of it, from the end of the first
batch after the random warm-up frames (the first batch pays for starting the workers) and after
the first update (VDN and QMIX wait for a replay of several batches). Each cell also gives the
share of its time spent in the update, and the table the most that share lets the most workers
give (Amdahl: they split only the collection).

The env's own rate is the same env and config stepped with random actions in one process, resets
(and their warm-up) included: what one env gives in one process. With several workers it is the
mean of that many processes stepping it at once where that reads higher: the one process met a
slow moment of the machine.

The ``envs_per_worker`` cells, for the algos in ``batched_algos``, use one worker that steps that
many envs as one batch (``collector.envs_per_worker``: on the ring, all of them in the worker's
one simulation, so such a cell can pass the one env's rate); their ``frames_per_batch`` is raised
to ``min_frames_per_env`` per env and rounded up to a multiple of the envs, which leaves the
updates per frame as they are (DQN's 200-frame batch would give 8 envs 25 steps each). The
overlapped cells, for the off-policy ``overlapped_algos``, are those again with
``collector.overlap=true``: the worker collects the next batch while the learner updates. SB3's
PPO runs beside PPO's one-worker cells, on the same envs (the task's vector env for a batch).
Several-agent algos run on ``multi_agent_env`` (by default the ring with 3 AVs); a frame is one
env step of all agents.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from typing import Any

from hydra import compose
from omegaconf import DictConfig, OmegaConf

from controllers.errors import ConfigError
from experiments import configs
from experiments.cli import output_dir, run
from experiments.env_rate import env_frames_per_second, env_frames_per_second_at_once
from marl import LEARNERS, CollectorConfig, caps, make_learner
from marl.learner import StopTraining


def check(cfg: DictConfig) -> None:
    configs.env_config(cfg.env)
    configs.seeds(cfg.seed, "seed")
    if not cfg.workers or min(cfg.workers) < 1:
        raise ConfigError("workers", f"must be a list of worker counts >= 1 (got {list(cfg.workers)})")
    if cfg.min_frames_per_env < 1:
        raise ConfigError("min_frames_per_env", f"must be >= 1 (got {cfg.min_frames_per_env})")
    if cfg.envs_per_worker and min(cfg.envs_per_worker) < 2:
        raise ConfigError("envs_per_worker", f"must be a list of env counts >= 2 (got {list(cfg.envs_per_worker)})")
    for key in ("seconds", "env_seconds"):
        if not 0 < cfg[key] < math.inf:
            raise ConfigError(key, f"must be a number of seconds > 0 (got {cfg[key]})")
    unknown = [
        a for a in [*cfg.algos, *cfg.algo_overrides, *cfg.batched_algos, *cfg.overlapped_algos] if a not in LEARNERS
    ]
    if unknown:
        raise ConfigError("algos", f"unknown {unknown}; choose from {', '.join(LEARNERS)}")
    not_off_policy = [a for a in cfg.overlapped_algos if not LEARNERS[a].learner.off_policy]
    if not_off_policy:
        off = [name for name, spec in LEARNERS.items() if spec.learner.off_policy]
        raise ConfigError("overlapped_algos", f"{not_off_policy} are not off-policy; choose from {', '.join(off)}")


def train_config(cfg: DictConfig, algo: str) -> DictConfig:
    """The config `experiments.train env=ENV algo=ALGO OVERRIDES` would use; several-agent algos on multi_agent_env."""
    env = cfg.multi_agent_env if caps.SEVERAL_AGENTS in LEARNERS[algo].needs else cfg.env.name
    own = list(cfg.algo_overrides.get(algo, []))
    return compose("train", overrides=[f"algo={algo}", f"env={env}", *own, *cfg.overrides])


@dataclass(frozen=True)
class CellTiming:
    frames_per_s: float
    update_share: float  # of the timed wall time, the part spent in the learner's update (its _learn)

    def bound_with(self, workers: int, timed_workers: int = 1) -> float:
        """The most ``workers`` workers can give over this cell of ``timed_workers`` (Amdahl): the
        collection split among more workers, the update, which the workers wait for, as it is."""
        return 1.0 / (self.update_share + (1.0 - self.update_share) * timed_workers / workers)


def frames_per_second(
    cfg: DictConfig,
    workers: int,
    envs: int,
    seconds: float,
    seed: int,
    min_frames_per_env: int = 1,
    overlap: bool = False,
) -> CellTiming:
    task, env_cfg = configs.env_config(cfg.env)
    algo_cfg = configs.algo_config(cfg.algo, task, env_cfg)
    count = workers * envs
    frames = max(algo_cfg.frames_per_batch, min_frames_per_env * envs)
    algo_cfg.frames_per_batch = -(-frames // count) * count
    collector = CollectorConfig(workers=workers, envs_per_worker=envs, overlap=overlap)
    learner = make_learner(task.env_source(env_cfg), algo_cfg, collector, seed)
    start_after = learner._init_random_frames() + learner._frames_per_batch()
    marks: list[tuple[float, int, float]] = []
    learning = [0.0]  # seconds spent in the update so far
    learn = learner._learn

    def timed_learn(batch: Any) -> dict[str, float]:
        begun = time.perf_counter()
        try:
            return learn(batch)
        finally:
            learning[0] += time.perf_counter() - begun

    learner._learn = timed_learn  # type: ignore[method-assign]  # this learner only, to split its time

    def clock(lr: Any, _: dict) -> None:
        # From a batch after the first update on: VDN and QMIX, say, wait for a replay of several
        # batches of sequences, and a window before that would time collection alone.
        if lr.frames_done < start_after or lr.updates_done == 0:
            return
        marks.append((time.perf_counter(), lr.frames_done, learning[0]))
        if len(marks) >= 2 and marks[-1][0] - marks[0][0] >= seconds:
            raise StopTraining

    learner.train(10**12, [clock])
    (t0, f0, l0), (t1, f1, l1) = marks[0], marks[-1]
    return CellTiming((f1 - f0) / (t1 - t0), (l1 - l0) / (t1 - t0))


def sb3_ppo_frames_per_second(
    cfg: DictConfig, seconds: float, seed: int, envs: int = 1
) -> tuple[float, dict[str, Any]] | None:
    """Stable-Baselines3's PPO on the same env, in one process, with tmarl's PPO batch, epochs,
    minibatch and network; ``envs`` > 1: on the task's own vector env of that many envs (None
    where it has none, or without the [sb3] extra)."""
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.callbacks import BaseCallback
        from stable_baselines3.common.logger import Logger

        from experiments.sb3_vector import SB3VectorEnv
    except ImportError:
        return None
    task, env_cfg = configs.env_config(cfg.env)
    algo = cfg.algo
    settings = {
        "envs": envs,
        "n_steps": -(-int(algo.frames_per_batch) // envs),  # per env: the same batch
        "batch_size": int(algo.minibatch_size),
        "n_epochs": int(algo.epochs),
        "net_arch": list(algo.num_cells),
    }
    if envs == 1:
        env = task.make_env(env_cfg, **task.learner_env_overrides)
    else:
        vector = task.make_vector_env(env_cfg, envs, **task.learner_env_overrides)
        if vector is None:
            return None
        env = SB3VectorEnv(vector)
    marks: list[tuple[float, int]] = []

    class Clock(BaseCallback):
        def _on_rollout_start(self) -> None:
            marks.append((time.perf_counter(), self.num_timesteps))

        def _on_step(self) -> bool:
            return not (len(marks) >= 3 and time.perf_counter() - marks[1][0] >= seconds)

    try:
        model = PPO(
            "MlpPolicy",
            env,
            n_steps=settings["n_steps"],
            batch_size=settings["batch_size"],
            n_epochs=settings["n_epochs"],
            policy_kwargs={"net_arch": settings["net_arch"]},
            device="cpu",
            seed=seed,
            verbose=0,
        )
        model.set_logger(Logger(folder=None, output_formats=[]))  # SB3's default makes a folder in /tmp per run
        model.learn(total_timesteps=10**12, callback=Clock())
    finally:
        env.close()
    (t0, f0), (t1, f1) = marks[1], marks[-1]  # from the end of the first rollout and update
    return (f1 - f0) / (t1 - t0), settings


def env_rate_taken(alone: float, at_once: list[float]) -> float:
    """The env's own rate every learner is set beside: the one process's, or the mean of the
    processes stepping at the same time where that is higher. Each of those has no more than a
    core of its own, so a higher mean says the one process was timed in a slow moment of this
    machine; taking the higher keeps the "÷ env" ratios from reading high on it."""
    return max(alone, sum(at_once) / len(at_once))


def env_key(cfg: DictConfig) -> str:
    return json.dumps(OmegaConf.to_container(cfg.env, resolve=True), sort_keys=True)


def job(cfg: DictConfig) -> None:
    started = time.perf_counter()
    train_cfgs = {algo: train_config(cfg, algo) for algo in cfg.algos}  # inside Hydra: compose needs no init
    # The envs' own rates first, on a quiet machine: a cell's worker processes may take a moment to exit.
    # With several workers, also the env alone in that many processes at once: the machine's own
    # ceiling for "N workers ÷ 1 worker", whatever the learner does.
    env_rates: dict[str, float] = {}
    alone_rates: dict[str, float] = {}  # the one process's reading, where env_rates takes the processes' mean
    at_once: dict[str, list[float]] = {}
    processes = cfg.workers[-1]
    for algo, train_cfg in train_cfgs.items():
        key = env_key(train_cfg)
        if key not in env_rates:
            env_rates[key] = env_frames_per_second(train_cfg.env, cfg.env_seconds, cfg.seed)
            print(f"  env={train_cfg.env.name} ({algo}'s config) itself: {env_rates[key]:8.0f} frames/s", flush=True)
            if processes > 1:
                at_once[key] = env_frames_per_second_at_once(train_cfg.env, processes, cfg.env_seconds, cfg.seed)
                alone = alone_rates[key] = env_rates[key]
                env_rates[key] = env_rate_taken(alone, at_once[key])
                print(
                    f"  the same env in {processes} processes at once: "
                    f"{' + '.join(f'{rate:.0f}' for rate in at_once[key])} = {sum(at_once[key]):.0f} frames/s; "
                    f"the env's rate taken: {env_rates[key]:.0f} frames/s"
                    + (" (their mean: the one process read lower)" if env_rates[key] > alone else ""),
                    flush=True,
                )
    rows: dict[str, dict[str, Any]] = {}
    for algo, train_cfg in train_cfgs.items():
        key = env_key(train_cfg)
        row: dict[str, Any] = {
            "env": train_cfg.env.name,
            "env_frames_per_s": env_rates[key],
            "cells": {},
            "update_share": {},
        }
        if key in at_once:
            row["env_frames_per_s_at_once"] = at_once[key]
            row["env_frames_per_s_one_process"] = alone_rates[key]
        for workers, envs, overlap in layouts(cfg, algo):
            cell_start = time.perf_counter()
            timing = frames_per_second(train_cfg, workers, envs, cfg.seconds, cfg.seed, cfg.min_frames_per_env, overlap)
            name, fps = cell_name(workers, envs, overlap), timing.frames_per_s
            row["cells"][name], row["update_share"][name] = fps, timing.update_share
            ratio, took = fps / env_rates[key], time.perf_counter() - cell_start
            print(
                f"  {algo:<16} {name:<32} {fps:8.0f} frames/s  ({ratio:.2f}x the env; "
                f"{timing.update_share:.0%} of it updating; {took:.0f} s)",
                flush=True,
            )
        rows[algo] = row
    sb3: dict[str, tuple[float, dict[str, Any]]] = {}
    if cfg.sb3 and "ppo" in train_cfgs:
        for workers, envs, _ in layouts(cfg, "ppo"):
            if workers != 1:
                continue
            timed = sb3_ppo_frames_per_second(train_cfgs["ppo"], cfg.seconds, cfg.seed, envs)
            if timed is None and envs == 1:
                print("  SB3 not installed (pip install -e '.[sb3]'): no SB3 row")
                break
            if timed is not None:
                sb3[cell_name(1, envs)] = timed
                print(f"  SB3 PPO, {envs:>2} env(s), one process {timed[0]:8.0f} frames/s  {timed[1]}", flush=True)
    print_table(cfg, rows, sb3)
    result = {
        "rows": rows,
        "sb3_ppo": {name: {"frames_per_s": fps, **settings} for name, (fps, settings) in sb3.items()},
    }
    result["wall_s"] = time.perf_counter() - started
    (output_dir() / "bench_train.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"wall time {result['wall_s']:.0f} s; wrote {output_dir() / 'bench_train.json'}")


def layouts(cfg: DictConfig, algo: str | None = None) -> list[tuple[int, int, bool]]:
    """(workers, envs per worker, overlapped) of each cell: every worker count with one env, then (for
    ``batched_algos``; all of them for ``algo=None``) one worker with each batch, then (for
    ``overlapped_algos``) those batches again with collection during the update."""
    batched = algo is None or algo in cfg.batched_algos
    overlapped = bool(cfg.overlapped_algos) if algo is None else algo in cfg.overlapped_algos
    return (
        [(w, 1, False) for w in cfg.workers]
        + [(1, k, False) for k in cfg.envs_per_worker if batched]
        + [(1, k, True) for k in cfg.envs_per_worker if overlapped]
    )


def cell_name(workers: int, envs: int, overlap: bool = False) -> str:
    name = f"{workers} worker{'s' if workers > 1 else ''}"
    name = name if envs == 1 else f"{name} x {envs} envs"
    return f"{name}, overlapped" if overlap else name


def print_table(cfg: DictConfig, rows: dict[str, dict[str, Any]], sb3: dict[str, tuple[float, dict]]) -> None:
    names = [cell_name(w, k, o) for w, k, o in layouts(cfg)]
    first, last = cell_name(cfg.workers[0], 1), cell_name(cfg.workers[-1], 1)
    fastest = "best ÷ env"
    most = cfg.workers[-1]
    # the machine's ceiling for N workers (the env alone in N processes), and the learner's own (its update)
    ceiling = f" env in {most} processes ÷ env | most by {first}'s update share |" if most > 1 else ""
    print(
        f"\n| algo | env | env frames/s | {' | '.join(names)} | {first} ÷ env | {fastest} | {last} ÷ {first} |{ceiling}"
    )
    print("|---|---|---|" + "---|" * (len(names) + 3 + 2 * bool(ceiling)))
    for algo, row in rows.items():
        cells, env_rate = row["cells"], row["env_frames_per_s"]
        values = " | ".join(f"{cells[name]:.0f}" if name in cells else "" for name in names)
        ratios = (
            f"{cells[first] / env_rate:.2f} | {max(cells.values()) / env_rate:.2f} | {cells[last] / cells[first]:.2f}x"
        )
        if ceiling:
            share = row.get("update_share", {}).get(first)
            timing = None if share is None else CellTiming(cells[first], share)
            bound = "" if timing is None else f"{timing.bound_with(most, cfg.workers[0]):.2f}x"
            ratios += f" | {sum(row['env_frames_per_s_at_once']) / env_rate:.2f}x | {bound}"
        print(f"| {algo} | {row['env']} | {env_rate:.0f} | {values} | {ratios} |")
    if sb3 and "ppo" in rows:
        cells = rows["ppo"]["cells"]
        same = [name for name in sb3 if name in cells]
        print(
            "\nSB3 PPO, env and learner in one process: "
            + ", ".join(f"{settings['envs']} env(s) {fps:.0f}" for fps, settings in sb3.values())
            + " frames/s. tmarl PPO / SB3 on the same envs (tmarl: the learner's process and one env worker): "
            + ", ".join(f"{name} {cells[name] / sb3[name][0]:.2f}" for name in same)
        )


def main() -> None:
    run("bench_train", check, job, configs.schemas())


if __name__ == "__main__":
    main()
