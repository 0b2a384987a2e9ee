"""The highway's plot: position along the road against time, one panel per lane."""

from __future__ import annotations

from pathlib import Path

from experiments.plots import plt
from experiments.tasks.highway_episodes import HighwayTrajectory


def highway_space_time(trajectory: HighwayTrajectory, path: Path, title: str = "") -> None:
    """Position along the road against time, one panel per lane, coloured by speed; agents in black."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), dpi=120, sharex=True, sharey=True)
    vmax = max(1.0, max(float(s.max()) for s in trajectory.speed))
    points = None
    for panel, lane in zip(axes, (2, 1)):
        for agents in (False, True):
            t, x, v = [], [], []
            for time, xs, lanes, speeds, is_agent in zip(
                trajectory.times, trajectory.x, trajectory.lane, trajectory.speed, trajectory.is_agent
            ):
                pick = (lanes == lane) & (is_agent == agents)
                t.extend([time] * int(pick.sum()))
                x.extend(xs[pick])
                v.extend(speeds[pick])
            if agents:
                panel.scatter(t, x, s=1.5, c="black", linewidths=0, rasterized=True, label="agents")
            else:
                points = panel.scatter(
                    t, x, s=0.8, c=v, cmap="RdYlGn", vmin=0, vmax=vmax, linewidths=0, rasterized=True
                )
        panel.set(ylabel=f"lane {lane}: position (m)")
    axes[-1].set(xlabel="time (s)")
    if points is not None:
        fig.colorbar(points, ax=axes, label="speed (m/s)")
    axes[0].set_title(title or "highway space-time diagram (agents in black)")
    fig.savefig(path)
    plt.close(fig)
