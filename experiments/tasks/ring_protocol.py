"""The ring's evaluation protocol (Stern et al. 2018 as the thesis behind seed 004 runs it), and its metrics.

600 s in all by default: IDM drives the AVs for ``override_s`` so stop-and-go waves form
(this is the env's warm-up), then the policy under test drives for ``control_s``. Metrics
come from the physical trajectory, never from the learned observation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv

from controllers import IDMParams, Policy, equilibrium_speed
from sumo_nets.ring import RingState


@dataclass
class Trajectory:
    """Every SUMO step of one episode, warm-up included. Arrays are (steps, vehicles)."""

    step_length: float
    length: float
    is_av: np.ndarray
    times: list[float] = field(default_factory=list)
    positions: list[np.ndarray] = field(default_factory=list)
    speeds: list[np.ndarray] = field(default_factory=list)
    accels: list[np.ndarray] = field(default_factory=list)
    collisions: list[int] = field(default_factory=list)
    controlled: list[bool] = field(default_factory=list)

    def __call__(self, state: RingState) -> None:  # a RingSimulation step listener
        self.times.append(state.time)
        self.positions.append(state.positions)
        self.speeds.append(state.speeds)
        self.accels.append(state.accels)
        self.collisions.append(state.collisions)
        self.controlled.append(state.controlled)

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "times": np.asarray(self.times),
            "positions": np.asarray(self.positions),
            "speeds": np.asarray(self.speeds),
            "accels": np.asarray(self.accels),
            "collisions": np.asarray(self.collisions),
            "controlled": np.asarray(self.controlled, dtype=bool),
        }


def run_episode(env: Any, policy: Policy, seed: int) -> Trajectory:
    """Roll one episode of a ring env (Gymnasium or PettingZoo) under ``policy``, recording every step."""
    sim = env.simulation
    trajectory = Trajectory(sim.dt, sim.length, sim.is_av.copy())
    sim.add_listener(trajectory)
    try:
        policy.reset()
        obs, info = env.reset(seed=seed)
        trajectory.length = sim.length
        if isinstance(env, ParallelEnv):
            while env.agents:
                obs, _, _, _, info = env.step(policy.act(obs, info))
        else:
            done = False
            while not done:
                obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
                done = terminated or truncated
    finally:
        sim.remove_listener(trajectory)
    return trajectory


def protocol_overrides(override_s: float, control_s: float) -> dict[str, float]:
    """Env settings that turn a training env into the evaluation protocol."""
    return {"warmup_s": override_s, "horizon_s": control_s, "length_range": None}


def ring_metrics(trajectory: Trajectory, window_s: float, idm: IDMParams, vehicle_length: float) -> dict[str, Any]:
    data = trajectory.arrays()
    speeds, controlled = data["speeds"], data["controlled"]
    window = max(1, round(window_s / trajectory.step_length))
    controlled_speeds = speeds[controlled]
    last = controlled_speeds[-window:]
    av_accels = data["accels"][controlled][-window:][:, trajectory.is_av]
    n = speeds.shape[1]
    # SUMO reports a collision every step the cars overlap; count each one once, when it starts.
    onsets = np.maximum(np.diff(data["collisions"], prepend=0), 0)
    return {
        "saturated_velocity": float(last.mean()),
        "speed_std": float(last.std()),
        "mean_speed": float(controlled_speeds.mean()),
        "collisions": int(onsets[controlled].sum()),
        "warmup_collisions": int(onsets[~controlled].sum()),
        "av_mean_abs_accel": float(np.abs(av_accels).mean()),
        "equilibrium_speed": equilibrium_speed(trajectory.length / n - vehicle_length, idm),
        "controlled_s": round(float(controlled.sum() * trajectory.step_length), 6),
        "length": trajectory.length,
        "num_vehicles": n,
        "num_avs": int(trajectory.is_av.sum()),
    }


METRIC_DOC = {
    "saturated_velocity": "mean speed of all vehicles over the last window_s, m/s",
    "speed_std": "std of all vehicles' speeds over the last window_s, m/s",
    "mean_speed": "mean speed of all vehicles over the whole controlled phase, m/s",
    "collisions": "collisions that began while the policy drove (0 is the only good value)",
    "warmup_collisions": "collisions that began during the IDM override",
    "av_mean_abs_accel": "the AVs' mean |acceleration| over the last window_s, m/s^2",
    "equilibrium_speed": "analytic uniform-flow IDM speed for this length and vehicle count, m/s",
}


def episode_return(trajectory: Trajectory, accel_penalty: float) -> float:
    """The ring reward summed over the controlled phase: mean speed - alpha * mean |a_AV| per step."""
    data = trajectory.arrays()
    controlled = data["controlled"]
    speeds = data["speeds"][controlled].mean(axis=1)
    effort = np.abs(data["accels"][controlled][:, trajectory.is_av]).mean(axis=1)
    return float((speeds - accel_penalty * effort).sum())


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
            out[key] = values[-1]
    if len(runs) > 1:
        out["seeds"] = len(runs)
    return out
