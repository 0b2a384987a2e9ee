"""Rebuild a run's plots, and its metrics, from its MCAP recording alone.

    python -m experiments.replay DIR/episode.mcap            # plots beside the recording
    python -m experiments.replay DIR/episode.mcap --out OUT

The recorded task's ``replay`` draws its plots again (the traffic tasks' space-time diagrams,
the robots' paths) and gives its metrics: computed again from the recording where the task can
(its steps or its vehicles), and then checked against the live run's (``/metrics``), else the
live run's. A file that is not a complete MCAP recording is refused in one line (exit status 2).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from controllers.errors import ConfigError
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


def replay(recording: Recording, out: Path) -> tuple[dict[str, Any], list[str], bool]:
    """Write the plots into ``out``; return the metrics, the plots' names, and whether the metrics were
    computed again from the recording (else they are the live run's)."""
    from experiments import tasks  # the task's replay; after the file has been read

    run = recording.meta("run")
    out.mkdir(parents=True, exist_ok=True)
    try:
        task = tasks.get(str(run.get("env")), key="env")
    except ConfigError as error:
        raise RecordingError(f"{recording.path}: recorded on a task this install does not have ({error})") from None
    return task.replay(recording, out)


def main(argv: list[str] | None = None) -> None:
    args = parse(argv)
    try:
        recording = read_recording(args.recording)
        run = recording.meta("run")
        if "kind" not in run:
            raise RecordingError(f"{args.recording}: not an experiments.evaluate recording (no 'run' metadata)")
        out = args.out or args.recording.parent
        metrics, written, rescored = replay(recording, out)
    except RecordingError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    git = recording.meta("git")
    steps = len(recording.topic("/step"))
    print(f"replaying {args.recording} ({run['env']}, {run['controller']}; commit {git.get('commit')}, {steps} steps)")
    width = max((len(k) for k in metrics), default=0)
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}" if isinstance(value, float) else f"  {key:<{width}}  {value}")
    if rescored:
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
