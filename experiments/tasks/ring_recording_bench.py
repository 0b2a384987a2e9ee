"""What recording costs: a ring evaluation with ``record=true`` against one without, and the file's size.

    python -m experiments.bench env=ring record=true

Both runs are the evaluation ``experiments.evaluate`` does (``RingTask.episode``: the protocol's
IDM override, then the controller), 600 s by default, follower_stopper, the same seed; each is run
``repeats`` times, alternating, and the fastest of each kind is compared: the default recorder
(its writer process on a second core) and, for reference, the in-process one. Targets: at most
30 % slower, at most 20 MB for the 600 s episode. The writer process needs a free core: on a
machine busy with other work the first number approaches the second.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from experiments.configs import protocol_config
from experiments.recording import Recorder
from experiments.schema import ProtocolSchema

SLOWDOWN_TARGET = 0.30
SIZE_TARGET_MB = 20.0


def timed_episode(
    task: Any, env_cfg: Any, protocol: ProtocolSchema, seed: int, path: Path | None, inline: bool
) -> float:
    """Wall time of one evaluation episode, the recording's file finished (writer process joined) included."""
    spec = task.controllers["follower_stopper"]
    policy = spec.make(spec.schema(), env_cfg)
    start = time.perf_counter()
    if path is None:
        task.episode(env_cfg, policy, seed, protocol)
    else:
        with Recorder(path, inline=inline) as recorder:
            task.episode(env_cfg, policy, seed, protocol, recorder)
    return time.perf_counter() - start


def bench_recording(
    task: Any, env_cfg: Any, protocol: ProtocolSchema, seed: int, folder: Path, repeats: int
) -> dict[str, Any]:
    """The default recorder (a writer process where there are two cores) and the in-process one, against none."""
    path = folder / "episode.mcap"
    timed_episode(task, env_cfg, protocol, seed, None, False)  # untimed: builds the network, warms caches
    process = Recorder.default_inline() is False
    runs: dict[str, list[float]] = {"plain": [], "recorded": [], "inline": []}
    for _ in range(repeats):
        runs["plain"].append(timed_episode(task, env_cfg, protocol, seed, None, False))
        runs["recorded"].append(timed_episode(task, env_cfg, protocol, seed, path, not process))
        runs["inline"].append(timed_episode(task, env_cfg, protocol, seed, folder / "inline.mcap", True))
    best = {k: min(v) for k, v in runs.items()}
    size_mb = path.stat().st_size / 1e6
    (folder / "inline.mcap").unlink()  # the same bytes as episode.mcap (tests/test_recording.py)
    return {
        "episode_s": protocol.override_s + protocol.control_s,
        "steps": round((protocol.override_s + protocol.control_s) / env_cfg.step_length),
        "writer": "process" if process else "inline",
        "cpus": os.cpu_count(),
        "plain_s": best["plain"],
        "recorded_s": best["recorded"],
        "inline_s": best["inline"],
        "runs_s": runs,
        "slowdown": best["recorded"] / best["plain"] - 1.0,
        "inline_slowdown": best["inline"] / best["plain"] - 1.0,
        "slowdown_target": SLOWDOWN_TARGET,
        "file_mb": size_mb,
        "file_mb_target": SIZE_TARGET_MB,
        "file": str(path),
    }


def report(result: dict[str, Any]) -> None:
    ok = {True: "ok", False: "MISSED"}
    print(f"  evaluation without recording           {result['plain_s']:7.2f} s")
    print(f"  with recording ({result['writer']} writer, {result['cpus']} CPUs) {result['recorded_s']:7.2f} s")
    print(
        f"  slowdown                               {100 * result['slowdown']:7.1f} %   (target <= "
        f"{100 * SLOWDOWN_TARGET:.0f} %: {ok[result['slowdown'] <= SLOWDOWN_TARGET]})"
    )
    print(
        f"  for reference, writing in-process      {result['inline_s']:7.2f} s, "
        f"{100 * result['inline_slowdown']:.1f} % slower"
    )
    print(
        f"  file for {result['episode_s']:g} s ({result['steps']} steps)          {result['file_mb']:7.2f} MB   "
        f"(target <= {SIZE_TARGET_MB:g} MB: {ok[result['file_mb'] <= SIZE_TARGET_MB]})"
    )


def run(task: Any, cfg: DictConfig, env_cfg: Any, folder: Path) -> dict[str, Any]:
    protocol = protocol_config(cfg.protocol, task, env_cfg)
    total = protocol.override_s + protocol.control_s
    print(f"timing a {total:g} s ring evaluation (follower_stopper) with and without recording, {cfg.repeats}x each")
    result = bench_recording(task, env_cfg, protocol, cfg.seed, folder, cfg.repeats)
    report(result)
    return result
