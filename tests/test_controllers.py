import numpy as np
import pytest

from controllers import (
    ConstantSpeed,
    FollowerStopper,
    FollowerStopperParams,
    IDMController,
    IDMParams,
    PerAgent,
    PISaturation,
    RandomAccel,
    equilibrium_speed,
    idm_accel,
)
from controllers.follower_stopper import follower_stopper_speed
from sumo_nets.ring.failsafe import STANDSTILL_MARGIN, apply_failsafe, safe_speed


def info(speed, leader_speed, gap):
    return {"speed": speed, "leader_speed": leader_speed, "gap": gap}


def test_equilibrium_speed_is_a_fixed_point_of_idm():
    p = IDMParams()
    gap = 230.4 / 22 - 5
    v = equilibrium_speed(gap, p)
    assert 3.4 < v < 3.5  # SPEC: 3.47 m/s measured in SUMO at 230.4 m
    assert abs(idm_accel(v, v, gap, p)) < 1e-9
    assert equilibrium_speed(p.s0, p) == 0.0


def test_idm_controller_brakes_when_closing_and_is_clipped():
    c = IDMController(max_accel=1.0)
    assert c.act(None, info(10.0, 0.0, 5.0))[0] == -1.0
    assert 0 < c.act(None, info(0.0, 5.0, 50.0))[0] <= 1.0


def test_follower_stopper_command_is_piecewise_in_the_gap():
    p = FollowerStopperParams()
    assert follower_stopper_speed(3.0, 3.0, 4.0, p) == 0.0  # below dx1
    assert follower_stopper_speed(3.0, 3.0, 50.0, p) == p.desired_speed  # beyond dx3
    mid = follower_stopper_speed(3.0, 3.0, 5.0, p)
    assert 0 < mid < 3.0  # between dx1 and dx2: a fraction of min(v_lead, U)
    # closing fast widens the thresholds, so the same gap commands less speed
    assert follower_stopper_speed(6.0, 3.0, 5.8, p) < follower_stopper_speed(3.0, 3.0, 5.8, p)
    gaps = np.linspace(0, 20, 200)
    speeds = [follower_stopper_speed(3.0, 3.0, g, p) for g in gaps]
    assert np.all(np.diff(speeds) >= -1e-12)


def test_follower_stopper_tracks_command_within_bounds():
    c = FollowerStopper(step_length=0.1, max_accel=1.0)
    assert c.act(None, info(4.15, 4.15, 50.0))[0] == pytest.approx(0.0)
    assert c.act(None, info(0.0, 4.0, 50.0))[0] == 1.0


def test_pi_follows_leader_at_small_gap_and_own_mean_at_large_gap():
    c = PISaturation(step_length=0.1, max_accel=10.0)
    a = c.act(None, info(3.0, 2.0, 0.5))  # alpha = 0: command = leader speed
    assert a[0] == pytest.approx((2.0 - 3.0) / 0.1)
    c.reset()
    for _ in range(100):
        a = c.act(None, info(3.0, 5.0, 20.0))  # alpha = 1: blends towards own mean speed + catch-up
    catch_up = (20.0 - 7.0) / 23.0
    assert c._v_cmd == pytest.approx(3.0 + catch_up, rel=1e-3)


def test_per_agent_keeps_one_policy_per_agent():
    policy = PerAgent(lambda: PISaturation(max_accel=1.0))
    obs = {"av_0": None, "av_1": None}
    out = policy.act(obs, {"av_0": info(3.0, 3.0, 20.0), "av_1": info(1.0, 1.0, 20.0)})
    assert set(out) == {"av_0", "av_1"}
    assert policy._policies["av_0"] is not policy._policies["av_1"]


def test_random_accel_spreads_over_the_action_range_and_replays_after_reset():
    policy = RandomAccel(max_accel=0.5, seed=3)
    first = np.concatenate([policy.act(None, {}) for _ in range(2000)])
    assert first.min() >= -0.5 and first.max() <= 0.5
    assert first.min() < -0.45 and first.max() > 0.45 and abs(first.mean()) < 0.03
    policy.reset()
    assert np.array_equal(np.concatenate([policy.act(None, {}) for _ in range(2000)]), first)
    assert not np.array_equal(RandomAccel(0.5, seed=4).act(None, {}), first[:1])


def test_failsafe_never_lets_av_hit_a_leader_braking_at_full_decel():
    dt, decel = 0.1, 4.5
    rng = np.random.default_rng(0)
    for _ in range(200):
        gap, v_l, v = rng.uniform(0.5, 20), rng.uniform(0, 15), rng.uniform(0, 15)
        v = min(v, safe_speed(gap, v_l, dt, decel))
        for _ in range(400):  # leader brakes as hard as assumed; AV asks for full throttle
            a = apply_failsafe(5.0, v, gap, v_l, dt, decel, 30.0)
            v_l = max(0.0, v_l - decel * dt)
            v = v + a * dt
            gap += (v_l - v) * dt
            assert gap > 0.0
        assert v == pytest.approx(0.0, abs=1e-6) and gap >= STANDSTILL_MARGIN - 0.5


def test_time_headway_failsafe_keeps_s0_plus_t_v_behind_a_leader_braking_up_to_decel():
    dt, decel, s0, headway = 0.1, 4.5, 2.0, 1.0
    rng = np.random.default_rng(1)
    for _ in range(100):
        v_l, v = rng.uniform(0, 12), rng.uniform(0, 12)
        gap = s0 + headway * v + v**2 / (2 * decel) + rng.uniform(0, 20)  # starts where it can keep the rule
        for _ in range(300):  # the leader brakes, holds or speeds up at random; the AV asks for full throttle
            a = apply_failsafe(1.0, v, gap, v_l, dt, decel, 30.0, (s0, headway))
            v_l = max(0.0, v_l + rng.uniform(-decel, 1.0) * dt)
            v = v + a * dt
            gap += (v_l - v) * dt
            assert gap >= s0 + headway * v - 1e-6


def test_constant_speed_commands_the_same_speed_whatever_it_sees():
    c = ConstantSpeed(4.5)
    for seen in (info(0.0, 5.0, 50.0), info(8.0, 0.0, 3.0)):
        np.testing.assert_array_equal(c.act(None, seen), np.array([4.5], np.float32))
