"""The ring's recordings: every SUMO step's vehicles on ``/vehicles`` and ``/scene`` (the tap), and the
trajectory and metrics rebuilt from them (the replay).

The ring is tapped as a ``RingSimulation`` step listener, so the IDM override (the env's warm-up,
inside ``reset``) is recorded too. ``/vehicles`` holds every step's positions, speeds,
accelerations and (when the env measures it) fuel rates at full precision, so ``ring_metrics``
on the rebuilt ``Trajectory`` gives the live run's numbers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from controllers import IDMParams
from experiments.recording.reader import Recording
from experiments.recording.rebuild import vehicles
from experiments.recording.traffic import Messages, RouteGeometry, Scene
from experiments.recording.wrappers import NoTap, first_info
from experiments.recording.writer import Recorder
from experiments.tasks.ring_protocol import Trajectory, episode_return, ring_metrics


class RingEncoder:
    """``/vehicles`` and ``/scene`` of one ring episode from a step's ``RingState`` arrays."""

    def __init__(self, ids: list[str], is_av: list[bool], lanes: list[tuple[float, np.ndarray]], vehicle_length: float):
        self.ids, self.is_av, self.geometry = ids, tuple(is_av), RouteGeometry(lanes)
        self.length = sum(length for length, _ in lanes)
        self.lane = [1] * len(ids)
        self.scene = Scene(vehicle_length)

    def __call__(
        self, ns: int, episode: int, time: float, arrays: bytes, collisions: int, controlled: bool
    ) -> Messages:
        rows = np.frombuffer(arrays).reshape(-1, len(self.ids))
        positions, speeds, accels = rows[:3]
        x, y = self.geometry.xy(positions)
        message = {
            "episode": episode,
            "time": time,
            "controlled": bool(controlled),
            "collisions": int(collisions),
            "length": self.length,
            "id": self.ids,
            "x": x.tolist(),
            "y": y.tolist(),
            "position": positions.tolist(),
            "lane": self.lane,
            "speed": speeds.tolist(),
            "accel": accels.tolist(),
            "is_av": list(self.is_av),
        }
        if len(rows) > 3:  # the env measures fuel (mg/s per vehicle)
            message["fuel"] = rows[3].tolist()
        yield "/vehicles", "tmarl.Vehicles", message
        yield "/scene", "foxglove.SceneUpdate", self.scene(ns, x, y, self.geometry.heading(positions), self.is_av)


class RingTap(NoTap):
    """A ``RingSimulation`` listener: after every SUMO step, the IDM override inside ``reset`` included,
    that step's arrays to the recorder. The clock is the step's ``time``."""

    def __init__(self, recorder: Recorder, multi: bool) -> None:
        self.recorder, self.multi = recorder, multi
        self.sim: Any = None
        self._key: int | None = None
        self._episode = -1

    def attach(self, env: Any) -> None:
        self.sim = env.unwrapped.simulation
        self.sim.add_listener(self)

    def detach(self, env: Any) -> None:
        if self.sim is not None:
            self.sim.remove_listener(self)
            self.sim = None

    def clock(self, env: Any, info: Any) -> float | None:
        info = first_info(info) if self.multi else info
        return float(info["time"]) if "time" in info else None

    def __call__(self, state: Any) -> None:
        rec, sim = self.recorder, self.sim
        if rec.episode != self._episode:  # the first step of an episode: its geometry (the length may change)
            self._episode = rec.episode
            encoder = RingEncoder(list(sim.ids), sim.is_av.tolist(), sim.lane_shapes(), float(sim.cfg.human.length))
            self._key = rec.encoder(encoder)
        ns = rec.time_ns(state.time)
        # One bytes object, not three arrays: the cheapest thing to hand to the writer process.
        fuel = () if state.fuel is None else (state.fuel,)
        arrays = np.concatenate((state.positions, state.speeds, state.accels, *fuel)).tobytes()
        rec.call(self._key, ns, rec.episode, state.time, arrays, state.collisions, state.controlled)


def ring_trajectory(recording: Recording) -> Trajectory:
    """The last episode's trajectory, warm-up included, as ``ring_protocol.run_episode`` made it."""
    steps = vehicles(recording)
    run = recording.meta("run")
    trajectory = Trajectory(float(run["step_length"]), float(steps[0]["length"]), np.asarray(steps[0]["is_av"]))
    for m in steps:
        trajectory.times.append(m["time"])
        trajectory.positions.append(np.asarray(m["position"]))
        trajectory.speeds.append(np.asarray(m["speed"]))
        trajectory.accels.append(np.asarray(m["accel"]))
        trajectory.collisions.append(m["collisions"])
        trajectory.controlled.append(m["controlled"])
        if "fuel" in m:
            trajectory.fuel.append(np.asarray(m["fuel"]))
    return trajectory


def ring_episode_metrics(recording: Recording, trajectory: Trajectory) -> dict[str, Any]:
    """``ring_metrics`` and the episode's return, as the live run computed them, from the recording."""
    run = recording.meta("run")
    metrics = ring_metrics(trajectory, float(run["window_s"]), IDMParams(**run["idm"]), float(run["vehicle_length"]))
    metrics["return"] = episode_return(trajectory, float(run["accel_penalty"]))
    return metrics
