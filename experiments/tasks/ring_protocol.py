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
    fuel: list[np.ndarray] = field(default_factory=list)  # mg/s per vehicle, when the env measures it

    def __call__(self, state: RingState) -> None:  # a RingSimulation step listener
        self.times.append(state.time)
        self.positions.append(state.positions)
        self.speeds.append(state.speeds)
        self.accels.append(state.accels)
        self.collisions.append(state.collisions)
        self.controlled.append(state.controlled)
        if state.fuel is not None:
            self.fuel.append(state.fuel)

    def arrays(self) -> dict[str, np.ndarray]:
        out = {
            "times": np.asarray(self.times),
            "positions": np.asarray(self.positions),
            "speeds": np.asarray(self.speeds),
            "accels": np.asarray(self.accels),
            "collisions": np.asarray(self.collisions),
            "controlled": np.asarray(self.controlled, dtype=bool),
        }
        if self.fuel:
            out["fuel"] = np.asarray(self.fuel)
        return out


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


def protocol_overrides(override_s: float, control_s: float) -> dict[str, Any]:
    """Env settings that turn a training env into the evaluation protocol."""
    return {"warmup_s": override_s, "horizon_s": control_s, "length_range": None, "measure_fuel": True}


PETROL_G_PER_L = 745.0  # density of petrol (EN 228: 720-775 g/L), to turn SUMO's mg of fuel into litres
STOPPED_BELOW = 0.5  # m/s: a vehicle slower than this counts as stopped
MOVING_ABOVE = 0.5  # m/s: time headway is taken only while the AV moves faster than this


def traffic_metrics(
    speeds: np.ndarray, gaps: np.ndarray, crossings: np.ndarray, fuel: np.ndarray | None, is_av: np.ndarray, dt: float
) -> dict[str, Any]:
    """What a traffic engineer reports over a span of steps; arrays are (steps, vehicles)."""
    leader = np.roll(np.arange(speeds.shape[1]), -1)
    closing = speeds - speeds[:, leader]
    ttc = np.where(closing > 1e-6, gaps / np.where(closing > 1e-6, closing, 1.0), np.inf)
    av_speed, av_gap = speeds[:, is_av], gaps[:, is_av]
    moving = av_speed > MOVING_ABOVE
    out: dict[str, Any] = {
        "speed_std": float(speeds.std()),
        "stopped_fraction": float((speeds < STOPPED_BELOW).mean()),
        "av_min_gap": float(av_gap.min()),
        "av_min_time_headway": float((av_gap[moving] / av_speed[moving]).min()) if moving.any() else None,
        "min_time_to_collision": float(ttc.min()) if np.isfinite(ttc).any() else None,
        "throughput": float(crossings.sum() * 3600.0 / (len(speeds) * dt)),
    }
    if fuel is not None:
        for key, columns in (("fuel", slice(None)), ("av_fuel", is_av)):
            litres = fuel[:, columns].sum() * dt / 1e3 / PETROL_G_PER_L
            km = speeds[:, columns].sum() * dt / 1e3
            out[f"{key}_l_per_100km"] = float(100.0 * litres / km) if km > 0 else None
        out["fuel_l_per_h"] = float(fuel.mean() * 3600.0 / 1e3 / PETROL_G_PER_L)  # per vehicle
    return out


def ring_gaps(positions: np.ndarray, length: float, vehicle_length: float) -> np.ndarray:
    """Bumper-to-bumper gaps to the vehicle ahead, (steps, vehicles), from ring positions in driving order."""
    return (np.roll(positions, -1, axis=1) - positions) % length - vehicle_length


def av_time_headways(trajectory: Trajectory, vehicle_length: float) -> tuple[np.ndarray, np.ndarray]:
    """Times and the AVs' smallest time headway (gap / speed, NaN while all AVs are slower than
    MOVING_ABOVE) at every controlled step."""
    data = trajectory.arrays()
    controlled = data["controlled"]
    gaps = ring_gaps(data["positions"][controlled], trajectory.length, vehicle_length)[:, trajectory.is_av]
    speeds = data["speeds"][controlled][:, trajectory.is_av]
    smallest = np.where(speeds > MOVING_ABOVE, gaps / np.maximum(speeds, MOVING_ABOVE), np.inf).min(axis=1)
    return data["times"][controlled], np.where(np.isinf(smallest), np.nan, smallest)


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
    positions = data["positions"]
    gaps = ring_gaps(positions, trajectory.length, vehicle_length)
    # a vehicle passes the ring's position 0 when its position wraps round
    crossings = np.vstack([np.zeros((1, n), bool), np.diff(positions, axis=0) < -trajectory.length / 2])
    fuel = data.get("fuel")
    spans = {"": np.flatnonzero(controlled)[-window:], "_control": np.flatnonzero(controlled)}
    traffic = {
        f"{key}{suffix}": value
        for suffix, rows in spans.items()
        for key, value in traffic_metrics(
            speeds[rows],
            gaps[rows],
            crossings[rows],
            None if fuel is None else fuel[rows],
            trajectory.is_av,
            trajectory.step_length,
        ).items()
    }
    return traffic | {
        "saturated_velocity": float(last.mean()),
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
    "speed_std": "std of all vehicles' speeds over the last window_s, m/s (_control: the whole controlled phase)",
    "stopped_fraction": f"fraction of vehicle-time below {STOPPED_BELOW} m/s, last window_s (and _control)",
    "av_min_gap": "the AVs' smallest bumper-to-bumper gap, m, last window_s (and _control)",
    "av_min_time_headway": f"the AVs' smallest gap / speed while faster than {MOVING_ABOVE} m/s, s (and _control)",
    "min_time_to_collision": "smallest gap / closing speed of any vehicle, s; None: nobody closed in (and _control)",
    "throughput": "vehicles per hour past the ring's position 0, last window_s (and _control)",
    "fuel_l_per_100km": f"all vehicles' fuel (SUMO HBEFA4/PC_petrol_Euro-4, {PETROL_G_PER_L:g} g/L), L/100 km "
    "(and _control)",
    "av_fuel_l_per_100km": "the same for the AVs alone",
    "fuel_l_per_h": "mean fuel rate per vehicle, L/h (standing traffic burns fuel and covers no distance)",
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
        if isinstance(value, float) or value is None:
            numbers = [v for v in values if v is not None]
            out[key] = float(np.mean(numbers)) if numbers else None
            if key in MEASURED and len(runs) > 1:
                out[f"{key}_std"] = float(np.std(values))
        elif key == "collisions":
            out[key] = int(sum(values))
        else:
            out[key] = values[-1]
    if len(runs) > 1:
        out["seeds"] = len(runs)
    return out
