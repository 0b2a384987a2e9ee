"""Parameters of the two-lane highway task. Defaults follow seed 004, chapter 3 (SPEC, highway).

The seed gives no vehicle counts, road length or inflow; the defaults here are chosen so that
an agent at its 22 m/s top speed can pass every environment vehicle within the 600-step
episode: the leading vehicle starts ``lead_gap + (ceil(n/2) - 1) * spacing + spacing/2`` =
190 m ahead and the agent gains up to 22 - 16.67 = 5.3 m/s on it, about 36 s of the 60 s.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from controllers.errors import ConfigError


@dataclass(frozen=True)
class TrafficProfile:
    """IDM parameters shared by every environment vehicle, and the spread of v0 and s0 between them."""

    v0: float = 16.67  # desired speed, m/s
    s0: float = 2.0  # minimum gap, m
    time_headway: float = 1.5  # T, s
    accel: float = 1.2  # a, m/s^2
    decel: float = 3.0  # b, m/s^2
    delta: float = 4.0
    sigma_v0: float = 0.0  # std of the per-vehicle v0, m/s
    sigma_s0: float = 0.0  # std of the per-vehicle s0, m


# Seed 004, tables 3.1 to 3.3.
PROFILES = {
    "light": TrafficProfile(),
    "medium": TrafficProfile(sigma_v0=3.75, sigma_s0=0.2),
    "dense": TrafficProfile(sigma_v0=5.75, sigma_s0=0.4),
}

ROAD_SPEED = 40.0  # m/s speed limit on both backends: above every desired speed, so never binding
BACKENDS = ("sumo", "highway_env")
FEATURES = ("lane", "velocity", "GF", "GB", "collision", "OGF", "OGB", "OFV", "OBV")
ACTIONS = ("accelerate", "decelerate", "shift_lane", "do_nothing")


@dataclass
class HighwayConfig:
    backend: str = "sumo"  # sumo (libsumo) or highway_env (the highway-env package)
    traffic: str = "medium"  # light, medium or dense: seed tables 3.1-3.3
    lanes: int = 2  # the seed's MDP knows one "other" lane, so exactly 2
    length: float = 3000.0  # m of straight road; long enough that no one reaches its end in an episode
    num_vehicles: int = 6  # environment vehicles placed ahead of the agents at reset, alternating lanes
    spacing: float = 60.0  # m between consecutive environment vehicles of one lane at reset
    lead_gap: float = 30.0  # m from the front agent to the first environment vehicle
    jitter: float = 5.0  # m, uniform +- offset of each environment vehicle's start position
    inflow: float = 0.0  # environment vehicles per hour per lane entering at the road's start
    num_agents: int = 1  # learning vehicles; highway is 1, highway_multi has several
    agent_start: float = 100.0  # m from the road's start to the front agent's front bumper
    agent_spacing: float = 20.0  # m between agents of one lane at reset
    # m/s: the agents' speed at reset; an environment vehicle starts at this or its own v0, if lower
    # (SUMO caps a vehicle at its v0 at once, where IDM would brake smoothly from above it).
    start_speed: float = 16.67
    max_speed: float = 22.0  # m/s, the agent's top speed
    accel: float = 2.0  # m/s^2 of the accelerate action
    decel: float = 3.0  # m/s^2 of the decelerate action
    step_length: float = 0.1  # s: the seed's 10 FPS
    horizon_steps: int = 600  # steps per episode
    vehicle_length: float = 5.0  # m, every vehicle
    sensing_range: float = 100.0  # m: gaps are capped here; an absent neighbour reads as this far away
    # Reward weights over the 9 raw features (seed eq. 3.1): 0.2 * velocity - 400 * collision.
    theta: list[float] = field(default_factory=lambda: [0.0, 0.2, 0.0, 0.0, -400.0, 0.0, 0.0, 0.0, 0.0])
    normalise_obs: bool = True  # divide the features by fixed scales (range, max speed); the reward uses raw ones
    lane_change_s: float = 1.0  # SUMO: duration of a lane change manoeuvre (0 = instantaneous)
    step_info: bool = True  # build step()'s info dicts; False: empty ones (training's envs, where nothing reads them)

    @property
    def profile(self) -> TrafficProfile:
        return PROFILES[self.traffic]


def _positive(cfg: HighwayConfig, *keys: str) -> None:
    for key in keys:
        value = getattr(cfg, key)
        if not value > 0:
            raise ConfigError(key, f"must be > 0 (got {value})")


def min_length(cfg: HighwayConfig) -> float:
    """The road length (m) at which no vehicle reaches the road's end within an episode."""
    fastest = max(cfg.max_speed, cfg.profile.v0 + 3 * cfg.profile.sigma_v0)
    ahead = cfg.lead_gap + cfg.spacing * (cfg.num_vehicles + 1) / 2 + cfg.jitter
    return cfg.agent_start + ahead + fastest * cfg.horizon_steps * cfg.step_length


def validate(cfg: HighwayConfig) -> None:
    """Raise ConfigError naming the first bad key; called before any simulation starts."""
    if cfg.backend not in BACKENDS:
        raise ConfigError("backend", f"must be one of {', '.join(BACKENDS)} (got {cfg.backend!r})")
    if cfg.traffic not in PROFILES:
        raise ConfigError("traffic", f"must be one of {', '.join(PROFILES)} (got {cfg.traffic!r})")
    if cfg.lanes != 2:
        raise ConfigError("lanes", f"must be 2: the seed's features see one other lane (got {cfg.lanes})")
    if len(cfg.theta) != len(FEATURES):
        raise ConfigError(
            "theta", f"must have {len(FEATURES)} weights, one per feature {', '.join(FEATURES)} (got {len(cfg.theta)})"
        )
    if cfg.num_vehicles < 0:
        raise ConfigError("num_vehicles", f"must be >= 0 (got {cfg.num_vehicles})")
    if cfg.num_agents < 1:
        raise ConfigError("num_agents", f"must be >= 1 (got {cfg.num_agents})")
    if cfg.horizon_steps < 1:
        raise ConfigError("horizon_steps", f"must be >= 1 (got {cfg.horizon_steps})")
    _positive(cfg, "step_length", "max_speed", "accel", "decel", "vehicle_length", "sensing_range")
    for key in ("inflow", "jitter", "lane_change_s", "start_speed"):
        if getattr(cfg, key) < 0:
            raise ConfigError(key, f"must be >= 0 (got {getattr(cfg, key)})")
    if cfg.start_speed > cfg.max_speed:
        raise ConfigError("start_speed", f"must be <= max_speed={cfg.max_speed} (got {cfg.start_speed})")
    clearance = cfg.vehicle_length + cfg.profile.s0 + 3 * cfg.profile.sigma_s0
    for key, need in (("spacing", clearance + 2 * cfg.jitter), ("agent_spacing", clearance)):
        if getattr(cfg, key) < need:
            raise ConfigError(
                key, f"must leave room for a vehicle and its minimum gap: >= {need:g} m (got {getattr(cfg, key)})"
            )
    if cfg.lead_gap < cfg.jitter + cfg.vehicle_length:
        raise ConfigError("lead_gap", f"must be >= jitter + vehicle_length = {cfg.jitter + cfg.vehicle_length:g} m")
    rows_behind = (cfg.num_agents - 1) // 2
    first_row = cfg.vehicle_length + rows_behind * cfg.agent_spacing
    if cfg.agent_start < first_row:
        raise ConfigError("agent_start", f"must fit {cfg.num_agents} agents behind it: >= {first_row:g} m")
    need = min_length(cfg)
    if cfg.length < need:
        raise ConfigError(
            "length",
            f"{cfg.length} m is too short: vehicles would reach the end within the episode; need >= {need:.0f} m",
        )
