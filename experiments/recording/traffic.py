"""What every traffic task's recording shares: vehicles as boxes on ``/scene`` for Foxglove's 3D panel,
and positions along a route of lanes as network (x, y).

A traffic task's tap (in its task module) only passes on the arrays a step already made; its
encoder (run where the recorder writes, see ``writer.py``) builds the messages: ``/vehicles``
holds one list per quantity (index k is one vehicle, named by ``id[k]``) at full precision, and
``/scene`` is a ``JsonTemplate`` (``Scene``) filled with poses rounded to a millimetre.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from experiments.recording import foxglove as fg
from experiments.recording.writer import NS, JsonTemplate, encode_numbers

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
