"""Seed 003's result regenerated: two e-pucks reach consensus, then the destination, avoiding obstacles.

    python -m experiments.table env=consensus [study.layouts=20] [study.learner=shared_ppo]

The avoidance Q-table is learnt first, on the avoidance sub-task (``ObstacleAvoidanceEnv``), by
the project's tabular learner (``algo=q_table``, the warehouse's) with the settings the seed's
avoidance worked with (alpha 0.3, gamma 0.5, epsilon 1 -> 0.1 over 70% of the episodes); it is
saved to a file, loaded back and transferred to every robot ("Q-table saved to a file and
reused"). Rows, each scored on the same ``study.layouts`` random arenas (seeds 0, 1, ...):

- ``seed``: seed 003's protocol alone (its Algorithm 2: meet, then drive together; the table
  turns on threshold events), ``robots.consensus.SEED_PROTOCOL``;
- ``seed+<addition>``: the same with one addition switched on (``commit_side``,
  ``formation_slots``, ``leader_slowdown``, ``regroup``), and ``all`` with all four (the
  ``controller=consensus_protocol`` default);
- ``*_default_turn``: the protocol with Q = 0, so every turn is the hand-written fallback;
  ``seed_no_fallback``: the seed's protocol where an unlearnt row takes its first turn;
- trivial rows: a constant move (forward), random moves, ``study.learner``'s untrained network;
- an end-to-end multi-agent learner (``study.learner``) trained on ``env=consensus`` for
  ``study.learner_frames`` frames in its own process (``experiments.train``), its last
  checkpoint rolled out with discrete actions. A run that fails leaves the row "not trained".

Each protocol row also counts its turns by source: the learnt table, the fallback
(``default_turn``) and an unlearnt row's first turn.

Writes DIR/results.md, DIR/results.json, DIR/trajectories.png (the protocol on the first
layout), DIR/avoidance.png (the sub-task's learning curve), DIR/avoidance_q.npz (the table) and
DIR/runs/<learner>/ (the training run; a finished one is reused on a rerun into DIR).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.patches import Circle, Rectangle
from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs, learned, subprocess_train
from experiments.plots import plt
from experiments.schema import typed
from experiments.stats import fmt_mean, fmt_rate
from experiments.tasks.consensus import TASK, ConsensusEnvSchema, summarise, team_episode
from marl import LEARNERS, CollectorConfig, EnvSource, QTableConfig, caps, make_learner
from robots.consensus import (
    ADDITIONS,
    NUM_ACTIONS,
    NUM_STATES,
    SEED_PROTOCOL,
    ArenaConfig,
    AvoidanceConfig,
    ConsensusEnv,
    ConsensusProtocol,
    ObstacleAvoidanceEnv,
    load_q_table,
    run_protocol_episode,
    save_q_table,
    transfer,
)
from robots.consensus.arena import box_distance

SEED_REPORTS = (
    "The seed (003) reports no numbers for this task: it says that the two robots, each with the Q-table learnt "
    "for obstacle avoidance (saved to a file and reused), reach consensus (meet) and then drive together to the "
    "destination while avoiding the obstacles."
)
ALPHA, GAMMA, EPSILON, EPSILON_END, DECAY_FRACTION = 0.3, 0.5, 1.0, 0.1, 0.7
CURVE_BLOCKS = 25  # points on the avoidance learning curve
NEAR_OBSTACLE = 0.15  # m from a box: within proximity range (0.1 m beyond the body), the plotted layout's test
CHECKPOINT = "last"  # the learner row rolls out the policy training ended with

Rollout = tuple[dict[str, Any], dict[str, Any]]  # metrics, trajectory (positions, obstacles, destination)


@dataclass(frozen=True)
class ProtocolRow:
    key: str
    label: str
    why: str  # one line for the notes under the table
    flags: dict[str, bool]
    learnt_table: bool = True  # False: Q = 0, so every turn is the fallback


ADDITION_WHY = {
    "commit_side": "a detour keeps the side of its first turn, so re-aiming behind an obstacle cannot undo it",
    "formation_slots": "after consensus each robot heads for its own slot beside the destination, not one point",
    "leader_slowdown": "a robot ahead of the other slows down until it catches up",
    "regroup": "consensus latches until the team spreads beyond 0.5 m (the seed re-meets beyond 0.2 m)",
}
PROTOCOL_ROWS = (
    ProtocolRow(
        "seed",
        "seed: seed 003's protocol + learnt table",
        "the seed's Algorithm 2 and nothing else: meet, drive to the destination, table turns on threshold events",
        dict(SEED_PROTOCOL),
    ),
    *(
        ProtocolRow(f"seed+{a}", f"seed + `{a}`", f"one addition: {ADDITION_WHY[a]}", {**SEED_PROTOCOL, a: True})
        for a in ADDITIONS
    ),
    ProtocolRow("all", "all four additions + learnt table", "the `controller=consensus_protocol` default", {}),
    ProtocolRow(
        "seed_default_turn",
        "seed, `default_turn` only (Q = 0)",
        "no learnt row: every turn is the hand-written fallback; what the table adds over it",
        dict(SEED_PROTOCOL),
        learnt_table=False,
    ),
    ProtocolRow(
        "all_default_turn",
        "all four additions, `default_turn` only (Q = 0)",
        "the same with every addition",
        {},
        learnt_table=False,
    ),
    ProtocolRow(
        "seed_no_fallback",
        "seed, unlearnt rows take their first turn",
        "no `default_turn`: a row the table never learnt turns 35° left, as an argmax over equal values does",
        {**SEED_PROTOCOL, "fallback_turn": False},
    ),
)


# -- config -----------------------------------------------------------------------------------


@dataclass
class ConsensusStudySchema:
    module: str = "experiments.studies.consensus"
    layouts: int = 50  # random arenas (seeds 0..layouts-1) every row is scored on
    avoidance_episodes: int = 500  # episodes of tabular Q-learning for the protocol's avoidance table
    learner: str = "shared_ppo"  # the end-to-end multi-agent learner
    learner_frames: int = 200_000
    seed: int = 0


def _at_least(cfg: ConsensusStudySchema, key: str, low: int) -> None:
    value = getattr(cfg, key)
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(f"study.{key}", f"must be an integer >= {low} (got {value!r})")


def check(table: DictConfig) -> None:
    """Refuse a bad ``study.*`` key (or an env the protocol cannot run on) before anything runs."""
    cfg = typed(table.study, ConsensusStudySchema, "study")
    _, env_cfg = configs.env_config(table.env)
    _at_least(cfg, "layouts", 1)
    _at_least(cfg, "avoidance_episodes", 1)
    _at_least(cfg, "learner_frames", 1)
    _at_least(cfg, "seed", 0)
    several = [name for name, spec in LEARNERS.items() if caps.SEVERAL_AGENTS in spec.needs]
    if cfg.learner not in several:
        raise ConfigError("study.learner", f"must be a several-agent learner, one of {', '.join(several)}")
    try:
        make_protocol(np.zeros((NUM_STATES, NUM_ACTIONS)), env_cfg)
    except ConfigError as error:
        key = "env.meet_distance" if error.key in ("formation_spacing", "regroup_distance") else error.key
        raise ConfigError(key, error.problem) from None


# -- the avoidance Q-table ----------------------------------------------------------------------


def avoidance_env(env_cfg: ConsensusEnvSchema) -> ObstacleAvoidanceEnv:
    """The avoidance sub-task in arenas like the task's (size, obstacles), one robot."""
    arena = ArenaConfig(size=env_cfg.size, num_obstacles=env_cfg.num_obstacles, robots=1)
    return ObstacleAvoidanceEnv(AvoidanceConfig(arena=arena))


def _unused_maker() -> Any:
    raise RuntimeError("the avoidance sub-task is stepped through EnvSource.make_raw only")


def avoidance_source(env_cfg: ConsensusEnvSchema) -> EnvSource:
    """An EnvSource for QTableLearner, which steps ``make_raw``'s Gymnasium env itself."""
    return EnvSource(
        make=_unused_maker,
        observation_shape=(8,),
        action_spec=None,
        name="obstacle_avoidance",
        make_raw=lambda: avoidance_env(env_cfg),
    )


def avoidance_config(episodes: int) -> QTableConfig:
    """The seed's avoidance Q-learning, as robots/consensus tests found it to work."""
    return QTableConfig(
        lr=ALPHA,
        gamma=GAMMA,
        epsilon=EPSILON,
        epsilon_end=EPSILON_END,
        decay_episodes=max(1, round(DECAY_FRACTION * episodes)),
        episodes=episodes,
        log_every=max(1, episodes // CURVE_BLOCKS),
    )


def learn_avoidance(env_cfg: ConsensusEnvSchema, episodes: int, seed: int) -> tuple[np.ndarray, dict[str, Any]]:
    """Train the table with ``algo=q_table``; returns it and a summary with the per-block curve."""
    learner = make_learner(avoidance_source(env_cfg), avoidance_config(episodes), CollectorConfig(), seed)
    curve: list[dict[str, float]] = []

    def record(trained: Any, stats: dict[str, float]) -> None:
        curve.append({**stats, "episodes_done": float(trained.episodes_done)})

    started = time.perf_counter()
    try:
        learner.train(10**12, [record])
    finally:
        learner.close()
    summary = {
        "episodes": learner.episodes_done,
        "frames": learner.frames_done,
        "wall_s": round(time.perf_counter() - started, 2),
        "states_visited": int(np.count_nonzero(np.any(learner.q != 0.0, axis=1))),
        "curve": curve,
    }
    return learner.q, summary


# -- rollouts ---------------------------------------------------------------------------------


def make_protocol(q: np.ndarray | Mapping[str, np.ndarray], env_cfg: ConsensusEnvSchema, **flags: bool) -> Any:
    return ConsensusProtocol(q, meet_distance=env_cfg.meet_distance, **flags)


def passes_obstacle(positions: np.ndarray, obstacles: np.ndarray) -> bool:
    """Did any robot come within ``NEAR_OBSTACLE`` of an obstacle box (so the plot shows avoidance)?"""
    if len(obstacles) == 0:
        return False
    return any(box_distance(p, obstacles).min() < NEAR_OBSTACLE for p in positions.reshape(-1, 2))


def layout_of(env: ConsensusEnv, points: list[np.ndarray]) -> dict[str, Any]:
    """An episode's trajectory: (steps + 1, robots, 2) positions with the arena they drove in."""
    assert env.arena is not None
    positions = np.array([*points, env.positions()])
    return {
        "positions": positions,
        "obstacles": env.arena.obstacles.copy(),
        "destination": env.arena.destination.copy(),
        "size": env.arena.size,
        "near_obstacle": passes_obstacle(positions, env.arena.obstacles),
        "consensus_step": None if env.consensus_time is None else round(env.consensus_time / env.config.control_dt),
    }


class PathRecorder:
    """Every robot's position before each step (``watch`` of ``run_team_episode``)."""

    def __init__(self) -> None:
        self.points: list[np.ndarray] = []

    def __call__(self, env: ConsensusEnv) -> None:
        self.points.append(env.positions())


def protocol_episode(env: ConsensusEnv, protocol: Any, seed: int) -> Rollout:
    """``run_protocol_episode`` (the seed's metrics), with the robots' paths kept."""
    path = PathRecorder()
    metrics = run_protocol_episode(env, protocol, seed, watch=path)
    return {**metrics, "turns": dict(protocol.turn_counts)}, layout_of(env, path.points)


def policy_episode(env: ConsensusEnv, policy: Any, seed: int) -> Rollout:
    """One episode of a discrete-action policy (dict of observations in, dict of actions out), same metrics."""
    path = PathRecorder()
    metrics = team_episode(env, policy, seed, watch=path)
    return metrics, layout_of(env, path.points)


def score(
    env_cfg: ConsensusEnvSchema, episode: Callable[[ConsensusEnv, int], Rollout], layouts: int, label: str, log: Any
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Every layout's metrics, and the trajectory on the first layout where a robot passed an obstacle (else 0)."""
    env = TASK.make_env(env_cfg)
    runs, shown = [], {}
    try:
        for seed in range(layouts):
            metrics, trajectory = episode(env, seed)
            runs.append({"layout": seed, **metrics})
            if not shown or (trajectory["near_obstacle"] and not shown["near_obstacle"]):
                shown = {**trajectory, "layout": seed, "success": metrics["success"]}
            outcome = "success" if metrics["success"] else "no success"
            log(f"{label}, layout {seed}: {outcome}, {metrics['collisions']} collisions, {metrics['time']:.1f} s")
    finally:
        env.close()
    return runs, shown


# -- the end-to-end learner ---------------------------------------------------------------------


def env_overrides(env_cfg: ConsensusEnvSchema) -> list[str]:
    """``env=consensus`` with every key as this table's env has it, so the learner trains on the same task."""
    values = {f.name: getattr(env_cfg, f.name) for f in dataclasses.fields(env_cfg) if f.name != "name"}
    return ["env=consensus", *(f"env.{k}={v}" for k, v in values.items())]


def train_learner(cfg: ConsensusStudySchema, env_cfg: ConsensusEnvSchema, folder: Path, log: Any) -> Path:
    """Train ``cfg.learner`` in its own process (reused when finished); returns its checkpoint."""
    run_dir = folder / "runs" / cfg.learner
    checkpoint = run_dir / "checkpoints" / f"{CHECKPOINT}.pt"
    overrides = [
        *env_overrides(env_cfg),
        f"algo={cfg.learner}",
        f"frames={cfg.learner_frames}",
        f"seed={cfg.seed}",
        "final_eval_seeds=[0]",  # metrics.json only; the table scores the policy itself
    ]
    if subprocess_train.reusable(run_dir, overrides, "study.learner", CHECKPOINT):
        log(f"{cfg.learner}: reusing {run_dir}")
        return checkpoint
    started = time.perf_counter()
    log(f"{cfg.learner}: training {cfg.learner_frames} frames into {run_dir} (log: train.log)")
    subprocess_train.train(run_dir, overrides, cfg.learner)
    log(f"{cfg.learner}: trained in {time.perf_counter() - started:.0f} s")
    return checkpoint


def scored_row(key: str, label: str, why: str, runs: list[dict[str, Any]], **extra: Any) -> dict[str, Any]:
    return {
        "row": key,
        "label": label,
        "why": why,
        "status": "ok",
        **extra,
        **summarise(runs, missing=None),
        "runs": runs,
    }


def learner_rows(
    cfg: ConsensusStudySchema, env_cfg: ConsensusEnvSchema, folder: Path, log: Any
) -> list[dict[str, Any]]:
    """The end-to-end learner's untrained network (a trivial row) and its trained checkpoint."""
    label = f"{cfg.learner}, end to end ({cfg.learner_frames:,} frames)"
    untrained_label = f"{cfg.learner}, untrained network"
    why = f"`experiments.train env=consensus algo={cfg.learner}`, seed {cfg.seed}, the `{CHECKPOINT}.pt` checkpoint"
    untrained_why = f"the same network before any training (its initial weights, seed {cfg.seed})"
    try:
        checkpoint = train_learner(cfg, env_cfg, folder, log)
        payload = learned.load_checkpoint(str(checkpoint), TASK.identity(env_cfg))
        source = TASK.env_source(env_cfg)
        policy, _ = learned.policy_from_checkpoint(payload, source)
        config = LEARNERS[payload["algo"]].config(**payload["algo_config"])
        untrained = make_learner(source, config, CollectorConfig(), cfg.seed).policy()
    except (RuntimeError, OSError, ValueError) as error:
        reason = " ".join(str(error).split())
        log(f"{cfg.learner}: not trained: {reason}")
        status = f"not trained: {reason}"
        return [
            {"row": "untrained", "label": untrained_label, "why": untrained_why, "status": status, "runs": []},
            {"row": "learner", "label": label, "why": why, "status": status, "runs": []},
        ]
    trained = json.loads((checkpoint.parent.parent / "metrics.json").read_text())
    rows = []
    for key, row_label, row_why, row_policy in (
        ("untrained", untrained_label, untrained_why, untrained),
        ("learner", label, why, policy),
    ):
        runs, _ = score(env_cfg, lambda env, seed, p=row_policy: policy_episode(env, p, seed), cfg.layouts, key, log)
        extra = {"checkpoint": str(checkpoint)} if key == "learner" else {}
        if key == "learner":
            extra |= {"frames_trained": trained.get("frames"), "train_wall_s": trained.get("train_wall_s")}
        rows.append(scored_row(key, row_label, row_why, runs, **extra))
    return rows


class ConstantMove:
    """Every robot drives forward (move 0) at every step."""

    def act(self, obs: Any, infos: Mapping[str, Any]) -> dict[str, int]:
        return dict.fromkeys(infos, 0)

    def reset(self) -> None:
        pass


class RandomMoves:
    """Every robot takes a uniformly random move (of six) at every step."""

    def __init__(self, seed: int) -> None:
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def act(self, obs: Any, infos: Mapping[str, Any]) -> dict[str, int]:
        return {agent: int(self.rng.integers(6)) for agent in infos}

    def reset(self) -> None:
        pass


def trivial_rows(cfg: ConsensusStudySchema, env_cfg: ConsensusEnvSchema, log: Any) -> list[dict[str, Any]]:
    move_cfg = dataclasses.replace(env_cfg, action="move")
    rows = []
    for key, label, why, policy in (
        ("constant", "constant move: forward", "both robots drive straight ahead all episode", ConstantMove()),
        (
            "random",
            "random moves",
            f"a uniformly random move of six per robot and step (rng seed {cfg.seed})",
            RandomMoves(cfg.seed),
        ),
    ):
        runs, _ = score(move_cfg, lambda env, seed, p=policy: policy_episode(env, p, seed), cfg.layouts, key, log)
        rows.append(scored_row(key, label, why, runs))
    return rows


# -- outputs ----------------------------------------------------------------------------------


def _fmt(value: float | None, spec: str) -> str:
    return "—" if value is None or (isinstance(value, float) and math.isnan(value)) else format(value, spec)


def turns_cell(row: dict[str, Any]) -> str:
    if not row["runs"] or "turns" not in row["runs"][0]:
        return "—"
    totals = {k: sum(r["turns"][k] for r in row["runs"]) for k in row["runs"][0]["turns"]}
    return " / ".join(str(totals[k]) for k in ("table", "fallback", "unlearnt_first"))


def table_line(row: dict[str, Any]) -> str:
    if row["status"] != "ok":
        return f"| {row['label']} | {row['status']} | | | | | |"
    runs, n = row["runs"], row["episodes"]

    def kept(key: str) -> list[float]:
        return [r[key] for r in runs if r[key] is not None]

    return (
        f"| {row['label']} | {fmt_rate(row['successes'], n)} | {row['collisions']} "
        f"({row['episodes_with_collisions']}/{n}) | {fmt_mean(kept('time_to_destination'), '.1f')} | "
        f"{fmt_mean(kept('mean_inter_robot_distance_after_consensus'), '.3f')} | "
        f"{fmt_mean(kept('consensus_time'), '.1f')} ({row['consensus_reached']}/{n}) | {turns_cell(row)} |"
    )


def training_note(row: dict[str, Any]) -> str:
    if row.get("train_wall_s") is None:
        return ""
    return f" ({row['frames_trained']:,} frames trained in {row['train_wall_s']:.0f} s)"


def layout_seeds(layouts: int) -> str:
    return "0" if layouts == 1 else f"0-{layouts - 1}"


def markdown(
    rows: list[dict[str, Any]], cfg: ConsensusStudySchema, env_cfg: ConsensusEnvSchema, avoid: dict[str, Any]
) -> str:
    last = avoid["curve"][-1] if avoid["curve"] else {}
    lines = [
        f"Seed 003's consensus task: {env_cfg.robots} e-pucks in a {env_cfg.size:g} m arena with "
        f"{env_cfg.num_obstacles} obstacles meet (within {env_cfg.meet_distance:g} m), then reach the destination "
        f"together (within {env_cfg.goal_radius:g} m); at most {env_cfg.max_steps * env_cfg.control_dt:g} s. "
        f"Every row is scored on the same {cfg.layouts} random layouts (seeds {layout_seeds(cfg.layouts)}).",
        "",
        "| row | success (95% CI) | collisions (episodes with any) | time to destination, s (successes) | "
        "inter-robot distance after consensus, m | consensus time, s (episodes reaching it) | "
        "turns: table / default_turn / unlearnt first |",
        "|---|---|---|---|---|---|---|",
        *(table_line(r) for r in rows),
        "",
        "Means ± the half-width of their 95% Student-t interval over the episodes; success rates with 95% Wilson "
        "intervals. The world differs from the source: a pymunk arena with random box layouts, not the seed's "
        "Webots world. Rows:",
        "",
        *(f"- {r['label']}: {r['why']}." for r in rows),
        "",
        f"- Avoidance Q-table: `algo=q_table` on the avoidance sub-task, {avoid['episodes']} episodes "
        f"({avoid['frames']} actions, {avoid['wall_s']:.1f} s), alpha {ALPHA}, gamma {GAMMA}, epsilon "
        f"{EPSILON} -> {EPSILON_END} over {DECAY_FRACTION:.0%} of the episodes; {avoid['states_visited']} states "
        f"visited; last block: return {last.get('episode_return', float('nan')):.2f}, "
        f"{last.get('episodes_terminated', 0):.0f}/{last.get('episodes', 0):.0f} episodes cleared. Saved to "
        "avoidance_q.npz, loaded back and transferred to each robot.",
        "- Collisions are contact begins counted by the physics (a robot-robot touch counts for both robots).",
        "- Consensus time: mean over the episodes that reached consensus; time to destination: over the successes.",
        f"- End to end: greedy actions{training_note(rows[-1])}.",
        f"- What the seed reports: {SEED_REPORTS}",
    ]
    return "\n".join(lines) + "\n"


def plot_avoidance(avoid: dict[str, Any], path: Path) -> None:
    curve = avoid["curve"]
    episodes = [p["episodes_done"] for p in curve]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), dpi=120, sharex=True)
    top.plot(episodes, [p["episode_return"] for p in curve], marker="o", markersize=3)
    top.set(ylabel="mean return per episode")
    top.set_title(f"avoidance sub-task: tabular Q-learning, {avoid['episodes']} episodes (mean per block)")
    cleared = [p["episodes_terminated"] / p["episodes"] for p in curve]
    bottom.plot(episodes, cleared, marker="o", markersize=3, label="episodes that cleared the threshold")
    bottom.plot(episodes, [p["epsilon"] for p in curve], linestyle="--", color="grey", label="epsilon")
    bottom.set(xlabel="training episodes", ylabel="fraction cleared", ylim=(-0.02, 1.02))
    bottom.legend()
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_trajectories(trajectory: dict[str, Any], env_cfg: ConsensusEnvSchema, title: str, path: Path) -> None:
    size = trajectory["size"]
    fig, ax = plt.subplots(figsize=(6.5, 6.5), dpi=120)
    ax.add_patch(Rectangle((0, 0), size, size, fill=False, edgecolor="black", linewidth=2))
    for x, y, w, h in trajectory["obstacles"]:
        ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, facecolor="0.6", edgecolor="0.3"))
    goal = trajectory["destination"]
    ax.add_patch(Circle(goal, env_cfg.goal_radius, facecolor="gold", alpha=0.5, edgecolor="orange"))
    ax.plot(*goal, marker="*", color="orange", markersize=14, linestyle="none", label="destination")
    positions = trajectory["positions"]
    for k in range(positions.shape[1]):
        line = ax.plot(positions[:, k, 0], positions[:, k, 1], linewidth=1.2, label=f"robot_{k}")[0]
        ax.plot(*positions[0, k], marker="o", color=line.get_color(), markersize=7)
        ax.plot(*positions[-1, k], marker="s", color=line.get_color(), markersize=6)
    step = trajectory["consensus_step"]
    if step is not None and step < len(positions):
        ax.plot(*positions[step].mean(axis=0), marker="X", color="red", markersize=9, linestyle="none")
        ax.plot([], [], marker="X", color="red", linestyle="none", label="consensus")
    ax.plot([], [], marker="o", color="0.3", linestyle="none", label="start")
    ax.set(xlim=(-0.2, size + 0.2), ylim=(-0.2, size + 0.2), xlabel="x (m)", ylabel="y (m)", aspect="equal")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# -- the job ----------------------------------------------------------------------------------


class Clock:
    """Progress lines with the seconds since the table began."""

    def __init__(self) -> None:
        self.started = time.perf_counter()

    def __call__(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.started:7.1f} s] {text}", flush=True)


def protocol_rows(
    q: np.ndarray, cfg: ConsensusStudySchema, env_cfg: ConsensusEnvSchema, log: Clock
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Every ``PROTOCOL_ROWS`` variant; the first layout's trajectory of the seed's protocol."""
    agents = [f"robot_{i}" for i in range(env_cfg.robots)]
    env_cfg = dataclasses.replace(env_cfg, action="wheels")  # the protocol commands wheel speeds
    unlearnt = np.zeros_like(q)
    rows, shown = [], {}
    for variant in PROTOCOL_ROWS:
        table = q if variant.learnt_table else unlearnt
        protocol = make_protocol(dict(zip(agents, transfer(table, env_cfg.robots))), env_cfg, **variant.flags)
        runs, trajectory = score(
            env_cfg, lambda env, seed, p=protocol: protocol_episode(env, p, seed), cfg.layouts, variant.key, log
        )
        shown = shown or trajectory
        rows.append(scored_row(variant.key, variant.label, variant.why, runs, flags=variant.flags))
    return rows, shown


def run(table: DictConfig, folder: Path) -> None:
    cfg = typed(table.study, ConsensusStudySchema, "study")
    _, env_cfg = configs.env_config(table.env)
    log = Clock()
    log(
        f"consensus table: {cfg.layouts} layouts, {cfg.avoidance_episodes} avoidance episodes, "
        f"{cfg.learner} for {cfg.learner_frames} frames; writing {folder}"
    )
    q, avoid = learn_avoidance(env_cfg, cfg.avoidance_episodes, cfg.seed)
    path = save_q_table(folder / "avoidance_q.npz", q)
    q = load_q_table(path)
    log(
        f"avoidance table: {avoid['episodes']} episodes, {avoid['frames']} actions in {avoid['wall_s']:.1f} s -> {path}"
    )
    rows, trajectory = protocol_rows(q, cfg, env_cfg, log)
    rows += trivial_rows(cfg, env_cfg, log)
    rows += learner_rows(cfg, env_cfg, folder, log)
    text = markdown(rows, cfg, env_cfg, avoid)
    print(text)
    (folder / "results.md").write_text(text)
    payload = {
        "config": {**dataclasses.asdict(cfg), "env": dataclasses.asdict(env_cfg)},
        "avoidance": avoid,
        "rows": rows,
    }
    (folder / "results.json").write_text(json.dumps(payload, indent=1) + "\n")
    plot_avoidance(avoid, folder / "avoidance.png")
    outcome = "success" if trajectory["success"] else "no success"
    title = f"{rows[0]['label']}\nlayout {trajectory['layout']}: {outcome}"
    plot_trajectories(trajectory, env_cfg, title, folder / "trajectories.png")
    log(f"wrote {folder}/results.md, results.json, trajectories.png, avoidance.png")
