"""The seed's ring-road findings, reproduced on SUMO: waves form, controllers damp them."""

import numpy as np
import pytest

from controllers import FollowerStopper, IDMController, IDMParams, PerAgent, PISaturation, equilibrium_speed
from experiments.tasks.ring_protocol import protocol_overrides, ring_metrics, run_episode
from sumo_nets.ring import RingEnv, RingParallelEnv

PROTOCOL = protocol_overrides(override_s=300.0, control_s=300.0)


def evaluate(policy, seed=0, **env_kwargs):
    env = RingEnv(**(PROTOCOL | env_kwargs))
    try:
        trajectory = run_episode(env, policy, seed)
    finally:
        env.close()
    return ring_metrics(trajectory, window_s=100.0, idm=IDMParams(), vehicle_length=5.0)


@pytest.fixture(scope="module")
def idm_at_230():
    return evaluate(IDMController(), length=230.0)


def test_waves_form_under_idm_only(idm_at_230):
    assert idm_at_230["speed_std"] > 1.0
    assert idm_at_230["collisions"] == 0
    assert idm_at_230["controlled_s"] == pytest.approx(300.0)


@pytest.mark.parametrize("controller", [FollowerStopper, PISaturation])
def test_controllers_damp_the_waves_on_the_same_seed(idm_at_230, controller):
    damped = evaluate(controller(), length=230.0)
    assert damped["speed_std"] < idm_at_230["speed_std"]
    assert damped["collisions"] == 0


def test_follower_stopper_dissolves_the_wave_at_260m_and_drives_at_its_desired_speed():
    metrics = evaluate(FollowerStopper(), length=260.0)
    assert metrics["speed_std"] < 0.2
    assert metrics["saturated_velocity"] == pytest.approx(4.15, abs=0.05)


def test_uniform_flow_without_noise_holds_the_analytic_equilibrium():
    # SUMO's IDM against the analytic equilibrium: the seed's fail-safe, whose stop rule never binds here
    # (the default time-headway rule keeps the AV a step's travel further back than the humans' IDM spacing)
    metrics = evaluate(IDMController(), length=230.4, noise=0.0, failsafe="seed")
    v_eq = equilibrium_speed(230.4 / 22 - 5.0, IDMParams())
    assert v_eq == pytest.approx(3.47, abs=0.02)  # SPEC: 3.47 m/s measured in SUMO
    assert abs(metrics["mean_speed"] - v_eq) / v_eq < 0.02
    assert abs(metrics["saturated_velocity"] - v_eq) / v_eq < 0.02


def test_multi_agent_ring_runs_the_same_protocol():
    env = RingParallelEnv(num_avs=3, **PROTOCOL)
    try:
        trajectory = run_episode(env, PerAgent(FollowerStopper), seed=0)
    finally:
        env.close()
    metrics = ring_metrics(trajectory, 100.0, IDMParams(), 5.0)
    assert metrics["num_avs"] == 3 and metrics["collisions"] == 0
    speeds = np.asarray(trajectory.speeds)
    assert speeds.shape == (6001, 22)
