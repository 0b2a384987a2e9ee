"""What a recording alone rebuilds: the trajectories the live run plotted, and its metrics.

The ring's ``/vehicles`` messages hold every SUMO step's positions, speeds and accelerations at
full precision, so ``ring_metrics`` on the rebuilt ``Trajectory`` gives the live run's numbers.
The highway and the line follower are scored by their own scoring code, on the recorded steps
played back (``playback.py``). The other robot tasks are scored from env state a step's info
does not hold: for them the live run's metrics (``/metrics``) are what the recording has.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from controllers import IDMParams  # noqa: E402
from experiments.highway_eval import HighwayTrajectory, mean_highway_metrics, run_highway_episode  # noqa: E402
from experiments.protocol import Trajectory, ring_metrics  # noqa: E402
from experiments.recording.playback import PlaybackEnv, PlaybackParallelEnv, Replayer, episodes  # noqa: E402
from experiments.recording.reader import Recording, RecordingError  # noqa: E402


def _last_episode(messages: list[dict[str, Any]]) -> list[dict[str, Any]]:
    last = messages[-1]["episode"]
    return [m for m in messages if m["episode"] == last]


def vehicles(recording: Recording) -> list[dict[str, Any]]:
    messages = recording.topic("/vehicles")
    if not messages:
        raise RecordingError(f"{recording.path}: no /vehicles messages to rebuild a traffic run from")
    return _last_episode(messages)


def ring_trajectory(recording: Recording) -> Trajectory:
    """The last episode's trajectory, warm-up included, as ``experiments.protocol.run_episode`` made it."""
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
    return trajectory


def ring_episode_metrics(recording: Recording, trajectory: Trajectory) -> dict[str, Any]:
    """``ring_metrics`` and the episode's return (as ``experiments.tasks.ring_episode``), from the recording."""
    run = recording.meta("run")
    from experiments.tasks import episode_return  # the live run's formula (tasks imports torch: only here)

    metrics = ring_metrics(trajectory, float(run["window_s"]), IDMParams(**run["idm"]), float(run["vehicle_length"]))
    metrics["return"] = episode_return(trajectory, SimpleNamespace(accel_penalty=float(run["accel_penalty"])))
    return metrics


def playback(recording: Recording, multi: bool, extra: list[list[dict[str, Any]]] | None = None, **attrs: Any) -> Any:
    """The recorded episodes as an env for the live run's scoring code (``playback.py``)."""
    recorded = episodes(recording.topic("/step"))
    if not recorded:
        raise RecordingError(f"{recording.path}: no /step messages to score the run from")
    return (PlaybackParallelEnv if multi else PlaybackEnv)(recorded, extra, **attrs)


def highway_metrics(recording: Recording) -> tuple[dict[str, Any], HighwayTrajectory]:
    """``run_highway_episode`` over the recorded episodes: the run's metrics and its last trajectory."""
    run = recording.meta("run")
    extra: list[list[dict[str, Any]]] = [[] for _ in episodes(recording.topic("/step"))]
    for m in recording.topic("/vehicles"):  # one per /step message: the info's shared vehicle arrays
        extra[m["episode"]].append(
            {
                "time": m["time"],
                "vehicle_ids": m["id"],
                "vehicle_x": np.asarray(m["position"], dtype=float),
                "vehicle_lane": np.asarray(m["lane"], dtype=int),
                "vehicle_speed": np.asarray(m["speed"], dtype=float),
                "vehicle_is_agent": np.asarray(m["is_av"], dtype=bool),
            }
        )
    task = SimpleNamespace(cfg=SimpleNamespace(step_length=float(run["step_length"])))
    env = playback(recording, run["env"] == "highway_multi", extra, task=task)
    runs, trajectory = [], None
    for _ in range(len(extra)):
        metrics, trajectory = run_highway_episode(env, Replayer(), 0)
        runs.append(metrics)
    return {"backend": run["backend"], "traffic": run["traffic"], **mean_highway_metrics(runs)}, trajectory


def line_follower_metrics(recording: Recording) -> dict[str, Any]:
    """``robot_eval.line_follower_metrics`` over the recorded episodes."""
    from experiments.robot_eval import line_follower_metrics as score

    env = playback(recording, multi=False)
    return score(env, Replayer(), list(range(len(env._episodes))))


def robot_tracks(recording: Recording) -> dict[int, dict[str, np.ndarray]]:
    """Per episode, per robot id: its (x, y) path, (steps, 2)."""
    messages = recording.topic("/robots")
    if not messages:
        raise RecordingError(f"{recording.path}: no /robots messages to rebuild a robot run from")
    tracks: dict[int, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for m in messages:
        for robot in m["robots"]:
            tracks[m["episode"]][robot["id"]].append((robot["x"], robot["y"]))
    return {e: {r: np.asarray(p) for r, p in robots.items()} for e, robots in tracks.items()}


def plot_robot_tracks(tracks: dict[int, dict[str, np.ndarray]], path: Path, title: str, most: int = 50) -> None:
    """Every robot's path (the first ``most`` episodes), a circle at its start and a cross at its end."""
    fig, ax = plt.subplots(figsize=(6.5, 6.5), dpi=120)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    names = sorted({r for robots in tracks.values() for r in robots})
    for episode in sorted(tracks)[:most]:
        for robot, xy in tracks[episode].items():
            colour = colours[names.index(robot) % len(colours)]
            label = robot if episode == min(tracks) else None
            ax.plot(xy[:, 0], xy[:, 1], color=colour, linewidth=1, alpha=0.8, label=label)
            ax.plot(*xy[0], "o", color=colour, markersize=3)
            ax.plot(*xy[-1], "x", color=colour, markersize=4)
    shown = min(len(tracks), most)
    ax.set(xlabel="x (m)", ylabel="y (m)", title=f"{title} ({shown} of {len(tracks)} episodes)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
