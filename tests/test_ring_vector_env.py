from dataclasses import replace

import numpy as np
import pytest
from torchrl.envs import GymWrapper
from torchrl.envs.utils import check_env_specs

from experiments import tasks
from experiments.tasks.ring import RingEnvSchema
from marl.envs import GROUP
from marl.team_env import TeamVectorEnv
from sumo_nets.ring import RingConfig, RingEnv, RingParallelEnv, RingVectorEnv

SHORT = RingConfig(warmup_s=10.0, horizon_s=8.0, length_range=[220.0, 270.0], observe_density=True, step_info=False)
# the catch-up gain reads each AV's gap every SUMO step, ring by ring
CATCH_UP = replace(SHORT, action="catch_up_gain", observe_speed_average_s=10.0, action_repeat=2)


def lone_rollout(
    seed: int, actions: np.ndarray, episodes: int, cfg: RingConfig = SHORT
) -> tuple[np.ndarray, np.ndarray]:
    """One RingEnv reset with ``seed`` and then without one, as a vector env's ring is."""
    env = RingEnv(cfg)
    try:
        observations, rewards = [], []
        for episode in range(episodes):
            obs, _ = env.reset(seed=seed if episode == 0 else None)
            observations.append(obs)
            for action in actions:
                obs, reward, _, _, _ = env.step(action)
                observations.append(obs)
                rewards.append(reward)
        return np.array(observations), np.array(rewards)
    finally:
        env.close()


@pytest.mark.parametrize(("cfg", "low", "high"), [(SHORT, -1.0, 1.0), (CATCH_UP, 0.0, 1.5)], ids=["accel", "catch_up"])
def test_each_ring_follows_the_trajectory_of_a_lone_ring_with_its_seed_over_two_episodes(cfg, low, high):
    rings = 3
    steps = round(cfg.horizon_s / (cfg.step_length * cfg.action_repeat))  # one episode
    actions = np.random.default_rng(0).uniform(low, high, (steps, rings, 1)).astype(np.float32)
    env = RingVectorEnv(rings, cfg)
    try:
        observations, rewards, lengths = [], [], []
        for episode in range(2):
            obs, _ = env.reset(seed=7 if episode == 0 else None)
            lengths.append(env.lengths)
            observations.append(obs)
            for t in range(steps):
                obs, reward, terminated, truncated, _ = env.step(actions[t])
                observations.append(obs)
                rewards.append(reward)
            assert truncated.all() and not terminated.any()
    finally:
        env.close()
    assert lengths[0] != lengths[1] and len(set(lengths[0])) == rings  # lengths drawn per ring and episode
    observations, rewards = np.array(observations), np.array(rewards)
    for ring in range(rings):
        lone_obs, lone_rewards = lone_rollout(7 + ring, actions[:, ring], episodes=2, cfg=cfg)
        np.testing.assert_array_equal(observations[:, ring], lone_obs)
        np.testing.assert_array_equal(rewards[:, ring], lone_rewards)


def test_a_crash_terminates_its_ring_and_truncates_the_others():
    env = RingVectorEnv(2, RingConfig(warmup_s=30.0, horizon_s=120.0, failsafe="off", step_info=False))
    try:
        env.reset(seed=0)
        full_throttle_and_brake = np.array([[1.0], [-1.0]], np.float32)
        while True:
            _, _, terminated, truncated, _ = env.step(full_throttle_and_brake)
            if (terminated | truncated).any():
                break
        assert terminated.tolist() == [True, False] and truncated.tolist() == [False, True]
        with pytest.raises(RuntimeError, match="call reset"):
            env.step(full_throttle_and_brake)
        with pytest.raises(ValueError, match="reset_mask: .* reset together"):
            env.reset(options={"reset_mask": np.array([True, False])})
        env.reset(options={"reset_mask": np.array([True, True])})
        with pytest.raises(ValueError, match="action: one per ring"):
            env.step(np.zeros((3, 1), np.float32))
        with pytest.raises(ValueError, match=r"action: acceleration must be one number in \[-1.0, 1.0\]"):
            env.step(np.array([[0.0], [2.0]], np.float32))
    finally:
        env.close()


def test_torchrl_steps_the_rings_as_one_batch_and_resets_them_together():
    env = GymWrapper(RingVectorEnv(4, SHORT), categorical_action_encoding=True, device="cpu")
    try:
        assert tuple(env.batch_size) == (4,)
        env.set_seed(0)
        rollout = env.rollout(100, break_when_any_done=False)  # one 80-step episode, then 20 of the next
        done = rollout["next", "done"].squeeze(-1)
        assert done[:, 79].all() and done.sum() == 4  # (ring, time)
        assert (rollout["next", "reward"] > 0).all()
    finally:
        env.close()


def test_with_several_avs_each_ring_is_a_team_that_follows_a_lone_ring_parallel_env():
    cfg = RingConfig(num_avs=3, warmup_s=5.0, horizon_s=4.0, action="discrete", discrete_levels=3, step_info=False)
    actions = np.random.default_rng(1).integers(0, 3, (40, 2, 3))
    env = RingVectorEnv(2, cfg)
    try:
        assert env.single_observation_space.shape == (3, 3) and env.single_action_space.shape == (3,)
        obs, _ = env.reset(seed=4)
        observations, states, rewards = [obs], [env.state()], []
        for step_actions in actions:
            obs, reward, _, truncated, _ = env.step(step_actions)
            observations.append(obs)
            states.append(env.state())
            rewards.append(reward)
        assert truncated.all()
    finally:
        env.close()
    for ring in range(2):
        lone = RingParallelEnv(cfg)
        try:
            obs, _ = lone.reset(seed=4 + ring)
            lone_obs, lone_states, lone_rewards = [np.stack(list(obs.values()))], [lone.state()], []
            for step_actions in actions[:, ring]:
                obs, reward, _, _, _ = lone.step(dict(zip(lone.possible_agents, step_actions)))
                lone_obs.append(np.stack(list(obs.values())))
                lone_states.append(lone.state())
                lone_rewards.append(reward["av_0"])
        finally:
            lone.close()
        np.testing.assert_array_equal(np.array(observations)[:, ring], np.array(lone_obs))
        np.testing.assert_array_equal(np.array(states)[:, ring], np.array(lone_states))
        np.testing.assert_array_equal(np.array(rewards)[:, ring], np.array(lone_rewards))


# one AV: RingVectorEnv leaves the agent dimension out of its observations, the team env puts it back
@pytest.mark.parametrize(("avs", "action"), [(2, "discrete"), (1, "discrete"), (1, "continuous")])
def test_the_team_envs_are_one_torchrl_env_laid_out_as_pettingzoo_envs_are(avs, action):
    env_cfg = RingEnvSchema(name="ring_multi", num_avs=avs, action=action, warmup_s=1.0, horizon_s=3.0)
    source = tasks.env_source(env_cfg)
    env = source.make_vector(3)
    try:
        assert isinstance(env, TeamVectorEnv) and env.group_map == {GROUP: [f"av_{k}" for k in range(avs)]}
        check_env_specs(env)
        single = source.make()
        try:
            assert set(env.full_done_spec.keys(True, True)) == set(single.full_done_spec.keys(True, True))
            for key in [(GROUP, "observation"), "state"]:
                assert env.observation_spec[key].shape[1:] == single.observation_spec[key].shape
        finally:
            single.close()
        env.set_seed(0)
        rollout = env.rollout(35, break_when_any_done=False)
        done = rollout["next", "done"].squeeze(-1)
        assert done[:, 29].all() and done.sum() == 3  # 3 s of 0.1 s steps: the rings end together
        assert (rollout["next", GROUP, "reward"] == rollout["next", GROUP, "reward"][:, :, :1]).all()  # the team's
    finally:
        env.close()


def test_a_vector_env_refuses_no_rings():
    with pytest.raises(ValueError, match="num_envs: must be >= 1"):
        RingVectorEnv(0)
