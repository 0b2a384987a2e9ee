"""One evaluation's recording: ``DIR/episode.mcap`` with the run's metadata, and its metrics at the end.

Metadata records (MCAP metadata, string values; JSON where not plain text):
- ``config``: the resolved config as YAML;
- ``git``: the commit and whether the tree had changes;
- ``versions``: Python and the packages the run used;
- ``run``: env, controller, seed, and what ``experiments.replay`` needs to rebuild the plots and
  the metrics from the messages alone (the ring's protocol window, IDM and vehicle length).
"""

from __future__ import annotations

import platform
import subprocess
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from experiments.recording.writer import Recorder, jsonable
from marl.checkpoint import package_versions

FILE_NAME = "episode.mcap"
PACKAGES = (
    "tmarl",
    "mcap",
    "numpy",
    "torch",
    "torchrl",
    "tensordict",
    "gymnasium",
    "pettingzoo",
    "libsumo",
    "eclipse-sumo",
    "highway-env",
    "pymunk",
    "opencv-python-headless",
    "hydra-core",
    "omegaconf",
    "matplotlib",
)


def git_info() -> dict[str, str]:
    root = Path(__file__).resolve().parents[2]

    def git(*args: str) -> str:
        done = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=10)
        return done.stdout.strip() if done.returncode == 0 else ""

    try:
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", False
    return {"commit": commit or "unknown", "dirty": str(dirty).lower()}


def versions() -> dict[str, str]:
    return {"python": platform.python_version(), **package_versions(PACKAGES)}


def start(folder: Path, cfg: DictConfig, run: dict[str, Any]) -> Recorder:
    """Open ``folder/episode.mcap`` and write the metadata; ``run`` is the ``run`` record's values."""
    recorder = Recorder(folder / FILE_NAME)
    recorder.metadata("config", {"yaml": OmegaConf.to_yaml(cfg, resolve=True)})
    recorder.metadata("git", git_info())
    recorder.metadata("versions", versions())
    recorder.metadata("run", jsonable(run))
    return recorder


def finish(recorder: Recorder, metrics: dict[str, Any]) -> int:
    """Write the run's metrics (as metrics.json has them) on ``/metrics``, after every step, and close.

    Returns the number of episodes recorded: 0 where the task's scoring drives no env it was given
    (the rendezvous grid world scores both robots on model roll-outs)."""
    recorder.write("/metrics", "tmarl.Metrics", recorder.time_ns(0.0), {"metrics": jsonable(metrics)})
    recorder.close()
    return recorder.episode + 1
