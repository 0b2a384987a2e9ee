"""Tasks as learners see them (TorchRL envs from a picklable factory), and how each is scored.

A ring policy is scored on seed 004's protocol; a highway policy over episodes (return,
collisions, vehicles passed); the robot tasks by their own metrics (experiments.robot_eval,
rendezvous_eval, consensus_eval); CartPole by its mean return.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.wrappers import TransformObservation
from pettingzoo import ParallelEnv
from torchrl.envs import EnvBase, GymWrapper

from controllers import Policy
from experiments import build
from experiments.consensus_eval import avoidance_metrics, protocol_metrics
from experiments.highway_eval import mean_highway_metrics, run_highway_episode
from experiments.protocol import protocol_overrides, ring_metrics, run_episode
from experiments.recording import Recorder, record
from experiments.rendezvous_eval import agent_model, grid_metrics, rendezvous_metrics
from experiments.robot_eval import consensus_metrics, line_follower_metrics, warehouse_metrics
from experiments.schema import (
    ConsensusEnvSchema,
    ObstacleAvoidanceEnvSchema,
    ProtocolSchema,
    RendezvousEnvSchema,
    RendezvousGridEnvSchema,
)
from marl import EnvSource, LearnedPolicy, pettingzoo_env
from robots.consensus import ConsensusProtocol


class TorchRLEnvMaker:
    """Builds one TorchRL env for the task; picklable, so it can start envs in worker processes."""

    def __init__(self, env_cfg: Any) -> None:
        self.env_cfg = env_cfg

    def __call__(self) -> EnvBase:
        env = build.make_env(self.env_cfg)
        if isinstance(env, ParallelEnv):
            return pettingzoo_env(env)
        return GymWrapper(network_view(env), categorical_action_encoding=True, device="cpu")

    def raw(self) -> Any:
        """The task's own Gymnasium env, for learners that step it directly (tabular Q-learning)."""
        return build.make_env(self.env_cfg)


def network_view(env: Any) -> Any:
    """A discrete observation (a cell, a table state) one-hot in float32, as networks take it; others unchanged."""
    space = env.observation_space
    if not isinstance(space, spaces.Discrete | spaces.MultiDiscrete):
        return env
    size = spaces.flatdim(space)

    def one_hot(obs: Any) -> np.ndarray:
        return spaces.flatten(space, obs).astype(np.float32)

    return TransformObservation(env, one_hot, spaces.Box(0.0, 1.0, (size,), np.float32))


def scoring_env(env: Any, policy: Policy) -> Any:
    """The env a policy is scored on: a network's policy sees the observation as it saw it in training."""
    return network_view(env) if isinstance(policy, LearnedPolicy) else env


def env_source(env_cfg: Any) -> EnvSource:
    details = {}
    if build.is_ring(env_cfg):
        keys = ("obs_speed_scale", "obs_gap_scale", "max_accel", "action", "discrete_levels")
        details = {k: getattr(env_cfg, k) for k in keys}
    if build.is_highway(env_cfg):
        # Not the backend: a policy trained on one simulator may be scored on the other.
        details = {k: getattr(env_cfg, k) for k in ("normalise_obs", "sensing_range", "max_speed")}
    model = None
    if isinstance(env_cfg, RendezvousEnvSchema):
        # What the fuzzy parameters mean: a table for other cores or dynamics is refused.
        keys = ("step_s", "mass", "damping", "goal_radius", "goal_speed", "position_cores", "velocity_cores")
        details = {k: getattr(env_cfg, k) for k in keys}
        model = agent_model(build.robot_config(env_cfg))
    if isinstance(env_cfg, RendezvousGridEnvSchema):
        details = {"court": list(env_cfg.court), "cells": list(env_cfg.cells)}
    if isinstance(env_cfg, ObstacleAvoidanceEnvSchema):
        details = {"threshold": env_cfg.threshold}
    maker = TorchRLEnvMaker(env_cfg)
    return EnvSource.probe(maker, env_cfg.name, details, make_raw=maker.raw, model=model)


def make_scored_env(env_cfg: Any, recorder: Recorder | None = None, **overrides: Any) -> Any:
    """The task's env, recording itself into ``recorder`` if one is given (experiments.recording)."""
    env = build.make_env(env_cfg, **overrides)
    return env if recorder is None else record(env, recorder)


def ring_episode(
    env_cfg: Any, policy: Policy, seed: int, protocol: ProtocolSchema, recorder: Recorder | None = None
) -> tuple[dict, Any, str]:
    """One episode of the ring protocol: its metrics, its trajectory, and the .sumocfg it ran."""
    env = make_scored_env(env_cfg, recorder, **protocol_overrides(protocol.override_s, protocol.control_s))
    try:
        trajectory = run_episode(env, policy, seed)
        sumocfg = str(env.simulation.files(trajectory.length).sumocfg)  # for sumo-gui; already built
    finally:
        env.close()
    metrics = ring_metrics(trajectory, protocol.window_s, build.env_idm_params(env_cfg), env_cfg.human.length)
    metrics["return"] = episode_return(trajectory, env_cfg)
    return metrics, trajectory, sumocfg


def highway_episode(env_cfg: Any, policy: Policy, seed: int, recorder: Recorder | None = None) -> tuple[dict, Any]:
    env = make_scored_env(env_cfg, recorder)
    try:
        return run_highway_episode(env, policy, seed)
    finally:
        env.close()


def score(
    env_cfg: Any, policy: Policy, seeds: list[int], protocol: ProtocolSchema, recorder: Recorder | None = None
) -> tuple[dict[str, Any], Any]:
    """Metrics averaged over ``seeds``, and the last episode's trajectory (ring, highway) for plots.

    With a ``recorder``, every episode is recorded into it (experiments.recording)."""
    if isinstance(env_cfg, ConsensusEnvSchema):
        env = make_scored_env(env_cfg, recorder)
        try:
            if isinstance(policy, ConsensusProtocol):
                return protocol_metrics(env, policy, seeds), None
            return consensus_metrics(env, policy, seeds), None
        finally:
            env.close()
    robot_scores = (
        (RendezvousEnvSchema, rendezvous_metrics),
        (RendezvousGridEnvSchema, grid_metrics),
        (ObstacleAvoidanceEnvSchema, avoidance_metrics),
    )
    for schema, metrics in robot_scores:
        if isinstance(env_cfg, schema):
            env = make_scored_env(env_cfg, recorder)
            try:
                return metrics(scoring_env(env, policy), policy, seeds), None
            finally:
                env.close()
    if build.is_warehouse(env_cfg) or build.is_line_follower(env_cfg):
        env = make_scored_env(env_cfg, recorder)
        try:
            view = scoring_env(env, policy)
            if build.is_warehouse(env_cfg):  # deterministic: every free start cell, whatever the seeds
                return warehouse_metrics(view, policy), None
            return line_follower_metrics(view, policy, seeds), None
        finally:
            env.close()
    if build.is_highway(env_cfg):
        runs, trajectory = [], None
        for seed in seeds:
            metrics, trajectory = highway_episode(env_cfg, policy, seed, recorder)
            runs.append(metrics)
        return {"backend": env_cfg.backend, "traffic": env_cfg.traffic, **mean_highway_metrics(runs)}, trajectory
    if build.is_ring(env_cfg):
        runs, trajectory = [], None
        for seed in seeds:
            metrics, trajectory, _ = ring_episode(env_cfg, policy, seed, protocol, recorder)
            runs.append(metrics)
        return mean_metrics(runs), trajectory
    returns = [play(build.make_env(env_cfg), policy, seed) for seed in seeds]
    return {"return": float(np.mean(returns)), "return_std": float(np.std(returns)), "episodes": len(returns)}, None


def episode_return(trajectory: Any, env_cfg: Any) -> float:
    """The ring reward summed over the controlled phase: mean speed - alpha * mean |a_AV| per step."""
    data = trajectory.arrays()
    controlled = data["controlled"]
    speeds = data["speeds"][controlled].mean(axis=1)
    effort = np.abs(data["accels"][controlled][:, trajectory.is_av]).mean(axis=1)
    return float((speeds - env_cfg.accel_penalty * effort).sum())


MEASURED = ("saturated_velocity", "speed_std", "mean_speed", "av_mean_abs_accel", "return")


def mean_metrics(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Means over seeds; the measured metrics also get their std over seeds (``<key>_std``)."""
    out: dict[str, Any] = {}
    for key, value in runs[0].items():
        values = [run[key] for run in runs]
        if isinstance(value, float):
            out[key] = float(np.mean(values))
            if key in MEASURED and len(runs) > 1:
                out[f"{key}_std"] = float(np.std(values))
        elif key == "collisions":
            out[key] = int(sum(values))
        else:
            out[key] = value
    out["seeds"] = len(runs)
    return out


def play(env: Any, policy: Policy, seed: int) -> float:
    try:
        policy.reset()
        obs, info = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
            total += float(reward)
            done = terminated or truncated
        return total
    finally:
        env.close()
