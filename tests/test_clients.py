"""Standard clients use the SUMO envs unchanged, several simulations in one process included."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger

import sumo_nets  # noqa: F401  (registers the ids)

SHORT = {"tmarl/Ring-v0": {"warmup_s": 2.0, "horizon_s": 5.0}, "tmarl/Highway-v0": {"horizon_steps": 40}}
IDS = list(SHORT)


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_make_vec_env_with_four_envs_in_one_process(env_id):
    venv = make_vec_env(env_id, n_envs=4, env_kwargs=SHORT[env_id], seed=0)
    try:
        obs = venv.reset()
        for _ in range(60):  # past an episode's end: the DummyVecEnv resets each env itself
            obs, rewards, dones, infos = venv.step(np.array([venv.action_space.sample() for _ in range(4)]))
        assert obs.shape[0] == 4 and np.isfinite(rewards).all()
    finally:
        venv.close()


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gymnasium_vector_envs(env_id, mode):
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode, **SHORT[env_id])
    try:
        first, _ = envs.reset(seed=4)
        for _ in range(20):
            envs.step(envs.action_space.sample())
        again, _ = envs.reset(seed=4)
        np.testing.assert_array_equal(first, again)
    finally:
        envs.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sync_vector_env_of_two_gives_each_seed_the_trajectory_of_a_single_env(env_id):
    vector = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, **SHORT[env_id]) for _ in range(2)])
    single = gym.make(env_id, **SHORT[env_id])
    try:
        obs, _ = vector.reset(seed=[1, 2])
        alone, _ = single.reset(seed=2)
        np.testing.assert_array_equal(obs[1], alone)
    finally:
        vector.close()
        single.close()


@pytest.mark.parametrize("env_id", IDS)
def test_a_train_env_and_an_eval_env_in_one_process(env_id):
    train, evaluation = gym.make(env_id, **SHORT[env_id]), gym.make(env_id, **SHORT[env_id])
    try:
        model = PPO("MlpPolicy", train, n_steps=64, batch_size=32, n_epochs=1, seed=0)
        model.set_logger(Logger(folder=None, output_formats=[]))  # SB3's default logger leaves a /tmp/SB3-* folder
        model.learn(total_timesteps=64)
        obs, _ = evaluation.reset(seed=0)
        action, _ = model.predict(obs, deterministic=True)
        evaluation.step(action)
    finally:
        train.close()
        evaluation.close()
