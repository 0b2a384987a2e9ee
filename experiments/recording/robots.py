"""What every robot task's recording shares: poses on ``/robots``, the robots as boxes on ``/scene``,
and proximity rays as ``foxglove.LaserScan``.

A robot task's tap (in its task module) subclasses ``RobotTap``: it says where the poses are, what
the episode's clock is, and what else Foxglove can draw of it (a track, shelves, a camera frame).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from experiments.recording import foxglove as fg
from experiments.recording.writer import Recorder

Pose = tuple[float, float, float]


def robots_message(episode: int, time: float, poses: dict[str, Pose]) -> dict[str, Any]:
    rows = [{"id": k, "x": float(x), "y": float(y), "heading": float(h)} for k, (x, y, h) in poses.items()]
    return {"episode": episode, "time": time, "robots": rows}


class RobotTap:
    """Writes ``/robots`` and ``/scene`` each step; subclasses say where the poses are and what else to draw."""

    robot_size = (0.2, 0.2, 0.1)

    def __init__(self, recorder: Recorder) -> None:
        self.recorder = recorder

    def attach(self, env: Any) -> None:
        pass

    def detach(self, env: Any) -> None:
        pass

    def clock(self, env: Any, info: dict[str, Any]) -> float:  # every task defines its own
        raise NotImplementedError

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:  # every task defines its own
        raise NotImplementedError

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        """Scene entities fixed for the episode (track, shelves, obstacles), written at reset."""
        return []

    def extra(self, env: Any, info: dict[str, Any], ns: int) -> None:
        """Per-step topics beyond poses and the robots' boxes."""

    def reset(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self._write(env, info, ns, self.static(env, ns))

    def step(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self._write(env, info, ns, [])

    def _write(self, env: Any, info: dict[str, Any], ns: int, entities: list[dict[str, Any]]) -> None:
        rec = self.recorder
        poses = self.poses(env, info)
        rec.write("/robots", "tmarl.Robots", ns, robots_message(rec.episode, self.clock(env, info), poses))
        boxes = [fg.cube(x, y, h, self.robot_size, fg.BLUE) for x, y, h in poses.values()]
        rec.write(
            "/scene", "foxglove.SceneUpdate", ns, fg.scene_update(*entities, *self.entities(env, info, ns, boxes))
        )
        self.extra(env, info, ns)

    def entities(self, env: Any, info: dict[str, Any], ns: int, boxes: list) -> list[dict[str, Any]]:
        return [fg.entity(ns, "robots", cubes=boxes)]


def write_scan(recorder: Recorder, topic: str, ns: int, pose: Pose, sensors: Any, readings: Any) -> None:
    """Proximity readings (robots.sensors' scale, higher is closer) as a LaserScan of surface distances."""
    c = sensors.config
    # The reading's scale inverted: surface distance in m, max_range when nothing is seen.
    ranges = c.max_range - np.asarray(readings, dtype=float) / 100.0 * (c.max_range - c.touch_distance)
    scan = fg.laser_scan(ns, *pose, sensors.angles, np.clip(ranges, 0.0, c.max_range))
    recorder.write(topic, "foxglove.LaserScan", ns, scan)
