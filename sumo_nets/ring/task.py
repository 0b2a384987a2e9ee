"""The ring-road MDP on top of RingSimulation: observation, action, reward and info.

Both the Gymnasium env (one AV) and the PettingZoo env (many AVs) are thin shells over
``RingTask``. Observation and reward are small functions so they are easy to replace.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from sumo_nets.ring.config import RingConfig
from sumo_nets.ring.simulation import RingSimulation, RingState


def mean_gap(length: float, cfg: RingConfig) -> float:
    """The bumper gap of uniform spacing on a ring of ``length``, scaled as the gaps are."""
    return (length / cfg.num_vehicles - cfg.human.length) / cfg.obs_gap_scale


def observe(
    state: RingState,
    av_slots: list[int],
    leader: list[int],
    cfg: RingConfig,
    length: float,
    speed_averages: np.ndarray | None = None,
) -> np.ndarray:
    """Per AV: [speed, leader speed - speed] / obs_speed_scale and gap / obs_gap_scale (and, with
    ``observe_density``, the ring's mean gap, scaled the same way; with ``speed_averages``, the
    AV's own average speed, scaled as the speeds are)."""
    speeds, gaps = state.speeds.tolist(), state.gaps.tolist()  # floats: numpy is slow one element at a time
    speed_scale, gap_scale = cfg.obs_speed_scale, cfg.obs_gap_scale
    density = [mean_gap(length, cfg)] if cfg.observe_density else []
    averages = [] if speed_averages is None else (speed_averages / speed_scale).tolist()
    rows = []
    for k, slot in enumerate(av_slots):
        v = speeds[slot]
        row = [v / speed_scale, (speeds[leader[slot]] - v) / speed_scale, gaps[slot] / gap_scale, *density]
        if averages:
            row.append(averages[k])
        rows.append(row)
    return np.array(rows, dtype=np.float32)


def reward(state: RingState, av_accel: np.ndarray, cfg: RingConfig) -> float:
    """Seed eq. 4.1: the mean speed of all vehicles minus alpha times the AVs' mean |a|."""
    # sum / count is what mean computes, without mean's Python-level overhead
    mean_speed = state.speeds.sum() / state.speeds.size
    return float(mean_speed - cfg.accel_penalty * (np.abs(av_accel).sum() / av_accel.size))


def global_state(state: RingState, cfg: RingConfig) -> np.ndarray:
    """Every vehicle's speed and gap, in ring order, scaled as the observations are."""
    return np.concatenate([state.speeds / cfg.obs_speed_scale, state.gaps / cfg.obs_gap_scale]).astype(np.float32)


class RingTask:
    def __init__(self, cfg: RingConfig) -> None:
        self.cfg = cfg
        self.sim = RingSimulation(cfg)
        self.av_slots = np.flatnonzero(self.sim.is_av).tolist()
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
        self.observation_space = spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)
        n = cfg.num_vehicles
        self.state_space = spaces.Box(
            low=np.array([0.0] * n + [gap_lo] * n, np.float32),
            high=np.array([v_hi] * n + [gap_hi] * n, np.float32),
            dtype=np.float32,
        )
        self.speed_action = cfg.action == "speed"  # read every SUMO step
        if cfg.action == "discrete":
            self.action_space: spaces.Space = spaces.Discrete(cfg.discrete_levels)
            self.accel_levels = np.linspace(-cfg.max_accel, cfg.max_accel, cfg.discrete_levels)
        elif cfg.action == "speed":
            self.action_space = spaces.Box(0.0, cfg.max_speed_command, shape=(1,), dtype=np.float32)
        else:
            self.action_space = spaces.Box(-cfg.max_accel, cfg.max_accel, shape=(1,), dtype=np.float32)

    # -- the MDP ---------------------------------------------------------------------------

    def reset(self, rng: np.random.Generator) -> tuple[np.ndarray, list[dict[str, Any]]]:
        self.steps = 0
        state = self.sim.reset(rng, self._draw_length(rng))
        if self.average_rate:
            self.speed_averages = state.speeds[self.av_slots]  # the memory starts when control does
        return self._observe(state), self._infos(state, np.zeros(len(self.av_slots)))

    def step(self, actions: list[Any]) -> tuple[np.ndarray, float, bool, bool, list[dict[str, Any]]]:
        """One decision: the commanded accelerations for ``action_repeat`` SUMO steps; the reward is their mean."""
        decided = np.array([self.decode_action(a) for a in actions])
        total, count = 0.0, 0
        for _ in range(self.cfg.action_repeat):
            commanded = self._tracking_accel(decided) if self.speed_action else decided
            state = self.sim.step(commanded)
            applied = self.sim.last_av_accel
            self.steps += 1
            if self.speed_averages is not None:
                self.speed_averages = self.speed_averages + self.average_rate * (
                    state.speeds[self.av_slots] - self.speed_averages
                )
            total += reward(state, applied, self.cfg)
            if self.cfg.failsafe_penalty:
                total -= self.cfg.failsafe_penalty * float(np.abs(commanded - applied).sum() / applied.size)
            count += 1
            terminated = state.collisions > 0
            truncated = self.steps >= self.horizon_steps
            if terminated or truncated:
                break
        return (
            self._observe(state),
            total / count,
            terminated,
            truncated,
            self._infos(state, applied),
        )

    def decode_action(self, action: Any) -> float:
        """The commanded acceleration in m/s^2 (action=speed: the speed command in m/s); raise on an
        action outside the action space."""
        bound = self.cfg.max_accel
        if self.cfg.action == "speed":
            top = self.cfg.max_speed_command
            speed = np.asarray(action, dtype=float).reshape(-1)
            if speed.size != 1 or not np.isfinite(speed[0]) or not -1e-6 <= speed[0] <= top * (1 + 1e-6):
                raise ValueError(f"action: speed command must be one number in [0, {top}] m/s, got {action!r}")
            return float(speed[0])
        if self.cfg.action == "discrete":
            index = np.asarray(action).reshape(-1)
            levels = self.cfg.discrete_levels
            if index.size != 1 or index[0] not in range(levels):
                raise ValueError(
                    f"action: must be an integer in [0, {levels - 1}] (accelerations -{bound}..+{bound} m/s^2), "
                    f"got {action!r}"
                )
            return float(self.accel_levels[int(index[0])])
        value = np.asarray(action, dtype=float).reshape(-1)
        if value.size != 1 or not np.isfinite(value[0]) or abs(value[0]) > bound * (1 + 1e-6):
            raise ValueError(f"action: acceleration must be one number in [-{bound}, {bound}] m/s^2, got {action!r}")
        return float(value[0])

    def _tracking_accel(self, speed_commands: np.ndarray) -> np.ndarray:
        """action=speed: the acceleration that closes the gap to each AV's speed command."""
        cfg = self.cfg
        speeds = self.sim.state.speeds[self.av_slots]
        return np.clip((speed_commands - speeds) / cfg.speed_tracking_s, -cfg.max_accel, cfg.max_accel)

    def runs_here(self) -> bool:
        """Whether this process's libsumo is free for this task (``sumo_nets.hosting``)."""
        return self.sim.runs_here()

    def global_state(self) -> np.ndarray:
        return np.clip(global_state(self.sim.state, self.cfg), self.state_space.low, self.state_space.high)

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
        obs = observe(state, self.av_slots, self.sim._leader_list, self.cfg, self.sim.length, self.speed_averages)
        space = self.observation_space
        return np.minimum(np.maximum(obs, space.low, out=obs), space.high, out=obs)  # np.clip, without its overhead

    def _infos(self, state: RingState, applied: np.ndarray) -> list[dict[str, Any]]:
        if not self.cfg.step_info:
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
