"""Seed 000's rendezvous: Gymnasium / PettingZoo APIs, the model against pymunk, bounds, config, fuzzy control."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

from controllers.errors import ConfigError
from marl.fuzzy import GaussianPartition, RolloutSynchroniser, TriangularPartition, fuzzy_q_iteration
from robots.rendezvous import (
    RUN1_START,
    RendezvousConfig,
    RendezvousEnv,
    RendezvousModel,
    RendezvousParallelEnv,
    run_episode,
)


def test_gymnasium_api():
    check_env(RendezvousEnv(), skip_render_check=True)
    env = gym.make("tmarl/Rendezvous-v0")
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(obs, RUN1_START)
    assert env.action_space == gym.spaces.MultiDiscrete([25, 25])


@pytest.mark.parametrize("observe", ["full", "own"])
def test_pettingzoo_parallel_api(observe):
    env = RendezvousParallelEnv(observe=observe, random_start=True, random_speed=1.0)
    parallel_api_test(env, num_cycles=60)
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"robot_0", "robot_1"}
    assert obs["robot_0"].shape == ((8,) if observe == "full" else (4,))


def test_model_transition_matches_the_pymunk_env():
    env = RendezvousEnv(random_start=True, random_speed=2.0, max_steps=120)
    model = env.model
    rng = np.random.default_rng(0)
    for episode in range(3):
        obs, _ = env.reset(seed=episode)
        state = obs
        for _ in range(120):
            action = rng.integers(0, 25, size=2)
            nxt, reward, terminal = model.transition(state, action)
            obs, env_reward, terminated, truncated, _ = env.step(action)
            np.testing.assert_allclose(nxt, obs, atol=1e-9)
            assert reward == env_reward and terminal == terminated
            for i in range(2):  # the per-robot model is the same dynamics
                own, _, _ = model.transition(state[4 * i : 4 * i + 4], int(action[i]))
                np.testing.assert_allclose(own, obs[4 * i : 4 * i + 4], atol=1e-9)
            state = obs
            if terminated or truncated:
                break


def test_positions_stay_within_bounds_and_walls_stop_the_robots():
    env = RendezvousEnv(max_steps=40)
    obs, _ = env.reset(seed=0)
    push_out = np.array([24, 0])  # robot 0 pushes (+2, +2), robot 1 (-2, -2)
    for _ in range(40):
        obs, _, terminated, truncated, _ = env.step(push_out)
        assert env.observation_space.contains(obs)
        assert np.all(np.abs(env.state[[0, 1, 4, 5]]) <= 6.0)
        if terminated or truncated:
            break
    np.testing.assert_allclose(obs, [6, 6, 0, 0, -6, -6, 0, 0])


def test_bad_config_raises_config_error():
    with pytest.raises(ConfigError, match=r"^start: component 4 = 7.0"):
        RendezvousConfig(start=(-4, -6, -2, 2, 7, 3, 2, -1))
    with pytest.raises(ConfigError, match=r"^start: "):
        RendezvousEnv().reset(options={"start": [0, 0, 0, 0, 0, 0, 5, 0]})
    with pytest.raises(ConfigError, match=r"^position_cores: .*odd"):
        RendezvousConfig(position_cores=(-6, -3, 3, 6))
    with pytest.raises(ConfigError, match=r"^velocity_cores: .*increasing"):
        RendezvousConfig(velocity_cores=(-3, 1, 0, -1, 3))
    with pytest.raises(ConfigError, match=r"^damping: "):
        RendezvousConfig(damping=0.5)  # 2 N would reach 4 m/s, over the 3 m/s velocity bound
    with pytest.raises(ConfigError, match=r"^bounds: "):
        RendezvousConfig(bounds=(6.0, -1.0))
    env = RendezvousEnv()
    env.reset()
    with pytest.raises(ValueError, match=r"^action: "):
        env.step([25, 0])


def test_arrival_docks_and_the_team_pays_for_waiting():
    model = RendezvousModel(RendezvousConfig(sync_penalty=2.0))
    docked_at_goal = np.array([0.05, 0.0, 0.0, 0.0])
    far = np.array([3.0, 0.0, 0.0, 0.0])
    nxt, reward, terminal = model.transition(np.concatenate([docked_at_goal, far]), [24, 12])
    np.testing.assert_allclose(nxt[:4], docked_at_goal)  # force ignored once arrived
    assert reward == -3.0 and not terminal
    _, reward, terminal = model.transition(docked_at_goal, 0)
    assert reward == 0.0 and terminal


class Act:
    """A function of the observation with the controller call shape."""

    def __init__(self, fn):
        self.fn = fn

    def act(self, obs, info=None):
        return self.fn(obs)

    def reset(self):
        pass


@pytest.fixture(scope="module")
def run1_solution():
    """Fuzzy Q-iteration on the per-robot 4-dim problem with the seed's full Run 1 cores, gamma 0.96, xi 0.05."""
    cfg = RendezvousConfig()
    model = RendezvousModel(cfg)
    part = TriangularPartition([cfg.position_cores, cfg.position_cores, cfg.velocity_cores, cfg.velocity_cores])
    assert part.n_cores * model.n_actions == 50625  # the seed's 50625 (core, action) pairs per robot
    return model, fuzzy_q_iteration(part, model.n_actions, model.robot_transition, gamma=0.96, xi=0.05)


def test_fuzzy_q_iteration_brings_both_robots_to_the_origin(run1_solution):
    model, res = run1_solution
    assert res.converged and res.changes[-1] <= 0.05
    assert np.all(np.diff(res.changes) <= 0)

    def interpolated(obs):
        return np.stack([res.interpolated_action(half, model.forces) for half in (obs[:4], obs[4:])])

    env = RendezvousEnv(RendezvousConfig(action="force"))
    out = run_episode(env, Act(interpolated))
    assert out["success"] and out["final_distance_max_m"] <= 0.1
    assert out["time_s"] <= 15.0 and out["arrival_time_difference_s"] <= 2.0

    def base(x):
        return res.interpolated_action(x, model.forces)

    sync = RolloutSynchroniser([base, base], [model.robot_force_transition] * 2, [model.forces] * 2)

    def synchronised(obs):
        return np.stack(sync([obs[:4], obs[4:]], active=~model.in_goal(obs.reshape(2, 4))))

    together = run_episode(env, Act(synchronised))
    assert together["success"] and together["final_distance_max_m"] <= 0.1
    assert together["arrival_time_difference_s"] <= 0.4 + 1e-9
    assert together["time_s"] <= out["time_s"] + 0.4 + 1e-9

    def greedy(obs):
        return np.array([res.greedy_action(obs[:4]), res.greedy_action(obs[4:])])

    discrete = run_episode(RendezvousEnv(RendezvousConfig(action="index")), Act(greedy))
    assert discrete["success"] and discrete["final_distance_max_m"] <= 0.1
    # The model replays the env's path, docking included.
    path = discrete["path"]
    for before, after in zip(path[:-1], path[1:]):
        np.testing.assert_allclose(model.transition(before, greedy(before))[0], after, atol=1e-9)


def test_gaussian_fuzzy_q_iteration_on_a_reduced_partition():
    """Gaussian memberships on reduced cores (5 x 5 x 3 x 3) keep the test fast; full size is in the report."""
    cfg = RendezvousConfig()
    model = RendezvousModel(cfg)
    pos, vel = (-6.0, -0.3, 0.0, 0.3, 6.0), (-3.0, 0.0, 3.0)
    part = GaussianPartition([pos, pos, vel, vel], support=3)
    res = fuzzy_q_iteration(part, model.n_actions, model.robot_transition, gamma=0.8, xi=0.05)
    assert res.converged
    ch = np.array(res.changes)
    assert np.all(ch[1:] <= 0.8 * ch[:-1] + 1e-12)
