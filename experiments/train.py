"""Train a learner on a task.

    python -m experiments.train env=ring algo=ppo seed=0 frames=N hydra.run.dir=DIR
    python -m experiments.train -m algo=dqn,double_dqn,dueling_dqn seed=0,1,2 env=cartpole

Writes DIR/logs/ (CSV and TensorBoard), DIR/curve.png, DIR/checkpoints/{last.pt,best.pt,frames_*.pt}
(best.pt: the best evaluation return so far, on eval_seeds), and DIR/metrics.json: the final
policy's evaluation on final_eval_seeds, on the protocol experiments.evaluate uses.
Ctrl-C saves DIR/checkpoints/last.pt before exiting; resume=PATH continues from a checkpoint.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from controllers.errors import ConfigError
from experiments import configs, plots, tasks
from experiments.cli import output_dir, run
from experiments.learned import load_checkpoint
from experiments.tasks import Task
from marl import LEARNERS, Learner, StopTraining, make_learner
from marl import checkpoint as ckpt
from marl.logs import TrainingLog


def check(cfg: DictConfig) -> None:
    task, env = configs.env_config(cfg.env)
    algo = configs.algo_config(cfg.algo, task, env)
    collector = configs.collector_config(cfg.collector)
    LEARNERS[algo.name].learner.check_collector(algo.name, collector)
    workers = collector.workers
    if getattr(algo, "frames_per_batch", workers) % workers:
        raise ConfigError(
            "algo.frames_per_batch",
            f"must be a multiple of collector.workers={workers} (got {algo.frames_per_batch})",
        )
    configs.protocol_config(cfg.protocol, task, env)
    configs.seeds(cfg.seed, "seed")
    configs.seeds(cfg.eval_seeds, "eval_seeds")
    configs.seeds(cfg.final_eval_seeds, "final_eval_seeds")
    if cfg.frames < 1:
        raise ConfigError("frames", f"must be >= 1 (got {cfg.frames})")
    for key in ("eval_every", "checkpoint_every"):
        if cfg[key] < 1:
            raise ConfigError(key, f"must be >= 1 frame (got {cfg[key]})")
    if cfg.stop_when_solved and not task.solvable:
        solvable = [name for name, t in tasks.load().items() if t.solvable]
        raise ConfigError("stop_when_solved", f"env={task.name} has no test of solved: env={', env='.join(solvable)}")
    if cfg.resume:
        payload = load_checkpoint(cfg.resume, task.identity(env), key="resume", algo=cfg.algo.name)
        for key in ("num_cells", "dueling"):
            trained = payload["algo_config"].get(key)
            if key in payload["algo_config"] and list(np.atleast_1d(trained)) != list(
                np.atleast_1d(getattr(algo, key))
            ):
                raise ConfigError(f"algo.{key}", f"the checkpoint's network has {key}={trained}; resume needs the same")


class Checkpoints:
    """Periodic checkpoints and last.pt, all written atomically."""

    def __init__(self, folder: Path, every: int, algo: Any, identity: dict, config: dict, start: int) -> None:
        self.folder, self.every, self.algo, self.identity, self.config = folder, every, algo, identity, config
        self.next_at = (start // every + 1) * every
        self.run_state: Callable[[], dict] = dict

    def save(self, learner: Learner, name: str = "last.pt") -> Path:
        path = self.folder / name
        ckpt.save(path, learner, self.algo.name, asdict(self.algo), self.identity, self.config, self.run_state())
        return path

    def __call__(self, learner: Learner, stats: dict[str, float]) -> None:
        if learner.frames_done >= self.next_at:
            self.save(learner, f"frames_{learner.frames_done:09d}.pt")
            self.save(learner)
            self.next_at = (learner.frames_done // self.every + 1) * self.every


class EvaluationCurve:
    """Scores the greedy policy every ``every`` frames; logs it, redraws curve.png, keeps best.pt."""

    def __init__(
        self,
        task: Task,
        env_cfg: Any,
        protocol: Any,
        seeds: list[int],
        every: int,
        folder: Path,
        log: TrainingLog,
        checkpoints: Checkpoints,
        start: int,
    ):
        self.task, self.env_cfg, self.protocol, self.seeds, self.every = task, env_cfg, protocol, list(seeds), every
        self.folder, self.log, self.checkpoints = folder, log, checkpoints
        self.points: list[dict[str, float]] = []
        self.next_at = (start // every + 1) * every
        self.best_return = -float("inf")
        checkpoints.run_state = self.state

    def state(self) -> dict:
        return {"curve": self.points, "best_return": self.best_return}

    def restore(self, state: dict) -> None:
        """Continue a resumed run's curve, and keep best.pt for a real improvement only."""
        self.points = list(state.get("curve", []))
        self.best_return = state.get("best_return", -float("inf"))

    def evaluate(self, learner: Learner) -> dict[str, Any]:
        policy = self.task.learner_policy(learner.policy(), self.env_cfg)
        metrics, _ = self.task.score(self.env_cfg, policy, self.seeds, self.protocol)
        point = {"frames": learner.frames_done, **{k: v for k, v in metrics.items() if isinstance(v, float)}}
        self.points.append(point)
        self.log.log(point, learner.frames_done, prefix="eval")
        plots.curve(self.points, self.folder / "curve.png", f"{self.task.name}: evaluation during training")
        (self.folder / "curve.json").write_text(json.dumps(self.points, indent=1) + "\n")
        if point["return"] > self.best_return:
            self.best_return = point["return"]
            self.checkpoints.save(learner, "best.pt")
        return point

    def __call__(self, learner: Learner, stats: dict[str, float]) -> None:
        if learner.frames_done >= self.next_at:
            point = self.evaluate(learner)
            stats["eval_return"] = point["return"]
            self.next_at = (learner.frames_done // self.every + 1) * self.every


class StopWhenSolved:
    """Ends training (``StopTraining``) at the first check where the task counts the greedy policy solved."""

    def __init__(self, task: Task, env_cfg: Any) -> None:
        self.task, self.env_cfg, self.env = task, env_cfg, task.make_env(env_cfg)
        self.solved_at: int | None = None

    def __call__(self, learner: Learner, stats: dict[str, float]) -> None:
        if self.task.solved(self.env, self.task.learner_policy(learner.policy(), self.env_cfg)):
            self.solved_at = learner.frames_done
            raise StopTraining

    def close(self) -> None:
        self.env.close()


class StopOnInterrupt:
    """Ctrl-C asks the run to stop after the batch in hand, wherever the signal lands.

    The default KeyboardInterrupt could strike inside library code (a collector starting its
    workers, say) that swallows it; the flag is checked by this callback, between batches,
    where stopping is safe. A second Ctrl-C interrupts at once.
    """

    def __init__(self) -> None:
        self.requested = False
        signal.signal(signal.SIGINT, self._handle)

    def _handle(self, signum: int, frame: Any) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __call__(self, learner: Learner, stats: dict[str, float]) -> None:
        if self.requested:
            raise KeyboardInterrupt


class Progress:
    def __init__(self, total: int, initial: int, enabled: bool) -> None:
        self.bar = tqdm(total=total, initial=initial, unit="frame", disable=not enabled, dynamic_ncols=True)
        self.start, self.start_frames = time.perf_counter(), initial
        self.recent_return: float | None = None

    def __call__(self, learner: Learner, stats: dict[str, float]) -> None:
        self.bar.update(learner.frames_done - self.bar.n)
        if "episode_return" in stats:
            self.recent_return = stats["episode_return"]
        fps = (learner.frames_done - self.start_frames) / max(1e-9, time.perf_counter() - self.start)
        postfix = {"fps": f"{fps:.0f}"}
        if self.recent_return is not None:
            postfix["return"] = f"{self.recent_return:.1f}"
        if "eval_return" in stats:
            postfix["eval"] = f"{stats['eval_return']:.1f}"
        if "max_change" in stats:  # a model-based solver: how far from convergence
            postfix["sweeps"] = f"{stats['iterations']:.0f}"
            postfix["change"] = f"{stats['max_change']:.3g}"
        self.bar.set_postfix(postfix, refresh=False)

    def close(self) -> None:
        self.bar.close()


def job(cfg: DictConfig) -> float:
    """Train, save, score. Returns the best evaluation return on ``eval_seeds`` (the selection seeds, not
    the reported ``final_eval_seeds``): the objective a Hydra sweeper such as Optuna's maximises."""
    folder = output_dir()
    task, env_cfg = configs.env_config(cfg.env)
    algo_cfg = configs.algo_config(cfg.algo, task, env_cfg)
    protocol = configs.protocol_config(cfg.protocol, task, env_cfg)
    source = task.env_source(env_cfg)
    identity = task.identity(env_cfg)
    learner = make_learner(source, algo_cfg, configs.collector_config(cfg.collector), cfg.seed)
    resumed = load_checkpoint(cfg.resume, identity, key="resume") if cfg.resume else None
    if resumed:
        learner.load_state_dict(resumed["learner"])
        print(f"resuming from {cfg.resume} at {learner.frames_done} frames")
    log = TrainingLog(folder / "logs", f"{task.name}-{algo_cfg.name}")
    resolved = OmegaConf.to_container(cfg, resolve=True)
    checkpoints = Checkpoints(
        folder / "checkpoints", cfg.checkpoint_every, algo_cfg, identity, resolved, learner.frames_done
    )
    curve = EvaluationCurve(
        task, env_cfg, protocol, cfg.eval_seeds, cfg.eval_every, folder, log, checkpoints, learner.frames_done
    )
    if resumed:
        curve.restore(resumed.get("run", {}))
    progress = Progress(cfg.frames, learner.frames_done, cfg.progress)
    episodes = getattr(algo_cfg, "episodes", None)  # the tabular learners' own budget, often the tighter one
    budget = f"{cfg.frames} frames" + (f" or {episodes} episodes" if episodes else "")
    until = ", until solved" if cfg.stop_when_solved else ""
    print(
        f"training {algo_cfg.name} on {task.name} for {budget}{until} "
        f"({cfg.collector.workers} worker{'s' if cfg.collector.workers > 1 else ''}), seed {cfg.seed}"
    )
    stop = StopOnInterrupt()
    callbacks = [log, curve, checkpoints, progress, stop]
    solved = StopWhenSolved(task, env_cfg) if cfg.stop_when_solved else None
    if solved is not None:
        callbacks.append(solved)
    if learner.frames_done == 0:
        curve.evaluate(learner)  # the untrained policy: the curve's baseline
    started = time.perf_counter()
    try:
        learner.train(max(0, cfg.frames - learner.frames_done), callbacks)
    except KeyboardInterrupt:
        progress.close()
        path = checkpoints.save(learner)
        print(f"\ninterrupted at {learner.frames_done} frames; saved {path}; continue with resume={path}")
        sys.exit(130)
    progress.close()
    wall = time.perf_counter() - started
    if solved is not None:
        solved.close()
        print(f"solved at {solved.solved_at} frames" if solved.solved_at else "not solved within the budget")
    if not curve.points or curve.points[-1]["frames"] != learner.frames_done:
        curve.evaluate(learner)
    last = checkpoints.save(learner)
    final_policy = task.learner_policy(learner.policy(), env_cfg)
    metrics, trajectory = task.score(env_cfg, final_policy, list(cfg.final_eval_seeds), protocol)
    metrics = {
        "env": task.name,
        "algo": algo_cfg.name,
        "seed": cfg.seed,
        "frames": learner.frames_done,
        "train_wall_s": round(wall, 1),
        **({"solved_at_frames": solved.solved_at or -1} if solved is not None else {}),
        **learner.summary(),
        "eval_seeds": list(cfg.final_eval_seeds),
        **metrics,
    }
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if trajectory is not None:
        task.plots(trajectory, folder, f"{algo_cfg.name} on {task.name}, seed {cfg.final_eval_seeds[-1]}")
    summary = ", ".join(f"{k}={v:.3f}" for k, v in metrics.items() if isinstance(v, float) and not k.endswith("_std"))
    print(f"done: {learner.frames_done} frames in {wall:.0f} s; {summary}")
    print(f"wrote {last}, {folder}/metrics.json, curve.png, logs/")
    return float(curve.best_return)


def main() -> None:
    run("train", check, job, configs.schemas())


if __name__ == "__main__":
    main()
