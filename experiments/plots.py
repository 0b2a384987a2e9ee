"""Plotting shared by every entry point: the one place the matplotlib backend is chosen, and learning curves.

Import ``plt`` from here (``from experiments.plots import plt``): the Agg backend is set before
pyplot loads, so no run needs a display. A task's own plots live in its task module.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["curve", "plt", "seed_curves"]


def curve(points: list[dict[str, float]], path: Path, title: str = "") -> None:
    """Evaluation return against frames, and the saturated velocity beside it where there is one."""
    frames = [p["frames"] for p in points]
    panels = ["return"] + (["saturated_velocity"] if "saturated_velocity" in points[0] else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 3.5), dpi=120, squeeze=False)
    for ax, key in zip(axes[0], panels):
        ax.plot(frames, [p[key] for p in points], marker="o", markersize=3)
        ax.set(xlabel="frames", ylabel=key.replace("_", " "))
        ax.grid(alpha=0.3)
    fig.suptitle(title or "evaluation during training")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def seed_curves(
    frames: np.ndarray, curves: dict[str, list[dict[str, np.ndarray]]], key: str, path: Path, ylabel: str, title: str
) -> None:
    """One line per algorithm: the mean over seeds of ``key`` against training frames, the band one std."""
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    for algo, runs in curves.items():
        values = np.array([run[key] for run in runs], dtype=float)
        valid = ~np.isnan(values).any(axis=0)
        mean, std = values[:, valid].mean(axis=0), values[:, valid].std(axis=0)
        (line,) = ax.plot(frames[valid], mean, label=algo)
        ax.fill_between(frames[valid], mean - std, mean + std, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set(xlabel="training steps (frames)", ylabel=ylabel, title=title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
