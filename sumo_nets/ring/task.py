"""The ring-road MDP on top of RingSimulation: observation, action, reward and info.

Both the Gymnasium env (one AV) and the PettingZoo env (many AVs) are thin shells over
``RingTask``, and so is ``RingVectorEnv``, whose task holds several rings in one simulation.
Observation and reward are small functions so they are easy to replace.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from sumo_nets.ring.config import DISCRETE_ACTION_KINDS, SPEED_OFFSET_KINDS, RingConfig, speed_offset_range
from sumo_nets.ring.simulation import RingSimulation, RingState


def mean_gap(length: float, cfg: RingConfig) -> float:
    """The bumper gap of uniform spacing on a ring of ``length``, scaled as the gaps are."""
    return (length / cfg.num_vehicles - cfg.human.length) / cfg.obs_gap_scale


def observe(
    state: RingState,
    av_slots: list[int],
    leader: list[int],
    cfg: RingConfig,
    av_lengths: Sequence[float],
    speed_averages: np.ndarray | None = None,
    time_fraction: float | None = None,
    speed_spreads: np.ndarray | None = None,
) -> np.ndarray:
    """Per AV: [speed, leader speed - speed] / obs_speed_scale and gap / obs_gap_scale (and, with
    ``observe_density``, the mean gap of its ring, of length ``av_lengths[k]``, scaled the same
    way; with ``speed_averages``, the AV's own average speed, and with ``speed_spreads`` the spread
    of its speed about that average, both scaled as the speeds are; with ``time_fraction``, the
    fraction of the controlled phase driven)."""
    speeds, gaps = state.speeds.tolist(), state.gaps.tolist()  # floats: numpy is slow one element at a time
    speed_scale, gap_scale = cfg.obs_speed_scale, cfg.obs_gap_scale
    averages = [] if speed_averages is None else (speed_averages / speed_scale).tolist()
    spreads = [] if speed_spreads is None else (speed_spreads / speed_scale).tolist()
    rows = []
    for k, slot in enumerate(av_slots):
        v = speeds[slot]
        row = [v / speed_scale, (speeds[leader[slot]] - v) / speed_scale, gaps[slot] / gap_scale]
        if cfg.observe_density:
            row.append(mean_gap(av_lengths[k], cfg))
        if averages:
            row.append(averages[k])
        if spreads:
            row.append(spreads[k])
        if time_fraction is not None:
            row.append(time_fraction)
        rows.append(row)
    return np.array(rows, dtype=np.float32)


def per_ring_mean(values: np.ndarray, rings: int) -> np.ndarray | float:
    """The mean of ``values`` (ring by ring, equally many per ring) within each ring; one ring: a float."""
    if rings == 1:  # the single env's hot path: plain floats cost a third of the array arithmetic
        return float(values.sum() / values.size)  # what mean computes, without its Python-level overhead
    grouped = values.reshape(rings, -1)
    return grouped.sum(axis=1) / grouped.shape[1]


def reward(state: RingState, av_accel: np.ndarray, cfg: RingConfig, rings: int = 1) -> np.ndarray | float:
    """Seed eq. 4.1, per ring: the mean speed of its vehicles minus alpha times its AVs' mean |a|."""
    return per_ring_mean(state.speeds, rings) - cfg.accel_penalty * per_ring_mean(np.abs(av_accel), rings)


def one_number_in(action: Any, low: float, high: float, what: str) -> float:
    """``action`` as one finite number in [low, high], with a relative 1e-6 of slack for float32
    actions at the bounds; otherwise ValueError("action: <what>, got <action>"), ``what`` a template
    formatted with ``low`` and ``high`` only then (this runs every step)."""
    value = np.asarray(action, dtype=float).reshape(-1)
    slack = 1e-6 * max(abs(low), abs(high))
    if value.size != 1 or not np.isfinite(value[0]) or not low - slack <= value[0] <= high + slack:
        raise ValueError(f"action: {what.format(low=low, high=high)}, got {action!r}")
    return float(value[0])


def global_state(state: RingState, cfg: RingConfig) -> np.ndarray:
    """Every vehicle's speed and gap, in ring order, scaled as the observations are."""
    return np.concatenate([state.speeds / cfg.obs_speed_scale, state.gaps / cfg.obs_gap_scale]).astype(np.float32)


class RingTask:
    """The MDP of one ring, or of ``rings`` rings in one simulation (``reset_rings``, ``step_rings``)."""

    def __init__(self, cfg: RingConfig, rings: int = 1) -> None:
        self.cfg = cfg
        self.rings = rings
        self.sim = RingSimulation(cfg, rings)
        self.av_slots = np.flatnonzero(self.sim.is_av).tolist()  # ring by ring
        self._av_lengths = [cfg.length] * len(self.av_slots)  # the length of each AV's ring
        self.horizon_steps = round(cfg.horizon_s / cfg.step_length)
        self.steps = 0
        longest = max(cfg.length, *(cfg.length_range or [cfg.length]))
        v_hi = cfg.human.v0 / cfg.obs_speed_scale
        gap_lo, gap_hi = -cfg.human.length / cfg.obs_gap_scale, longest / cfg.obs_gap_scale
        low, high = [0.0, -v_hi, gap_lo], [v_hi, v_hi, gap_hi]
        if cfg.observe_density:
            low.append(0.0)
            high.append(mean_gap(longest, cfg))
        # each SUMO step moves the average this fraction of the way to the current speed
        average_s = cfg.observe_speed_average_s
        self.average_rate = min(1.0, cfg.step_length / average_s) if average_s else 0.0
        self.speed_averages: np.ndarray | None = None
        if self.average_rate:
            low.append(0.0)
            high.append(v_hi)
        self.speed_variances: np.ndarray | None = None  # cfg.observe_speed_spread: about speed_averages
        if cfg.observe_speed_spread:
            low.append(0.0)
            high.append(v_hi)
        if cfg.observe_time:
            low.append(0.0)
            high.append(1.0)
        self.observation_space = spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)
        n = cfg.num_vehicles
        self.state_space = spaces.Box(
            low=np.array([0.0] * n + [gap_lo] * n, np.float32),
            high=np.array([v_hi] * n + [gap_hi] * n, np.float32),
            dtype=np.float32,
        )
        self.speed_action = cfg.action in ("speed", *SPEED_OFFSET_KINDS)  # read every SUMO step
        self.offset_action = cfg.action in SPEED_OFFSET_KINDS
        self.catch_up_action = cfg.action == "catch_up_gain"
        if cfg.action in DISCRETE_ACTION_KINDS:
            self.action_space: spaces.Space = spaces.Discrete(cfg.discrete_levels)
            low, top = (-cfg.max_accel, cfg.max_accel) if cfg.action == "discrete" else speed_offset_range(cfg)
            self.action_levels = np.linspace(low, top, cfg.discrete_levels)
        elif cfg.action == "speed":
            self.action_space = spaces.Box(0.0, cfg.max_speed_command, shape=(1,), dtype=np.float32)
        elif cfg.action == "speed_offset":
            self.action_space = spaces.Box(*speed_offset_range(cfg), shape=(1,), dtype=np.float32)
        elif cfg.action == "catch_up_gain":
            self.action_space = spaces.Box(0.0, cfg.max_catch_up_gain, shape=(1,), dtype=np.float32)
        else:
            self.action_space = spaces.Box(-cfg.max_accel, cfg.max_accel, shape=(1,), dtype=np.float32)

    # -- the MDP ---------------------------------------------------------------------------

    def reset(self, rng: np.random.Generator) -> tuple[np.ndarray, list[dict[str, Any]]]:
        return self.reset_rings([rng])

    def reset_rings(self, rngs: Sequence[np.random.Generator]) -> tuple[np.ndarray, list[dict[str, Any]]]:
        """Reset every ring, ring r drawing its length and noise from ``rngs[r]``."""
        self.steps = 0
        lengths = [self._draw_length(rng) for rng in rngs]
        state = self.sim.reset_rings(rngs, lengths)
        per_ring = len(self.av_slots) // self.rings
        self._av_lengths = [length for length in lengths for _ in range(per_ring)]
        if self.average_rate:
            self.speed_averages = state.speeds[self.av_slots]  # the memory starts when control does
        if self.cfg.observe_speed_spread:
            self.speed_variances = np.zeros(len(self.av_slots))
        return self._observe(state), self._infos(state, np.zeros(len(self.av_slots)))

    def step(self, actions: list[Any]) -> tuple[np.ndarray, float, bool, bool, list[dict[str, Any]]]:
        """One decision: the commanded accelerations for ``action_repeat`` SUMO steps; the reward is their mean."""
        state, mean_reward, crashed, truncated, applied = self._decide(actions)
        return self._observe(state), mean_reward, crashed, truncated, self._infos(state, applied)

    def step_rings(
        self, actions: list[Any]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """``step`` for every ring at once (actions ring by ring): rewards, terminated, truncated per ring.

        The rings share one clock, so a crash in one ring ends the other rings' episodes too, as
        truncated: all of them reset together."""
        state, rewards, crashed, truncated, applied = self._decide(actions)
        terminated = state.ring_collisions > 0 if self.rings > 1 else np.array([crashed])
        return (
            self._observe(state),
            np.atleast_1d(rewards),
            terminated,
            np.full(self.rings, truncated) | (crashed & ~terminated),
            self._infos(state, applied),
        )

    def _decide(self, actions: list[Any]) -> tuple[RingState, Any, bool, bool, np.ndarray]:
        """Run one decision's SUMO steps: the last state, the mean reward (per ring, or a float for one
        ring), whether any ring crashed, whether the horizon is reached, and the applied accelerations."""
        decided = np.array([self.decode_action(a) for a in actions])
        rings = self.rings
        total, count = 0.0, 0
        for _ in range(self.cfg.action_repeat):
            if self.speed_action:
                if self.catch_up_action:
                    offsets = decided * self._catch_up()
                elif self.cfg.offset_catch_up_gain:
                    offsets = decided + self.cfg.offset_catch_up_gain * self._catch_up()
                else:
                    offsets = decided
                commanded = self._tracking_accel(offsets + self.speed_averages if self.offset_action else offsets)
            else:
                commanded = decided
            state = self.sim.step(commanded)
            applied = self.sim.last_av_accel
            self.steps += 1
            if self.speed_averages is not None:
                deviation = state.speeds[self.av_slots] - self.speed_averages
                self.speed_averages = self.speed_averages + self.average_rate * deviation
                if self.speed_variances is not None:  # the exponentially weighted variance's own update
                    rate = self.average_rate
                    self.speed_variances = (1.0 - rate) * (self.speed_variances + rate * deviation * deviation)
            total += reward(state, applied, self.cfg, rings)
            if self.cfg.failsafe_penalty:
                total -= self.cfg.failsafe_penalty * per_ring_mean(np.abs(commanded - applied), rings)
            count += 1
            crashed = state.collisions > 0
            truncated = self.steps >= self.horizon_steps
            if truncated or crashed:
                break
        return state, total / count, crashed, truncated, applied

    def decode_action(self, action: Any) -> float:
        """The commanded acceleration in m/s^2 (action=speed: the speed command in m/s; speed_offset and
        discrete_speed_offset: the offset in m/s; catch_up_gain: the gain in m/s); raise on an action
        outside the action space."""
        cfg = self.cfg
        if cfg.action in DISCRETE_ACTION_KINDS:
            index = np.asarray(action).reshape(-1)
            levels = cfg.discrete_levels
            if index.size != 1 or index[0] not in range(levels):
                low, top = self.action_levels[0], self.action_levels[-1]
                unit = "accelerations" if cfg.action == "discrete" else "speed offsets"
                meaning = f"{unit} {low:+g}..{top:+g} {'m/s^2' if cfg.action == 'discrete' else 'm/s'}"
                raise ValueError(f"action: must be an integer in [0, {levels - 1}] ({meaning}), got {action!r}")
            return float(self.action_levels[int(index[0])])
        if cfg.action == "speed":
            what = "speed command must be one number in [0, {high}] m/s"
            return one_number_in(action, 0.0, cfg.max_speed_command, what)
        if cfg.action == "speed_offset":
            what = "speed offset must be one number in [{low}, {high}] m/s (added to the AV's average speed)"
            return one_number_in(action, *speed_offset_range(cfg), what)
        if cfg.action == "catch_up_gain":
            what = "catch-up gain must be one number in [0, {high}] m/s"
            return one_number_in(action, 0.0, cfg.max_catch_up_gain, what)
        what = "acceleration must be one number in [{low}, {high}] m/s^2"
        return one_number_in(action, -cfg.max_accel, cfg.max_accel, what)

    def _catch_up(self) -> np.ndarray:
        """Each AV's catch-up share at its current gap, in [0, 1] (catch_up_gain, offset_catch_up_gain)."""
        cfg = self.cfg
        gaps = self.sim.state.gaps[self.av_slots]
        span = cfg.catch_up_gap_upper - cfg.catch_up_gap_lower
        return np.clip((gaps - cfg.catch_up_gap_lower) / span, 0.0, 1.0)

    def _tracking_accel(self, speed_commands: np.ndarray) -> np.ndarray:
        """action=speed (and speed_offset): the acceleration that closes the gap to each AV's speed command."""
        cfg = self.cfg
        speeds = self.sim.state.speeds[self.av_slots]
        return np.clip((speed_commands - speeds) / cfg.speed_tracking_s, -cfg.max_accel, cfg.max_accel)

    def runs_here(self) -> bool:
        """Whether this process's libsumo is free for this task (``sumo_nets.hosting``)."""
        return self.sim.runs_here()

    def global_state(self) -> np.ndarray:
        return np.clip(global_state(self.sim.state, self.cfg), self.state_space.low, self.state_space.high)

    def ring_states(self) -> np.ndarray:
        """``global_state`` of each ring, shape (rings, 2 * num_vehicles)."""
        state, n = self.sim.state, self.sim.n
        speeds, gaps = state.speeds.reshape(self.rings, n), state.gaps.reshape(self.rings, n)
        scaled = np.concatenate([speeds / self.cfg.obs_speed_scale, gaps / self.cfg.obs_gap_scale], axis=1)
        return np.clip(scaled.astype(np.float32), self.state_space.low, self.state_space.high)

    def close(self) -> None:
        self.sim.close()

    # -- helpers ---------------------------------------------------------------------------

    def _draw_length(self, rng: np.random.Generator) -> float:
        if self.cfg.length_range is None:
            return float(self.cfg.length)
        lo, hi = (float(x) for x in self.cfg.length_range)
        drawn = float(rng.uniform(lo, hi))
        rounded = float(round(drawn))  # whole metres keep the network cache small
        return rounded if lo <= rounded <= hi else drawn

    def _observe(self, state: RingState) -> np.ndarray:
        clock = self.steps / self.horizon_steps if self.cfg.observe_time else None
        spreads = None if self.speed_variances is None else np.sqrt(self.speed_variances)
        obs = observe(
            state, self.av_slots, self.sim._leader_list, self.cfg, self._av_lengths, self.speed_averages, clock, spreads
        )
        space = self.observation_space
        return np.minimum(np.maximum(obs, space.low, out=obs), space.high, out=obs)  # np.clip, without its overhead

    def _infos(self, state: RingState, applied: np.ndarray) -> list[dict[str, Any]]:
        if not self.cfg.step_info or self.rings > 1:  # several rings: no infos (RingVectorEnv)
            return [{} for _ in self.av_slots]
        shared = {
            "time": state.time,
            "length": self.sim.length,
            "positions": state.positions,
            "speeds": state.speeds,
            "gaps": state.gaps,
            "is_av": self.sim.is_av.copy(),  # a fresh array per call: callers may keep infos
            "collisions": state.collisions,
        }
        leader = self.sim.leader
        return [
            {
                **shared,
                "speed": float(state.speeds[slot]),
                "leader_speed": float(state.speeds[leader[slot]]),
                "gap": float(state.gaps[slot]),
                "accel": float(applied[k]),
            }
            for k, slot in enumerate(self.av_slots)
        ]
