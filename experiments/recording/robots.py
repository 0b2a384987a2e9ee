"""Robot taps: poses on ``/robots``, and per task what Foxglove can draw of it.

- line follower: the camera frame as ``foxglove.RawImage`` on ``/camera``, the track and the robot on ``/scene``;
- warehouse: shelves, the goal and the path so far (cells) as a scene on ``/scene``;
- consensus: each robot's proximity rays as ``foxglove.LaserScan`` on ``/robots/<id>/scan``,
  the walls, the obstacles, the destination and the robots on ``/scene``;
- obstacle avoidance: the e-puck's rays on ``/robots/robot/scan`` and the arena on ``/scene``;
- rendezvous: the two robots (and the origin, their goal) on ``/scene``; its grid world: the robot and the court.

Each tap has ``clock(env, info)`` (the episode's simulation time, s), ``reset`` and ``step``.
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


class LineFollowerTap(RobotTap):
    robot_size = (0.4, 0.35, 0.25)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["time"])

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        return {"robot": tuple(info["pose"])}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        track = env.unwrapped.track
        return [fg.entity(ns, "track", lines=[fg.line_strip(track.points, fg.DARK, track.width, loop=True)])]

    def extra(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self.recorder.write("/camera", "foxglove.RawImage", ns, fg.raw_image(ns, env.unwrapped.last_image))


class WarehouseTap(RobotTap):
    """Cells are 1 m: a cell (row, col) is at x = col + 0.5, y = rows - row - 0.5, as plots.warehouse_path reads it."""

    robot_size = (0.6, 0.6, 0.3)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["steps"])  # one move a second

    def _xy(self, env: Any, cell: tuple[int, int]) -> tuple[float, float]:
        return cell[1] + 0.5, env.unwrapped.grid.rows - cell[0] - 0.5

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        x, y = self._xy(env, tuple(info["cell"]))
        return {"robot": (x, y, 0.0)}

    def reset(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self._path = [self._xy(env, tuple(info["cell"]))]
        super().reset(env, info, ns)

    def step(self, env: Any, info: dict[str, Any], ns: int) -> None:
        self._path.append(self._xy(env, tuple(info["cell"])))
        super().step(env, info, ns)

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        grid = env.unwrapped.grid
        kinds = np.asarray(grid.cells)
        cubes = []
        for (row, col), kind in np.ndenumerate(kinds):
            if kind in (0, 2):  # a shelf, the goal
                x, y = self._xy(env, (row, col))
                cubes.append(
                    fg.cube(x, y, 0.0, (1.0, 1.0, 1.0 if kind == 0 else 0.05), fg.DARK if kind == 0 else fg.GREEN)
                )
        return [fg.entity(ns, "grid", cubes=cubes)]

    def entities(self, env: Any, info: dict[str, Any], ns: int, boxes: list) -> list[dict[str, Any]]:
        path = fg.line_strip(self._path, fg.RED, 0.15)
        return [fg.entity(ns, "robots", cubes=boxes), fg.entity(ns, "path", lines=[path])]


def arena_entities(arena: Any, ns: int) -> list[dict[str, Any]]:
    """seed 003's floor: the walls, the box obstacles and the destination (if any)."""
    boxes = [fg.cube(x, y, 0.0, (w, h, 0.2), fg.DARK) for x, y, w, h in arena.obstacles.tolist()]
    size = arena.size
    walls = fg.line_strip([(0, 0), (size, 0), (size, size), (0, size)], fg.DARK, 0.05, loop=True)
    destination = getattr(arena, "destination", None)
    if destination is not None:
        dx, dy = np.asarray(destination, dtype=float).tolist()
        boxes.append(fg.cube(dx, dy, 0.0, (0.3, 0.3, 0.01), fg.GREEN))
    return [fg.entity(ns, "arena", cubes=boxes, lines=[walls])]


def write_scan(recorder: Recorder, topic: str, ns: int, pose: Pose, sensors: Any, readings: Any) -> None:
    """Proximity readings (robots.sensors' scale, higher is closer) as a LaserScan of surface distances."""
    c = sensors.config
    # The reading's scale inverted: surface distance in m, max_range when nothing is seen.
    ranges = c.max_range - np.asarray(readings, dtype=float) / 100.0 * (c.max_range - c.touch_distance)
    scan = fg.laser_scan(ns, *pose, sensors.angles, np.clip(ranges, 0.0, c.max_range))
    recorder.write(topic, "foxglove.LaserScan", ns, scan)


class ConsensusTap(RobotTap):
    """Poses from the arena's robots; each robot's rays from its info's readings (no second, noisy read)."""

    robot_size = (0.074, 0.074, 0.05)  # an e-puck

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(env.unwrapped.time)

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        arena = env.unwrapped.arena
        return {agent: robot.pose for agent, robot in zip(env.unwrapped.possible_agents, arena.robots)}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        return arena_entities(env.unwrapped.arena, ns)

    def extra(self, env: Any, info: dict[str, Any], ns: int) -> None:
        arena = env.unwrapped.arena
        for agent, robot, sensors in zip(env.unwrapped.possible_agents, arena.robots, arena.sensors):
            if agent in info:
                write_scan(self.recorder, f"/robots/{agent}/scan", ns, robot.pose, sensors, info[agent]["readings"])


class AvoidanceTap(RobotTap):
    """seed 003's avoidance sub-task: one e-puck; a step is a whole turn, so its time is the world's."""

    robot_size = ConsensusTap.robot_size

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["time"])

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        return {"robot": tuple(info["pose"])}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        return arena_entities(env.unwrapped.arena, ns)

    def extra(self, env: Any, info: dict[str, Any], ns: int) -> None:
        sensors = env.unwrapped.arena.sensors[0]
        write_scan(self.recorder, "/robots/robot/scan", ns, tuple(info["pose"]), sensors, info["readings"])


class RendezvousGridTap(RobotTap):
    """seed 000's grid world: the robot at its cell's centre, a move every ``step_s``."""

    robot_size = (0.15, 0.15, 0.1)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["steps"] * env.unwrapped.config.step_s)

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        x, y = info["position"]
        return {"robot": (x, y, 0.0)}

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        hx, hy = env.unwrapped.config.court
        court = fg.line_strip([(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)], fg.DARK, 0.02, loop=True)
        return [fg.entity(ns, "court", lines=[court])]


class RendezvousTap(RobotTap):
    robot_size = (0.3, 0.3, 0.2)

    def clock(self, env: Any, info: dict[str, Any]) -> float:
        return float(info["steps"] * env.unwrapped.config.step_s)

    def poses(self, env: Any, info: dict[str, Any]) -> dict[str, Pose]:
        out = {}
        for k, ((x, y), (vx, vy)) in enumerate(zip(info["positions"], info["velocities"])):
            out[f"robot_{k}"] = (x, y, float(np.arctan2(vy, vx)) if vx or vy else 0.0)
        return out

    def static(self, env: Any, ns: int) -> list[dict[str, Any]]:
        radius = env.unwrapped.config.goal_radius
        return [fg.entity(ns, "goal", cubes=[fg.cube(0.0, 0.0, 0.0, (2 * radius, 2 * radius, 0.01), fg.GREEN)])]
