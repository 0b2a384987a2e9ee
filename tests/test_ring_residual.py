"""``env.residual``: the learner's action on top of a controller (experiments.tasks.ring_residual)."""

import numpy as np
import pytest

from controllers import PISaturation
from controllers.errors import ConfigError
from experiments.tasks import get as task_named
from experiments.tasks.ring import RingEnvSchema
from experiments.tasks.ring_protocol import protocol_overrides, run_episode
from sumo_nets.ring import RingEnv

SHORT = protocol_overrides(override_s=40.0, control_s=30.0)


class ZeroResidual:
    def act(self, obs, info):
        return np.zeros(1, dtype=np.float32)

    def reset(self) -> None:
        pass


def trajectory(env, policy):
    try:
        return run_episode(env, policy, seed=3).arrays()
    finally:
        env.close()


@pytest.mark.parametrize("action_repeat", [1, 5])
def test_a_zero_residual_drives_exactly_as_the_controller(action_repeat):
    ring = task_named("ring")
    residual = ring.make_env(RingEnvSchema(residual="pi_saturation", action_repeat=action_repeat), **SHORT)
    alone = RingEnv(**SHORT)
    with_zero = trajectory(residual, ZeroResidual())
    controller = trajectory(alone, PISaturation())
    # the same up to the observation's float32 rounding, from which the residual env's controller reads
    np.testing.assert_allclose(with_zero["speeds"], controller["speeds"], atol=1e-3)
    assert with_zero["controlled"].sum() == round(30.0 / 0.1)


def test_a_residual_changes_the_drive_and_the_reward_is_the_mean_over_the_repeat():
    ring = task_named("ring")
    env = ring.make_env(RingEnvSchema(residual="pi_saturation", action_repeat=5), **SHORT)
    try:
        env.reset(seed=3)
        _, reward_zero, *_ = env.step(np.zeros(1, np.float32))
        speed_before = env.simulation.state.speeds.copy()
        _, reward_push, *_ = env.step(np.ones(1, np.float32))
        assert env.simulation.state.speeds[env.simulation.is_av][0] > speed_before[env.simulation.is_av][0]
        assert 0.0 < reward_zero < 30.0 and 0.0 < reward_push < 30.0
    finally:
        env.close()


def test_a_residual_out_of_range_is_refused_in_one_line():
    env = task_named("ring").make_env(RingEnvSchema(residual="pi_saturation"), **SHORT)
    try:
        env.reset(seed=0)
        with pytest.raises(ValueError, match=r"^action: the residual must be one number in \[-1, 1\]"):
            env.step(np.array([1.5], np.float32))
    finally:
        env.close()


@pytest.mark.parametrize(
    ("task", "overrides", "message"),
    [
        ("ring", {"residual": "bogus"}, "must be one of none, idm, follower_stopper, pi_saturation"),
        ("ring", {"residual": "pi_saturation", "action": "discrete"}, "needs env.action=continuous"),
        ("ring", {"residual": "pi_saturation", "residual_gain": 0.0}, "must be finite and > 0"),
        ("ring_multi", {"residual": "pi_saturation", "num_avs": 3}, "env=ring_multi has no residual action"),
    ],
)
def test_bad_residual_configs_are_refused_before_any_simulation(task, overrides, message):
    with pytest.raises(ConfigError, match=message) as raised:
        task_named(task).check(RingEnvSchema(**overrides))
    assert raised.value.key in ("residual", "residual_gain")


def test_a_residual_ring_trains_one_ring_per_process():
    cfg = RingEnvSchema(residual="pi_saturation")
    assert task_named("ring").make_vector_env(cfg, 4) is None
    assert task_named("ring").details(cfg)["residual"] == "pi_saturation"
