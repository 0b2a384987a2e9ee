"""Seed 002's tables 1-3 regenerated: Q-table sizes, tracks and baselines of the camera line follower.

    python -m experiments.table env=line_follower [line_follower.train_episodes=30 line_follower.seeds=[0]]

Table 1 trains tabular Q-learning (``marl.q_table``) on the circle once per training seed for
every Q-table size of the seed (states x actions, with that row's epsilon, alpha and gamma;
the arrows are linear decays over all ``train_episodes``, from init_q 0, so with epsilon 0 only
random tie-breaking explores). "Episodes to converge" is the first (1-based) training episode
that starts ``converge_run`` lap completions in a row. Each greedy policy is then scored on
``eval_episodes`` perturbed start poses (episode seeds 1000, 1001, ...): mean |offset|, the
fraction of laps completed and the lap time; rows report mean +- std over the training seeds.
Table 2 trains the 7 x 7 row on the oval and the figure eight as well (the circle is Table 1's).
Table 3 sets the circle's 7 x 7 Q-learner beside the PID and rule-based controllers (their
schema defaults), which are deterministic given the start pose: mean +- std over the episodes.

The (row, seed) trainings are independent and run in two spawned worker processes. Writes
DIR/results.md (ours beside the seed's numbers, with a generated line per table on where they
disagree), DIR/results.json (every per-seed and per-episode number) and DIR/training_<S>x<A>.png.
"""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs
from experiments.plots import plt
from experiments.schema import typed
from experiments.tasks.base import with_overrides
from experiments.tasks.line_follower import TASK, LineFollowerEnvSchema, line_follower_metrics
from marl import CollectorConfig, QTableConfig, make_learner

EVAL_SEED_START = 1000
WORKERS = 2
SMOOTH_EPISODES = 10  # the plotted lap-completion rate: a trailing mean over this many episodes


@dataclass(frozen=True)
class QRow:
    """One Q-table of the seed's Table 1: size, schedules (None: constant) and the seed's own numbers."""

    states: int
    actions: int
    epsilon: float
    epsilon_end: float | None
    lr: float
    lr_end: float | None
    gamma: float
    seed_offset: str
    seed_converge: str

    @property
    def label(self) -> str:
        return f"{self.states}×{self.actions}"

    @property
    def name(self) -> str:
        return f"{self.states}x{self.actions}"

    def algo(self, episodes: int) -> QTableConfig:
        return QTableConfig(
            lr=self.lr,
            lr_end=self.lr_end,
            gamma=self.gamma,
            epsilon=self.epsilon,
            epsilon_end=self.epsilon_end,
            decay_episodes=episodes,
            episodes=episodes,
            init_q=0.0,
            log_every=1,
        )


TABLE1_ROWS = (
    QRow(3, 3, 0.0, None, 0.2, None, 0.8, "0.38", "2"),
    QRow(5, 5, 0.0, None, 0.2, None, 0.8, "0.23", "15"),
    QRow(7, 7, 0.01, None, 0.4, 0.05, 0.9, "0.16", "65"),
    QRow(9, 9, 0.2, 0.01, 0.4, 0.05, 0.95, "~0.12, unstable", "120+"),
)
SEED_OFFSETS = (0.38, 0.23, 0.16, 0.12)  # Table 1's mean displacement, as numbers
TRACK_ROW = TABLE1_ROWS[2]  # Tables 2 and 3 use the 7 x 7 table
# Seed's Table 2: track -> (mean deviation, success rate, lap time s).
SEED_TRACKS = {"circle": (0.16, 1.00, 32.4), "oval": (0.17, 0.95, 34.1), "eight": (0.18, 0.93, 36.2)}
TRACK_LABELS = {"circle": "circle", "oval": "oval", "eight": "figure eight"}
# Seed's Table 3: row -> (label, mean deviation, success range).
SEED_BASELINES = {
    "q_learning": ("Q-learning 7×7", 0.16, (0.95, 1.00)),
    "pid": ("PID", 0.22, (0.90, 0.95)),
    "rule_based": ("rule-based", 0.31, (0.85, 0.90)),
}


@dataclass
class LineFollowerStudySchema:
    module: str = "experiments.studies.line_follower"
    train_episodes: int = 150  # training episodes per Q-table
    eval_episodes: int = 20  # greedy episodes from perturbed start poses, per row
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])  # training seeds per row
    converge_run: int = 5  # episodes to converge: the first of this many laps in a row


def check(table: DictConfig) -> None:
    cfg = typed(table.study, LineFollowerStudySchema, "study")
    for key in ("train_episodes", "eval_episodes", "converge_run"):
        if getattr(cfg, key) < 1:
            raise ConfigError(f"study.{key}", f"must be >= 1 (got {getattr(cfg, key)})")
    seeds = configs.seeds(cfg.seeds, "study.seeds")
    if len(set(seeds)) != len(seeds):
        raise ConfigError("study.seeds", f"must not repeat a seed (got {seeds})")


def env_schema(track: str, row: QRow = TRACK_ROW) -> LineFollowerEnvSchema:
    return LineFollowerEnvSchema(track=track, num_states=row.states, num_actions=row.actions)


def converge_episode(laps: Sequence[bool], run: int) -> int | None:
    """The first 1-based episode starting ``run`` consecutive laps, or None."""
    streak = 0
    for k, lap in enumerate(laps):
        streak = streak + 1 if lap else 0
        if streak == run:
            return k - run + 2
    return None


class EpisodeRecorder(gym.Wrapper):
    """Appends each finished episode's lap completion and mean |offset| to ``episodes`` (in-process)."""

    def __init__(self, env: gym.Env, episodes: list[dict[str, Any]]) -> None:
        super().__init__(env)
        self.episodes = episodes
        self._offsets: list[float] = []

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        self._offsets = []
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not info["line_lost"]:
            self._offsets.append(abs(info["offset"]))
        if terminated or truncated:
            offset = float(np.mean(self._offsets)) if self._offsets else math.nan
            self.episodes.append({"lap": bool(info["lap_complete"]), "mean_abs_offset": offset})
        return obs, reward, terminated, truncated, info


@dataclass(frozen=True)
class TrainJob:
    row: QRow
    track: str
    seed: int
    episodes: int
    converge_run: int
    eval_seeds: tuple[int, ...]


def train_and_evaluate(job: TrainJob) -> dict[str, Any]:
    """Worker: train one Q-table, record every training episode, score its greedy policy."""
    started = time.perf_counter()
    env_cfg = env_schema(job.track, job.row)
    episodes: list[dict[str, Any]] = []
    source = dataclasses.replace(
        TASK.env_source(env_cfg), make_raw=lambda: EpisodeRecorder(TASK.make_env(env_cfg), episodes)
    )
    learner = make_learner(source, job.row.algo(job.episodes), CollectorConfig(), job.seed)
    returns: list[float] = []
    try:
        learner.train(10**12, [lambda _learner, stats: returns.append(stats["episode_return"])])
        policy, frames = learner.policy(), learner.frames_done
    finally:
        learner.close()
    train_s = time.perf_counter() - started
    env = TASK.make_env(env_cfg)
    try:
        metrics = line_follower_metrics(env, policy, list(job.eval_seeds))
    finally:
        env.close()
    laps = [e["lap"] for e in episodes]
    return {
        "row": job.row.name,
        "label": job.row.label,
        "track": job.track,
        "seed": job.seed,
        "episodes": len(returns),
        "frames": frames,
        "returns": returns,
        "laps": laps,
        "train_mean_abs_offset": [e["mean_abs_offset"] for e in episodes],
        "converge_episode": converge_episode(laps, job.converge_run),
        "eval": metrics,
        "train_s": train_s,
        "eval_s": time.perf_counter() - started - train_s,
        "q": policy.q.tolist(),
    }


def evaluate_controller(name: str, eval_seeds: tuple[int, ...]) -> dict[str, Any]:
    """Worker: one hand-written controller (schema defaults) on the circle, one metrics dict per episode."""
    spec = TASK.controllers[name]
    env_cfg = with_overrides(env_schema("circle"), spec.env_overrides)
    policy = spec.make(spec.schema(), env_cfg)
    env = TASK.make_env(env_cfg)
    try:
        runs = [line_follower_metrics(env, policy, [seed]) for seed in eval_seeds]
    finally:
        env.close()
    return {"controller": name, "runs": [dict(r, seed=s) for r, s in zip(runs, eval_seeds)]}


def spread(values: Sequence[float | None]) -> tuple[float, float]:
    """Mean and std, ignoring NaN and None; (nan, nan) when nothing is left."""
    kept = [float(v) for v in values if v is not None and not math.isnan(v)]
    if not kept:
        return math.nan, math.nan
    return float(np.mean(kept)), float(np.std(kept))


def summarise(runs: list[dict[str, Any]], key: str = "eval") -> dict[str, Any]:
    """Mean and std over runs of each scored metric (per-run dicts under ``key``, or the runs themselves)."""
    scored = [r[key] if key else r for r in runs]
    out: dict[str, Any] = {"n": len(runs)}
    for metric in ("mean_abs_offset", "success_rate", "lap_time", "line_lost_rate", "mean_distance_to_line", "return"):
        out[metric], out[f"{metric}_std"] = spread([s[metric] for s in scored])
    out["success_min"] = float(min(s["success_rate"] for s in scored))
    out["success_max"] = float(max(s["success_rate"] for s in scored))
    return out


def summarise_training(runs: list[dict[str, Any]], episodes: int) -> dict[str, Any]:
    converged = [r["converge_episode"] for r in runs]
    mean, std = spread(converged)
    tail = max(1, min(10, episodes))
    final = spread([float(np.mean(r["returns"][-tail:])) for r in runs])
    return {
        "converge_episodes": converged,
        "converge_mean": mean,
        "converge_std": std,
        "converged_seeds": sum(c is not None for c in converged),
        "final_return": final[0],
        "final_return_std": final[1],
        "final_return_episodes": tail,
        "train_s": float(np.mean([r["train_s"] for r in runs])),
    }


def _number(mean: float, std: float, digits: int, n: int) -> str:
    if math.isnan(mean):
        return "—"
    return f"{mean:.{digits}f}" if n < 2 else f"{mean:.{digits}f} ± {std:.{digits}f}"


def _percent(mean: float, std: float, n: int) -> str:
    return _number(100 * mean, 100 * std, 0, n) + " %"


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _schedule(start: float, end: float | None) -> str:
    return f"{start:g}" if end is None else f"{start:g}→{end:g}"


def _converge_text(train: dict[str, Any], episodes: int) -> str:
    k, n = train["converged_seeds"], len(train["converge_episodes"])
    if k == 0:
        return f"not within {episodes}"
    text = _number(train["converge_mean"], train["converge_std"], 0 if k < 2 else 1, k)
    return text if k == n else f"{text} ({k}/{n} seeds; the rest not within {episodes})"


def _join(items: list[str], agreed: str) -> str:
    return "Where ours disagree with the seed: " + "; ".join(items) + "." if items else agreed


def _failures(e: dict[str, Any]) -> str:
    """How the episodes without a lap ended: the line lost, or the time limit."""
    lost = e["line_lost_rate"]
    timed_out = max(0.0, 1.0 - e["success_rate"] - lost)
    return f" (episodes: {100 * lost:.0f} % lost the line, {100 * timed_out:.0f} % timed out)"


def _off(ours: float, seed: float) -> bool:
    """Ours is more than 0.03 and 25% away from the seed's number (or missing)."""
    return math.isnan(ours) or abs(ours - seed) > max(0.03, 0.25 * seed)


def table1_note(rows: list[dict[str, Any]], episodes: int) -> str:
    items = []
    offsets = [r["eval"]["mean_abs_offset"] for r in rows]
    labels = [r["label"] for r in rows]
    if not all(a > b for a, b in zip(offsets, offsets[1:])):
        listed = ", ".join(f"{lab} {o:.3f}" for lab, o in zip(labels, offsets))
        items.append(f"the mean |offset| does not fall steadily with the table size as the seed's does ({listed})")
    far = [f"{lab} {o:.3f} vs {s:.2f}" for lab, o, s in zip(labels, offsets, SEED_OFFSETS) if _off(o, s)]
    if far:
        items.append("mean |offset| far from the seed's: " + ", ".join(far))
    conv = [r["train"]["converge_mean"] if r["train"]["converged_seeds"] else math.inf for r in rows]
    if not all(a <= b for a, b in zip(conv, conv[1:])):
        listed = ", ".join(f"{lab} {_converge_text(r['train'], episodes)}" for lab, r in zip(labels, rows))
        items.append(f"episodes to converge do not grow with the table size as the seed's 2, 15, 65, 120+ ({listed})")
    elif conv[2] < 65 / 3:
        items.append(
            f"7×7 converges far sooner than the seed's 65 episodes ({_converge_text(rows[2]['train'], episodes)})"
        )
    stds = [r["eval"]["mean_abs_offset_std"] for r in rows]
    if rows[0]["eval"]["n"] > 1 and not stds[3] >= max(stds[:3]):
        items.append(f"9×9 is no less stable over training seeds than the smaller tables (std {stds[3]:.3f})")
    return _join(items, "Ours agree with the seed's trends: the deviation falls and convergence slows with size.")


def table2_note(rows: list[dict[str, Any]]) -> str:
    items = []
    offsets = [r["eval"]["mean_abs_offset"] for r in rows]
    if not all(a <= b for a, b in zip(offsets, offsets[1:])):
        items.append("the deviation does not grow circle → oval → figure eight as the seed's does")
    for r in rows:
        seed_offset, seed_success, seed_lap = SEED_TRACKS[r["track"]]
        e, label = r["eval"], TRACK_LABELS[r["track"]]
        if _off(e["mean_abs_offset"], seed_offset):
            items.append(f"{label} mean |offset| {e['mean_abs_offset']:.3f} vs {seed_offset:.2f}")
        if abs(e["success_rate"] - seed_success) > 0.05:
            text = f"{label} success {100 * e['success_rate']:.0f} % vs {100 * seed_success:.0f} %"
            items.append(text + (_failures(e) if e["success_rate"] < 1 else ""))
        if math.isnan(e["lap_time"]):
            items.append(f"{label} never laps (the seed: {seed_lap:.1f} s)")
        elif abs(e["lap_time"] - seed_lap) > 0.1 * seed_lap:
            items.append(f"{label} lap time {e['lap_time']:.1f} s vs {seed_lap:.1f} s")
    return _join(items, "Ours agree with the seed's Table 2 (within 25% on deviation, 5 points, 10% on lap time).")


def table3_note(rows: list[dict[str, Any]]) -> str:
    items = []
    by = {r["key"]: r["eval"] for r in rows}
    q, pid, rule = by["q_learning"], by["pid"], by["rule_based"]
    for name, other in (("PID", pid), ("rule-based", rule)):
        if other["mean_abs_offset"] <= q["mean_abs_offset"]:
            items.append(
                f"{name} follows the line as closely as Q-learning or closer "
                f"({other['mean_abs_offset']:.3f} vs {q['mean_abs_offset']:.3f})"
            )
        if other["success_rate"] > q["success_rate"]:
            items.append(f"{name} completes more laps than Q-learning")
    if rule["mean_abs_offset"] < pid["mean_abs_offset"]:
        items.append("rule-based beats PID on deviation")
    for key, e in by.items():
        label, seed_offset, (low, high) = SEED_BASELINES[key]
        if _off(e["mean_abs_offset"], seed_offset):
            items.append(f"{label} mean |offset| {e['mean_abs_offset']:.3f} vs {seed_offset:.2f}")
        if not low - 1e-9 <= e["success_rate"] <= high + 1e-9:
            text = f"{label} success {100 * e['success_rate']:.0f} % outside {100 * low:.0f}–{100 * high:.0f} %"
            items.append(text + (_failures(e) if e["success_rate"] < 1 else ""))
    return _join(items, "Ours agree with the seed's ranking: Q-learning, then PID, then rule-based.")


def table1_markdown(rows: list[dict[str, Any]], cfg: LineFollowerStudySchema) -> str:
    lines = [
        f"### Table 1: Q-table size on the circle ({_count(len(cfg.seeds), 'training seed')} × "
        f"{_count(cfg.train_episodes, 'episode')}, {_count(cfg.eval_episodes, 'greedy evaluation episode')} each; "
        "mean ± std over training seeds)",
        "",
        "The seed also tried 7×5, which gave no gain over 7×7; it is not rerun here. "
        f"Episodes to converge: the first of {cfg.converge_run} lap completions in a row.",
        "",
        "| Q-table | ε | α | γ | mean \\|offset\\| | seed's mean displacement | episodes to converge "
        "| seed's episodes to converge | success | lap time (s) | training return, last episodes |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        q, e, t = r["qrow"], r["eval"], r["train"]
        lines.append(
            f"| {q.label} | {_schedule(q.epsilon, q.epsilon_end)} | {_schedule(q.lr, q.lr_end)} | {q.gamma:g} | "
            f"{_number(e['mean_abs_offset'], e['mean_abs_offset_std'], 3, e['n'])} | {q.seed_offset} | "
            f"{_converge_text(t, cfg.train_episodes)} | {q.seed_converge} | "
            f"{_percent(e['success_rate'], e['success_rate_std'], e['n'])} | "
            f"{_number(e['lap_time'], e['lap_time_std'], 1, e['n'])} | "
            f"{_number(t['final_return'], t['final_return_std'], 0, e['n'])} |"
        )
    return "\n".join([*lines, "", table1_note(rows, cfg.train_episodes)]) + "\n"


def table2_markdown(rows: list[dict[str, Any]], cfg: LineFollowerStudySchema) -> str:
    lines = [
        f"### Table 2: tracks, 7×7 Q-table ({_count(len(cfg.seeds), 'training seed')}; mean ± std over them)",
        "",
        "| track | mean \\|offset\\| | seed's mean deviation | success | seed's success | lap time (s) "
        "| seed's lap time (s) | episodes to converge |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        e, (seed_offset, seed_success, seed_lap) = r["eval"], SEED_TRACKS[r["track"]]
        lines.append(
            f"| {TRACK_LABELS[r['track']]} | {_number(e['mean_abs_offset'], e['mean_abs_offset_std'], 3, e['n'])} | "
            f"{seed_offset:.2f} | {_percent(e['success_rate'], e['success_rate_std'], e['n'])} | "
            f"{100 * seed_success:.0f} % | {_number(e['lap_time'], e['lap_time_std'], 1, e['n'])} | {seed_lap:.1f} | "
            f"{_converge_text(r['train'], cfg.train_episodes)} |"
        )
    return "\n".join([*lines, "", table2_note(rows)]) + "\n"


def table3_markdown(rows: list[dict[str, Any]], cfg: LineFollowerStudySchema) -> str:
    lines = [
        "### Table 3: baselines on the circle",
        "",
        "| controller | mean \\|offset\\| | seed's mean deviation | success | seed's success | lap time (s) | over |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        e = r["eval"]
        label, seed_offset, (low, high) = SEED_BASELINES[r["key"]]
        success = _percent(e["success_rate"], e["success_rate_std"], e["n"])
        if r["key"] == "q_learning" and e["n"] > 1:
            success += f" (range {100 * e['success_min']:.0f}–{100 * e['success_max']:.0f})"
        lines.append(
            f"| {label} | {_number(e['mean_abs_offset'], e['mean_abs_offset_std'], 3, e['n'])} | {seed_offset:.2f} | "
            f"{success} | {100 * low:.0f}–{100 * high:.0f} % | "
            f"{_number(e['lap_time'], e['lap_time_std'], 1, e['n'])} | {r['over']} |"
        )
    return "\n".join([*lines, "", table3_note(rows)]) + "\n"


def trailing_mean(values: np.ndarray, window: int) -> np.ndarray:
    sums = np.cumsum(np.insert(values, 0, 0.0))
    ends = np.arange(1, len(values) + 1)
    starts = np.maximum(0, ends - window)
    return (sums[ends] - sums[starts]) / (ends - starts)


def plot_training(row: dict[str, Any], path: Path, converge_run: int) -> None:
    """Training return per episode (mean over seeds, std band) and the smoothed lap-completion rate."""
    runs = row["runs"]
    returns = np.array([r["returns"] for r in runs], dtype=float)
    laps = np.array([r["laps"] for r in runs], dtype=float)
    x = np.arange(1, returns.shape[1] + 1)
    window = max(1, min(SMOOTH_EPISODES, len(x)))
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    mean, std = returns.mean(axis=0), returns.std(axis=0)
    top.plot(x, mean, color="C0", label=f"mean over {len(runs)} seeds")
    top.fill_between(x, mean - std, mean + std, color="C0", alpha=0.25, label="± std")
    top.set_ylabel("training return")
    rate = np.mean([trailing_mean(lap, window) for lap in laps], axis=0)
    bottom.plot(x, rate, color="C1", label=f"laps completed, trailing mean of {window} episodes")
    bottom.set_ylim(-0.05, 1.05)
    bottom.set_ylabel("lap completion rate")
    bottom.set_xlabel("training episode")
    for r in runs:
        if r["converge_episode"] is not None:
            for ax in (top, bottom):
                ax.axvline(r["converge_episode"], color="grey", linestyle=":", linewidth=1)
    train = row["train"]
    if train["converged_seeds"]:
        for ax in (top, bottom):
            ax.axvline(
                train["converge_mean"], color="C3", linestyle="--", label=f"converged (mean, {converge_run} laps)"
            )
    top.legend(loc="lower right", fontsize=8)
    bottom.legend(loc="lower right", fontsize=8)
    fig.suptitle(f"{row['label']} Q-table on the circle; episodes to converge: {_converge_text(train, len(x))}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


class Progress:
    def __init__(self) -> None:
        self.started = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.started

    def log(self, text: str) -> None:
        print(f"[{self.elapsed():7.0f} s] {text}", flush=True)


def _training_line(result: dict[str, Any]) -> str:
    e, converged = result["eval"], result["converge_episode"]
    return (
        f"{result['label']} {result['track']} seed {result['seed']}: {result['episodes']} episodes "
        f"({result['frames']} frames) in {result['train_s']:.0f} s, converged at {converged or '—'}; "
        f"greedy mean |offset| {e['mean_abs_offset']:.3f}, success {100 * e['success_rate']:.0f} %, "
        f"lap {_number(e['lap_time'], 0, 1, 1)} s"
    )


class Runner:
    """Runs the trainings and controllers in worker processes, printing each table once its parts are done."""

    def __init__(self, cfg: LineFollowerStudySchema, progress: Progress) -> None:
        self.cfg, self.progress = cfg, progress
        self.eval_seeds = tuple(range(EVAL_SEED_START, EVAL_SEED_START + cfg.eval_episodes))
        self.trainings: dict[tuple[str, str, int], dict[str, Any]] = {}
        self.controllers: dict[str, dict[str, Any]] = {}

    def jobs(self) -> list[TrainJob]:
        cfg, jobs = self.cfg, []
        # The figure eight first: its failed episodes run to the time limit, 3 laps long, and a long
        # job last would leave one worker idle.
        keys = [(TRACK_ROW, "eight"), (TRACK_ROW, "oval"), *((row, "circle") for row in TABLE1_ROWS)]
        for row, track in keys:
            for seed in cfg.seeds:
                jobs.append(TrainJob(row, track, seed, cfg.train_episodes, cfg.converge_run, self.eval_seeds))
        return jobs

    def run(self, on_done: Callable[[], None]) -> None:
        jobs = self.jobs()
        workers = max(1, min(WORKERS, os.cpu_count() or 1))
        self.progress.log(
            f"{len(jobs)} Q-table trainings of {self.cfg.train_episodes} episodes and 2 controllers, "
            f"{self.cfg.eval_episodes} evaluation episodes each, in {workers} worker processes"
        )
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures: dict[Future, str] = {pool.submit(train_and_evaluate, job): "train" for job in jobs}
            for name in TASK.controllers:
                futures[pool.submit(evaluate_controller, name, self.eval_seeds)] = "controller"
            for future in as_completed(futures):
                result = future.result()
                if futures[future] == "train":
                    self.trainings[(result["row"], result["track"], result["seed"])] = result
                    self.progress.log(_training_line(result))
                else:
                    self.controllers[result["controller"]] = result
                    s = summarise(result["runs"], key="")
                    self.progress.log(
                        f"{result['controller']}: mean |offset| {s['mean_abs_offset']:.3f}, "
                        f"success {100 * s['success_rate']:.0f} %, lap {_number(s['lap_time'], 0, 1, 1)} s"
                    )
                on_done()

    def runs(self, row: QRow, track: str) -> list[dict[str, Any]] | None:
        found = [self.trainings.get((row.name, track, seed)) for seed in self.cfg.seeds]
        return None if any(r is None for r in found) else found


def q_row(row: QRow, track: str, runs: list[dict[str, Any]], episodes: int) -> dict[str, Any]:
    return {
        "qrow": row,
        "label": row.label,
        "track": track,
        "eval": summarise(runs),
        "train": summarise_training(runs, episodes),
        "runs": runs,
    }


class Tables:
    """Builds each table from the runner's results as soon as all it needs is there."""

    def __init__(self, cfg: LineFollowerStudySchema, runner: Runner, progress: Progress) -> None:
        self.cfg, self.runner, self.progress = cfg, runner, progress
        self.rows: dict[str, list[dict[str, Any]]] = {}
        self.text: dict[str, str] = {}

    def table1(self) -> list[dict[str, Any]] | None:
        found = [self.runner.runs(row, "circle") for row in TABLE1_ROWS]
        if any(r is None for r in found):
            return None
        return [q_row(row, "circle", runs, self.cfg.train_episodes) for row, runs in zip(TABLE1_ROWS, found)]

    def table2(self) -> list[dict[str, Any]] | None:
        found = {track: self.runner.runs(TRACK_ROW, track) for track in SEED_TRACKS}
        if any(r is None for r in found.values()):
            return None
        return [q_row(TRACK_ROW, track, runs, self.cfg.train_episodes) for track, runs in found.items()]

    def table3(self) -> list[dict[str, Any]] | None:
        runs = self.runner.runs(TRACK_ROW, "circle")
        if runs is None or len(self.runner.controllers) < len(TASK.controllers):
            return None
        rows = [dict(q_row(TRACK_ROW, "circle", runs, self.cfg.train_episodes), key="q_learning")]
        rows[0]["over"] = _count(len(runs), "training seed")
        for name, result in self.runner.controllers.items():
            summary = summarise(result["runs"], key="")
            over = _count(summary["n"], "evaluation episode")
            rows.append({"key": name, "eval": summary, "runs": result["runs"], "over": over})
        rows.sort(key=lambda r: list(SEED_BASELINES).index(r["key"]))
        return rows

    def update(self) -> None:
        builders = {"table1": (self.table1, table1_markdown), "table2": (self.table2, table2_markdown)}
        builders["table3"] = (self.table3, table3_markdown)
        for name, (build_rows, markdown) in builders.items():
            if name in self.text:
                continue
            rows = build_rows()
            if rows is not None:
                self.rows[name], self.text[name] = rows, markdown(rows, self.cfg)
                self.progress.log(f"Table {name[-1]} done")
                print("\n" + self.text[name], flush=True)


def _jsonable(value: Any) -> Any:
    """NaN as null, dataclasses as dicts, for strict JSON."""
    if isinstance(value, QRow):
        return dataclasses.asdict(value)
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def run(table: DictConfig, folder: Path) -> None:
    cfg = typed(table.study, LineFollowerStudySchema, "study")
    progress = Progress()
    progress.log(f"seed 002's line-follower tables 1-3; writing {folder}")
    runner = Runner(cfg, progress)
    tables = Tables(cfg, runner, progress)
    runner.run(tables.update)
    for row in tables.rows["table1"]:
        plot_training(row, folder / f"training_{row['qrow'].name}.png", cfg.converge_run)
    wall = progress.elapsed()
    header = (
        f"# Seed 002's line-follower tables, regenerated\n\nTraining seeds {list(cfg.seeds)}, {cfg.train_episodes} "
        f"training episodes, {cfg.eval_episodes} greedy evaluation episodes (seeds {EVAL_SEED_START}+, perturbed "
        f"start pose); mean |offset| is the normalised image offset over the frames that see the line. "
        f"Wall time {wall:.0f} s.\n"
    )
    text = "\n".join([header, tables.text["table1"], tables.text["table2"], tables.text["table3"]])
    (folder / "results.md").write_text(text)
    results = {"config": dataclasses.asdict(cfg), "wall_s": wall, **tables.rows}
    (folder / "results.json").write_text(json.dumps(_jsonable(results), indent=2, allow_nan=False) + "\n")
    progress.log(f"wrote {folder}/results.md, results.json, training_<S>x<A>.png")
