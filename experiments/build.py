"""Turn a resolved config into objects: the env, the controller, the protocol.

Every range check lives here or in the package that owns the parameter, and each raises
ConfigError with the full dotted key, so the CLI can refuse bad input in one line.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from omegaconf import DictConfig, OmegaConf

from controllers import (
    FollowerStopper,
    FollowerStopperParams,
    HighwayRules,
    HighwayRulesParams,
    IDMController,
    IDMParams,
    PerAgent,
    PISaturation,
    PISaturationParams,
    Policy,
)
from controllers.line_following import PIDLineFollower, RuleBasedLineFollower
from experiments.schema import (
    CONTROLLER_NAMES,
    ENV_NAMES,
    CartPoleSchema,
    ConsensusEnvSchema,
    ConsensusProtocolSchema,
    FollowerStopperSchema,
    HighwayEnvSchema,
    HighwayRulesSchema,
    IDMControllerSchema,
    LineFollowerEnvSchema,
    ObstacleAvoidanceEnvSchema,
    PIDSchema,
    PISaturationSchema,
    ProtocolSchema,
    RendezvousEnvSchema,
    RendezvousGridEnvSchema,
    RingEnvSchema,
    RuleBasedSchema,
    WarehouseEnvSchema,
)
from marl import LEARNERS, MODEL_BASED, MULTI_AGENT
from robots import consensus, line_follower, rendezvous, warehouse
from robots import errors as robot_errors
from sumo_nets import highway
from sumo_nets.errors import ConfigError
from sumo_nets.ring import RingConfig, RingEnv, RingParallelEnv, validate

CONTROLLER_SCHEMAS = {
    "idm": IDMControllerSchema,
    "follower_stopper": FollowerStopperSchema,
    "pi_saturation": PISaturationSchema,
    "highway_rules": HighwayRulesSchema,
    "pid": PIDSchema,
    "rule_based": RuleBasedSchema,
    "consensus_protocol": ConsensusProtocolSchema,
}
RING_CONTROLLERS = ("idm", "follower_stopper", "pi_saturation")
HIGHWAY_CONTROLLERS = ("highway_rules",)
LINE_CONTROLLERS = ("pid", "rule_based")
CONSENSUS_CONTROLLERS = ("consensus_protocol",)


def seeds(values: Any, key: str) -> list[int]:
    values = [values] if isinstance(values, int) else list(values)
    if not values or min(values) < 0:
        raise ConfigError(key, f"needs seeds >= 0 (got {values})")
    return values


EnvSchema = RingEnvSchema | HighwayEnvSchema | WarehouseEnvSchema | LineFollowerEnvSchema | CartPoleSchema
ROBOT_SCHEMAS = {
    "warehouse": WarehouseEnvSchema,
    "line_follower": LineFollowerEnvSchema,
    "consensus": ConsensusEnvSchema,
    "rendezvous": RendezvousEnvSchema,
    "rendezvous_grid": RendezvousGridEnvSchema,
    "obstacle_avoidance": ObstacleAvoidanceEnvSchema,
}


def env_config(node: DictConfig) -> EnvSchema:
    cfg = OmegaConf.to_object(node)
    if cfg.name not in ENV_NAMES:
        raise ConfigError("env.name", f"must be one of {', '.join(ENV_NAMES)} (got {cfg.name!r})")
    if isinstance(cfg, HighwayEnvSchema):
        return _highway_config(cfg)
    if isinstance(cfg, tuple(ROBOT_SCHEMAS.values())):
        return _robot_config(cfg)
    if cfg.name in ROBOT_SCHEMAS:
        raise ConfigError("env.name", f"{cfg.name} is its own env group option: use env={cfg.name}")
    if cfg.name.startswith("highway"):
        raise ConfigError("env.name", f"{cfg.name} is its own env group option: use env={cfg.name}")
    if isinstance(cfg, CartPoleSchema):
        if cfg.name != "cartpole":
            raise ConfigError("env.name", f"env=cartpole is named cartpole (got {cfg.name!r})")
        return cfg
    if cfg.name == "cartpole":
        raise ConfigError("env.name", "cartpole is its own env group option: use env=cartpole")
    try:
        validate(cfg)
    except ConfigError as error:
        raise ConfigError(f"env.{error.key}", error.problem) from None
    if cfg.name == "ring" and cfg.num_avs != 1:
        raise ConfigError("env.num_avs", f"env=ring has exactly 1 AV (got {cfg.num_avs}); use env=ring_multi")
    return cfg


def _highway_config(cfg: HighwayEnvSchema) -> HighwayEnvSchema:
    if cfg.name not in ("highway", "highway_multi"):
        raise ConfigError("env.name", f"the highway schema is for env=highway or env=highway_multi (got {cfg.name!r})")
    try:
        highway.validate(cfg)
    except ConfigError as error:
        raise ConfigError(f"env.{error.key}", error.problem) from None
    if cfg.name == "highway" and cfg.num_agents != 1:
        raise ConfigError(
            "env.num_agents", f"env=highway has exactly 1 agent (got {cfg.num_agents}); use env=highway_multi"
        )
    return cfg


def _robot_config(cfg: WarehouseEnvSchema | LineFollowerEnvSchema) -> WarehouseEnvSchema | LineFollowerEnvSchema:
    expected = ROBOT_SCHEMAS.get(cfg.name)
    if expected is None or not isinstance(cfg, expected):
        raise ConfigError("env.name", f"must name its own group option (got {cfg.name!r})")
    try:
        robot_config(cfg)
    except robot_errors.ConfigError as error:
        raise ConfigError(f"env.{error.key}", error.problem) from None
    return cfg


def robot_config(cfg: WarehouseEnvSchema | LineFollowerEnvSchema) -> Any:
    """The robots package's own config (checked there) for a robot env schema."""
    fields = {k: v for k, v in vars(cfg).items() if k != "name"}
    if isinstance(cfg, WarehouseEnvSchema):
        config = warehouse.WarehouseConfig(**fields)
        warehouse.validate(config)
        return config
    if isinstance(cfg, ConsensusEnvSchema):
        arena = consensus.ArenaConfig(size=cfg.size, num_obstacles=cfg.num_obstacles, robots=cfg.robots)
        keys = ("max_steps", "control_dt", "meet_distance", "goal_radius")
        return consensus.ConsensusConfig(arena=arena, **{k: fields[k] for k in keys})  # validates itself
    if isinstance(cfg, RendezvousEnvSchema):
        lists = ("start", "position_cores", "velocity_cores")
        return rendezvous.RendezvousConfig(**{k: tuple(v) if k in lists else v for k, v in fields.items()})
    if isinstance(cfg, RendezvousGridEnvSchema):
        return rendezvous.RendezvousGridConfig(
            court=tuple(cfg.court), cells=tuple(cfg.cells), step_s=cfg.step_s, max_steps=cfg.max_steps
        )
    if isinstance(cfg, ObstacleAvoidanceEnvSchema):
        arena = consensus.ArenaConfig(size=cfg.size, num_obstacles=cfg.num_obstacles, robots=1)
        return consensus.AvoidanceConfig(arena=arena, threshold=cfg.threshold, max_actions=cfg.max_actions)
    return line_follower.LineFollowerConfig(**fields)  # validates itself


def is_warehouse(cfg: Any) -> bool:
    return isinstance(cfg, WarehouseEnvSchema)


def is_line_follower(cfg: Any) -> bool:
    return isinstance(cfg, LineFollowerEnvSchema)


def is_ring(cfg: Any) -> bool:
    return isinstance(cfg, RingEnvSchema)


def is_highway(cfg: Any) -> bool:
    return isinstance(cfg, HighwayEnvSchema)


def make_env(cfg: EnvSchema, **overrides: Any) -> Any:
    """The task's own env: RingEnv, RingParallelEnv, HighwayEnv, HighwayParallelEnv or Gymnasium's CartPole-v1."""
    if isinstance(cfg, CartPoleSchema):
        return gym.make("CartPole-v1")
    if isinstance(cfg, HighwayEnvSchema):
        fields = {k: v for k, v in vars(cfg).items() if k != "name"} | overrides
        road = highway.HighwayConfig(**fields)
        return highway.HighwayEnv(road) if cfg.name == "highway" else highway.HighwayParallelEnv(road)
    if isinstance(cfg, WarehouseEnvSchema):
        return warehouse.WarehouseEnv(robot_config(cfg))
    if isinstance(cfg, LineFollowerEnvSchema):
        return line_follower.LineFollowerEnv(robot_config(cfg))
    if isinstance(cfg, ConsensusEnvSchema):
        return consensus.ConsensusEnv(robot_config(cfg))
    if isinstance(cfg, RendezvousEnvSchema):
        return rendezvous.RendezvousEnv(robot_config(cfg))
    if isinstance(cfg, RendezvousGridEnvSchema):
        return rendezvous.RendezvousGridEnv(robot_config(cfg))
    if isinstance(cfg, ObstacleAvoidanceEnvSchema):
        return consensus.ObstacleAvoidanceEnv(robot_config(cfg))
    fields = {k: v for k, v in vars(cfg).items() if k != "name"} | overrides
    ring = RingConfig(**fields)
    return RingEnv(ring) if cfg.name == "ring" else RingParallelEnv(ring)


def protocol_config(node: DictConfig, env: Any = None, key: str = "protocol") -> ProtocolSchema:
    p: ProtocolSchema = OmegaConf.to_object(node)
    if env is not None and is_ring(env) and p.control_s < env.step_length:
        raise ConfigError(f"{key}.control_s", f"must be >= env.step_length={env.step_length} (got {p.control_s})")
    if p.override_s < 0:
        raise ConfigError(f"{key}.override_s", f"must be >= 0 (got {p.override_s})")
    if not 0 < p.window_s <= p.control_s:
        raise ConfigError(f"{key}.window_s", f"must be in (0, control_s={p.control_s}] (got {p.window_s})")
    return p


def controller_config(node: DictConfig, env: RingEnvSchema, key: str = "controller") -> Any:
    cfg = OmegaConf.to_object(node)
    if not (is_ring(env) or is_highway(env) or is_line_follower(env) or isinstance(env, ConsensusEnvSchema)):
        raise ConfigError("controller", f"env={env.name} has no controllers: give checkpoint=PATH")
    if cfg.name not in CONTROLLER_NAMES or not isinstance(cfg, CONTROLLER_SCHEMAS[cfg.name]):
        raise ConfigError(
            f"{key}.name",
            f"must name its own group option, one of {', '.join(CONTROLLER_NAMES)}"
            f" (got {cfg.name!r}); pick another controller with controller=NAME",
        )
    if is_highway(env):
        allowed = HIGHWAY_CONTROLLERS
    elif is_line_follower(env):
        allowed = LINE_CONTROLLERS
    elif isinstance(env, ConsensusEnvSchema):
        allowed = CONSENSUS_CONTROLLERS
    else:
        allowed = RING_CONTROLLERS
    if cfg.name not in allowed:
        raise ConfigError(
            "controller", f"env={env.name} is driven by controller={', controller='.join(allowed)} (got {cfg.name})"
        )
    if isinstance(cfg, ConsensusProtocolSchema) and not cfg.q_table:
        raise ConfigError(
            f"{key}.q_table",
            "needs an algo=q_table checkpoint of env=obstacle_avoidance "
            "(python -m experiments.train env=obstacle_avoidance algo=q_table)",
        )
    if is_highway(env) or is_line_follower(env) or isinstance(env, ConsensusEnvSchema):
        return cfg
    if env.action != "continuous":
        raise ConfigError(
            "env.action", f"controller={cfg.name} commands accelerations: needs continuous (got {env.action})"
        )
    if isinstance(cfg, FollowerStopperParams):
        if cfg.desired_speed <= 0:
            raise ConfigError(f"{key}.desired_speed", f"must be > 0 (got {cfg.desired_speed})")
        if len(cfg.dx0) != 3 or not cfg.dx0[0] < cfg.dx0[1] < cfg.dx0[2]:
            raise ConfigError(f"{key}.dx0", f"must be three increasing gaps in m (got {list(cfg.dx0)})")
        if len(cfg.decel) != 3 or min(cfg.decel) <= 0 or not cfg.decel[0] >= cfg.decel[1] >= cfg.decel[2]:
            raise ConfigError(f"{key}.decel", f"must be three decreasing decelerations > 0 (got {list(cfg.decel)})")
    if isinstance(cfg, PISaturationParams):
        for name in ("history_s", "gamma"):
            if getattr(cfg, name) <= 0:
                raise ConfigError(f"{key}.{name}", f"must be > 0 (got {getattr(cfg, name)})")
        if cfg.s_upper <= cfg.s_lower:
            raise ConfigError(f"{key}.s_upper", f"must be > s_lower={cfg.s_lower} (got {cfg.s_upper})")
    return cfg


def make_controller(cfg: Any, env: RingEnvSchema | HighwayEnvSchema) -> Policy:
    """The controller for one vehicle, or a PerAgent copy per agent when the env is multi-agent."""

    params = {k: v for k, v in vars(cfg).items() if k != "name"}
    if cfg.name == "pid":
        return PIDLineFollower(**params, dt=1.0 / env.control_hz, base_speed=env.base_speed)
    if cfg.name == "rule_based":
        return RuleBasedLineFollower(**params, base_speed=env.base_speed)

    def single() -> Policy:
        if cfg.name == "highway_rules":
            params = HighwayRulesParams(**{k: v for k, v in vars(cfg).items() if k != "name"})
            return HighwayRules(params, env.step_length, env.max_speed)
        bound, dt = env.max_accel, env.step_length
        if cfg.name == "idm":
            return IDMController(env_idm_params(env), bound)
        if cfg.name == "follower_stopper":
            params = FollowerStopperParams(cfg.desired_speed, list(cfg.dx0), list(cfg.decel))
            return FollowerStopper(params, dt, bound)
        params = PISaturationParams(**{k: v for k, v in vars(cfg).items() if k != "name"})
        return PISaturation(params, dt, bound)

    return single() if env.name in ("ring", "highway") else PerAgent(single)


def env_idm_params(env: RingEnvSchema) -> IDMParams:
    h = env.human
    return IDMParams(h.v0, h.s0, h.time_headway, h.accel, h.decel, h.delta)


DQN_FAMILY = ("dqn", "double_dqn", "dueling_dqn")
DISCRETE_ONLY = (*DQN_FAMILY, "vdn", "qmix")
MULTI_AGENT_ENVS = ("ring_multi", "highway_multi", "consensus")
TABULAR_ENVS = ("warehouse", "line_follower", "rendezvous_grid", "obstacle_avoidance")
MODEL_ENVS = ("rendezvous",)  # envs that give their model to the model-based learners


def algo_config(node: DictConfig, env: Any, key: str = "algo") -> Any:
    cfg = OmegaConf.to_object(node)
    if cfg.name not in LEARNERS or not isinstance(cfg, LEARNERS[cfg.name][1]):
        raise ConfigError(
            f"{key}.name",
            f"must name its own group option, one of {', '.join(LEARNERS)}"
            f" (got {cfg.name!r}); pick another algorithm with algo=NAME",
        )
    try:
        cfg.validate(key)
    except ValueError as error:
        bad_key, _, problem = str(error).partition(": ")
        raise ConfigError(bad_key, problem) from None
    multi_env = env.name in MULTI_AGENT_ENVS
    if cfg.name in MULTI_AGENT and not multi_env:
        raise ConfigError("env", f"algo={cfg.name} trains several agents: use env={', env='.join(MULTI_AGENT_ENVS)}")
    if cfg.name not in MULTI_AGENT and multi_env:
        raise ConfigError(
            "algo", f"env={env.name} has several agents: use algo={', algo='.join(MULTI_AGENT)} (got {cfg.name})"
        )
    if cfg.name in MODEL_BASED and env.name not in MODEL_ENVS:
        raise ConfigError("algo", f"algo={cfg.name} solves a known model: env={', env='.join(MODEL_ENVS)}")
    if env.name in MODEL_ENVS and cfg.name not in MODEL_BASED:
        raise ConfigError(
            "algo",
            f"env={env.name} is solved on its model: algo={', algo='.join(MODEL_BASED)} "
            f"(for algo=q_table use the seed's grid world, env=rendezvous_grid)",
        )
    if cfg.name == "q_table" and env.name not in TABULAR_ENVS:
        raise ConfigError("algo", f"algo=q_table needs a discrete state space: env={', env='.join(TABULAR_ENVS)}")
    if cfg.name in DISCRETE_ONLY and is_ring(env) and env.action != "discrete":
        raise ConfigError("env.action", f"algo={cfg.name} needs discrete actions: set env.action=discrete")
    return cfg


def collector_config(node: DictConfig) -> Any:
    cfg = OmegaConf.to_object(node)
    try:
        cfg.validate("collector")
    except ValueError as error:
        bad_key, _, problem = str(error).partition(": ")
        raise ConfigError(bad_key, problem) from None
    return cfg
