"""Checkpoints: everything needed to reload a policy or resume a run, written atomically."""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import torch

FORMAT = "tmarl-checkpoint-1"
PACKAGES = ("tmarl", "torch", "torchrl", "tensordict", "gymnasium", "pettingzoo", "libsumo", "numpy")


class CheckpointMismatch(ValueError):
    pass


def package_versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    versions = {}
    for name in packages:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def git_commit() -> str:
    try:
        result = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, cwd=Path(__file__).resolve().parent
        )
        return result.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def save(
    path: Path, learner: Any, algo: str, algo_config: dict, env_identity: dict, config: dict, run: dict | None = None
) -> None:
    """Write to a temporary file in the same folder, then rename: a crash never leaves half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT,
        "algo": algo,
        "algo_config": algo_config,
        "env": env_identity,
        "learner": learner.state_dict(),
        "frames_done": learner.frames_done,
        "config": config,
        "run": run or {},  # the training run's own bookkeeping (evaluation curve, best return)
        "versions": package_versions(),
        "git_commit": git_commit(),
    }
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as stream:
            torch.save(payload, stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load(path: Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise CheckpointMismatch(f"no checkpoint file at {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # a truncated or foreign file
        raise CheckpointMismatch(f"{path} is not a readable checkpoint ({type(error).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CheckpointMismatch(f"{path} is not a tmarl checkpoint")
    return payload


def describe(identity: dict[str, Any]) -> str:
    """An env identity in words: "env=ring (3 discrete actions, observation continuous (3,))"."""
    return f"env={identity['env']} ({identity['actions']}, observation {identity['observation']})"


def _detail(details: dict[str, Any], key: str) -> str:
    # A key an identity leaves out of its details is one the config left at its default (unset).
    return str(details[key]) if key in details else "unset"


def check_matches(payload: dict[str, Any], env_identity: dict, algo: str | None = None) -> None:
    """Refuse a checkpoint made for another env or algorithm, saying what it was made for.

    An identity (``experiments.tasks``) holds the env's name, its spaces in words, its agents and
    ``details``: the config values the observations depend on (scales, cores ...)."""
    trained = payload["env"]
    if {k: v for k, v in trained.items() if k != "details"} != {
        k: v for k, v in env_identity.items() if k != "details"
    }:
        raise CheckpointMismatch(f"trained on {describe(trained)}, but this run is {describe(env_identity)}")
    if trained.get("details") != env_identity.get("details"):
        theirs, ours = trained.get("details", {}), env_identity.get("details", {})
        differ = sorted(k for k in set(theirs) | set(ours) if theirs.get(k) != ours.get(k))
        raise CheckpointMismatch(
            "observations differ from training: "
            + ", ".join(f"env.{k}={_detail(ours, k)} here, {_detail(theirs, k)} in training" for k in differ)
        )
    if algo is not None and payload["algo"] != algo:
        raise CheckpointMismatch(f"trained with algo={payload['algo']}, but this run is algo={algo}")
