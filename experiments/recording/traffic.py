"""Traffic taps: every simulation step's vehicles on ``/vehicles``, and boxes on ``/scene`` for Foxglove's 3D panel.

The ring is tapped as a ``RingSimulation`` step listener, so the IDM override (the env's warm-up,
inside ``reset``) is recorded too; the highway from the shared part of each step's ``info``.

The taps only pass on the arrays a step already made; the encoders (run where the recorder
writes, see ``writer.py``) build the messages: ``/vehicles`` holds one list per quantity (index
k is one vehicle, named by ``id[k]``) at full precision, and ``/scene`` is a ``JsonTemplate``
filled with poses rounded to a millimetre.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from experiments.recording import foxglove as fg
from experiments.recording.writer import NS, JsonTemplate, Recorder, encode_numbers

VEHICLE_SIZE = (1.8, 1.5)  # m: width and height of every vehicle's box
SUMO_LANE_WIDTH = 3.2  # m, netconvert's default: the highway's lanes lie right of the edge line y = 0
HOLE = JsonTemplate.HOLE
Messages = Iterator[tuple[str, str, Any]]


def scene_template(is_av: tuple[bool, ...], length: float) -> JsonTemplate:
    """The ``vehicles`` entity, a box per vehicle (AVs red); holes: sec, nsec, then x, y, qz, qw per vehicle."""
    size = (length, *VEHICLE_SIZE)
    cubes = []
    for av in is_av:
        cube = fg.cube(0.0, 0.0, 0.0, size, fg.RED if av else fg.GREY)
        cube["pose"]["position"] |= {"x": HOLE, "y": HOLE}
        cube["pose"]["orientation"] |= {"z": HOLE, "w": HOLE}
        cubes.append(cube)
    entity = fg.entity(0, "vehicles", cubes=cubes)
    entity["timestamp"] = {"sec": HOLE, "nsec": HOLE}
    return JsonTemplate(fg.scene_update(entity))


class Scene:
    """``/scene`` bytes from vehicle poses, reusing the template while the vehicles' kinds stay the same."""

    def __init__(self, length: float) -> None:
        self.length = length
        self._templates: dict[tuple[bool, ...], JsonTemplate] = {}

    def __call__(self, ns: int, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, is_av: tuple[bool, ...]) -> bytes:
        template = self._templates.get(is_av)
        if template is None:
            template = self._templates[is_av] = scene_template(is_av, self.length)
        half = yaw / 2
        poses = np.round(np.stack([x, y, np.sin(half), np.cos(half)], axis=1), 3)  # mm, and 1e-3 of a quaternion
        return template.fill([str(ns // NS).encode(), str(ns % NS).encode(), *encode_numbers(poses.ravel().tolist())])


class RouteGeometry:
    """Network (x, y) and heading of positions along a route of lanes, as SUMO places a vehicle on a lane:
    at the same fraction of the lane's shape as of its length."""

    def __init__(self, lanes: list[tuple[float, np.ndarray]]) -> None:
        route, points, start = [], [], 0.0
        for length, shape in lanes:
            steps = np.hypot(*np.diff(shape, axis=0).T)
            along = np.concatenate([[0.0], np.cumsum(steps)])
            route.append(start + along * (length / along[-1]))
            points.append(shape)
            start += length
        self.route, self.points = np.concatenate(route), np.concatenate(points)
        d = np.diff(self.points, axis=0)
        self.headings = np.arctan2(d[:, 1], d[:, 0])

    def xy(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.interp(positions, self.route, self.points[:, 0]), np.interp(positions, self.route, self.points[:, 1])

    def heading(self, positions: np.ndarray) -> np.ndarray:
        segment = np.searchsorted(self.route, positions, side="right") - 1
        return self.headings[np.minimum(np.maximum(segment, 0), len(self.headings) - 1)]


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
        positions, speeds, accels = np.frombuffer(arrays).reshape(3, -1)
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
        yield "/vehicles", "tmarl.Vehicles", message
        yield "/scene", "foxglove.SceneUpdate", self.scene(ns, x, y, self.geometry.heading(positions), self.is_av)


class RingTap:
    """A ``RingSimulation`` listener: after every SUMO step, that step's arrays to the recorder."""

    def __init__(self, recorder: Recorder, simulation: Any) -> None:
        self.recorder, self.sim = recorder, simulation
        self._key: int | None = None
        self._episode = -1

    def __call__(self, state: Any) -> None:
        rec, sim = self.recorder, self.sim
        if rec.episode != self._episode:  # the first step of an episode: its geometry (the length may change)
            self._episode = rec.episode
            encoder = RingEncoder(list(sim.ids), sim.is_av.tolist(), sim.lane_shapes(), float(sim.cfg.human.length))
            self._key = rec.encoder(encoder)
        ns = rec.time_ns(state.time)
        # One bytes object, not three arrays: the cheapest thing to hand to the writer process.
        arrays = np.concatenate((state.positions, state.speeds, state.accels)).tobytes()
        rec.call(self._key, ns, rec.episode, state.time, arrays, state.collisions, state.controlled)


class HighwayEncoder:
    """``/vehicles`` and ``/scene`` from a highway step's shared info (the same on either backend)."""

    def __init__(self, step_length: float, lanes: int, vehicle_length: float) -> None:
        self.step_length, self.lanes, self.vehicle_length = step_length, lanes, vehicle_length
        self.scene = Scene(vehicle_length)
        self._episode, self._last = -1, {}

    def __call__(self, ns: int, episode: int, time: float, ids: list[str], x: np.ndarray, *rest) -> Messages:
        lane, speed, is_agent = rest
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
            "id": list(ids),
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


class HighwayTap:
    def __init__(self, recorder: Recorder, cfg: Any) -> None:
        self.recorder = recorder
        self._key = recorder.encoder(HighwayEncoder(cfg.step_length, cfg.lanes, cfg.vehicle_length))

    def __call__(self, info: dict[str, Any], ns: int) -> None:
        shared = (info["vehicle_ids"], info["vehicle_x"], info["vehicle_lane"], info["vehicle_speed"])
        self.recorder.call(self._key, ns, self.recorder.episode, float(info["time"]), *shared, info["vehicle_is_agent"])
