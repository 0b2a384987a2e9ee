"""The ring's plots: the space-time diagram and every vehicle's speed, with the policy's take-over marked."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from experiments.plots import plt
from experiments.tasks.ring_protocol import Trajectory


def _takeover_time(times: np.ndarray, controlled: np.ndarray) -> float | None:
    return float(times[np.argmax(controlled)]) if controlled.any() else None


def space_time(trajectory: Trajectory, path: Path, title: str = "") -> None:
    """Position along the ring against time, coloured by speed. Points, so no line jumps at wrap-around."""
    data = trajectory.arrays()
    times, positions, speeds = data["times"], data["positions"], data["speeds"]
    stride = max(1, len(times) // 3000)  # about 3000 columns of points is plenty for the eye
    t = np.repeat(times[::stride, None], positions.shape[1], axis=1)
    fig, ax = plt.subplots(figsize=(10, 4.5), dpi=120)
    points = ax.scatter(
        t.ravel(),
        positions[::stride].ravel(),
        c=speeds[::stride].ravel(),
        s=0.6,
        cmap="RdYlGn",
        vmin=0.0,
        vmax=max(1.0, float(speeds.max())),
        linewidths=0,
        rasterized=True,
    )
    for k in np.flatnonzero(trajectory.is_av):
        ax.scatter(times[::stride], positions[::stride, k], s=0.4, c="black", linewidths=0, rasterized=True)
    takeover = _takeover_time(times, data["controlled"])
    if takeover is not None:
        ax.axvline(takeover, color="black", linestyle="--", linewidth=1)
    fig.colorbar(points, ax=ax, label="speed (m/s)")
    ax.set(xlabel="time (s)", ylabel="position along the ring (m)", ylim=(0, trajectory.length), xlim=(0, times[-1]))
    ax.set_title(title or "space-time diagram (AVs in black; dashed: the policy takes over)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def velocity(trajectory: Trajectory, path: Path, title: str = "") -> None:
    """Every vehicle's speed over time: humans grey, AVs red."""
    data = trajectory.arrays()
    times, speeds = data["times"], data["speeds"]
    fig, ax = plt.subplots(figsize=(10, 4), dpi=120)
    ax.plot(times, speeds[:, ~trajectory.is_av], color="0.6", linewidth=0.5)
    ax.plot(times, speeds[:, trajectory.is_av], color="red", linewidth=1.0)
    takeover = _takeover_time(times, data["controlled"])
    if takeover is not None:
        ax.axvline(takeover, color="black", linestyle="--", linewidth=1)
    ax.set(xlabel="time (s)", ylabel="speed (m/s)", xlim=(0, times[-1]))
    ax.set_title(title or "velocity of every vehicle (AVs red, humans grey)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
