"""The line-following Gymnasium env (seed 002): spaces, reward and state semantics, laps, and the
PID, rule-based and greedy discrete policies following the tracks."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from controllers.errors import ConfigError
from controllers.line_following import PIDLineFollower, RuleBasedLineFollower
from robots.line_follower import (
    LOST_REWARD,
    LineFollowerConfig,
    LineFollowerEnv,
    correcting_action,
    line_offset,
    offset_to_state,
    run_episode,
    validate,
)


class Greedy:
    """The discrete action that best cancels the seen offset."""

    def __init__(self, num_actions: int) -> None:
        self.num_actions = num_actions

    def reset(self) -> None:
        pass

    def act(self, obs: Any, info: dict[str, Any]) -> int:
        return correcting_action(info["offset"], self.num_actions)


def test_check_env_passes() -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*alternative render modes.*")
        check_env(LineFollowerEnv())
        check_env(LineFollowerEnv(render_mode="rgb_array"))
    env = LineFollowerEnv(LineFollowerConfig(num_states=5, num_actions=3), render_mode="rgb_array")
    assert env.observation_space.n == 6 and env.action_space.n == 3
    env.reset(seed=0)
    frame = env.render()
    assert frame is not None and frame.shape == (*env.last_image.shape, 3) and frame.dtype == np.uint8


def test_on_the_line_reward_and_state_follow_the_perception() -> None:
    env = LineFollowerEnv()
    obs, info = env.reset(seed=1)
    policy = Greedy(env.config.num_actions)
    for _ in range(60):
        assert info["offset"] == line_offset(env.last_image, env.config.perception)
        assert obs == info["state"] == offset_to_state(info["offset"], env.config.num_states)
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
        assert not (terminated or truncated) and not info["line_lost"] and np.isfinite(info["offset"])
        assert -1.0 <= reward <= 1.0
        assert reward == pytest.approx(1.0 - 2.0 * abs(info["offset"]))
    assert 0.0 < info["progress"] < 0.3 and info["time"] == pytest.approx(60 / 30.0)
    assert info["distance_to_line"] < 0.1


def test_losing_the_line_gives_minus_ten_and_ends_the_episode() -> None:
    env = LineFollowerEnv(LineFollowerConfig(action="wheels"))
    env.reset(seed=0)
    for _ in range(60):
        obs, reward, terminated, truncated, info = env.step((-6.0, 6.0))  # spin on the spot
        if info["line_lost"]:
            break
    else:
        pytest.fail("the line never left the camera's view")
    assert reward == LOST_REWARD == -10.0 and terminated and not truncated
    assert obs == env.config.num_states and info["offset"] == 0.0 and info["line_lost"] and not info["lap_complete"]


def test_time_cap_truncates() -> None:
    env = LineFollowerEnv(LineFollowerConfig(max_lap_s=1.0))
    env.reset(seed=0)
    for step in range(1, 31):
        _, _, terminated, truncated, _ = env.step(env.config.num_actions // 2)
        assert not terminated and truncated == (step == 30)
    assert LineFollowerEnv().max_episode_s == pytest.approx(3 * LineFollowerEnv().nominal_lap_s)


WHEELS = LineFollowerConfig(action="wheels")


def test_pid_laps_the_circle() -> None:
    env = LineFollowerEnv(WHEELS)
    m = run_episode(env, PIDLineFollower(), seed=0)
    assert m["lap_complete"] and not m["line_lost"] and not m["truncated"]
    assert m["mean_abs_offset"] < 0.2 and m["max_distance_to_line"] < 0.15
    assert 25.0 < m["lap_time"] < 40.0 and m["lap_time"] == pytest.approx(m["steps"] / 30.0)


def test_rule_based_laps_the_circle() -> None:
    m = run_episode(LineFollowerEnv(WHEELS), RuleBasedLineFollower(), seed=3)
    assert m["lap_complete"] and not m["line_lost"] and 25.0 < m["lap_time"] < 40.0
    assert m["mean_abs_offset"] < 0.3


@pytest.mark.parametrize("track", ["circle", "oval", "eight"])
def test_the_discrete_actions_follow_every_track(track: str) -> None:
    env = LineFollowerEnv(LineFollowerConfig(track=track))
    m = run_episode(env, Greedy(env.config.num_actions), seed=4)
    assert m["lap_complete"] and not m["line_lost"]
    assert m["mean_abs_offset"] < 0.4 and m["max_distance_to_line"] < 0.2
    assert m["lap_time"] == pytest.approx(env.nominal_lap_s, rel=0.2)


def test_same_seed_same_trajectory() -> None:
    def trajectory(seed: int) -> list[tuple[float, float, float]]:
        env = LineFollowerEnv(LineFollowerConfig(camera_noise=20.0, action="wheels"))
        obs, info = env.reset(seed=seed)
        policy = PIDLineFollower()
        poses = [info["pose"]]
        for _ in range(40):
            obs, _, _, _, info = env.step(policy.act(obs, info))
            poses.append(info["pose"])
        return poses

    assert trajectory(7) == trajectory(7)
    start_a, start_b = trajectory(7)[0], trajectory(8)[0]
    assert start_a != start_b
    x, y, heading = LineFollowerEnv().track.start_pose
    assert math.hypot(start_a[0] - x, start_a[1] - y) <= 0.03 * math.sqrt(2)
    assert abs(math.remainder(start_a[2] - heading, math.tau)) <= 0.1


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("num_states", 4),
        ("num_states", 1),
        ("num_actions", 6),
        ("num_actions", 2),
        ("track", "square"),
        ("robot", "roomba"),
        ("base_speed", 0.0),
        ("turn_speed", -1.0),
        ("control_hz", 0.0),
        ("start_noise_pos", -0.01),
        ("start_noise_heading", -0.1),
        ("camera_noise", -1.0),
        ("max_lap_s", 0.0),
    ],
)
def test_bad_config_names_its_key(field: str, value: object) -> None:
    with pytest.raises(ConfigError) as err:
        LineFollowerConfig(**{field: value})
    assert err.value.key == field
    assert "\n" not in str(err.value)


def test_validate_returns_the_config_and_bad_commands_are_refused() -> None:
    cfg = LineFollowerConfig(track="eight", num_states=9, num_actions=3)
    assert validate(cfg) is cfg
    env = LineFollowerEnv(cfg)
    env.reset(seed=0)
    for bad in (3, -1, 1.0, True):
        with pytest.raises(ValueError, match=r"^action: must be an integer in \[0, 2\]"):
            env.step(bad)
    wheels = LineFollowerEnv(WHEELS)
    wheels.reset(seed=0)
    assert wheels.action_space.shape == (2,)
    for bad in ((float("nan"), 0.0), (1.0, 2.0, 3.0), "fast"):
        with pytest.raises(ValueError, match="^action: must be two finite wheel speeds"):
            wheels.step(bad)


def test_an_unknown_action_variant_is_refused() -> None:
    with pytest.raises(ValueError, match="^action: must be one of index, wheels"):
        LineFollowerConfig(action="throttle")
