"""A new task is one module plus one yaml: a toy task written to a temp folder runs train, evaluate and bench.

The module registers itself (``experiments.tasks.register``) and is found through the
``TMARL_TASKS`` environment variable; its yaml through Hydra's ``hydra.searchpath``. Nothing in
the repository is edited.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

TOY_MODULE = '''
"""A corridor of cells: walk right to the exit."""

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from controllers.errors import ConfigError
from experiments.tasks import ControllerSpec, Task, register
from marl import caps


@dataclass
class CorridorSchema:
    name: str = "corridor"
    cells: int = 6


@dataclass
class WalkRightSchema:
    name: str = "walk_right"


class CorridorEnv(gym.Env):
    def __init__(self, cells: int) -> None:
        self.cells = cells
        self.observation_space = spaces.Discrete(cells)
        self.action_space = spaces.Discrete(2)  # 0 left, 1 right

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.cell, self.steps = 0, 0
        return self.cell, {"cell": self.cell}

    def step(self, action):
        if action not in (0, 1):
            raise ValueError(f"action: must be 0 or 1, got {action!r}")
        self.cell = max(0, self.cell + (1 if action == 1 else -1))
        self.steps += 1
        done = self.cell == self.cells - 1
        return self.cell, 10.0 if done else -1.0, done, self.steps >= 50, {"cell": self.cell}


class WalkRight:
    def act(self, obs: Any, info: Any) -> int:
        return 1

    def reset(self) -> None:
        pass


class CorridorTask(Task):
    name = "corridor"
    schema = CorridorSchema
    controllers = {"walk_right": ControllerSpec(WalkRightSchema, lambda cfg, env: WalkRight())}
    benchmark = "steps/s of the corridor under random actions"

    def check(self, cfg):
        if cfg.cells < 2:
            raise ConfigError("cells", f"must be >= 2 (got {cfg.cells})")

    def make_env(self, cfg, **overrides):
        return CorridorEnv(cfg.cells)

    def offers(self, cfg):
        return frozenset({caps.ONE_AGENT, caps.DISCRETE_ACTIONS, caps.DISCRETE_OBSERVATIONS})

    def bench(self, cfg, env_cfg, folder):
        import time

        env, rng = self.make_env(env_cfg), np.random.default_rng(cfg.seed)
        env.reset(seed=cfg.seed)
        start = time.perf_counter()
        for _ in range(cfg.steps):
            _, _, terminated, truncated, _ = env.step(int(rng.integers(2)))
            if terminated or truncated:
                env.reset()
        rate = cfg.steps / (time.perf_counter() - start)
        print(f"  corridor  {rate:9.0f} steps/s")
        return {"steps_per_s": rate}


register(CorridorTask())
'''

TOY_YAML = """
defaults:
  - corridor_schema
  - _self_

name: corridor
cells: 6
"""

CONTROLLER_YAML = """
defaults:
  - walk_right_schema
  - _self_
"""


@pytest.fixture(scope="module")
def toy(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    folder = tmp_path_factory.mktemp("toy")
    (folder / "corridor_task.py").write_text(textwrap.dedent(TOY_MODULE))
    (folder / "conf" / "env").mkdir(parents=True)
    (folder / "conf" / "controller").mkdir(parents=True)
    (folder / "conf" / "env" / "corridor.yaml").write_text(TOY_YAML)
    (folder / "conf" / "controller" / "walk_right.yaml").write_text(CONTROLLER_YAML)
    env = dict(os.environ, TMARL_TASKS="corridor_task")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(folder), env.get("PYTHONPATH", "")]))
    return folder, env


def cli(toy: tuple[Path, dict[str, str]], module: str, *args: str) -> subprocess.CompletedProcess:
    folder, env = toy
    command = [sys.executable, "-m", module, f"hydra.searchpath=[file://{folder / 'conf'}]", *args]
    return subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)


def test_a_toy_task_trains_evaluates_and_benchmarks_with_no_edit_elsewhere(toy, tmp_path):
    run = tmp_path / "train"
    trained = cli(
        toy,
        "experiments.train",
        "env=corridor",
        "algo=q_table",
        "algo.episodes=200",
        "progress=false",
        f"hydra.run.dir={run}",
    )
    assert trained.returncode == 0, trained.stderr
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["env"] == "corridor" and metrics["return"] == pytest.approx(10.0 - 4.0)  # 5 moves, the last +10

    scored = cli(
        toy,
        "experiments.evaluate",
        f"checkpoint={run}/checkpoints/last.pt",
        "episodes=2",
        f"hydra.run.dir={tmp_path / 'eval'}",
    )
    assert scored.returncode == 0, scored.stderr
    assert json.loads((tmp_path / "eval" / "metrics.json").read_text())["return"] == metrics["return"]

    driven = cli(
        toy,
        "experiments.evaluate",
        "env=corridor",
        "controller=walk_right",
        "episodes=1",
        f"hydra.run.dir={tmp_path / 'controller'}",
    )
    assert driven.returncode == 0, driven.stderr
    assert json.loads((tmp_path / "controller" / "metrics.json").read_text())["return"] == pytest.approx(6.0)

    timed = cli(toy, "experiments.bench", "env=corridor", "steps=200", f"hydra.run.dir={tmp_path / 'bench'}")
    assert timed.returncode == 0, timed.stderr
    assert json.loads((tmp_path / "bench" / "bench.json").read_text())["steps_per_s"] > 0


def test_the_toy_tasks_bad_values_and_mismatched_algorithms_are_refused_in_one_line(toy, tmp_path):
    for args, start in (
        (["env=corridor", "env.cells=1"], "error: env.cells: must be >= 2"),
        (["env=corridor", "algo=vdn"], "error: env: algo=vdn trains several agents"),
        (["env=corridor", "algo=fuzzy_q"], "error: algo: algo=fuzzy_q solves a known model"),
    ):
        result = cli(toy, "experiments.train", *args, f"hydra.run.dir={tmp_path / 'x'}")
        lines = result.stderr.strip().splitlines()
        assert result.returncode == 2 and len(lines) == 1 and lines[0].startswith(start), result.stderr
