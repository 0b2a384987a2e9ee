"""Rebuild a run's plots, and its metrics, from its MCAP recording alone.

    python -m experiments.replay DIR/episode.mcap            # plots beside the recording
    python -m experiments.replay DIR/episode.mcap --out OUT

Traffic: ``space_time.png`` (and on the ring ``velocity.png``) of the recorded episode, as
``experiments.evaluate`` draws them. Robots: ``trajectory.png``, every robot's path. Prints the
metrics: on the ring, the highway and the line follower computed again from the recording
(experiments.recording.rebuild) and checked against the live run's (``/metrics``); on the other
robot tasks the live run's. A file that is not a complete MCAP recording is refused in one
line (exit status 2).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from experiments.recording import RecordingError, read_recording
from experiments.recording.reader import Recording

SAME_TOLERANCE = 1e-9  # relative: the ring's metrics from the recording against the live run's


def parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m experiments.replay", description=__doc__.splitlines()[0])
    parser.add_argument("recording", type=Path, help="an episode.mcap written by experiments.evaluate record=true")
    parser.add_argument("--out", type=Path, default=None, help="folder for the plots (default: the recording's)")
    return parser.parse_args(argv)


def differences(rebuilt: dict[str, Any], live: dict[str, Any]) -> list[str]:
    """The rebuilt metrics that the live run has and that differ from it."""
    out = []
    for key, value in rebuilt.items():
        if key not in live:
            continue
        other = live[key]
        if isinstance(value, float) and math.isnan(value):  # JSON has no NaN: the recording says null
            same = other is None or (isinstance(other, float) and math.isnan(other))
        elif isinstance(value, float) and isinstance(other, int | float):
            same = math.isclose(value, other, rel_tol=SAME_TOLERANCE, abs_tol=1e-12)
        else:
            same = value == other
        if not same:
            out.append(f"{key}: {value!r} (live {other!r})")
    return out


def replay(recording: Recording, out: Path) -> tuple[dict[str, Any], list[str]]:
    """Write the plots into ``out``; return the metrics and the plots' names."""
    from experiments import plots  # matplotlib: after the file has been read
    from experiments.recording import rebuild

    run = recording.meta("run")
    live = (recording.topic("/metrics") or [{"metrics": {}}])[-1]["metrics"]
    label = f"{run.get('env')}, {run.get('controller')}, seed {run.get('seed')}"
    out.mkdir(parents=True, exist_ok=True)
    kind = run.get("kind")
    if kind == "ring":
        trajectory = rebuild.ring_trajectory(recording)
        metrics = {k: live[k] for k in ("env", "controller", "seed") if k in live}
        metrics |= rebuild.ring_episode_metrics(recording, trajectory)  # not sumocfg: the live run's file
        title = f"{label}, L={trajectory.length:g} m (replayed)"
        plots.space_time(trajectory, out / "space_time.png", f"space-time diagram: {title}")
        plots.velocity(trajectory, out / "velocity.png", f"velocities: {title} (AVs red)")
        return metrics, ["space_time.png", "velocity.png"]
    header = {k: live[k] for k in ("env", "controller", "seed") if k in live}
    if kind == "highway":
        scored, trajectory = rebuild.highway_metrics(recording)
        title = f"{label} ({run.get('backend')}, {run.get('traffic')}), last episode (replayed)"
        plots.highway_space_time(trajectory, out / "space_time.png", title)
        return header | scored, ["space_time.png"]
    if not recording.topic("/robots"):
        return live, []  # the task's scoring stepped no recorded env (evaluate said so)
    tracks = rebuild.robot_tracks(recording)
    rebuild.plot_robot_tracks(tracks, out / "trajectory.png", f"{label} (replayed)")
    if run.get("env") == "line_follower":
        return header | rebuild.line_follower_metrics(recording), ["trajectory.png"]
    return live, ["trajectory.png"]


def rescored(run: dict[str, Any]) -> bool:
    """Whether replay scores the run again from its steps (else it prints the live run's metrics)."""
    return run.get("kind") in ("ring", "highway") or run.get("env") == "line_follower"


def main(argv: list[str] | None = None) -> None:
    args = parse(argv)
    try:
        recording = read_recording(args.recording)
        run = recording.meta("run")
        if "kind" not in run:
            raise RecordingError(f"{args.recording}: not an experiments.evaluate recording (no 'run' metadata)")
        out = args.out or args.recording.parent
        metrics, written = replay(recording, out)
    except RecordingError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    git = recording.meta("git")
    steps = len(recording.topic("/step"))
    print(f"replaying {args.recording} ({run['env']}, {run['controller']}; commit {git.get('commit')}, {steps} steps)")
    width = max((len(k) for k in metrics), default=0)
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}" if isinstance(value, float) else f"  {key:<{width}}  {value}")
    if rescored(run):
        live = (recording.topic("/metrics") or [{"metrics": {}}])[-1]["metrics"]
        wrong = differences(metrics, live) if live else ["the recording has no /metrics to compare with"]
        print(
            "metrics rebuilt from the recording equal the live run's" if not wrong else "differs: " + "; ".join(wrong)
        )
    else:
        print(f"the live run's metrics, as recorded ({run['env']} is scored from env state the steps do not hold)")
    print(f"wrote {out}/{', '.join(written)}" if written else "no steps recorded: nothing to plot")


if __name__ == "__main__":
    main()
