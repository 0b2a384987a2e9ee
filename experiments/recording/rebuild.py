"""What a recording alone rebuilds, for every task: the recorded steps as an env, the robots' paths.

A task's ``replay`` (in its task module) uses these: the traffic tasks rebuild their trajectories
from ``/vehicles``, tasks scored from their steps score the recorded steps again through
``playback``, and the others show the live run's metrics (``/metrics``) beside the robots' paths.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from experiments.plots import plt
from experiments.recording.playback import PlaybackEnv, PlaybackParallelEnv, episodes
from experiments.recording.reader import Recording, RecordingError


def live_metrics(recording: Recording) -> dict[str, Any]:
    """The metrics the live run wrote on ``/metrics`` ({} when the recording has none)."""
    return (recording.topic("/metrics") or [{"metrics": {}}])[-1]["metrics"]


def header(recording: Recording) -> dict[str, Any]:
    """The live run's env, controller and seed, to head the rebuilt metrics."""
    live = live_metrics(recording)
    return {k: live[k] for k in ("env", "controller", "seed") if k in live}


def label(recording: Recording) -> str:
    run = recording.meta("run")
    return f"{run.get('env')}, {run.get('controller')}, seed {run.get('seed')}"


def _last_episode(messages: list[dict[str, Any]]) -> list[dict[str, Any]]:
    last = messages[-1]["episode"]
    return [m for m in messages if m["episode"] == last]


def vehicles(recording: Recording) -> list[dict[str, Any]]:
    """The last episode's ``/vehicles`` messages."""
    messages = recording.topic("/vehicles")
    if not messages:
        raise RecordingError(f"{recording.path}: no /vehicles messages to rebuild a traffic run from")
    return _last_episode(messages)


def playback(recording: Recording, multi: bool, extra: list[list[dict[str, Any]]] | None = None, **attrs: Any) -> Any:
    """The recorded episodes as an env for the live run's scoring code (``playback.py``)."""
    recorded = episodes(recording.topic("/step"))
    if not recorded:
        raise RecordingError(f"{recording.path}: no /step messages to score the run from")
    return (PlaybackParallelEnv if multi else PlaybackEnv)(recorded, extra, **attrs)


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
