"""Seed 000's Table 1 regenerated: fuzzy Q-iteration against grid Q-learning on the two-robot rendezvous.

    python -m experiments.table env=rendezvous [study.random_starts=20 study.seed=0]

Rows (``marl.fuzzy`` on ``robots.rendezvous``, with the env group's model: step, mass, damping, cores, goal):

- fuzzy Q-iteration, triangular memberships, gamma 0.96 (the seed's Run 1); Gaussian memberships at
  gamma 0.96 and gamma 0.8 (the seed's tennis-court run); xi = 0.05 for all. Each solution is scored
  with the seed's policy (the memberships' interpolation of every core's best force) and with that
  policy under ``marl.fuzzy.RolloutSynchroniser`` (a faster robot dawdles to arrive with the other).
- the seed's "modified WoLF-PHC": fuzzy Q-iteration sweeps, each followed by a WoLF policy step at
  every core (``wolf_fuzzy_q_iteration``, run until the mixed policy has settled on the greedy one);
  scored by the mixed policy's mean force, alone and synchronised.
- the seed's grid world: positions only, one cell per step, 7 x 8 cells of 30 cm (a 2.1 m x 2.4 m
  court) and 42 x 48 cells of 5 cm on the same court; solved by grid Q-iteration (to xi) and by the
  seed's 24 trials of Q-learning; both robots synchronised. The starts are the model's starts with
  positions scaled onto the court; one move counts as one step T.
- a crisp grid on the real model (x, y at 7 x 8 or 42 x 48, vx, vy at 5 x 5 cells), Q-iteration, greedy.

Every policy runs in ``RendezvousEnv`` (pymunk) from the env's start s0 (Run 1 by default) and from
``random_starts`` random states (positions uniform in the arena, speeds uniform in +-1 m/s, drawn with
``seed``); reported: the arrival-time difference (s, both arrived), the larger final distance to the
origin (m), the time taken (s) and the success rate (both robots arrived). ``random_starts=0`` scores
from s0 only (the quick mode the tests use).

Writes DIR/results.md (ours beside the seed's numbers, and generated lines on where they disagree),
DIR/results.json (every number, the random starts included) and DIR/paths_triangular.png,
DIR/paths_gaussian.png (the seed's Figs 6 and 10: both robots' paths from s0, positions and velocities).
"""

from __future__ import annotations

import json
import math
import multiprocessing
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from controllers.errors import ConfigError
from experiments import configs
from experiments.plots import plt
from experiments.schema import typed
from experiments.stats import fmt_mean, fmt_rate
from experiments.tasks.rendezvous import cores
from marl.fuzzy import (
    FuzzyQ,
    FuzzyWoLFPHC,
    GaussianPartition,
    GridQ,
    Partition,
    RolloutSynchroniser,
    TriangularPartition,
    UniformGrid,
    WoLFConfig,
    fuzzy_q_iteration,
    grid_q_iteration,
    grid_q_learning,
    one_cell_moves,
    wolf_fuzzy_q_iteration,
)
from robots.rendezvous import RendezvousConfig, RendezvousEnv, RendezvousModel, run_episode

XI = 0.05  # the seed's stopping threshold on ||theta_{l+1} - theta_l||_inf
RANDOM_SPEED = 1.0  # m/s: random starts draw each velocity component uniformly in +-this
COURT = (1.05, 1.2)  # m, half extents of the seed's grid world: 7 x 8 cells of 30 cm
CELL_GRIDS = ((7, 8), (42, 48))
GRID_TRIALS = 24  # the seed's Q-learning trials
CELL_MAX_STEPS = 100  # moves per cell-world episode (and the synchroniser's horizon): 2x the 42 x 48 diameter
GAUSSIAN_SUPPORT = 3  # memberships kept per dimension
WOLF = WoLFConfig(gamma=0.96, delta_w=0.02, delta_l=0.08)
WOLF_MAX_SWEEPS = 3000
TENNIS_START = (-10.0, -12.0, -7.0, 16.0, 21.0, 11.0, 13.0, -4.0)  # the seed's tennis-court s0

BatchPolicy = Callable[[np.ndarray], np.ndarray]  # one robot's states (B, 4) -> its forces or force indices (B, ...)
ALONE = "synchronise=false"  # the learned policies alone: each robot acts from its own state
SYNCED = "synchronise=true (+ synchroniser)"  # the CLI's default: the rollout synchroniser on top


class Independent:
    """The env policy obs (8,) -> (2, ...): each robot acts from its own 4-dim state (the controller call shape)."""

    def __init__(self, base: BatchPolicy) -> None:
        self.base = base

    def act(self, obs: np.ndarray, info: Any = None) -> np.ndarray:
        return np.asarray(self.base(np.asarray(obs).reshape(2, 4)))

    def reset(self) -> None:
        pass


class Synchronised:
    """Two copies of ``base`` under the rollout synchroniser: obs (8,) -> forces (2, 2), arriving together."""

    def __init__(self, base: BatchPolicy, model: RendezvousModel, horizon: int) -> None:
        self.model = model
        self.sync = RolloutSynchroniser([base, base], [model.robot_force_transition] * 2, [model.forces] * 2, horizon)

    def act(self, obs: np.ndarray, info: Any = None) -> np.ndarray:
        active = ~self.model.in_goal(np.asarray(obs).reshape(2, 4))
        return np.stack(self.sync([obs[:4], obs[4:]], active=active))

    def reset(self) -> None:
        pass


@dataclass
class RendezvousStudySchema:
    module: str = "experiments.studies.rendezvous"
    random_starts: int = 20  # extra random start states the policies are also scored from
    seed: int = 0


@dataclass(frozen=True)
class SeedNumbers:
    """What the seed reports for a row (text, as the seed gives ranges and words, not a table)."""

    iterations: str = "—"
    accuracy: str = "—"
    training: str = "—"


SEED_FUZZY = SeedNumbers("≈330 (310 in Figs 4-5)", "ξ = 5 cm", "similar to grid 7×8")
SEED_TENNIS = SeedNumbers("≈250", "ξ = 5 cm", "—")
SEED_GRID_7X8 = SeedNumbers("24 trials", "one cell, ≈30 cm", "similar to fuzzy")
SEED_GRID_42X48 = SeedNumbers("—", "5 cm", "6× the 7×8's, 160 s")


class Clock:
    """Progress lines with the seconds since the table started."""

    def __init__(self) -> None:
        self.started = time.perf_counter()

    def log(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.started:6.1f} s] {text}", flush=True)


@dataclass
class Setting:
    """What every row shares: the model, the envs the policies run in (by action kind), the start states."""

    config: RendezvousConfig
    model: RendezvousModel
    envs: dict[str, RendezvousEnv]  # "force" and "index"
    starts: np.ndarray  # (random_starts, 8)
    seed: int
    clock: Clock


def check(table: DictConfig) -> None:
    """Refuse bad table keys (``study.<key>``) before anything runs."""
    cfg = typed(table.study, RendezvousStudySchema, "study")
    configs.env_config(table.env)
    for key in ("random_starts", "seed"):
        value = getattr(cfg, key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError(f"study.{key}", f"must be an integer >= 0 (got {value!r})")


def draw_starts(config: RendezvousConfig, n: int, seed: int) -> np.ndarray:
    """``n`` random 8-dim starts: positions uniform in the arena, velocities uniform in +-RANDOM_SPEED."""
    bx, by = config.bounds  # type: ignore[misc]
    v = min(RANDOM_SPEED, config.velocity_bound)
    high = np.array([bx, by, v, v, bx, by, v, v])
    return np.random.default_rng(seed).uniform(-high, high, size=(n, 8))


# -- scoring ------------------------------------------------------------------------------------

METRICS = ("arrival_time_difference_s", "final_distance_max_m", "time_s", "success")


def pick(episode: dict[str, Any]) -> dict[str, Any]:
    """The table's metrics of one episode."""
    return {k: episode[k] for k in (*METRICS, "arrival_time_s", "final_distance_m", "steps")}


def summarise(episodes: Sequence[dict[str, Any]]) -> dict[str, Any] | None:
    """Means over episodes; the arrival gap over the episodes where both robots arrived."""
    if not episodes:
        return None
    gaps = [e["arrival_time_difference_s"] for e in episodes if e["success"]]
    return {
        "arrival_time_difference_s": float(np.mean(gaps)) if gaps else float("nan"),
        "final_distance_max_m": float(np.mean([e["final_distance_max_m"] for e in episodes])),
        "time_s": float(np.mean([e["time_s"] for e in episodes])),
        "success": float(np.mean([e["success"] for e in episodes])),
        "episodes": len(episodes),
    }


def score_env(setting: Setting, policy: Any, forces: bool) -> tuple[dict[str, Any], dict[str, Any]]:
    """(row metrics, the s0 episode with its path) of a policy in the pymunk env (its force or index variant)."""
    env = setting.envs["force" if forces else "index"]
    first = run_episode(env, policy)
    runs = [pick(run_episode(env, policy, start=s)) for s in setting.starts]
    return {"s0": pick(first), "random": summarise(runs), "random_runs": runs}, first


def training(result: FuzzyQ | GridQ, unit: str = "iterations") -> dict[str, Any]:
    """How a solve went: iterations, convergence, time per iteration, total training time."""
    total = result.setup_time_s + result.iteration_time_s
    return {
        "iterations": result.iterations,
        "unit": unit,
        "converged": bool(result.converged),
        "first_change": float(result.changes[0]) if result.changes else None,
        "per_iteration_s": result.iteration_time_s / max(result.iterations, 1),
        "training_s": total,
    }


def make_row(label: str, policy: str, world: str, size: str, seed: SeedNumbers, **fields: Any) -> dict[str, Any]:
    return {"label": label, "policy": policy, "world": world, "size": size, "seed": vars(seed), **fields}


# -- fuzzy rows ---------------------------------------------------------------------------------


def fuzzy_pair(
    setting: Setting, label: str, base: BatchPolicy, train: dict[str, Any], seed: SeedNumbers, gamma: float, name: str
) -> tuple[list[dict[str, Any]], dict[str, dict[str, Any]]]:
    """The interpolated and synchronised rows of one fuzzy solution, and their s0 episodes."""
    rows, episodes = [], {}
    size = "×".join(str(len(c)) for c in cores(setting.config)) + " cores"
    for policy_name, policy in (
        (f"{name}, {ALONE}", Independent(base)),
        (f"{name}, {SYNCED}", Synchronised(base, setting.model, setting.config.max_steps)),
    ):
        metrics, first = score_env(setting, policy, forces=True)
        rows.append(make_row(label, policy_name, "model", size, seed, gamma=gamma, **train, **metrics))
        episodes[policy_name] = first
        s0 = metrics["s0"]
        setting.clock.log(
            f"{label}, {policy_name}: from s0 success {s0['success']}, gap {s0['arrival_time_difference_s']:.2f} s, "
            f"distance {s0['final_distance_max_m']:.3f} m, time {s0['time_s']:.1f} s"
        )
    return rows, episodes


def fuzzy_rows(
    setting: Setting, label: str, partition: Partition, gamma: float, seed: SeedNumbers, tennis: bool = False
) -> tuple[list[dict[str, Any]], dict[str, dict[str, Any]]]:
    """Fuzzy Q-iteration with ``partition`` at ``gamma``, scored interpolated and synchronised."""
    model = setting.model
    result = fuzzy_q_iteration(partition, model.n_actions, model.robot_transition, gamma, XI)
    train = training(result)
    setting.clock.log(
        f"{label}: {result.iterations} iterations (converged {result.converged}), "
        f"{train['per_iteration_s'] * 1e3:.1f} ms/iteration, {train['training_s']:.2f} s"
    )

    def base(x: np.ndarray) -> np.ndarray:
        return result.interpolated_action(x, model.forces)

    rows, episodes = fuzzy_pair(setting, label, base, train, seed, gamma, "interpolated")
    if tennis:
        start = scaled_tennis_start(setting.config)
        for row, policy in zip(rows, (Independent(base), Synchronised(base, model, setting.config.max_steps))):
            row["tennis_start_scaled"] = start.tolist()
            row["tennis_s0"] = pick(run_episode(setting.envs["force"], policy, start=start))
    return rows, episodes


def scaled_tennis_start(config: RendezvousConfig) -> np.ndarray:
    """The seed's tennis-court s0 scaled into the model's bounds (its largest position and speed onto them)."""
    s = np.array(TENNIS_START)
    high = config.state_high()
    pos, vel = np.abs(s[[0, 1, 4, 5]]).max(), np.abs(s[[2, 3, 6, 7]]).max()
    scale = np.where(np.isin(np.arange(8), [0, 1, 4, 5]), high[0] / pos, high[2] / vel)
    return np.clip(s * scale, -high, high)


def solve_wolf(config: RendezvousConfig) -> tuple[FuzzyQ, FuzzyWoLFPHC]:
    """Fuzzy Q-iteration sweeps with a WoLF-PHC policy step each, until the mixed policy has settled.

    Top level, so that it runs in a worker process beside the other rows (it takes the longest).
    """
    model = RendezvousModel(config)
    partition = TriangularPartition(cores(config))
    return wolf_fuzzy_q_iteration(
        partition, model.n_actions, model.robot_transition, XI, WOLF, max_iterations=WOLF_MAX_SWEEPS, settle_policy=True
    )


def wolf_rows(setting: Setting, result: FuzzyQ, learner: FuzzyWoLFPHC) -> list[dict[str, Any]]:
    """The WoLF-PHC solution scored by its mixed policy's mean force, alone and synchronised."""
    model, partition = setting.model, result.partition
    train = training(result)
    theta_done = next((k + 1 for k, c in enumerate(result.changes) if c <= XI), None)
    greedy = learner.pi[np.arange(partition.n_cores), result.theta.argmax(axis=1)]
    train["wolf"] = {
        "delta_w": WOLF.delta_w,
        "delta_l": WOLF.delta_l,
        "theta_converged_sweeps": theta_done,
        "min_greedy_probability": float(greedy.min()),
    }
    setting.clock.log(
        f"WoLF-PHC: theta converged after {theta_done} sweeps, the policy settled after {result.iterations} "
        f"(converged {result.converged}), {train['per_iteration_s'] * 1e3:.1f} ms/sweep, {train['training_s']:.2f} s"
    )

    def base(x: np.ndarray) -> np.ndarray:
        return partition.interpolate(np.atleast_2d(x), learner.pi) @ model.forces

    rows, _ = fuzzy_pair(setting, WOLF_LABEL, base, train, SEED_FUZZY, WOLF.gamma, "mixed-policy mean force")
    return rows


# -- trivial rows -------------------------------------------------------------------------------


class RandomForces:
    """Each robot a uniformly random force of the 25 at every step (seeded)."""

    def __init__(self, forces: np.ndarray, seed: int) -> None:
        self.forces, self.seed = forces, seed
        self.rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray, info: Any = None) -> np.ndarray:
        return self.forces[self.rng.integers(len(self.forces), size=2)]

    def reset(self) -> None:
        pass


def trivial_rows(setting: Setting) -> list[dict[str, Any]]:
    """A constant action (no force), random forces, and the triangular solution's untrained start (θ = 0)."""
    model = setting.model
    partition = TriangularPartition(cores(setting.config))
    untrained = FuzzyQ(partition, np.zeros((partition.n_cores, model.n_actions)), 0.96)

    def zero(x: np.ndarray) -> np.ndarray:
        return np.zeros((len(np.atleast_2d(x)), 2))

    def unlearnt(x: np.ndarray) -> np.ndarray:
        return untrained.interpolated_action(x, model.forces)

    rows = []
    for label, policy in (
        ("constant action: no force", Independent(zero)),
        (f"random forces (rng seed {setting.seed})", RandomForces(model.forces, setting.seed)),
        ("untrained: triangular θ = 0 (every core's first force)", Independent(unlearnt)),
    ):
        metrics, _ = score_env(setting, policy, forces=True)
        train = {"iterations": 0, "unit": "none", "converged": True, "per_iteration_s": 0.0, "training_s": 0.0}
        rows.append(make_row(label, ALONE, "model", "—", SeedNumbers(), gamma=None, **train, **metrics))
        s0 = metrics["s0"]
        setting.clock.log(f"{label}: from s0 success {s0['success']}, distance {s0['final_distance_max_m']:.3f} m")
    return rows


# -- the seed's grid world ----------------------------------------------------------------------


def court_starts(setting: Setting) -> tuple[np.ndarray, np.ndarray]:
    """s0's and the random starts' positions, (2, 2) and (n, 2, 2), scaled from the arena onto the court."""
    scale = np.array(COURT) / np.array(setting.config.bounds)
    s0 = np.array(setting.config.start)[[0, 1, 4, 5]].reshape(2, 2) * scale
    rnd = setting.starts[:, [0, 1, 4, 5]].reshape(-1, 2, 2) * scale
    return s0, rnd


def cell_episode(
    result: GridQ, transition: Callable, n_moves: int, starts: np.ndarray, step_s: float
) -> dict[str, Any]:
    """Both robots from their start cells under the synchronised greedy grid policy (one move per step)."""
    grid = result.grid

    def base(x: np.ndarray) -> np.ndarray:
        return np.atleast_1d(result.greedy_action(x))

    sync = RolloutSynchroniser([base, base], [transition] * 2, [np.arange(n_moves)] * 2, horizon=CELL_MAX_STEPS)
    xs = [grid.centres[grid.index(s[None])[0]] for s in starts]
    arrived: list[int | None] = [0 if result.goal[grid.index(x[None])[0]] else None for x in xs]
    steps = 0
    while None in arrived and steps < CELL_MAX_STEPS:
        steps += 1
        actions = sync(xs, active=[a is None for a in arrived])
        for i in range(2):
            if arrived[i] is None:
                nxt, _, terminal = transition(xs[i][None], np.atleast_1d(actions[i]))
                xs[i] = nxt[0]
                arrived[i] = steps if terminal[0] else None
    times = [float("nan") if a is None else a * step_s for a in arrived]
    distances = [float(np.hypot(*x)) for x in xs]
    return {
        "arrival_time_s": times,
        "arrival_time_difference_s": abs(times[0] - times[1]),
        "final_distance_m": distances,
        "final_distance_max_m": max(distances),
        "time_s": steps * step_s,
        "steps": steps,
        "success": None not in arrived,
    }


def cell_rows(setting: Setting) -> list[dict[str, Any]]:
    """The seed's one-cell-move grid world at 7 x 8 and 42 x 48 cells: Q-iteration and 24 Q-learning trials."""
    s0, rnd = court_starts(setting)
    step_s = setting.config.step_s
    rows = []
    for nx, ny in CELL_GRIDS:
        grid = UniformGrid([-COURT[0], -COURT[1]], list(COURT), [nx, ny])
        transition, moves = one_cell_moves(grid, goal=[0.0, 0.0])
        solved = grid_q_iteration(grid, len(moves), transition, 0.96, XI, goal=[0.0, 0.0], rest_action=0)
        learned = grid_q_learning(
            grid,
            len(moves),
            transition,
            lambda rng: s0[int(rng.integers(2))],
            0.96,
            episodes=GRID_TRIALS,
            alpha=0.5,
            epsilon=0.2,
            max_steps=2000,
            goal=[0.0, 0.0],
            rest_action=0,
            seed=setting.seed,
        )
        seed = SEED_GRID_7X8 if (nx, ny) == CELL_GRIDS[0] else SEED_GRID_42X48
        cell = f"{grid.width[0] * 100:.0f}×{grid.width[1] * 100:.0f} cm"
        for name, result, unit in (("Q-iteration", solved, "iterations"), ("Q-learning", learned, "trials")):
            runs = [cell_episode(result, transition, len(moves), s, step_s) for s in rnd]
            first = cell_episode(result, transition, len(moves), s0, step_s)
            metrics = {"s0": first, "random": summarise(runs), "random_runs": runs}
            label = f"grid {name}, {nx}×{ny} one-cell world"
            train = training(result, unit)
            size = f"{grid.n_cells} cells of {cell}"
            rows.append(make_row(label, "greedy + synchroniser", "court", size, seed, gamma=0.96, **train, **metrics))
            setting.clock.log(
                f"{label}: {result.iterations} {unit}, {train['training_s']:.3f} s; from s0 success "
                f"{first['success']}, distance {first['final_distance_max_m']:.3f} m"
            )
    return rows


# -- a crisp grid on the real model -------------------------------------------------------------


def model_grid_rows(setting: Setting) -> list[dict[str, Any]]:
    """Grid Q-iteration over (x, y, vx, vy) cells of the continuous model, scored greedily in the env."""
    config, model = setting.config, setting.model
    bx, by = config.bounds  # type: ignore[misc]
    v = config.velocity_bound
    rows = []
    for nx, ny in CELL_GRIDS:
        grid = UniformGrid([-bx, -by, -v, -v], [bx, by, v, v], [nx, ny, 5, 5])
        goal = [0.0, 0.0, 0.0, 0.0]
        result = grid_q_iteration(grid, model.n_actions, model.robot_transition, 0.96, XI, goal, model.rest_action)

        metrics, _ = score_env(setting, Independent(result.greedy_action), forces=False)
        label = f"grid Q-iteration, {nx}×{ny}×5×5 on the model"
        train = training(result)
        size = f"{grid.n_cells} cells"
        rows.append(make_row(label, "greedy", "model", size, SeedNumbers(), gamma=0.96, **train, **metrics))
        s0 = metrics["s0"]
        setting.clock.log(
            f"{label}: {result.iterations} iterations, {train['training_s']:.2f} s; from s0 success {s0['success']}, "
            f"distance {s0['final_distance_max_m']:.3f} m"
        )
    return rows


# -- output -------------------------------------------------------------------------------------


def number(value: Any, digits: int = 3) -> str:
    """A table cell: — for missing, yes/no for booleans, ``digits`` decimals (two significant ones if smaller)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if 0 < abs(value) < 10**-digits:
        return f"{value:.2g}"
    return f"{value:.{digits}f}"


COLUMNS = (
    "row",
    "policy",
    "world",
    "cells / cores",
    "iterations",
    "seed's iterations",
    "ms / iteration",
    "training (s)",
    "seed's training",
    "s0: arrival gap (s)",
    "s0: final distance (m)",
    "seed's accuracy",
    "s0: time (s)",
    "s0: success",
    "random: arrival gap (s)",
    "random: final distance (m)",
    "random: time (s)",
    "random: success",
)


def table_line(row: dict[str, Any]) -> str:
    s0 = row["s0"]
    iterations = f"{row['iterations']}" + ("" if row["converged"] or row["unit"] == "trials" else " (not converged)")
    if row["unit"] == "trials":
        iterations += " trials"
    if row["unit"] == "none":
        iterations = "—"
    runs = row.get("random_runs") or []
    gaps = [e["arrival_time_difference_s"] for e in runs if e["success"]]
    cells = [
        row["label"],
        row["policy"],
        row["world"],
        row["size"],
        iterations,
        row["seed"]["iterations"],
        number(row["per_iteration_s"] * 1e3, 2),
        number(row["training_s"], 2),
        row["seed"]["training"],
        number(s0["arrival_time_difference_s"], 2),
        number(s0["final_distance_max_m"]),
        row["seed"]["accuracy"],
        number(s0["time_s"], 1),
        number(bool(s0["success"])),
        fmt_mean(gaps, ".2f"),
        fmt_mean([e["final_distance_max_m"] for e in runs], ".3f"),
        fmt_mean([e["time_s"] for e in runs], ".1f"),
        fmt_rate(sum(bool(e["success"]) for e in runs), len(runs)),
    ]
    return "| " + " | ".join(cells) + " |"


def find(rows: list[dict[str, Any]], label: str, policy: str | None = None) -> dict[str, Any]:
    return next(r for r in rows if r["label"] == label and (policy is None or r["policy"] == policy))


def contraction_bound(row: dict[str, Any]) -> int:
    """The most iterations a gamma-contraction can take to a change <= xi: 1 + ceil(log(xi / change_0) / log gamma)."""
    first = row["first_change"] or 1.0
    return 1 + max(0, math.ceil(math.log(XI / first) / math.log(row["gamma"])))


def tennis_summary(rows: list[dict[str, Any]]) -> str:
    """The gamma 0.8 rows' episodes from the scaled tennis-court start, in words."""
    parts = []
    for row in rows:
        if "tennis_s0" in row:
            e = row["tennis_s0"]
            outcome = "both arrive" if e["success"] else "not both arrive"
            parts.append(
                f"{row['policy']}: {outcome}, gap {number(e['arrival_time_difference_s'], 1)} s, "
                f"{e['final_distance_max_m']:.3f} m, {e['time_s']:.1f} s"
            )
    return "; ".join(parts)


def disagreements(rows: list[dict[str, Any]], config: RendezvousConfig) -> list[str]:
    """Generated lines on where our numbers and the seed's differ."""
    lines = []
    for label, seed_count in ((TRIANGULAR, 330), (GAUSSIAN_08, 250)):
        row = find(rows, label)
        lines.append(
            f"- Iterations, {label}: ours {row['iterations']}, the seed's ≈{seed_count}. The rewards are -1 or 0, "
            f"so the first change is {row['first_change']:g} and a γ = {row['gamma']:g} contraction reaches "
            f"ξ = {XI:g} within {contraction_bound(row)} iterations; ≈{seed_count} cannot follow from the seed's "
            f"own γ and ξ."
        )
    wolf = find(rows, WOLF_LABEL)
    settled = f"settled after {wolf['iterations']}" if wolf["converged"] else f"had not settled by {wolf['iterations']}"
    lines.append(
        f"- WoLF-PHC: θ follows fuzzy Q-iteration and converges after {wolf['wolf']['theta_converged_sweeps']} sweeps; "
        f"the mixed policy (δ_w {WOLF.delta_w:g}, δ_l {WOLF.delta_l:g}; the seed gives none) {settled} sweeps, "
        f"i.e. until every core puts >= 1 - ξ on its greedy action. The seed's ≈330 is of the order of such policy "
        f"sweeps, not of θ's."
    )
    tri = find(rows, TRIANGULAR, f"interpolated, {ALONE}")
    sync = find(rows, TRIANGULAR, f"interpolated, {SYNCED}")
    lines.append(
        f"- Accuracy: from s0 the triangular policy ends {tri['s0']['final_distance_max_m']:.3f} m from the origin "
        f"(synchronised {sync['s0']['final_distance_max_m']:.3f} m), against the seed's 5 cm. The seed equates "
        f"accuracy with ξ, a bound on the change of θ, not a distance; here the distance is set by the arrival "
        f"tolerance (goal_radius {config.goal_radius:g} m at speed <= {config.goal_speed:g} m/s)."
    )
    gap = number(tri["s0"]["arrival_time_difference_s"], 1)
    mean_gap = number((tri["random"] or {}).get("arrival_time_difference_s"), 2)
    synced = number(sync["s0"]["arrival_time_difference_s"], 1)
    lines.append(
        f"- Arriving together: the seed's interpolated policy alone arrives {gap} s apart from s0 (random starts: "
        f"{mean_gap} s on average); the seed claims implicit coordination, but each robot's Q-function knows only "
        f"its own state. With the rollout synchroniser the gap is {synced} s."
    )
    small, large = (find(rows, f"grid Q-iteration, {nx}×{ny} one-cell world") for nx, ny in CELL_GRIDS)
    ratio = large["training_s"] / max(small["training_s"], 1e-9)
    lines.append(
        f"- Grid world: 7×8 ends {small['s0']['final_distance_max_m']:.3f} m from the origin (the goal cells' "
        f"centres; the seed: one cell, 30 cm), 42×48 {large['s0']['final_distance_max_m']:.3f} m (the seed: 5 cm). "
        f"Training 42×48 takes {ratio:.0f}× the 7×8's time by Q-iteration ({large['training_s']:.3f} s against "
        f"{small['training_s']:.4f} s; the seed: 6×, 160 s): the table is tiny on today's hardware."
    )
    for nx, ny in CELL_GRIDS:
        row = find(rows, f"grid Q-learning, {nx}×{ny} one-cell world")
        lines.append(
            f"- {GRID_TRIALS} Q-learning trials on {nx}×{ny}: from s0 "
            f"{'both robots reach the goal' if row['s0']['success'] else 'the greedy policy does not reach the goal'}"
            f" (random starts: success {number((row['random'] or {}).get('success'), 2)}); the seed reports its "
            f"7×8 Q-table converged after 24 trials."
        )
    lines.append(
        f"- Tennis court: the seed's s0 {list(TENNIS_START)} lies outside the model's bounds (positions to 21 m, "
        f"speeds to 16 m/s against ±{config.bounds[0]:g} m, ±{config.velocity_bound:g} m/s; the largest force "  # type: ignore[index]
        f"reaches {config.terminal_speed:.1f} m/s), so the Gaussian rows run from Run 1's s0. From the tennis s0 "
        f"scaled into the bounds (results.json), γ 0.8: {tennis_summary(rows)}."
    )
    return lines


def coordination_lines(rows: list[dict[str, Any]]) -> list[str]:
    """Generated lines on which rows show learned coordination and which the synchroniser's."""
    lines = []
    for label in (TRIANGULAR, GAUSSIAN_096, GAUSSIAN_08, WOLF_LABEL):
        pair = [r for r in rows if r["label"] == label]
        alone = next(r for r in pair if r["policy"].endswith(ALONE))
        synced = next(r for r in pair if r["policy"].endswith(SYNCED))
        parts = []
        for name, row in (("alone (synchronise=false)", alone), ("with the synchroniser", synced)):
            runs = row["random_runs"]
            gaps = [e["arrival_time_difference_s"] for e in runs if e["success"]]
            both = sum(bool(e["success"]) for e in runs)
            parts.append(
                f"{name} {number(row['s0']['arrival_time_difference_s'], 2)} s apart from s0, "
                f"{fmt_mean(gaps, '.2f')} s from the random starts where both arrive ({both}/{len(runs)})"
            )
        lines.append(f"- {label}: {'; '.join(parts)}.")
    lines.append(
        "- So the synchronise=false rows are what the learned policies do by themselves: each robot's policy is a "
        "function of its own state only, and whatever arrival gap is left there is the learned result. The "
        "synchronise=true rows' small gaps are the synchroniser's: it rolls both policies forward in the model "
        "and holds back the robot that would arrive first. Learning gives the way to the origin; the timing "
        "comes from the synchroniser."
    )
    return lines


def markdown(rows: list[dict[str, Any]], cfg: RendezvousStudySchema, config: RendezvousConfig) -> str:
    head = [
        f"Seed 000's Table 1 on the two-robot rendezvous: ξ = {XI:g}, step {config.step_s:g} s, s0 = "
        f"{list(config.start)}; {cfg.random_starts} random starts (seed {cfg.seed}, speeds ±{RANDOM_SPEED:g} m/s). "
        "Arrival gap: over the episodes where both robots arrived; final distance: the farther robot's; the "
        "one-cell world counts one move as one step and starts from the same states scaled onto its "
        f"{2 * COURT[0]:g} m × {2 * COURT[1]:g} m court.",
        "",
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
    ]
    body = [table_line(r) for r in rows]
    notes = [
        "",
        "Means over the random starts carry ± the half-width of their 95% Student-t interval; success counts "
        "carry 95% Wilson intervals. The trivial rows (no force, random forces, θ = 0) run alone.",
        "",
        "Which results show learned coordination and which the synchroniser's:",
        "",
        *coordination_lines(rows),
        "",
        "Where we disagree with the seed:",
        "",
        *disagreements(rows, config),
    ]
    return "\n".join(head + body + notes) + "\n"


def plot_paths(episodes: dict[str, dict[str, Any]], step_s: float, path: Path, title: str) -> None:
    """x-y paths of both robots (every policy), and the first policy's positions and velocities against time."""
    fig, axes = plt.subplots(1, 3, figsize=(16, 5))
    styles = ("-", "--", ":")
    for (name, episode), style in zip(episodes.items(), styles):
        p = episode["path"]
        for i, colour in enumerate(("tab:blue", "tab:red")):
            axes[0].plot(p[:, 4 * i], p[:, 4 * i + 1], style, color=colour, label=f"robot {i + 1}, {name}")
            axes[0].plot(p[0, 4 * i], p[0, 4 * i + 1], "o", color=colour)
    axes[0].plot(0, 0, "k*", markersize=12)
    axes[0].set(xlabel="x (m)", ylabel="y (m)", title="paths from s0")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[0].legend(fontsize=7)
    name, episode = next(iter(episodes.items()))
    p = episode["path"]
    t = np.arange(len(p)) * step_s
    names = ("x1", "y1", "vx1", "vy1", "x2", "y2", "vx2", "vy2")
    for k in range(8):
        ax = axes[1] if k % 4 < 2 else axes[2]
        ax.plot(t, p[:, k], "-" if k < 4 else "--", label=names[k])
    axes[1].set(xlabel="time (s)", ylabel="position (m)", title=f"positions, {name}")
    axes[2].set(xlabel="time (s)", ylabel="velocity (m/s)", title=f"velocities, {name}")
    for ax in axes[1:]:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def clean(value: Any) -> Any:
    """JSON-safe: numpy to Python, NaN to None, paths dropped."""
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items() if k != "path"}
    if isinstance(value, list | tuple):
        return [clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return clean(value.tolist())
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return None if math.isnan(value) else float(value)
    return value


TRIANGULAR = "fuzzy Q-iteration, triangular, γ 0.96"
GAUSSIAN_096 = "fuzzy Q-iteration, Gaussian, γ 0.96"
GAUSSIAN_08 = "fuzzy Q-iteration, Gaussian, γ 0.8"
WOLF_LABEL = "WoLF-PHC over fuzzy Q-iteration, triangular"


def fuzzy_table(
    setting: Setting, c: list[tuple[float, ...]]
) -> tuple[list[dict[str, Any]], dict[str, dict[str, Any]], dict[str, dict[str, Any]]]:
    """The fuzzy Q-iteration rows (triangular, Gaussian at both gammas) and the two plots' s0 episodes."""
    rows, tri_paths = fuzzy_rows(setting, TRIANGULAR, TriangularPartition(c), 0.96, SEED_FUZZY)
    gaussian = GaussianPartition(c, support=GAUSSIAN_SUPPORT)
    more, _ = fuzzy_rows(setting, GAUSSIAN_096, gaussian, 0.96, SeedNumbers())
    rows += more
    more, gauss_paths = fuzzy_rows(setting, GAUSSIAN_08, gaussian, 0.8, SEED_TENNIS, tennis=True)
    return rows + more, tri_paths, gauss_paths


def run(table: DictConfig, folder: Path) -> None:
    """Solve, score and write every row (see the module docstring)."""
    cfg = typed(table.study, RendezvousStudySchema, "study")
    task, env_cfg = configs.env_config(table.env)
    clock = Clock()
    config = task.robot_config(env_cfg)
    starts = draw_starts(config, int(cfg.random_starts), int(cfg.seed))
    envs = {kind: RendezvousEnv(replace(config, random_start=False, action=kind)) for kind in ("force", "index")}
    setting = Setting(config, RendezvousModel(config), envs, starts, int(cfg.seed), clock)
    clock.log(f"rendezvous table: s0 {list(config.start)}, {cfg.random_starts} random starts; writing {folder}")
    c = cores(config)
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        wolf = pool.submit(solve_wolf, config)  # on the second core, beside the rows below
        rows, tri_paths, gauss_paths = fuzzy_table(setting, c)
        grids = cell_rows(setting) + model_grid_rows(setting)
        rows += wolf_rows(setting, *wolf.result())
    rows += grids + trivial_rows(setting)
    text = markdown(rows, cfg, config)
    print(text)
    (folder / "results.md").write_text(text)
    payload = {"random_starts": setting.starts, "xi": XI, "start": list(config.start), "rows": rows}
    (folder / "results.json").write_text(json.dumps(clean(payload), indent=2, ensure_ascii=False) + "\n")
    plot_paths(tri_paths, config.step_s, folder / "paths_triangular.png", f"{TRIANGULAR} (seed's Fig. 6)")
    plot_paths(gauss_paths, config.step_s, folder / "paths_gaussian.png", f"{GAUSSIAN_08} (seed's Fig. 10)")
    clock.log(f"wrote {folder}/results.md, results.json, paths_triangular.png, paths_gaussian.png")
