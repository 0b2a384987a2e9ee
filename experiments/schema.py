"""Structured-config schemas of the entry points, and their registration with Hydra.

Hydra checks types and refuses unknown keys against these dataclasses; ``experiments.configs``
then checks ranges, so a bad value stops the run before any simulation starts. The env,
controller and algorithm schemas are the tasks' and the learners' own: ``register`` is handed
them (``experiments.cli.run``), and stores each under ``<option>_schema`` in its group, the name
the option's yaml lists in its defaults.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from controllers.errors import ConfigError
from marl import CollectorConfig


@dataclass
class ProtocolSchema:
    """An evaluation with a warm-up: the task's default driver for override_s, then the policy for control_s."""

    override_s: float = 300.0
    control_s: float = 300.0
    window_s: float = 100.0  # metrics are taken over the last window_s seconds


@dataclass
class EvaluateSchema:
    env: Any = MISSING
    controller: Any = MISSING
    checkpoint: str | None = None  # a trained policy instead of the controller; its env config comes with it
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)
    episodes: int | None = None  # episodes, seeds seed..seed+episodes-1; None: the task's default
    seed: int = 0
    plots: bool = True
    record: bool = False  # also write DIR/episode.mcap (experiments.recording; open it in Foxglove)


@dataclass
class TrainSchema:
    env: Any = MISSING
    algo: Any = MISSING
    collector: CollectorConfig = field(default_factory=CollectorConfig)
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)
    frames: int = 100_000  # total frames of the run (a resumed run counts those already done)
    seed: int = 0
    resume: str | None = None  # a checkpoint to continue from
    eval_every: int = 20_000  # frames between evaluations (the curve)
    eval_seeds: list[int] = field(default_factory=lambda: [1000])  # the curve's and best.pt's (selection) seeds
    # metrics.json's (reporting) seeds: apart from eval_seeds and from the seeds a run's training envs
    # start from (seed, seed + 1, ... per env), as the ring benchmark's reporting seeds are
    final_eval_seeds: list[int] = field(default_factory=lambda: [100, 101, 102])
    checkpoint_every: int = 50_000  # frames between periodic checkpoints
    progress: bool = True
    # End training at the first check (every callback: a learner's logged block) where the task
    # counts its greedy policy as solved (Task.solved: every warehouse path a shortest one).
    stop_when_solved: bool = False


@dataclass
class CompareSchema:
    env: Any = MISSING
    controllers: dict[str, Any] = field(default_factory=dict)
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)
    seed: int = 0
    plots: bool = True


@dataclass
class BenchSchema:
    env: Any = MISSING
    steps: int = 5000  # timed steps for each loop
    warmup_steps: int = 500  # untimed steps first, so every loop starts in moving traffic
    seed: int = 0
    record: bool = False  # what an MCAP recording costs an evaluation (for the tasks that time it)
    repeats: int = 3  # runs of each kind, alternating, the fastest compared (env=ring; record=true)
    vector_rings: int = 8  # env=ring: the rings of the RingVectorEnv timed beside RingEnv
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)  # record=true: the evaluation timed
    # scaling=true: steps/s against vehicle count instead (scaling.png); vehicles: the counts, null: the task's
    scaling: bool = False
    vehicles: list[int] | None = None


@dataclass
class BenchTrainSchema:
    env: Any = MISSING  # the env of the one-agent algorithms
    multi_agent_env: str = MISSING  # the env group option the several-agent algorithms train on
    algos: list[str] = field(default_factory=lambda: ["dqn", "ppo", "shared_ppo", "independent_ppo", "vdn", "qmix"])
    workers: list[int] = field(default_factory=lambda: [1, 2])
    envs_per_worker: list[int] = field(default_factory=lambda: [8])  # cells of 1 worker stepping this many envs
    batched_algos: list[str] = field(
        default_factory=lambda: ["dqn", "ppo", "shared_ppo", "independent_ppo", "vdn", "qmix"]
    )  # the algos those cells run for
    # and, for these off-policy algos, the same cells with the next batch collected during the update
    # (collector.overlap)
    overlapped_algos: list[str] = field(default_factory=lambda: ["dqn"])
    min_frames_per_env: int = 125  # those cells' frames_per_batch: at least this many per env
    seconds: float = 2.0  # timed wall seconds per cell, after its first batch
    env_seconds: float = 1.0  # timed wall seconds of each training env by itself
    sb3: bool = True  # time SB3's PPO on the same env beside tmarl's (with the [sb3] extra)
    algo_overrides: dict[str, list[str]] = field(default_factory=dict)  # per algo, before ``overrides``
    overrides: list[str] = field(default_factory=list)  # applied to each algo's train config
    seed: int = 0


@dataclass
class TableSchema:
    env: Any = MISSING  # the env whose study runs (conf/study/<env>.yaml)
    study: Any = None  # the study's module and its own parameters, checked by the study


@dataclass
class CurvesSchema:
    env: Any = MISSING  # the env group option every run trains on (its name is passed to experiments.train)
    algos: list[str] = field(default_factory=lambda: ["dqn", "double_dqn", "dueling_dqn"])
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    frames: int = 100_000  # per run
    parallel: int = 2  # training runs at once, each in its own process
    overrides: list[str] = field(default_factory=list)  # extra experiments.train overrides for every run
    smooth_episodes: int = 10  # the average reward is over this many most recent training episodes
    eval_seeds: list[int] = field(default_factory=lambda: list(range(10)))  # the final greedy policy's episodes
    # An ordering to test the results against (best first), and what to call it; empty: none.
    expected_order: list[str] = field(default_factory=list)
    expected_order_source: str = ""


@dataclass
class PathSchema:
    env: Any = MISSING
    checkpoint: str | None = None  # a policy trained on a task with paths; its env config comes with it
    start: list[int] = field(default_factory=lambda: [13, 15])  # [row, col] of a free cell
    physical: bool = True  # also drive a pymunk robot along the path and its reverse


ENTRY_POINTS: dict[str, type] = {
    "train_schema": TrainSchema,
    "evaluate_schema": EvaluateSchema,
    "compare_schema": CompareSchema,
    "bench_schema": BenchSchema,
    "bench_train_schema": BenchTrainSchema,
    "table_schema": TableSchema,
    "curves_schema": CurvesSchema,
    "path_schema": PathSchema,
}


def register(
    env_schemas: Mapping[str, type], controller_schemas: Mapping[str, type], algo_schemas: Mapping[str, type]
) -> None:
    """Store every schema Hydra composes against: the entry points', and the given options' per group."""
    cs = ConfigStore.instance()
    for name, node in ENTRY_POINTS.items():
        cs.store(name=name, node=node)
    for group, schemas in (("env", env_schemas), ("controller", controller_schemas), ("algo", algo_schemas)):
        for option, node in schemas.items():
            cs.store(group=group, name=f"{option}_schema", node=node)


def typed(node: Any, schema: type, key: str) -> Any:
    """An untyped node (a study's parameters) as ``schema``'s dataclass; a wrong key or type names ``key.<k>``."""
    try:
        value = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(schema), node))
    except OmegaConfBaseException as error:
        inner = getattr(error, "full_key", "") or ""
        raise ConfigError(
            f"{key}.{inner}" if inner else key, str(getattr(error, "msg", error)).splitlines()[0]
        ) from None
    refuse_non_finite(value, key)
    return value


def refuse_non_finite(value: Any, key: str) -> None:
    """Every float in a config object (dataclasses, lists and dicts of them, nested) finite; else
    ConfigError naming its key. NaN slips through every ``<``/``>`` range check, so it is refused here."""
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ConfigError(key, f"must be a finite number (got {value})")
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            refuse_non_finite(getattr(value, f.name), f"{key}.{f.name}")
    elif isinstance(value, list | tuple):
        for k, item in enumerate(value):
            refuse_non_finite(item, f"{key}[{k}]")
    elif isinstance(value, dict):
        for name, item in value.items():
            refuse_non_finite(item, f"{key}.{name}")
