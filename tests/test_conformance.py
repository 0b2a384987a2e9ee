"""Every task's env passes the peer test suites: a new task in the registry is checked without an edit here.

Gymnasium envs: Gymnasium's ``check_env`` and SB3's, TorchRL's ``check_env_specs`` through
``GymWrapper`` (and ``GymEnv`` for a registered id). ParallelEnvs: PettingZoo's
``parallel_api_test`` and ``parallel_seed_test``, TorchRL's ``check_env_specs`` through
``PettingZooWrapper``. All: ``info`` holds numbers and arrays only, and the same seed gives the same
trajectory, bitwise, on two live envs at once (the second SUMO simulation runs in a worker).
"""

from __future__ import annotations

import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo import ParallelEnv
from pettingzoo.test import parallel_api_test, parallel_seed_test
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from torchrl.envs import GymEnv, GymWrapper, PettingZooWrapper
from torchrl.envs.utils import check_env_specs

from experiments import tasks

TASKS = sorted(tasks.load())
NUMBERS = (bool, int, float, np.number, np.bool_)


def make(name: str) -> Any:
    task = tasks.get(name)
    return task.make_env(task.schema())


def kind(name: str) -> str:
    env = make(name)
    env.close()
    return "parallel" if isinstance(env, ParallelEnv) else "gymnasium"


GYMNASIUM = [n for n in TASKS if kind(n) == "gymnasium"]
PARALLEL = [n for n in TASKS if kind(n) == "parallel"]


@pytest.fixture(autouse=True)
def quiet():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="PettingZoo in TorchRL is tested", category=UserWarning)
        yield


def numeric(value: Any) -> bool:
    if isinstance(value, NUMBERS):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "biuf"
    if isinstance(value, list | tuple):
        return all(numeric(v) for v in value)
    return False


@pytest.mark.parametrize("name", GYMNASIUM)
def test_gymnasium_and_sb3_check_env(name):
    env = make(name)
    try:
        check_env(env)
        sb3_check_env(env, warn=False)
    finally:
        env.close()


@pytest.mark.parametrize("name", GYMNASIUM)
def test_torchrl_check_env_specs_through_gym_wrapper(name):
    env = GymWrapper(make(name), categorical_action_encoding=True)
    try:
        check_env_specs(env, seed=0)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", [e for e in gym.registry if e.startswith("tmarl/")])
def test_torchrl_check_env_specs_through_gym_env_on_every_registered_id(env_id):
    env = GymEnv(env_id, categorical_action_encoding=True)
    try:
        check_env_specs(env, seed=0)
    finally:
        env.close()


@pytest.mark.parametrize("name", PARALLEL)
def test_pettingzoo_api_and_seed_tests(name):
    env = make(name)
    try:
        parallel_api_test(env, num_cycles=30)
    finally:
        env.close()
    parallel_seed_test(lambda: make(name), num_cycles=20)


@pytest.mark.parametrize("name", PARALLEL)
def test_torchrl_check_env_specs_through_pettingzoo_wrapper(name):
    env = PettingZooWrapper(make(name), categorical_actions=True, use_mask=False)
    try:
        check_env_specs(env, seed=0)
    finally:
        env.close()


def rollout(env: Any, seed: int, steps: int = 40) -> list[Any]:
    """Observations, rewards, flags and infos of a seeded episode under seeded random actions."""
    parallel = isinstance(env, ParallelEnv)
    obs, info = env.reset(seed=seed)
    out = [obs, info]
    spaces = {a: env.action_space(a) for a in env.possible_agents} if parallel else {"": env.action_space}
    for space in spaces.values():
        space.seed(seed)
    for _ in range(steps):
        if parallel:
            if not env.agents:
                break
            action = {a: spaces[a].sample() for a in env.agents}
        else:
            action = spaces[""].sample()
        step = env.step(action)
        out.append(step)
        if not parallel and (step[2] or step[3]):
            break
    return out


def equal(a: Any, b: Any) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(equal(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple):
        return len(a) == len(b) and all(equal(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return a == b


@pytest.mark.parametrize("name", TASKS)
def test_the_same_seed_gives_the_same_trajectory_bitwise_on_two_live_envs(name):
    first, second = make(name), make(name)
    try:
        here, there = rollout(first, 11), rollout(second, 11)
    finally:
        first.close()
        second.close()
    assert equal(here, there)


@pytest.mark.parametrize("name", TASKS)
def test_info_holds_numbers_and_arrays_only(name):
    env = make(name)
    try:
        _, info, *steps = rollout(env, 3, steps=10)
        infos = [info] + [step[4] for step in steps]
        parallel = isinstance(env, ParallelEnv)
    finally:
        env.close()
    for info in infos:
        for agent_info in info.values() if parallel else [info]:
            bad = {k: type(v).__name__ for k, v in agent_info.items() if not numeric(v)}
            assert not bad, f"non-numeric info entries: {bad}"
