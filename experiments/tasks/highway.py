"""``env=highway``: seed 004's two-lane highway with IDM traffic and one agent, on SUMO or on highway-env.

A policy is scored over episodes (return, collisions, vehicles passed, speed), with the same
metrics on either backend (``env.backend``), so a policy trained on one simulator can be scored
on the other: the backend is not part of a checkpoint's identity. ``docs/tasks/highway.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from omegaconf import DictConfig
from pettingzoo import ParallelEnv

from controllers import HighwayRules, HighwayRulesParams, Policy
from controllers.errors import ConfigError
from experiments.tasks import register
from experiments.tasks.base import ControllerSpec, Scored, Task
from experiments.tasks.highway_episodes import mean_highway_metrics, run_highway_episode
from marl import caps
from sumo_nets import highway


@dataclass
class HighwayEnvSchema(highway.HighwayConfig):
    name: str = "highway"


@dataclass
class HighwayRulesSchema(HighwayRulesParams):
    """The hand-written highway driver (controllers/highway_rules.py)."""

    name: str = "highway_rules"


def highway_rules(cfg: Any, env: highway.HighwayConfig) -> Policy:
    params = HighwayRulesParams(**{k: v for k, v in vars(cfg).items() if k != "name"})
    return HighwayRules(params, env.step_length, env.max_speed)


HIGHWAY_CONTROLLERS = {"highway_rules": ControllerSpec(HighwayRulesSchema, highway_rules)}


class HighwayTask(Task):
    name = "highway"
    schema = HighwayEnvSchema
    controllers = HIGHWAY_CONTROLLERS
    recorded_family = "highway"
    benchmark = "steps/s on SUMO against the highway-env backend, on the same scenario"

    learner_env_overrides = {"step_info": False}  # TorchRL reads no info: training builds none

    def check(self, cfg: HighwayEnvSchema) -> None:
        check_highway(cfg)
        if cfg.num_agents != 1:
            raise ConfigError(
                "num_agents", f"env=highway has exactly 1 agent (got {cfg.num_agents}); use env=highway_multi"
            )

    def road(self, cfg: HighwayEnvSchema, **overrides: Any) -> highway.HighwayConfig:
        return highway.HighwayConfig(**(self.fields(cfg) | overrides))

    def make_env(self, cfg: HighwayEnvSchema, **overrides: Any) -> Any:
        return highway.HighwayEnv(self.road(cfg, **overrides))

    def offers(self, cfg: HighwayEnvSchema) -> frozenset[str]:
        return frozenset({caps.ONE_AGENT, caps.DISCRETE_ACTIONS})

    def details(self, cfg: HighwayEnvSchema) -> dict[str, Any]:
        # Not the backend: a policy trained on one simulator may be scored on the other.
        return {k: getattr(cfg, k) for k in ("normalise_obs", "sensing_range", "max_speed")}

    def describe_evaluation(self, cfg: Any, label: str, seeds: list[int], protocol: Any) -> str:
        where = f"({cfg.backend} backend, {cfg.traffic} traffic)"
        return f"evaluating {label} on {self.name} {where} over {len(seeds)} episodes"

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        runs, trajectory = [], None
        for seed in seeds:
            env = self.recorded(self.make_env(cfg), recorder)
            try:
                metrics, trajectory = run_highway_episode(env, policy, seed)
            finally:
                env.close()
            runs.append(metrics)
        return {"backend": cfg.backend, "traffic": cfg.traffic, **mean_highway_metrics(runs)}, trajectory

    def plots(self, trajectory: Any, folder: Path, title: str) -> list[str]:
        from experiments.tasks.highway_plots import highway_space_time

        highway_space_time(trajectory, folder / "space_time.png", f"{title}, last episode")
        return ["space_time.png"]

    def tap(self, env: Any, recorder: Any) -> Any:
        from experiments.tasks.highway_recording import HighwayTap

        return HighwayTap(recorder, env.unwrapped.task.cfg, multi=isinstance(env, ParallelEnv))

    def run_metadata(self, cfg: HighwayEnvSchema, protocol: Any) -> dict[str, Any]:
        return {
            "kind": self.recorded_family,
            "step_length": cfg.step_length,
            "backend": cfg.backend,
            "traffic": cfg.traffic,
            "multi": caps.SEVERAL_AGENTS in self.offers(cfg),
        }

    def replay(self, recording: Any, out: Path) -> tuple[dict[str, Any], list[str], bool]:
        from experiments.recording import rebuild
        from experiments.tasks.highway_recording import highway_metrics

        scored, trajectory = highway_metrics(recording)
        run = recording.meta("run")
        title = f"{rebuild.label(recording)} ({run.get('backend')}, {run.get('traffic')}) (replayed)"
        return rebuild.header(recording) | scored, self.plots(trajectory, out, title), True

    scaling_vehicles = (6, 25, 50, 100, 200)

    def bench_scaling(self, cfg: DictConfig, env_cfg: HighwayEnvSchema, vehicles: list[int]) -> list[dict[str, Any]]:
        from experiments.tasks import highway_bench

        return highway_bench.scaling(replace(self.road(env_cfg), backend="sumo"), cfg, vehicles)

    def bench(self, cfg: DictConfig, env_cfg: HighwayEnvSchema, folder: Path) -> dict[str, Any]:
        from experiments.tasks import highway_bench

        return highway_bench.run(replace(self.road(env_cfg), backend="sumo"), cfg)


def check_highway(cfg: HighwayEnvSchema) -> None:
    highway.validate(cfg)


TASK = register(HighwayTask())
