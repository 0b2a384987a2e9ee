"""Training runs of the studies and the curves, launched as Hydra jobs in their own processes.

libsumo holds one simulation per process, and a crash stays contained. Several seeds of one
configuration are one Hydra sweep (``experiments.train -m seed=...``) on Hydra's joblib launcher
(``hydra/launcher=joblib``), ``n_jobs`` at a time: the launching is Hydra's, not ours.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

from hydra import compose
from hydra.errors import HydraException
from omegaconf import OmegaConf

from controllers.errors import ConfigError

IGNORED_KEYS = ("progress",)  # how a run reports, not what it trains


def is_finished(folder: Path, checkpoint: str = "last") -> bool:
    """A run that wrote its metrics and the checkpoint is done; a rerun into the same folder reuses it."""
    return (folder / "metrics.json").exists() and (folder / "checkpoints" / f"{checkpoint}.pt").exists()


def reusable(folder: Path, overrides: list[str], key: str, checkpoint: str = "last") -> bool:
    """Whether FOLDER holds a finished run of ``experiments.train OVERRIDES`` to reuse. A finished run
    trained with other settings is refused (ConfigError on ``key``) rather than reused or overwritten."""
    if not is_finished(folder, checkpoint):
        return False
    differ = settings_that_differ(folder, overrides)
    if differ:
        raise ConfigError(
            key,
            f"{folder} was trained with other settings ({'; '.join(differ[:3])}); move it away or use another "
            "hydra.run.dir",
        )
    return True


def settings_that_differ(folder: Path, overrides: list[str]) -> list[str]:
    """The keys where FOLDER's saved config differs from ``experiments.train OVERRIDES`` composed now,
    as ``key: saved -> wanted`` (needs Hydra initialised, as inside an entry point).

    A key the saved config lacks was added to the schema after the run; it differs only where the
    wanted value is not the one the run's own overrides compose to now (its default)."""
    saved = _flat(OmegaConf.to_container(OmegaConf.load(folder / ".hydra" / "config.yaml")))
    wanted = _flat(OmegaConf.to_container(compose("train", overrides=overrides)))
    keys = sorted((set(saved) | set(wanted)) - set(IGNORED_KEYS))
    if set(wanted) - set(saved):
        saved = {**_composed_now(folder), **saved}
    return [f"{k}: {saved.get(k)} -> {wanted.get(k)}" for k in keys if saved.get(k) != wanted.get(k)]


def _composed_now(folder: Path) -> dict[str, Any]:
    """FOLDER's run's own overrides composed with today's schema, flat; {} where they no longer compose
    (a key since removed), so that the keys the saved config lacks count as differing."""
    try:
        return _flat(
            OmegaConf.to_container(
                compose("train", overrides=list(OmegaConf.load(folder / ".hydra" / "overrides.yaml")))
            )
        )
    except HydraException:
        return {}


def _flat(node: Any, prefix: str = "") -> dict[str, Any]:
    if not isinstance(node, dict):
        return {prefix: node}
    out: dict[str, Any] = {}
    for key, value in node.items():
        out |= _flat(value, f"{prefix}.{key}" if prefix else str(key))
    return out


def _fail(log: Path, label: str, code: int) -> None:
    tail = log.read_text().strip().splitlines()[-5:]
    raise RuntimeError(f"training {label} failed (exit {code}): " + " / ".join(tail))


def train(folder: Path, overrides: list[str], label: str) -> None:
    """``python -m experiments.train OVERRIDES hydra.run.dir=FOLDER``, its output in FOLDER/train.log."""
    folder.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", "experiments.train", *overrides, "progress=false", f"hydra.run.dir={folder}"]
    with open(folder / "train.log", "w") as log:
        code = run_as_group(command, log)
    if code != 0:
        _fail(folder / "train.log", label, code)


def sweep(folder: Path, overrides: list[str], seeds: list[int], n_jobs: int, label: str) -> list[int]:
    """Train ``overrides`` once per seed into ``FOLDER/seed<k>/``, ``n_jobs`` at a time; finished seeds are reused.

    One Hydra multirun on the joblib launcher; its output is in FOLDER/sweep.log. Returns the seeds
    it trained."""
    todo = [seed for seed in seeds if not is_finished(folder / f"seed{seed}")]
    if not todo:
        return []
    folder.mkdir(parents=True, exist_ok=True)
    command = [
        sys.executable,
        "-m",
        "experiments.train",
        "--multirun",
        "hydra/launcher=joblib",
        f"hydra.launcher.n_jobs={n_jobs}",
        f"hydra.sweep.dir={folder}",
        "hydra.sweep.subdir=seed${seed}",
        f"seed={','.join(map(str, todo))}",
        *overrides,
        "progress=false",
    ]
    with open(folder / "sweep.log", "a") as log:
        code = run_as_group(command, log)
    if code != 0 or not all(is_finished(folder / f"seed{seed}") for seed in todo):
        _fail(folder / "sweep.log", label, code)
    return todo


def run_as_group(command: list[str], log: Any) -> int:
    """``command``'s exit status, its output into ``log``. It runs as its own process group, which goes
    when this process is stopped: a run's joblib workers and collector processes would otherwise go on
    training, orphaned, after the benchmark that launched them was killed.

    Ctrl-C is passed on, so that each run saves its checkpoint and exits (a second Ctrl-C kills the
    group); anything else that ends this process (SIGTERM, through ``experiments.cli``) kills it."""
    child = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, process_group=0)
    try:
        return child.wait()
    except KeyboardInterrupt:
        try:
            os.killpg(child.pid, signal.SIGINT)
            child.wait()
        finally:
            _kill_group(child)
        raise
    except BaseException:
        _kill_group(child)
        raise


def _kill_group(child: subprocess.Popen) -> None:
    try:
        os.killpg(child.pid, signal.SIGKILL)
    except ProcessLookupError:  # the group is gone already
        return
    child.wait()
