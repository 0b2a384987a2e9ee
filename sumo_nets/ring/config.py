"""Parameters of the ring-road task. Defaults are the seed's (SPEC, ring road)."""

from __future__ import annotations

from dataclasses import dataclass, field

from controllers.errors import ConfigError


@dataclass
class HumanDriverConfig:
    """SUMO IDM parameters of the human drivers (and of an AV while IDM overrides it)."""

    v0: float = 30.0  # desired speed, m/s
    s0: float = 2.0  # minimum gap, m
    time_headway: float = 1.0  # T, s
    accel: float = 1.0  # a, m/s^2
    decel: float = 1.5  # b, m/s^2
    delta: float = 4.0
    length: float = 5.0  # m


@dataclass
class RingConfig:
    length: float = 260.0  # m, one lap
    num_vehicles: int = 22
    num_avs: int = 1
    noise: float = 0.2  # std of the humans' acceleration noise, m/s^2
    noise_sqrt_dt: bool = True  # scale the noise by sqrt(step_length), as Flow does
    warmup_s: float = 75.0  # AVs drive as IDM humans; part of reset()
    horizon_s: float = 300.0  # controlled time per episode
    length_range: list[float] | None = None  # [lo, hi]: draw the length per reset, rounded to 1 m
    # continuous: an acceleration in [-max_accel, max_accel]; discrete: one of discrete_levels
    # accelerations; speed: a speed command in [0, max_speed_command], which the AV tracks every
    # SUMO step with (command - speed) / speed_tracking_s, bounded by max_accel (then the fail-safe);
    # speed_offset: the same tracking of the command "the AV's own average speed (over
    # observe_speed_average_s, which must be > 0) + the action", the action in
    # [min_speed_offset, max_speed_offset]: the structure of PI with saturation's target;
    # discrete_speed_offset: speed_offset with one of discrete_levels offsets, evenly spaced in
    # that range (for the value-based learners); catch_up_gain: the command "average speed + g *
    # clip((gap - catch_up_gap_lower) / (catch_up_gap_upper - catch_up_gap_lower), 0, 1)" with the
    # gap read every SUMO step and the gain g in [0, max_catch_up_gain] the action: PI with
    # saturation's target, whose catch-up gain (PI's v_catch) the policy sets
    action: str = "continuous"
    max_speed_command: float = 15.0  # m/s, action=speed only
    max_speed_offset: float = 1.0  # m/s, action=speed_offset and discrete_speed_offset only
    # m/s, the range's other end (None: -max_speed_offset). Above 0, every offset asks the AV to
    # go faster than its own average, and no action brakes the ring down
    min_speed_offset: float | None = None
    # m/s, action=speed_offset and discrete_speed_offset: the command also adds this gain x the
    # catch-up share clip((gap - catch_up_gap_lower) / (catch_up_gap_upper - catch_up_gap_lower), 0, 1),
    # read every SUMO step, so that the offset is a residual on the catch-up rule (an offset of 0
    # drives as action=catch_up_gain with this gain); 0: none
    offset_catch_up_gain: float = 0.0
    max_catch_up_gain: float = 1.5  # m/s, action=catch_up_gain only
    catch_up_gap_lower: float = 7.0  # m, action=catch_up_gain: no catch-up below this gap (PI's s_lower)
    catch_up_gap_upper: float = 30.0  # m, the whole gain from this gap on (PI's s_upper)
    speed_tracking_s: float = 1.0  # s, action=speed only
    # evenly spaced in [-max_accel, max_accel] (discrete_speed_offset: in [min_speed_offset, max_speed_offset]);
    # 2 is the seed's {-max_accel, +max_accel}
    discrete_levels: int = 2
    max_accel: float = 1.0  # m/s^2, bound of the AV action
    action_repeat: int = 1  # SUMO steps per decision: the AVs decide every action_repeat * step_length s
    accel_penalty: float = 0.1  # alpha in r = mean speed - alpha * mean |a_AV|
    # training shaping, 0 = the seed's reward: also subtract this times the AVs' mean
    # |commanded - applied| acceleration, the fail-safe's intervention. A command the fail-safe
    # clips changes nothing, so without it a policy at the floor gets no gradient to leave it.
    # The protocol's return (experiments.tasks.ring_protocol) never includes it.
    failsafe_penalty: float = 0.0
    step_length: float = 0.1  # s
    # time_headway: the AV can always stop behind its leader and keeps >= human.s0 + av_min_time_headway * v
    # to it; seed: the seed's rule, the stop only (1 m margin); off: none (a crash ends the episode)
    failsafe: str = "time_headway"
    av_min_time_headway: float = 1.0  # s, the humans' IDM T
    failsafe_decel: float = 4.5  # m/s^2, braking the fail-safe assumes of AV and leader
    # add the mean bumper gap (length / num_vehicles - human.length) / obs_gap_scale to each AV's
    # observation: with length_range the density changes per episode, and the AV's own three
    # features cannot tell a dense ring from a sparse one
    observe_density: bool = False
    # > 0: add each AV's own speed, averaged exponentially over this many seconds of its
    # controlled time (scaled as the speeds are). PI with saturation drives on such a memory;
    # without it a policy sees only the present, and cannot tell a wave's trough from the mean.
    observe_speed_average_s: float = 0.0
    # add each AV's own speed spread: the standard deviation of its speed, weighted exponentially
    # over the same observe_speed_average_s (scaled as the speeds are). The average alone cannot
    # tell a settled ring from one that still oscillates, where a steeper catch-up feeds the wave.
    observe_speed_spread: bool = False
    # add the fraction of the controlled phase already driven (0 at reset, 1 at the horizon) to each
    # AV's observation. The return sums a fixed horizon, so a state's value depends on the time
    # left, and without the clock a policy cannot tell the first seconds of control from the last.
    observe_time: bool = False
    # build step()'s info dicts; False: empty ones (training's envs, where nothing reads them)
    step_info: bool = True
    measure_fuel: bool = False  # read SUMO's fuel rate (default emission class) per vehicle and step into the state
    obs_speed_scale: float = 15.0  # m/s; observation = speed / scale (Flow's choice)
    # m; observation = gap / scale. Flow divides by 270 m, which squeezes the gaps that matter
    # (2-20 m) into 0.01-0.07; 30 m keeps them near 0.1-1 for the network.
    obs_gap_scale: float = 30.0
    human: HumanDriverConfig = field(default_factory=HumanDriverConfig)


ACTION_KINDS = ("continuous", "discrete", "speed", "speed_offset", "discrete_speed_offset", "catch_up_gain")
DISCRETE_ACTION_KINDS = ("discrete", "discrete_speed_offset")
SPEED_OFFSET_KINDS = ("speed_offset", "discrete_speed_offset", "catch_up_gain")  # on the AV's average speed
OFFSET_ACTION_KINDS = ("speed_offset", "discrete_speed_offset")  # the action is the offset itself
FAILSAFES = ("time_headway", "seed", "off")


def speed_offset_range(cfg: RingConfig) -> tuple[float, float]:
    """The lowest and highest speed offset, m/s (action=speed_offset and discrete_speed_offset)."""
    low = -cfg.max_speed_offset if cfg.min_speed_offset is None else cfg.min_speed_offset
    return low, cfg.max_speed_offset


def _positive(key: str, value: float) -> None:
    if not value > 0:
        raise ConfigError(key, f"must be > 0 (got {value})")


def _min_length(cfg: RingConfig) -> float:
    """The length below which the vehicles cannot fit at their minimum gap."""
    return cfg.num_vehicles * (cfg.human.length + cfg.human.s0)


def validate(cfg: RingConfig) -> None:
    """Raise ConfigError naming the first bad key; called before SUMO starts."""
    if cfg.num_vehicles < 2:
        raise ConfigError("num_vehicles", f"must be >= 2 (got {cfg.num_vehicles})")
    if not 1 <= cfg.num_avs <= cfg.num_vehicles:
        raise ConfigError("num_avs", f"must be in [1, num_vehicles={cfg.num_vehicles}] (got {cfg.num_avs})")
    for key in ("step_length", "max_accel", "failsafe_decel", "obs_speed_scale", "obs_gap_scale"):
        _positive(key, getattr(cfg, key))
    for key in ("v0", "time_headway", "accel", "decel", "delta", "length"):
        _positive(f"human.{key}", getattr(cfg.human, key))
    if cfg.human.s0 < 0:
        raise ConfigError("human.s0", f"must be >= 0 (got {cfg.human.s0})")
    if cfg.noise < 0:
        raise ConfigError("noise", f"must be >= 0 (got {cfg.noise})")
    if cfg.warmup_s < 0:
        raise ConfigError("warmup_s", f"must be >= 0 (got {cfg.warmup_s})")
    if cfg.horizon_s < cfg.step_length:
        raise ConfigError("horizon_s", f"must be >= step_length={cfg.step_length} (got {cfg.horizon_s})")
    if cfg.action not in ACTION_KINDS:
        raise ConfigError("action", f"must be one of {', '.join(ACTION_KINDS)} (got {cfg.action!r})")
    if cfg.failsafe not in FAILSAFES:
        raise ConfigError("failsafe", f"must be one of {', '.join(FAILSAFES)} (got {cfg.failsafe!r})")
    if not cfg.av_min_time_headway >= 0:
        raise ConfigError("av_min_time_headway", f"must be >= 0 s (got {cfg.av_min_time_headway})")
    if not cfg.observe_speed_average_s >= 0:
        raise ConfigError("observe_speed_average_s", f"must be >= 0 s (0: off; got {cfg.observe_speed_average_s})")
    if cfg.action in SPEED_OFFSET_KINDS and not cfg.observe_speed_average_s > 0:
        raise ConfigError(
            "observe_speed_average_s",
            f"must be > 0 s with action={cfg.action}: the command is that average + the action "
            f"(got {cfg.observe_speed_average_s})",
        )
    if cfg.observe_speed_spread and not cfg.observe_speed_average_s > 0:
        raise ConfigError(
            "observe_speed_spread",
            f"needs env.observe_speed_average_s > 0 s, the window it is weighted over "
            f"(got {cfg.observe_speed_average_s})",
        )
    for key in ("max_speed_command", "max_speed_offset", "max_catch_up_gain", "speed_tracking_s"):
        if not getattr(cfg, key) > 0:
            raise ConfigError(key, f"must be > 0 (got {getattr(cfg, key)})")
    if cfg.min_speed_offset is not None and not cfg.min_speed_offset < cfg.max_speed_offset:
        raise ConfigError(
            "min_speed_offset",
            f"must be below max_speed_offset={cfg.max_speed_offset} m/s, or null for -max_speed_offset "
            f"(got {cfg.min_speed_offset})",
        )
    if not cfg.offset_catch_up_gain >= 0:
        raise ConfigError("offset_catch_up_gain", f"must be >= 0 m/s (0: none; got {cfg.offset_catch_up_gain})")
    if cfg.offset_catch_up_gain and cfg.action not in OFFSET_ACTION_KINDS:
        raise ConfigError(
            "offset_catch_up_gain",
            f"adds to a speed offset: needs env.action={' or '.join(OFFSET_ACTION_KINDS)} (got {cfg.action})",
        )
    if not cfg.catch_up_gap_lower >= 0:
        raise ConfigError("catch_up_gap_lower", f"must be >= 0 m (got {cfg.catch_up_gap_lower})")
    if not cfg.catch_up_gap_upper > cfg.catch_up_gap_lower:
        lower, upper = cfg.catch_up_gap_lower, cfg.catch_up_gap_upper
        raise ConfigError("catch_up_gap_upper", f"must be > catch_up_gap_lower={lower} m (got {upper})")
    if cfg.action_repeat < 1:
        raise ConfigError("action_repeat", f"must be >= 1 SUMO step (got {cfg.action_repeat})")
    if cfg.discrete_levels < 2:
        raise ConfigError("discrete_levels", f"must be >= 2 (got {cfg.discrete_levels})")
    if cfg.accel_penalty < 0:
        raise ConfigError("accel_penalty", f"must be >= 0 (got {cfg.accel_penalty})")
    if not cfg.failsafe_penalty >= 0:
        raise ConfigError("failsafe_penalty", f"must be >= 0 (got {cfg.failsafe_penalty})")
    need = _min_length(cfg)
    lengths = [("length", cfg.length)]
    if cfg.length_range is not None:
        if len(cfg.length_range) != 2 or not cfg.length_range[0] <= cfg.length_range[1]:
            raise ConfigError("length_range", f"must be [lo, hi] with lo <= hi (got {list(cfg.length_range)})")
        lengths.append(("length_range", float(cfg.length_range[0])))
    for key, value in lengths:
        if value <= need:
            raise ConfigError(
                key,
                f"{value} m is too short for {cfg.num_vehicles} vehicles of {cfg.human.length} m "
                f"at {cfg.human.s0} m minimum gap: must be > {need} m",
            )
