"""The highway's recordings: every step's vehicles on ``/vehicles`` and ``/scene`` (the tap), and the
metrics rebuilt by the live run's own scoring code on the recorded steps (the replay).

The tap reads the shared part of each step's ``info`` (the same on either backend).
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np

from experiments.recording.playback import Replayer, episodes
from experiments.recording.reader import Recording
from experiments.recording.rebuild import playback
from experiments.recording.traffic import SUMO_LANE_WIDTH, Messages, Scene
from experiments.recording.wrappers import NoTap, first_info
from experiments.recording.writer import Recorder
from experiments.tasks.highway_episodes import HighwayTrajectory, mean_highway_metrics, run_highway_episode


class HighwayEncoder:
    """``/vehicles`` and ``/scene`` from a highway step's shared info (the same on either backend)."""

    def __init__(self, step_length: float, lanes: int, vehicle_length: float) -> None:
        self.step_length, self.lanes, self.vehicle_length = step_length, lanes, vehicle_length
        self.scene = Scene(vehicle_length)
        self._episode, self._last = -1, {}

    def __call__(self, ns: int, episode: int, time: float, index: np.ndarray, x: np.ndarray, *rest) -> Messages:
        lane, speed, is_agent = rest
        ids = [int(i) for i in np.asarray(index)]
        if episode != self._episode:
            self._episode, self._last = episode, {}
        speeds = np.asarray(speed, dtype=float).tolist()
        # info has the agents' accelerations only: every vehicle's is its speed change over the step.
        last = self._last
        accel = [(v - last[i]) / self.step_length if i in last else 0.0 for i, v in zip(ids, speeds)]
        self._last = dict(zip(ids, speeds))
        x = np.asarray(x, dtype=float)
        lane = np.asarray(lane).astype(int)
        # The road runs along +x from (0, 0); lane 1 (the rightmost) is the farthest right of y = 0.
        y = -(self.lanes - lane + 0.5) * SUMO_LANE_WIDTH
        is_av = tuple(np.asarray(is_agent, dtype=bool).tolist())
        message = {
            "episode": episode,
            "time": time,
            "id": [f"vehicle_{i}" for i in ids],  # the episode's vehicle numbers (agents first)
            "x": x.tolist(),
            "y": y.tolist(),
            "position": x.tolist(),
            "lane": lane.tolist(),
            "speed": speeds,
            "accel": accel,
            "is_av": list(is_av),
        }
        yield "/vehicles", "tmarl.Vehicles", message
        yield "/scene", "foxglove.SceneUpdate", self.scene(ns, x - self.vehicle_length / 2, y, np.zeros(len(x)), is_av)


class HighwayTap(NoTap):
    """Each step's vehicles, from the shared part of its info (the first agent's, on a ParallelEnv)."""

    def __init__(self, recorder: Recorder, cfg: Any, multi: bool) -> None:
        self.recorder, self.multi = recorder, multi
        self._key = recorder.encoder(HighwayEncoder(cfg.step_length, cfg.lanes, cfg.vehicle_length))

    def _shared(self, info: Any) -> dict[str, Any]:
        return first_info(info) if self.multi else info

    def clock(self, env: Any, info: Any) -> float | None:
        shared = self._shared(info)
        return float(shared["time"]) if "time" in shared else None

    def reset(self, env: Any, info: Any, ns: int) -> None:
        self.step(env, info, ns)

    def step(self, env: Any, info: Any, ns: int) -> None:
        shared = self._shared(info)
        if not shared:
            return
        vehicles = (shared["vehicle_index"], shared["vehicle_x"], shared["vehicle_lane"], shared["vehicle_speed"])
        self.recorder.call(
            self._key, ns, self.recorder.episode, float(shared["time"]), *vehicles, shared["vehicle_is_agent"]
        )


def highway_metrics(recording: Recording) -> tuple[dict[str, Any], HighwayTrajectory]:
    """``run_highway_episode`` over the recorded episodes: the run's metrics and its last trajectory."""
    run = recording.meta("run")
    extra: list[list[dict[str, Any]]] = [[] for _ in episodes(recording.topic("/step"))]
    for m in recording.topic("/vehicles"):  # one per /step message: the info's shared vehicle arrays
        extra[m["episode"]].append(
            {
                "time": m["time"],
                "vehicle_index": np.array([int(name.rsplit("_", 1)[1]) for name in m["id"]], dtype=np.int64),
                "vehicle_x": np.asarray(m["position"], dtype=float),
                "vehicle_lane": np.asarray(m["lane"], dtype=int),
                "vehicle_speed": np.asarray(m["speed"], dtype=float),
                "vehicle_is_agent": np.asarray(m["is_av"], dtype=bool),
            }
        )
    task = SimpleNamespace(cfg=SimpleNamespace(step_length=float(run["step_length"])))
    env = playback(recording, bool(run["multi"]), extra, task=task)
    runs, trajectory = [], None
    for _ in range(len(extra)):
        metrics, trajectory = run_highway_episode(env, Replayer(), 0)
        runs.append(metrics)
    return {"backend": run["backend"], "traffic": run["traffic"], **mean_highway_metrics(runs)}, trajectory
