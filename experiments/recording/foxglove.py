"""Builders of Foxglove messages as plain JSON (foxglove.SceneUpdate, LaserScan, RawImage)."""

from __future__ import annotations

import base64
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from experiments.recording.writer import stamp

FRAME = "map"  # every message's frame: poses are given in it, so no transforms are needed
RED = {"r": 0.9, "g": 0.1, "b": 0.1, "a": 1.0}
GREY = {"r": 0.75, "g": 0.75, "b": 0.75, "a": 1.0}
DARK = {"r": 0.2, "g": 0.2, "b": 0.2, "a": 1.0}
GREEN = {"r": 0.2, "g": 0.7, "b": 0.3, "a": 1.0}
BLUE = {"r": 0.1, "g": 0.4, "b": 0.9, "a": 1.0}
ZERO = {"sec": 0, "nsec": 0}


def quaternion_z(yaw: float) -> dict[str, float]:
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}


def pose(x: float, y: float, z: float = 0.0, yaw: float = 0.0) -> dict[str, Any]:
    return {"position": {"x": x, "y": y, "z": z}, "orientation": quaternion_z(yaw)}


def cube(x: float, y: float, yaw: float, size: Sequence[float], color: dict[str, float]) -> dict[str, Any]:
    """A box resting on the ground (z = 0), ``size`` (length, width, height) m."""
    return {"pose": pose(x, y, size[2] / 2, yaw), "size": dict(zip("xyz", size)), "color": color}


def line_strip(
    points: Sequence[Sequence[float]], color: dict[str, float], thickness: float, loop: bool = False
) -> dict:
    return {
        "type": 1 if loop else 0,
        "pose": pose(0.0, 0.0),
        "thickness": thickness,
        "scale_invariant": False,
        "points": [{"x": float(p[0]), "y": float(p[1]), "z": 0.01} for p in points],
        "color": color,
        "colors": [],
        "indices": [],
    }


def entity(ns: int, name: str, cubes: list | None = None, lines: list | None = None) -> dict[str, Any]:
    return {
        "timestamp": stamp(ns),
        "frame_id": FRAME,
        "id": name,
        "lifetime": ZERO,
        "frame_locked": False,
        "metadata": [],
        "arrows": [],
        "cubes": cubes or [],
        "spheres": [],
        "cylinders": [],
        "lines": lines or [],
        "triangles": [],
        "texts": [],
        "models": [],
    }


def scene_update(*entities: dict[str, Any]) -> dict[str, Any]:
    """Entities replace earlier ones of the same id on the topic."""
    return {"deletions": [], "entities": list(entities)}


def laser_scan(ns: int, x: float, y: float, heading: float, angles: np.ndarray, ranges: np.ndarray) -> dict:
    """A scan from the pose (x, y, heading). Foxglove spaces its ranges evenly, and rays such as the
    e-puck's are not: they go in 1-degree bins from the first ray's angle to the last, the bins
    between rays at range 0 (drawn at the scan's origin, under the robot)."""
    degrees = np.round(np.degrees(angles)).astype(int)
    order = np.argsort(degrees)
    lo, hi = int(degrees[order[0]]), int(degrees[order[-1]])
    bins = np.zeros(hi - lo + 1)
    intensities = np.zeros(hi - lo + 1)
    bins[degrees - lo] = ranges
    intensities[degrees - lo] = 1.0
    return {
        "timestamp": stamp(ns),
        "frame_id": FRAME,
        "pose": pose(x, y, 0.02, heading),
        "start_angle": math.radians(lo),
        "end_angle": math.radians(hi),
        "ranges": bins.tolist(),
        "intensities": intensities.tolist(),
    }


def raw_image(ns: int, image: np.ndarray, frame_id: str = "camera") -> dict[str, Any]:
    """A mono8 image (H x W uint8)."""
    image = np.ascontiguousarray(image, dtype=np.uint8)
    height, width = image.shape
    return {
        "timestamp": stamp(ns),
        "frame_id": frame_id,
        "width": int(width),
        "height": int(height),
        "encoding": "mono8",
        "step": int(width),
        "data": base64.b64encode(image.tobytes()).decode("ascii"),
    }
