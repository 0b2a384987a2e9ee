"""``env=ring``: the 22-vehicle single-lane ring with one AV among IDM humans (Sugiyama et al. 2008, Stern et al. 2018).

A policy is scored on the ring's evaluation protocol (``ring_protocol``): IDM drives the AV for
``protocol.override_s`` so that stop-and-go waves form, then the policy for ``protocol.control_s``;
the metrics come from the physical trajectory. Controllers: IDM, FollowerStopper, PI with
saturation. ``docs/tasks/ring.md`` has the MDP and every metric.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, ClassVar

from omegaconf import DictConfig
from pettingzoo import ParallelEnv

from controllers import (
    ConstantAccel,
    ConstantSpeed,
    FollowerStopper,
    FollowerStopperParams,
    IDMController,
    IDMParams,
    PISaturation,
    PISaturationParams,
    Policy,
    RandomAccel,
)
from controllers.errors import ConfigError
from experiments.tasks import register
from experiments.tasks.base import ControllerSpec, Scored, Task
from experiments.tasks.ring_plots import space_time, velocity
from experiments.tasks.ring_protocol import Trajectory, episode_return, mean_metrics, protocol_overrides, ring_metrics
from experiments.tasks.ring_protocol import run_episode as run_protocol_episode
from experiments.tasks.ring_residual import ResidualRingEnv
from experiments.tasks.untrained import untrained_controller
from marl import caps
from sumo_nets.ring import RingConfig, RingEnv, RingVectorEnv, validate
from sumo_nets.ring.config import DISCRETE_ACTION_KINDS, speed_offset_range


@dataclass
class RingEnvSchema(RingConfig):
    name: str = "ring"
    # "none", or a controller (with its default parameters) whose acceleration the learner's
    # action is added to, every SUMO step (experiments.tasks.ring_residual); env=ring only
    residual: str = "none"
    residual_gain: float = 1.0  # m/s^2 per unit of the residual action in [-1, 1]
    # ring lengths an evaluation scores at (every seed at each, averaged): with env.length_range,
    # training's curve and best.pt then stand for the range, not one length; None: env.length
    eval_lengths: list[float] | None = None


@dataclass
class IDMControllerSchema:
    """The AV drives as a noise-free IDM human with the env's human parameters."""

    name: str = "idm"


@dataclass
class FollowerStopperSchema(FollowerStopperParams):
    name: str = "follower_stopper"


@dataclass
class PISaturationSchema(PISaturationParams):
    name: str = "pi_saturation"


@dataclass
class ConstantAccelSchema:
    """The AV commands ``accel`` m/s^2 at every step (the trivial baseline)."""

    name: str = "constant_accel"
    accel: float = 0.0  # m/s^2, within [-env.max_accel, env.max_accel]


@dataclass
class ConstantSpeedSchema:
    """The AV commands ``speed`` m/s at every step (the trivial baseline of ``env.action=speed``)."""

    name: str = "constant_speed"
    speed: float = 4.0  # m/s, within [0, env.max_speed_command]


@dataclass
class ConstantOffsetSchema:
    """The AV commands its own average speed + ``offset`` m/s at every step (the trivial baseline of
    ``env.action=speed_offset``)."""

    name: str = "constant_offset"
    offset: float = 0.0  # m/s, within [env.min_speed_offset, env.max_speed_offset] (min: -max unless set)


@dataclass
class ConstantGainSchema:
    """The AV commands its own average speed + ``gain`` times its catch-up share at every step (the
    trivial baseline of ``env.action=catch_up_gain``)."""

    name: str = "constant_gain"
    gain: float = 0.75  # m/s, within [0, env.max_catch_up_gain]


@dataclass
class RandomAccelSchema:
    """The AV commands an acceleration uniform in [-env.max_accel, env.max_accel] at every step."""

    name: str = "random_accel"
    seed: int = 0  # the draws restart from it every episode


def env_idm_params(env: RingConfig) -> IDMParams:
    h = env.human
    return IDMParams(h.v0, h.s0, h.time_headway, h.accel, h.decel, h.delta)


def needs_continuous(controller: Any, env: RingConfig, key: str) -> None:
    if env.action != "continuous":
        raise ConfigError(
            "env.action", f"controller={controller.name} commands accelerations: needs continuous (got {env.action})"
        )


def constant_accel_check(controller: Any, env: RingConfig, key: str) -> None:
    needs_continuous(controller, env, key)
    if abs(controller.accel) > env.max_accel:
        raise ConfigError(
            f"{key}.accel",
            f"must be in [-env.max_accel, env.max_accel] = [-{env.max_accel}, {env.max_accel}] m/s^2 "
            f"(got {controller.accel})",
        )


def constant_speed_check(controller: Any, env: RingConfig, key: str) -> None:
    if env.action != "speed":
        raise ConfigError(
            "env.action", f"controller=constant_speed commands speeds: needs env.action=speed (got {env.action})"
        )
    if not 0 <= controller.speed <= env.max_speed_command:
        raise ConfigError(
            f"{key}.speed",
            f"must be in [0, env.max_speed_command={env.max_speed_command}] m/s (got {controller.speed})",
        )


def constant_offset_check(controller: Any, env: RingConfig, key: str) -> None:
    if env.action != "speed_offset":
        raise ConfigError(
            "env.action",
            f"controller=constant_offset commands speed offsets: needs env.action=speed_offset (got {env.action})",
        )
    low, high = speed_offset_range(env)
    if not low <= controller.offset <= high:
        raise ConfigError(
            f"{key}.offset",
            f"must be in [env.min_speed_offset, env.max_speed_offset] = [{low}, {high}] m/s (got {controller.offset})",
        )


def constant_gain_check(controller: Any, env: RingConfig, key: str) -> None:
    if env.action != "catch_up_gain":
        raise ConfigError(
            "env.action",
            f"controller=constant_gain commands catch-up gains: needs env.action=catch_up_gain (got {env.action})",
        )
    if not 0 <= controller.gain <= env.max_catch_up_gain:
        raise ConfigError(
            f"{key}.gain", f"must be in [0, env.max_catch_up_gain={env.max_catch_up_gain}] m/s (got {controller.gain})"
        )


def random_accel_check(controller: Any, env: RingConfig, key: str) -> None:
    needs_continuous(controller, env, key)
    if controller.seed < 0:
        raise ConfigError(f"{key}.seed", f"must be >= 0 (got {controller.seed})")


def idm(cfg: Any, env: RingConfig) -> Policy:
    return IDMController(env_idm_params(env), env.max_accel)


def follower_stopper(cfg: Any, env: RingConfig) -> Policy:
    params = FollowerStopperParams(cfg.desired_speed, list(cfg.dx0), list(cfg.decel))
    return FollowerStopper(params, env.step_length, env.max_accel)


def pi_saturation(cfg: Any, env: RingConfig) -> Policy:
    params = PISaturationParams(**{k: v for k, v in vars(cfg).items() if k != "name"})
    return PISaturation(params, env.step_length, env.max_accel)


RING_CONTROLLERS = {
    "idm": ControllerSpec(IDMControllerSchema, idm, check=needs_continuous),
    "follower_stopper": ControllerSpec(FollowerStopperSchema, follower_stopper, check=needs_continuous),
    "pi_saturation": ControllerSpec(PISaturationSchema, pi_saturation, check=needs_continuous),
    "constant_accel": ControllerSpec(
        ConstantAccelSchema, lambda cfg, env: ConstantAccel(cfg.accel), check=constant_accel_check
    ),
    "constant_speed": ControllerSpec(
        ConstantSpeedSchema, lambda cfg, env: ConstantSpeed(cfg.speed), check=constant_speed_check
    ),
    "constant_offset": ControllerSpec(
        ConstantOffsetSchema, lambda cfg, env: ConstantAccel(cfg.offset), check=constant_offset_check
    ),
    "constant_gain": ControllerSpec(
        ConstantGainSchema, lambda cfg, env: ConstantAccel(cfg.gain), check=constant_gain_check
    ),
    "random_accel": ControllerSpec(
        RandomAccelSchema, lambda cfg, env: RandomAccel(env.max_accel, cfg.seed), check=random_accel_check
    ),
}

CONTROLLERS = {**RING_CONTROLLERS, "untrained": untrained_controller()}


class RingTask(Task):
    name = "ring"
    schema = RingEnvSchema
    controllers = CONTROLLERS
    hints: ClassVar = {caps.DISCRETE_ACTIONS: ("env.action", "env.action=discrete")}
    default_episodes = 1  # one protocol episode per evaluation seed
    compare_columns = (
        "saturated_velocity",
        "speed_std",
        "mean_speed",
        "av_mean_abs_accel",
        "collisions",
        "equilibrium_speed",
    )
    recorded_family = "ring"
    benchmark = "RingEnv's steps/s against a bare libsumo loop (record=true: what recording costs)"

    learner_env_overrides = {"step_info": False}  # TorchRL reads no info: training builds none

    def check(self, cfg: RingEnvSchema) -> None:
        check_ring(cfg)
        if cfg.num_avs != 1:
            raise ConfigError("num_avs", f"env=ring has exactly 1 AV (got {cfg.num_avs}); use env=ring_multi")

    def check_protocol(self, protocol: Any, cfg: Any, key: str) -> None:
        if cfg is not None and protocol.control_s < cfg.step_length:
            raise ConfigError(
                f"{key}.control_s", f"must be >= env.step_length={cfg.step_length} (got {protocol.control_s})"
            )

    def ring_config(self, cfg: RingEnvSchema, **overrides: Any) -> RingConfig:
        return RingConfig(**(self.fields(cfg, drop=("name", "residual", "residual_gain", "eval_lengths")) | overrides))

    def make_env(self, cfg: RingEnvSchema, **overrides: Any) -> Any:
        ring = self.ring_config(cfg, **overrides)
        if cfg.residual == "none":
            return RingEnv(ring)
        spec = RING_CONTROLLERS[cfg.residual]
        return ResidualRingEnv(ring, lambda: spec.make(spec.schema(), ring), cfg.residual_gain)

    def make_vector_env(self, cfg: RingEnvSchema, count: int, **overrides: Any) -> Any:
        """``count`` rings in this process's one simulation (``RingVectorEnv``); with a residual, None
        (each ring in its own process: the residual's controller runs beside its env)."""
        if cfg.residual != "none":
            return None
        return RingVectorEnv(count, self.ring_config(cfg, **overrides))

    def offers(self, cfg: RingEnvSchema) -> frozenset[str]:
        discrete = {caps.DISCRETE_ACTIONS} if cfg.action in DISCRETE_ACTION_KINDS else set()
        return frozenset({caps.ONE_AGENT, *discrete})

    def details(self, cfg: RingEnvSchema) -> dict[str, Any]:
        keys = (
            "obs_speed_scale",
            "obs_gap_scale",
            "max_accel",
            "action",
            "discrete_levels",
            "max_speed_command",
            "max_speed_offset",
            "max_catch_up_gain",
            "catch_up_gap_lower",
            "catch_up_gap_upper",
            "speed_tracking_s",
            "residual",
            "residual_gain",
        )
        details = {k: getattr(cfg, k) for k in keys}
        if cfg.min_speed_offset is not None:  # only where set: checkpoints from before the key still load
            details["min_speed_offset"] = cfg.min_speed_offset
        if cfg.offset_catch_up_gain:
            details["offset_catch_up_gain"] = cfg.offset_catch_up_gain
        return details

    # -- scoring ------------------------------------------------------------------------------

    def describe_evaluation(self, cfg: Any, label: str, seeds: list[int], protocol: Any) -> str:
        return (
            f"evaluating {label} on {self.name}{lengths_text(cfg)}: IDM for {protocol.override_s:g} s, "
            f"then the policy for {protocol.control_s:g} s"
        )

    def episode(
        self, cfg: RingEnvSchema, policy: Policy, seed: int, protocol: Any, recorder: Any = None
    ) -> tuple[dict[str, Any], Trajectory, str]:
        """One protocol episode: its metrics, its trajectory, and the .sumocfg it ran (for sumo-gui)."""
        env = self.recorded(self.make_env(cfg, **protocol_overrides(protocol.override_s, protocol.control_s)), recorder)
        try:
            trajectory = run_protocol_episode(env, policy, seed)
            sumocfg = str(env.unwrapped.simulation.files(trajectory.length).sumocfg)  # already built
        finally:
            env.close()
        metrics = ring_metrics(trajectory, protocol.window_s, env_idm_params(cfg), cfg.human.length)
        metrics["return"] = episode_return(trajectory, cfg.accel_penalty)
        return metrics, trajectory, sumocfg

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        runs, trajectory = [], None
        for length in cfg.eval_lengths or [cfg.length]:
            at_length = replace(cfg, length=float(length), eval_lengths=None)
            for seed in seeds:
                metrics, trajectory, sumocfg = self.episode(at_length, policy, seed, protocol, recorder)
                runs.append(metrics | {"sumocfg": sumocfg})
        scored = mean_metrics(runs)
        if cfg.eval_lengths:
            scored |= {"seeds": len(seeds), "eval_lengths": [float(length) for length in cfg.eval_lengths]}
        return scored, trajectory

    def plots(self, trajectory: Trajectory, folder: Path, title: str) -> list[str]:
        title = f"{title}, L={trajectory.length:g} m"
        space_time(trajectory, folder / "space_time.png", f"space-time diagram: {title}")
        velocity(trajectory, folder / "velocity.png", f"velocities: {title} (AVs red)")
        return ["space_time.png", "velocity.png"]

    # -- recordings ---------------------------------------------------------------------------

    def tap(self, env: Any, recorder: Any) -> Any:
        from experiments.tasks.ring_recording import RingTap

        return RingTap(recorder, multi=isinstance(env, ParallelEnv))

    def run_metadata(self, cfg: RingEnvSchema, protocol: Any) -> dict[str, Any]:
        idm_params = env_idm_params(cfg)
        return {
            "kind": self.recorded_family,
            "step_length": cfg.step_length,
            "window_s": protocol.window_s,
            "idm": {k: getattr(idm_params, k) for k in ("v0", "s0", "time_headway", "accel", "decel", "delta")},
            "vehicle_length": cfg.human.length,
            "accel_penalty": cfg.accel_penalty,
        }

    def replay(self, recording: Any, out: Path) -> tuple[dict[str, Any], list[str], bool]:
        from experiments.recording import rebuild
        from experiments.tasks.ring_recording import ring_episode_metrics, ring_trajectory

        trajectory = ring_trajectory(recording)
        metrics = rebuild.header(recording) | ring_episode_metrics(recording, trajectory)
        return metrics, self.plots(trajectory, out, f"{rebuild.label(recording)} (replayed)"), True

    # -- benchmark ----------------------------------------------------------------------------

    def check_bench(self, cfg: DictConfig, env_cfg: Any) -> None:
        pass

    scaling_vehicles = (22, 44, 88, 176)

    def bench_scaling(self, cfg: DictConfig, env_cfg: RingEnvSchema, vehicles: list[int]) -> list[dict[str, Any]]:
        from experiments.tasks import ring_bench

        return ring_bench.scaling(self.ring_config(env_cfg), cfg, vehicles)

    def bench(self, cfg: DictConfig, env_cfg: RingEnvSchema, folder: Path) -> dict[str, Any]:
        from experiments.tasks import ring_bench, ring_recording_bench

        if cfg.record:
            return ring_recording_bench.run(self, cfg, env_cfg, folder)
        return ring_bench.run(self.ring_config(env_cfg), cfg)


RESIDUAL_BASES = ("none", "idm", "follower_stopper", "pi_saturation")


def lengths_text(cfg: RingEnvSchema) -> str:
    if not cfg.eval_lengths:
        return ""
    return f" at {', '.join(f'{length:g}' for length in cfg.eval_lengths)} m (averaged)"


def check_ring(cfg: RingEnvSchema) -> None:
    validate(cfg)
    if cfg.eval_lengths is not None:
        if not cfg.eval_lengths:
            raise ConfigError("eval_lengths", "needs at least one ring length, or null for env.length")
        for length in cfg.eval_lengths:
            try:
                validate(replace(cfg, length=float(length), length_range=None))
            except ConfigError as error:
                raise ConfigError("eval_lengths", f"{length:g} m: {error.problem}") from None
    if cfg.residual not in RESIDUAL_BASES:
        raise ConfigError("residual", f"must be one of {', '.join(RESIDUAL_BASES)} (got {cfg.residual!r})")
    if not cfg.residual_gain > 0 or not math.isfinite(cfg.residual_gain):
        raise ConfigError("residual_gain", f"must be finite and > 0 m/s^2 (got {cfg.residual_gain})")
    if cfg.residual != "none" and cfg.action != "continuous":
        raise ConfigError("residual", f"needs env.action=continuous (got env.action={cfg.action!r})")


TASK = register(RingTask())
