"""Structured-config schemas behind every YAML file in experiments/conf.

Hydra checks types and refuses unknown keys against these dataclasses; ``to_objects``
then checks ranges, so a bad value stops the run before any simulation starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from controllers import FollowerStopperParams, PISaturationParams
from controllers.highway_rules import HighwayRulesParams
from marl import (
    CollectorConfig,
    DQNConfig,
    FuzzyQConfig,
    MultiAgentPPOConfig,
    PPOConfig,
    QTableConfig,
    ValueDecompositionConfig,
    WoLFPHCConfig,
)
from robots.warehouse import WarehouseConfig
from sumo_nets.highway import HighwayConfig
from sumo_nets.ring import RingConfig

ENV_NAMES = (
    "ring",
    "ring_multi",
    "highway",
    "highway_multi",
    "warehouse",
    "line_follower",
    "consensus",
    "rendezvous",
    "rendezvous_grid",
    "obstacle_avoidance",
    "cartpole",
)
CONTROLLER_NAMES = (
    "idm",
    "follower_stopper",
    "pi_saturation",
    "highway_rules",
    "pid",
    "rule_based",
    "consensus_protocol",
)


@dataclass
class RingEnvSchema(RingConfig):
    name: str = "ring"


@dataclass
class HighwayEnvSchema(HighwayConfig):
    name: str = "highway"


@dataclass
class WarehouseEnvSchema(WarehouseConfig):
    name: str = "warehouse"


@dataclass
class LineFollowerEnvSchema:
    """robots.line_follower.LineFollowerConfig's scalar keys (its camera and perception keep their defaults)."""

    name: str = "line_follower"
    track: str = "circle"  # circle, oval or eight
    num_states: int = 7  # odd, >= 3; the lost line is one more state
    num_actions: int = 7  # odd, >= 3
    robot: str = "p3dx"  # p3dx or epuck
    base_speed: float = 3.0  # rad/s of each wheel
    turn_speed: float = 1.5  # rad/s: the steering part of the action map
    control_hz: float = 30.0  # camera frames (and decisions) per second
    substeps: int = 5
    max_lap_s: float | None = None  # None: three times the lap at base_speed
    lap_fraction: float = 0.75  # of the track travelled before the start line counts a lap
    start_noise_pos: float = 0.03  # m, uniform +- in x and y
    start_noise_heading: float = 0.1  # rad, uniform +-
    camera_noise: float = 0.0  # grey levels


@dataclass
class ConsensusEnvSchema:
    """robots.consensus.ConsensusEnv's main keys: two e-pucks meet, then drive together to a destination."""

    name: str = "consensus"
    size: float = 10.0  # m, the square arena's side
    num_obstacles: int = 3
    robots: int = 2
    max_steps: int = 3000  # of control_dt
    control_dt: float = 0.1  # s
    meet_distance: float = 0.2  # m: consensus
    goal_radius: float = 0.3  # m around the destination


@dataclass
class RendezvousEnvSchema:
    """robots.rendezvous.RendezvousEnv's main keys: two force-driven robots reach the origin together."""

    name: str = "rendezvous"
    step_s: float = 0.4
    mass: float = 1.0  # kg
    damping: float = 1.0  # N s/m
    goal_radius: float = 0.1  # m
    goal_speed: float = 0.2  # m/s
    sync_penalty: float = 1.0  # extra cost per step while only one robot has arrived
    max_steps: int = 200
    random_start: bool = False
    start: list[float] = field(default_factory=lambda: [-4.0, -6.0, -2.0, 2.0, 5.0, 3.0, 2.0, -1.0])
    position_cores: list[float] = field(default_factory=lambda: [-6.0, -3.0, -0.3, -0.1, 0.0, 0.1, 0.3, 3.0, 6.0])
    velocity_cores: list[float] = field(default_factory=lambda: [-3.0, -1.0, 0.0, 1.0, 3.0])
    # force: each robot's (fx, fy) in N, so a fuzzy policy can interpolate forces (the seed's);
    # index: one of the 25 discrete forces per robot
    action: str = "force"


@dataclass
class RendezvousGridEnvSchema:
    """robots.rendezvous.RendezvousGridEnv: seed 000's grid world, one robot, one cell per move (algo=q_table)."""

    name: str = "rendezvous_grid"
    court: list[float] = field(default_factory=lambda: [1.05, 1.2])  # m, half extents
    cells: list[int] = field(default_factory=lambda: [7, 8])  # the seed's 7 x 8 (30 cm); or 42 x 48 (5 cm)
    step_s: float = 0.4  # s per move
    max_steps: int = 100


@dataclass
class ObstacleAvoidanceEnvSchema:
    """robots.consensus.ObstacleAvoidanceEnv: seed 003's avoidance sub-task, one e-puck, 6 turns."""

    name: str = "obstacle_avoidance"
    size: float = 10.0  # m, the square arena's side
    num_obstacles: int = 3
    threshold: int = 75  # proximity reading (higher = closer) at which an obstacle must be avoided
    max_actions: int = 8  # turns per episode before it is truncated


@dataclass
class CartPoleSchema:
    """Gymnasium's CartPole-v1: a sanity task showing the learners know no traffic."""

    name: str = "cartpole"


@dataclass
class ConsensusProtocolSchema:
    """Seed 003's consensus protocol (robots.consensus.ConsensusProtocol) with a transferred avoidance Q-table."""

    name: str = "consensus_protocol"
    q_table: str | None = None  # an algo=q_table checkpoint trained on env=obstacle_avoidance (required)
    commit_side: bool = True  # a detour keeps the side of its first turn; False: every turn the table's greedy one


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
class HighwayRulesSchema(HighwayRulesParams):
    """The hand-written highway driver (controllers/highway_rules.py)."""

    name: str = "highway_rules"


@dataclass
class PIDSchema:
    """PID on the line offset (controllers/line_following.py); the base speed is the env's."""

    name: str = "pid"
    kp: float = 3.0
    ki: float = 1.0
    kd: float = 0.1
    max_speed: float = 12.0
    integral_limit: float = 1.0
    search_speed: float = 1.0


@dataclass
class RuleBasedSchema:
    """Three-zone line following (controllers/line_following.py); the base speed is the env's."""

    name: str = "rule_based"
    threshold: float = 0.1
    turn_speed: float = 0.8
    max_speed: float = 12.0
    search_speed: float = 1.0


@dataclass
class ProtocolSchema:
    """Seed 004's evaluation: IDM drives the AVs for override_s, then the policy for control_s."""

    override_s: float = 300.0
    control_s: float = 300.0
    window_s: float = 100.0  # metrics are taken over the last window_s seconds


@dataclass
class EvaluateSchema:
    env: Any = MISSING
    controller: Any = MISSING
    checkpoint: str | None = None  # a trained policy instead of the controller
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)
    episodes: int = 10  # envs without the ring protocol (highway, cartpole): episodes, seeds seed..seed+episodes-1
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
    eval_seeds: list[int] = field(default_factory=lambda: [1000])  # evaluation episodes' seeds
    final_eval_seeds: list[int] = field(default_factory=lambda: [0, 1, 2])  # for metrics.json
    checkpoint_every: int = 50_000  # frames between periodic checkpoints
    progress: bool = True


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
    steps: int = 5000  # timed steps for each of the two loops
    warmup_steps: int = 500  # untimed steps first, so both loops start in moving traffic
    seed: int = 0
    record: bool = False  # env=ring: an evaluation with recording against one without (bench_recording.py)
    repeats: int = 2  # record=true: runs of each kind, the fastest compared
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)  # record=true: the evaluation timed


@dataclass
class BenchTrainSchema:
    env: Any = MISSING
    algos: list[str] = field(default_factory=lambda: ["dqn", "ppo", "shared_ppo", "independent_ppo", "vdn", "qmix"])
    workers: list[int] = field(default_factory=lambda: [1, 2])
    frames: int = 30_000  # timed frames per cell
    overrides: list[str] = field(default_factory=list)  # applied to each algo's train config
    seed: int = 0


@dataclass
class TableRowSchema:
    label: str = MISSING
    kind: str = "learner"  # equilibrium, controller or learner
    name: str = ""  # the controller (controller rows) or the algo (learner rows)
    env: str = "ring"
    frames: int = 0  # learner rows: training frames per seed
    overrides: list[str] = field(default_factory=list)  # learner rows: extra experiments.train overrides
    seed_value: float | None = None  # the seed's own Table 4.10 number; None where it has none


@dataclass
class WarehouseTableSchema:
    """``experiments.table env=warehouse``: tabular Q-learning's optimal-path fraction and wall time."""

    seeds: list[int] = field(default_factory=lambda: [0, 1, 2, 3, 4])  # training seeds per layout
    generated_layouts: list[int] = field(default_factory=lambda: [0, 1])  # rng seeds of extra generated layouts
    check_every: int = 100  # episodes between checks of the optimal-path fraction (untimed)


@dataclass
class LineFollowerTableSchema:
    """``experiments.table env=line_follower``: seed 002's tables 1 (Q-table sizes), 2 (tracks), 3 (baselines)."""

    train_episodes: int = 150  # training episodes per Q-table
    eval_episodes: int = 20  # greedy episodes from perturbed start poses, per row
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])  # training seeds per row
    converge_run: int = 5  # episodes to converge: the first of this many laps in a row


@dataclass
class RendezvousTableSchema:
    """``experiments.table env=rendezvous``: seed 000's Table 1 (experiments/table_rendezvous.py)."""

    random_starts: int = 20  # extra random start states the policies are also scored from
    seed: int = 0


@dataclass
class ConsensusTableSchema:
    """``experiments.table env=consensus``: the seed's protocol against an end-to-end learner (table_consensus.py)."""

    layouts: int = 20  # random arenas (seeds 0..layouts-1) every row is scored on
    avoidance_episodes: int = 500  # episodes of tabular Q-learning for the protocol's avoidance table
    learner: str = "shared_ppo"  # the end-to-end multi-agent learner
    learner_frames: int = 200_000
    seed: int = 0


@dataclass
class TableSchema:
    env: Any = MISSING  # ring (seed 004's Table 4.10), warehouse (seed 001) or line_follower (seed 002)
    warehouse: WarehouseTableSchema = field(default_factory=WarehouseTableSchema)
    line_follower: LineFollowerTableSchema = field(default_factory=LineFollowerTableSchema)
    rendezvous: RendezvousTableSchema = field(default_factory=RendezvousTableSchema)
    consensus: ConsensusTableSchema = field(default_factory=ConsensusTableSchema)
    profile: str = "full"
    rows: dict[str, TableRowSchema] = field(default_factory=dict)
    train_seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    eval_seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    checkpoint: str = "best"  # best: best evaluation return during training (seeds 1000+); or last
    train_overrides: list[str] = field(default_factory=list)  # applied to every training run
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)


@dataclass
class CurvesSchema:
    env: Any = MISSING  # the env group option every run trains on (its name is passed to experiments.train)
    algos: list[str] = field(default_factory=lambda: ["dqn", "double_dqn", "dueling_dqn"])
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    frames: int = 100_000  # per run (seed table 3.4)
    parallel: int = 2  # training runs at once, each in its own process
    overrides: list[str] = field(default_factory=list)  # extra experiments.train overrides for every run
    smooth_episodes: int = 10  # the average reward is over this many most recent training episodes
    eval_seeds: list[int] = field(default_factory=lambda: list(range(10)))  # the final greedy policy's episodes


@dataclass
class PathSchema:
    env: Any = MISSING
    checkpoint: str | None = None  # a policy trained on env=warehouse
    start: list[int] = field(default_factory=lambda: [13, 15])  # [row, col] of a free cell
    physical: bool = True  # also drive a pymunk robot along the path and its reverse


def register() -> None:
    cs = ConfigStore.instance()
    cs.store(group="env", name="ring_schema", node=RingEnvSchema)
    cs.store(group="env", name="highway_schema", node=HighwayEnvSchema)
    cs.store(group="env", name="warehouse_schema", node=WarehouseEnvSchema)
    cs.store(group="env", name="line_follower_schema", node=LineFollowerEnvSchema)
    cs.store(group="env", name="consensus_schema", node=ConsensusEnvSchema)
    cs.store(group="env", name="rendezvous_schema", node=RendezvousEnvSchema)
    cs.store(group="env", name="rendezvous_grid_schema", node=RendezvousGridEnvSchema)
    cs.store(group="env", name="obstacle_avoidance_schema", node=ObstacleAvoidanceEnvSchema)
    cs.store(group="env", name="cartpole_schema", node=CartPoleSchema)
    cs.store(group="algo", name="dqn_schema", node=DQNConfig)
    cs.store(group="algo", name="ppo_schema", node=PPOConfig)
    cs.store(group="algo", name="ma_ppo_schema", node=MultiAgentPPOConfig)
    cs.store(group="algo", name="value_decomposition_schema", node=ValueDecompositionConfig)
    cs.store(group="algo", name="q_table_schema", node=QTableConfig)
    cs.store(group="algo", name="fuzzy_q_schema", node=FuzzyQConfig)
    cs.store(group="algo", name="wolf_phc_schema", node=WoLFPHCConfig)
    cs.store(name="train_schema", node=TrainSchema)
    cs.store(group="controller", name="idm_schema", node=IDMControllerSchema)
    cs.store(group="controller", name="follower_stopper_schema", node=FollowerStopperSchema)
    cs.store(group="controller", name="pi_saturation_schema", node=PISaturationSchema)
    cs.store(group="controller", name="highway_rules_schema", node=HighwayRulesSchema)
    cs.store(group="controller", name="pid_schema", node=PIDSchema)
    cs.store(group="controller", name="rule_based_schema", node=RuleBasedSchema)
    cs.store(group="controller", name="consensus_protocol_schema", node=ConsensusProtocolSchema)
    cs.store(name="evaluate_schema", node=EvaluateSchema)
    cs.store(name="compare_schema", node=CompareSchema)
    cs.store(name="bench_schema", node=BenchSchema)
    cs.store(name="bench_train_schema", node=BenchTrainSchema)
    cs.store(name="table_schema", node=TableSchema)
    cs.store(name="curves_schema", node=CurvesSchema)
    cs.store(name="path_schema", node=PathSchema)
