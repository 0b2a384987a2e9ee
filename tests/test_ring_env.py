import functools

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

import sumo_nets  # noqa: F401  (registers the Gymnasium ids)
from controllers.errors import ConfigError
from sumo_nets import ring_multi
from sumo_nets.ring import RingEnv, RingParallelEnv
from tests.subprocess_env import SubprocessParallelEnv

SHORT = {"warmup_s": 5.0, "horizon_s": 20.0}


@pytest.fixture
def env():
    env = RingEnv(**SHORT)
    yield env
    env.close()


def rollout(env, seed, steps, action):
    env.reset(seed=seed)
    speeds = []
    for _ in range(steps):
        _, _, _, _, info = env.step(action)
        speeds.append(info["speeds"])
    return np.array(speeds)


def test_gymnasium_check_env(env):
    check_env(env, skip_render_check=True)


def test_registered_gymnasium_id():
    env = gym.make("tmarl/Ring-v0", **SHORT)
    try:
        obs, _ = env.reset(seed=0)
        assert env.observation_space.contains(obs)
    finally:
        env.close()


def test_pettingzoo_parallel_api():
    env = ring_multi.parallel_env(**SHORT)
    try:
        parallel_api_test(env, num_cycles=100)
    finally:
        env.close()


def test_pettingzoo_parallel_seed_in_two_processes():
    # libsumo allows one simulation per process: each env of the pair lives in its own.
    factory = functools.partial(ring_multi.parallel_env, warmup_s=2.0, horizon_s=10.0)
    parallel_seed_test(lambda: SubprocessParallelEnv(factory), num_cycles=50)


def test_same_seed_same_trajectory_and_other_seed_differs(env):
    action = np.array([0.3], np.float32)
    first = rollout(env, 7, 100, action)
    again = rollout(env, 7, 100, action)
    other = rollout(env, 8, 100, action)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)


def test_observation_is_normalised_speed_relative_speed_gap(env):
    obs, info = env.reset(seed=1)
    obs, reward, _, _, info = env.step(np.array([0.5], np.float32))
    expected = [info["speed"] / 15.0, (info["leader_speed"] - info["speed"]) / 15.0, info["gap"] / 30.0]
    np.testing.assert_allclose(obs, expected, rtol=1e-5)
    assert reward == pytest.approx(info["speeds"].mean() - 0.1 * abs(info["accel"]))
    assert env.state().shape == (44,)


@pytest.mark.parametrize("action", [np.array([1.5], np.float32), np.array([np.nan]), np.array([0.1, 0.2])])
def test_continuous_action_out_of_range_is_refused(env, action):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action: acceleration must be one number in \[-1.0, 1.0\]"):
        env.step(action)


def test_a_speed_command_is_tracked_within_max_accel_and_out_of_range_is_refused():
    env = RingEnv(action="speed", warmup_s=20.0, horizon_s=40.0)
    try:
        assert env.action_space == gym.spaces.Box(0.0, 15.0, (1,), np.float32)
        obs, _ = env.reset(seed=0)
        for _ in range(100):  # 10 s of a 3 m/s command: a speed the ring can carry behind its leader
            obs, *_, info = env.step(np.array([3.0], np.float32))
            assert info["accel"] <= 1.0 + 1e-9  # the fail-safe may brake harder than max_accel
        assert info["speed"] == pytest.approx(3.0, abs=1e-3)
        for bad in (np.array([-0.5], np.float32), np.array([15.5], np.float32), np.array([np.nan])):
            with pytest.raises(ValueError, match=r"action: speed command must be one number in \[0, 15.0\] m/s"):
                env.step(bad)
    finally:
        env.close()


def test_discrete_actions_are_minus_and_plus_max_accel():
    env = RingEnv(action="discrete", **SHORT)
    try:
        assert env.action_space == gym.spaces.Discrete(2)
        env.reset(seed=0)
        _, _, _, _, info = env.step(0)
        assert info["accel"] <= 0.0
        with pytest.raises(ValueError, match=r"action: must be an integer in \[0, 1\]"):
            env.step(2)
    finally:
        env.close()


def test_length_range_draws_whole_metres_within_range():
    env = RingEnv(length_range=[220.0, 270.0], warmup_s=0.0, horizon_s=1.0)
    try:
        lengths = set()
        for seed in range(6):
            _, info = env.reset(seed=seed)
            lengths.add(info["length"])
        assert len(lengths) > 1
        assert all(220 <= L <= 270 and L == round(L) for L in lengths)
    finally:
        env.close()


def test_failsafe_keeps_full_throttle_av_from_rear_ending():
    env = RingEnv(warmup_s=30.0, horizon_s=120.0)
    try:
        env.reset(seed=0)
        done, collisions, min_gap = False, 0, np.inf
        while not done:
            _, _, terminated, truncated, info = env.step(np.array([1.0], np.float32))
            collisions += info["collisions"]
            min_gap = min(min_gap, info["gap"])
            done = terminated or truncated
        assert not terminated and collisions == 0 and min_gap > 0.0
    finally:
        env.close()


def full_throttle_gaps(**overrides) -> tuple[np.ndarray, np.ndarray]:
    """The AV's gaps and speeds over an episode of +1 m/s^2 commands."""
    env = RingEnv(warmup_s=30.0, horizon_s=120.0, **overrides)
    try:
        env.reset(seed=0)
        gaps, speeds, done = [], [], False
        while not done:
            _, _, terminated, truncated, info = env.step(np.array([1.0], np.float32))
            gaps.append(info["gap"])
            speeds.append(info["speed"])
            done = terminated or truncated
        assert not terminated
        return np.array(gaps), np.array(speeds)
    finally:
        env.close()


def test_default_failsafe_keeps_the_humans_time_headway_and_the_seeds_lets_the_av_tailgate():
    gaps, speeds = full_throttle_gaps()
    moving = speeds > 0.5
    assert (gaps[moving] / speeds[moving]).min() >= 1.0  # av_min_time_headway, on top of s0 = 2 m
    assert (gaps[100:] >= 2.0 + 1.0 * speeds[100:] - 0.05).all()  # after 10 s of braking towards it
    seed_gaps, _ = full_throttle_gaps(failsafe="seed")
    assert seed_gaps[100:].min() < 1.5 < gaps[100:].min()


def test_bad_failsafe_is_refused_with_the_key():
    with pytest.raises(ConfigError, match="failsafe: must be one of time_headway, seed, off"):
        RingEnv(failsafe="yes")


def test_without_failsafe_a_crash_is_detected_counted_and_ends_the_episode():
    env = RingEnv(warmup_s=30.0, horizon_s=120.0, failsafe="off")
    try:
        env.reset(seed=0)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(np.array([1.0], np.float32))
            done = terminated or truncated
        assert terminated and info["collisions"] > 0
    finally:
        env.close()


def test_multi_agent_avs_are_evenly_spaced_and_share_the_team_reward():
    env = RingParallelEnv(num_avs=3, **SHORT)
    try:
        obs, infos = env.reset(seed=0)
        assert env.agents == ["av_0", "av_1", "av_2"]
        assert list(np.flatnonzero(env.simulation.is_av)) == [0, 7, 15]
        actions = {a: np.array([0.2], np.float32) for a in env.agents}
        _, rewards, _, _, _ = env.step(actions)
        assert len(set(rewards.values())) == 1
        assert env.state().shape == env.state_space.shape
        env.agents = []  # as after the last step
        with pytest.raises(RuntimeError, match="call reset"):
            env.step(actions)
    finally:
        env.close()


def test_action_repeat_holds_each_decision_for_several_sumo_steps():
    env = RingEnv(action_repeat=5, **SHORT)
    try:
        _, info = env.reset(seed=0)
        start = info["time"]
        _, _, _, _, info = env.step([1.0])
        assert info["time"] == pytest.approx(start + 0.5)
        steps = 1
        truncated = False
        while not truncated:
            _, _, _, truncated, _ = env.step([0.0])
            steps += 1
        assert steps == 40  # 20 s of control at one decision per 0.5 s
    finally:
        env.close()


def test_observe_density_tells_the_policy_the_rings_mean_gap():
    env = RingEnv(observe_density=True, length_range=[220.0, 270.0], warmup_s=5.0)
    try:
        seen = set()
        for seed in range(4):
            obs, info = env.reset(seed=seed)
            assert obs.shape == (4,) and env.observation_space.contains(obs)
            assert obs[3] == pytest.approx((info["length"] / 22 - 5.0) / 30.0, rel=1e-6)
            seen.add(float(obs[3]))
        assert len(seen) > 1
    finally:
        env.close()


def test_observe_time_tells_the_policy_how_much_of_the_controlled_phase_is_driven():
    env = RingEnv(observe_time=True, observe_density=True, action_repeat=5, warmup_s=5.0, horizon_s=20.0)
    try:
        obs, _ = env.reset(seed=0)
        assert obs.shape == (5,) and obs[4] == 0.0 and env.observation_space.contains(obs)
        clock, done = [obs[4]], False
        while not done:
            obs, _, terminated, truncated, _ = env.step(np.array([0.0], np.float32))
            clock.append(obs[4])
            done = terminated or truncated
        assert clock == pytest.approx([k / 40 for k in range(41)])  # 40 decisions of 0.5 s, then the horizon
        obs, _ = env.reset(seed=1)
        assert obs[4] == 0.0
    finally:
        env.close()


@pytest.mark.parametrize("kind", ["speed_offset", "discrete_speed_offset", "catch_up_gain"])
def test_an_action_on_the_avs_own_average_speed_needs_that_average(kind):
    with pytest.raises(ConfigError, match=f"observe_speed_average_s: must be > 0 s with action={kind}"):
        RingEnv(action=kind)


def test_a_speed_offset_is_tracked_on_top_of_the_avs_own_average_speed():
    env = RingEnv(action="speed_offset", observe_speed_average_s=10.0, warmup_s=30.0, horizon_s=60.0)
    try:
        assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        obs, info = env.reset(seed=1)
        for _ in range(5):  # the command is the average + the offset, tracked over 1 s within max_accel
            average = obs[3] * 15.0
            obs, *_, info = env.step(np.array([-0.5], np.float32))
            tracking = np.clip((average - 0.5 - (info["speed"] - info["accel"] * 0.1)) / 1.0, -1.0, 1.0)
            assert info["accel"] == pytest.approx(min(tracking, info["accel"] + 1e-9), abs=1e-4)
        start = info["speed"]
        for _ in range(300):  # a steady -0.5 m/s below its own average drags the AV's speed down and down
            obs, *_, info = env.step(np.array([-0.5], np.float32))
        assert info["speed"] < start - 1.0
        for bad in (np.array([1.5], np.float32), np.array([np.nan])):
            with pytest.raises(ValueError, match=r"action: speed offset must be one number in \[-1.0, 1.0\] m/s"):
                env.step(bad)
    finally:
        env.close()


def test_a_catch_up_gain_is_the_speed_offset_of_the_gain_times_the_avs_catch_up_share():
    # the gain's offset follows the gap every SUMO step: with one step per decision, the offset
    # action g * clip((gap - 7) / 23, 0, 1) computed from the gap the env reports drives the same ring
    kwargs = {"observe_speed_average_s": 10.0, "warmup_s": 30.0, "horizon_s": 40.0}
    gain = RingEnv(action="catch_up_gain", **kwargs)
    offset = RingEnv(action="speed_offset", max_speed_offset=1.5, **kwargs)
    try:
        assert gain.action_space == gym.spaces.Box(0.0, 1.5, (1,), np.float32)
        (obs_g, info), (obs_o, _) = gain.reset(seed=3), offset.reset(seed=3)
        assert np.array_equal(obs_g, obs_o)
        shares = []
        for k in range(400):
            g = [1.5, 0.75, 0.0, 1.0][k // 100]
            share = float(np.clip((info["gap"] - 7.0) / 23.0, 0.0, 1.0))
            shares.append(share)
            obs_g, reward_g, *_, info = gain.step(np.array([g], np.float32))
            obs_o, reward_o, *_ = offset.step(np.array([g * share], np.float32))
            assert np.allclose(obs_g, obs_o, atol=1e-6) and reward_g == pytest.approx(reward_o, abs=1e-9)
        assert any(0.0 < share < 1.0 for share in shares) and min(shares) < max(shares)  # offsets that change
        for bad in (np.array([-0.1], np.float32), np.array([1.6], np.float32), np.array([np.nan])):
            with pytest.raises(ValueError, match=r"action: catch-up gain must be one number in \[0, 1.5\] m/s"):
                gain.step(bad)
    finally:
        gain.close()
        offset.close()


def test_an_offset_on_the_catch_up_rule_drives_as_the_gain_plus_that_offset():
    # offset_catch_up_gain G puts the offset action on top of the catch-up rule: offset 0 drives as
    # action=catch_up_gain with gain G, and an offset u as the plain speed offset u + G * share
    kwargs = {"observe_speed_average_s": 10.0, "warmup_s": 30.0, "horizon_s": 30.0}
    residual = RingEnv(action="speed_offset", offset_catch_up_gain=0.75, **kwargs)
    gain = RingEnv(action="catch_up_gain", **kwargs)
    plain = RingEnv(action="speed_offset", max_speed_offset=2.0, **kwargs)
    try:
        (obs_r, info), (obs_g, _), (obs_p, _) = residual.reset(seed=4), gain.reset(seed=4), plain.reset(seed=4)
        assert np.array_equal(obs_r, obs_g) and np.array_equal(obs_r, obs_p)
        shares = []
        for k in range(300):
            u = [0.0, 0.5, -0.25][k // 100]
            share = float(np.clip((info["gap"] - 7.0) / 23.0, 0.0, 1.0))
            shares.append(share)
            obs_r, reward_r, *_, info = residual.step(np.array([u], np.float32))
            obs_p, reward_p, *_ = plain.step(np.array([u + 0.75 * share], np.float32))
            # the plain env gets the sum as float32
            assert np.allclose(obs_r, obs_p, atol=1e-6) and reward_r == pytest.approx(reward_p, abs=1e-6)
            if k < 100:
                obs_g, reward_g, *_ = gain.step(np.array([0.75], np.float32))
                assert np.allclose(obs_r, obs_g, atol=1e-6) and reward_r == pytest.approx(reward_g, abs=1e-9)
        assert min(shares) < max(shares)
    finally:
        residual.close()
        gain.close()
        plain.close()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"action": "catch_up_gain", "catch_up_gap_upper": 5.0}, "catch_up_gap_upper: must be > catch_up_gap_lower=7"),
        ({"action": "catch_up_gain", "catch_up_gap_lower": -1.0}, "catch_up_gap_lower: must be >= 0 m"),
        (
            {"action": "catch_up_gain", "offset_catch_up_gain": 0.5},
            "offset_catch_up_gain: adds to a speed offset: needs env.action=speed_offset or discrete_speed_offset",
        ),
        ({"action": "speed_offset", "offset_catch_up_gain": -0.5}, "offset_catch_up_gain: must be >= 0 m/s"),
    ],
)
def test_bad_catch_up_config_is_refused_with_the_key(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        RingEnv(observe_speed_average_s=10.0, **kwargs)


def test_a_discrete_speed_offset_drives_as_the_continuous_offset_of_its_level():
    discrete = RingEnv(
        action="discrete_speed_offset", discrete_levels=5, observe_speed_average_s=10.0, warmup_s=30.0, horizon_s=60.0
    )
    continuous = RingEnv(action="speed_offset", observe_speed_average_s=10.0, warmup_s=30.0, horizon_s=60.0)
    try:
        assert discrete.action_space == gym.spaces.Discrete(5)
        levels = [-1.0, -0.5, 0.0, 0.5, 1.0]
        indices = [4, 4, 3, 0, 1, 2] * 20
        first = discrete.reset(seed=2)[0]
        assert np.array_equal(first, continuous.reset(seed=2)[0])
        for index in indices:
            a = discrete.step(index)
            b = continuous.step(np.array([levels[index]], np.float32))
            assert np.array_equal(a[0], b[0]) and a[1] == b[1]
        for bad in (5, -1, 1.5):
            with pytest.raises(ValueError, match=r"action: must be an integer in \[0, 4\] \(speed offsets"):
                discrete.step(bad)
    finally:
        discrete.close()
        continuous.close()


def test_min_speed_offset_moves_the_low_end_of_both_offset_actions():
    kwargs = {"observe_speed_average_s": 10.0, "warmup_s": 30.0, "horizon_s": 60.0, "max_speed_offset": 1.5}
    discrete = RingEnv(action="discrete_speed_offset", discrete_levels=5, min_speed_offset=0.5, **kwargs)
    continuous = RingEnv(action="speed_offset", min_speed_offset=0.5, **kwargs)
    try:
        assert continuous.action_space == gym.spaces.Box(0.5, 1.5, (1,), np.float32)
        levels = [0.5, 0.75, 1.0, 1.25, 1.5]
        assert np.array_equal(discrete.reset(seed=4)[0], continuous.reset(seed=4)[0])
        for index in [0, 4, 2, 1, 3] * 20:
            a, b = discrete.step(index), continuous.step(np.array([levels[index]], np.float32))
            assert np.array_equal(a[0], b[0]) and a[1] == b[1]
        with pytest.raises(ValueError, match=r"action: speed offset must be one number in \[0.5, 1.5\] m/s"):
            continuous.step(np.array([0.0], np.float32))
        with pytest.raises(ValueError, match=r"\(speed offsets \+0.5\.\.\+1.5 m/s\)"):
            discrete.step(5)
    finally:
        discrete.close()
        continuous.close()
    with pytest.raises(ConfigError, match="min_speed_offset: must be below max_speed_offset=1.0 m/s"):
        RingEnv(action="speed_offset", observe_speed_average_s=10.0, min_speed_offset=1.0)


def test_observe_speed_average_remembers_the_avs_own_past_speeds():
    env = RingEnv(observe_speed_average_s=10.0, warmup_s=30.0, horizon_s=40.0)
    try:
        obs, _ = env.reset(seed=1)
        assert obs.shape == (4,) and obs[3] == obs[0]  # the memory starts at the speed control starts at
        speeds, averages = [obs[0]], [obs[3]]
        for _ in range(150):  # brake for 15 s: the average trails the speed down
            obs, *_ = env.step(np.array([-1.0], np.float32))
            speeds.append(obs[0])
            averages.append(obs[3])
            assert env.observation_space.contains(obs)
        assert speeds[-1] < speeds[0] and speeds[-1] < averages[-1] < averages[0]
        # an exponential average with a 10 s time constant, one SUMO step (0.1 s) at a time
        expected = speeds[0]
        for v in speeds[1:]:
            expected += 0.01 * (v - expected)
        assert averages[-1] == pytest.approx(expected, abs=1e-5)
    finally:
        env.close()


def test_failsafe_penalty_charges_the_clipped_part_of_a_command_and_changes_nothing_else():
    plain, shaped = RingEnv(warmup_s=30.0), RingEnv(warmup_s=30.0, failsafe_penalty=2.0)
    try:
        plain.reset(seed=2)
        shaped.reset(seed=2)
        clipped = 0
        for _ in range(200):  # +1 m/s^2 runs the AV into the fail-safe's floor behind its leader
            obs_a, reward_a, *_, info = plain.step(np.array([1.0], np.float32))
            obs_b, reward_b, *_ = shaped.step(np.array([1.0], np.float32))
            np.testing.assert_array_equal(obs_a, obs_b)
            assert reward_b == pytest.approx(reward_a - 2.0 * abs(1.0 - info["accel"]), abs=1e-9)
            clipped += info["accel"] < 0.99
        assert clipped > 20
    finally:
        plain.close()
        shaped.close()


def test_a_negative_speed_average_window_or_failsafe_penalty_is_refused_in_one_line():
    with pytest.raises(ConfigError, match="observe_speed_average_s: must be >= 0 s"):
        RingEnv(observe_speed_average_s=-1.0)
    with pytest.raises(ConfigError, match="failsafe_penalty: must be >= 0"):
        RingEnv(failsafe_penalty=-0.5)


def test_without_step_info_the_env_drives_the_same_trajectory_and_returns_empty_infos():
    action = np.array([0.3], np.float32)
    with_info, without = RingEnv(**SHORT), RingEnv(**SHORT, step_info=False)
    try:
        for env in (with_info, without):
            env.reset(seed=3)
        for _ in range(50):
            obs_a, reward_a, *_, info = with_info.step(action)
            obs_b, reward_b, *_, empty = without.step(action)
            np.testing.assert_array_equal(obs_a, obs_b)
            assert reward_a == reward_b and empty == {} and "speeds" in info
    finally:
        with_info.close()
        without.close()


def test_training_envs_ask_for_no_info_and_the_cli_keeps_it_on(assert_refused_in_one_line, tmp_path):
    from experiments import tasks

    task = tasks.get("ring")
    env = task.make_env(task.schema(), **task.learner_env_overrides)
    assert env.task.cfg.step_info is False
    env.close()
    overrides = ["env=ring", "controller=idm", "env.step_info=false"]
    assert_refused_in_one_line("experiments.evaluate", overrides, "error: env.step_info", tmp_path / "run")


def test_the_speed_spread_is_the_avs_exponentially_weighted_speed_std_over_its_average_window():
    kwargs = {"observe_speed_average_s": 5.0, "warmup_s": 30.0, "horizon_s": 40.0, "action_repeat": 1}
    plain, spread = RingEnv(**kwargs), RingEnv(observe_speed_spread=True, **kwargs)
    try:
        assert spread.observation_space.shape == (plain.observation_space.shape[0] + 1,)
        (obs_p, _), (obs_s, info) = plain.reset(seed=2), spread.reset(seed=2)
        speeds, rate = [info["speed"]], 0.1 / 5.0
        assert obs_s[-1] == 0.0 and np.array_equal(obs_s[:-1], obs_p)
        for k in range(200):  # a square wave of accelerations swings the AV's speed
            accel = np.array([1.0 if (k // 25) % 2 == 0 else -1.0], np.float32)
            (obs_p, *_), (obs_s, *_, info) = plain.step(accel), spread.step(accel)
            speeds.append(info["speed"])
            n = len(speeds) - 1  # the weights of an exponential average started at the first speed
            weights = np.array([(1 - rate) ** n] + [rate * (1 - rate) ** (n - i) for i in range(1, n + 1)])
            mean = weights @ np.array(speeds)
            std = np.sqrt(weights @ (np.array(speeds) - mean) ** 2)
            assert obs_s[-1] * 15.0 == pytest.approx(std, abs=1e-4)
            assert np.array_equal(obs_s[:-1], obs_p)  # the spread only adds a feature
        assert obs_s[-1] * 15.0 > 0.3
    finally:
        plain.close()
        spread.close()


def test_a_speed_spread_without_an_average_window_is_refused():
    with pytest.raises(ConfigError, match="observe_speed_spread: needs env.observe_speed_average_s > 0 s"):
        RingEnv(observe_speed_spread=True)
