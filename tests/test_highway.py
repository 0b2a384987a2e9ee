"""The two-lane highway (seed 004, chapter 3) on SUMO and on highway-env: API, physics, MDP and bad input."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

from controllers import HighwayRules
from controllers import highway_rules as rules
from controllers.errors import ConfigError
from sumo_nets.highway import ACTIONS, FEATURES, PROFILES, HighwayConfig, HighwayEnv, HighwayParallelEnv
from sumo_nets.highway.traffic import draw_drivers

BACKENDS = ["sumo", "highway_env"]
ACCELERATE, DECELERATE, SHIFT_LANE, DO_NOTHING = range(4)


def run(env, actions, seed=0):
    """Step a Gymnasium highway env through ``actions`` (stopping at the episode's end); every step's outputs."""
    obs, info = env.reset(seed=seed)
    steps = [(obs, 0.0, False, False, info)]
    for action in actions:
        steps.append(env.step(action))
        if steps[-1][2] or steps[-1][3]:
            break
    return steps


@pytest.mark.parametrize("backend", BACKENDS)
def test_gymnasium_api(backend):
    env = HighwayEnv(backend=backend)
    try:
        check_env(env, skip_render_check=True)
        obs, _ = env.reset(seed=0)
        assert obs.shape == (len(FEATURES),) and env.action_space.n == len(ACTIONS)
    finally:
        env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_pettingzoo_api(backend):
    env = HighwayParallelEnv(backend=backend, num_agents=3, horizon_steps=60)
    try:
        parallel_api_test(env, num_cycles=100)
        obs, infos = env.reset(seed=1)
        assert list(obs) == ["agent_0", "agent_1", "agent_2"]
        assert env.state().shape == (3 * len(FEATURES),)
        _, rewards, _, _, infos = env.step(dict.fromkeys(env.agents, ACCELERATE))
        assert len(set(rewards.values())) >= 1
        team = np.mean(list(rewards.values()))
        assert all(info["team_reward"] == pytest.approx(team) for info in infos.values())
    finally:
        env.close()


def test_same_seed_same_trajectory_and_other_seed_another():
    env = HighwayEnv(traffic="medium")
    try:
        policy = [ACCELERATE] * 30 + [SHIFT_LANE] + [DO_NOTHING] * 60
        first = [s[4]["vehicle_x"] for s in run(env, policy, seed=5)]
        again = [s[4]["vehicle_x"] for s in run(env, policy, seed=5)]
        other = [s[4]["vehicle_x"] for s in run(env, policy, seed=6)]
    finally:
        env.close()
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    assert not all(a.shape == b.shape and np.allclose(a, b) for a, b in zip(first, other))


@pytest.mark.parametrize("backend", BACKENDS)
def test_environment_vehicles_never_change_lane(backend):
    # The agent weaves through dense traffic, with inflow; no environment vehicle ever leaves its lane.
    env = HighwayEnv(backend=backend, traffic="dense", inflow=1200.0)
    policy = HighwayRules(max_speed=22.0)
    try:
        obs, info = env.reset(seed=3)
        lanes = {}
        agent_changes, done = 0, False
        while not done:
            lane_before = info["lane"]
            obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
            agent_changes += info["lane"] != lane_before
            for vid, lane, agent in zip(info["vehicle_index"], info["vehicle_lane"], info["vehicle_is_agent"]):
                if not agent:
                    assert lanes.setdefault(vid, lane) == lane, f"{vid} changed lane"
            done = terminated or truncated
    finally:
        env.close()
    assert agent_changes >= 1 and len(lanes) > 6  # the agent did change lanes; the inflow added vehicles
    assert info["env_lane_changes"] == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_collision_is_detected_counted_and_ends_the_episode(backend):
    # Full throttle into the vehicle ahead in the same lane.
    env = HighwayEnv(backend=backend, traffic="light")
    try:
        steps = run(env, [ACCELERATE] * 600)
    finally:
        env.close()
    obs, reward, terminated, truncated, info = steps[-1]
    assert terminated and not truncated and len(steps) < 200
    assert info["collision"] and info["collisions"] == 1
    assert obs[FEATURES.index("collision")] == 1.0
    assert reward == pytest.approx(0.2 * round(info["speed"]) - 400.0)
    assert not any(s[4]["collision"] for s in steps[:-1])


@pytest.mark.parametrize("backend", BACKENDS)
def test_lane_change_completes_within_two_seconds(backend):
    env = HighwayEnv(backend=backend, num_vehicles=0, normalise_obs=False)
    try:
        steps = run(env, [SHIFT_LANE] + [DO_NOTHING] * 40)
        there_and_back = run(env, [SHIFT_LANE] + [DO_NOTHING] * 25 + [SHIFT_LANE] + [DO_NOTHING] * 25)
    finally:
        env.close()
    lanes = [s[4]["lane"] for s in steps]
    assert lanes[0] == 1
    arrived = lanes.index(2)
    assert arrived * 0.1 <= 2.0 and set(lanes[arrived:]) == {2}  # within 2 s, and it stays
    assert all(s[0][0] == s[4]["lane"] for s in steps)  # the observation's lane feature agrees
    assert there_and_back[-1][4]["lane"] == 1


@pytest.mark.parametrize("traffic", list(PROFILES))
def test_traffic_profiles_draw_the_configured_spread(traffic):
    profile = PROFILES[traffic]
    drivers = draw_drivers(profile, 20_000, np.random.default_rng(0))
    v0, s0 = np.array([d.v0 for d in drivers]), np.array([d.s0 for d in drivers])
    assert v0.mean() == pytest.approx(profile.v0, abs=0.1) and s0.mean() == pytest.approx(profile.s0, abs=0.01)
    # Clipping at 3 sigma keeps 98.7% of the spread.
    assert v0.std() == pytest.approx(0.987 * profile.sigma_v0, rel=0.03, abs=1e-9)
    assert s0.std() == pytest.approx(0.987 * profile.sigma_s0, rel=0.03, abs=1e-9)


def test_sumo_vehicles_drive_with_their_drawn_v0_and_s0():
    import libsumo

    env = HighwayEnv(traffic="dense")
    try:
        env.reset(seed=2)
        drivers = env.task.backend.drivers
        assert len(drivers) == 6 and len({d.v0 for d in drivers.values()}) == 6
        for vid, driver in drivers.items():
            assert libsumo.vehicle.getMaxSpeed(vid) == pytest.approx(driver.v0)
            assert libsumo.vehicle.getMinGap(vid) == pytest.approx(driver.s0)
    finally:
        env.close()


def test_sumo_reads_use_libsumo_compiled_getters_and_fall_back_to_its_public_ones(monkeypatch):
    import libsumo

    from sumo_nets.highway import sumo_backend

    for name in ("getLaneIndex", "getLanePosition", "getSpeed"):
        assert sumo_backend._getter(name) is getattr(libsumo._libsumo, f"vehicle_{name}")
        monkeypatch.delattr(libsumo._libsumo, f"vehicle_{name}")
        assert sumo_backend._getter(name) == getattr(libsumo.vehicle, name)


def test_both_backends_observe_the_same_features():
    policy = [ACCELERATE] * 15 + [SHIFT_LANE] + [DO_NOTHING] * 25 + [DECELERATE] * 10 + [DO_NOTHING] * 20
    observed = {}
    for backend in BACKENDS:
        env = HighwayEnv(backend=backend, normalise_obs=False)
        try:
            observed[backend] = np.array([s[0] for s in run(env, policy, seed=3)])
        finally:
            env.close()
    sumo, hwe = observed["sumo"], observed["highway_env"]
    assert sumo.shape == hwe.shape == (len(policy) + 1, len(FEATURES))
    assert np.allclose(sumo[0], hwe[0], atol=1e-3)  # the same traffic at reset
    gaps = [FEATURES.index(k) for k in ("GF", "GB", "OGF", "OGB")]
    speeds = [FEATURES.index(k) for k in ("velocity", "OFV", "OBV")]
    lanes_differ = sumo[:, 0] != hwe[:, 0]
    assert lanes_differ.sum() <= 10  # lane changes take different times on the two simulators
    same_lane = ~lanes_differ
    assert np.abs(sumo[same_lane][:, gaps] - hwe[same_lane][:, gaps]).max() < 2.0  # m
    assert np.abs(sumo[same_lane][:, speeds] - hwe[same_lane][:, speeds]).max() <= 1.0  # m/s (velocity is rounded)


def nearest_by_sorting(xs, speeds, lanes, k, lane, length, reach):
    """The neighbour search as its definition: sort lane ``lane``'s other rows by distance (a stable sort,
    so on a tie the first row counts)."""
    x, v = xs[k], speeds[k]
    rows = [j for j in range(len(xs)) if lanes[j] == lane and j != k]
    ahead = sorted((j for j in rows if xs[j] - x >= 0), key=lambda j: xs[j] - x)
    behind = sorted((j for j in rows if xs[j] - x < 0), key=lambda j: x - xs[j])
    gap_front, v_front, gap_back, v_back = reach, v, reach, v
    if ahead and xs[ahead[0]] - length - x < reach:
        gap_front, v_front = xs[ahead[0]] - length - x, speeds[ahead[0]]
    if behind and x - length - xs[behind[0]] < reach:
        gap_back, v_back = x - length - xs[behind[0]], speeds[behind[0]]
    return max(gap_front, 0.0), v_front, max(gap_back, 0.0), v_back


def test_neighbour_search_finds_the_nearest_vehicle_in_each_lane_ties_included():
    from sumo_nets.highway.features import neighbours

    rng = np.random.default_rng(0)
    for trial in range(300):
        n = int(rng.integers(1, 40))
        grid = trial % 2 == 0  # positions on a 2.5 m grid: ties, and vehicles overlapping the agent
        xs = (rng.choice(np.arange(0, 150, 2.5), n) if grid else rng.random(n) * 400).tolist()
        speeds, lanes = (rng.random(n) * 22).tolist(), rng.integers(0, 2, n).tolist()
        for k in range(min(n, 3)):
            own, other = neighbours(xs, speeds, lanes, k, 5.0, 100.0)
            assert own == pytest.approx(nearest_by_sorting(xs, speeds, lanes, k, lanes[k], 5.0, 100.0))
            assert other == pytest.approx(nearest_by_sorting(xs, speeds, lanes, k, 1 - lanes[k], 5.0, 100.0))


def test_normalised_observation_is_the_raw_features_scaled():
    observed = {}
    for normalise in (True, False):
        env = HighwayEnv(normalise_obs=normalise)
        try:
            observed[normalise] = run(env, [ACCELERATE] * 10, seed=4)[-1][0]
        finally:
            env.close()
    obs, raw = observed[True], observed[False]
    scale = np.array([2, 22, 100, 100, 1, 100, 100, 22, 22])
    assert np.allclose(obs, raw / scale, atol=1e-6)


def test_reward_is_theta_dot_features():
    theta = [0.0, 0.0, 0.01, 0.0, -100.0, 0.0, 0.0, 0.0, 0.0]
    env = HighwayEnv(theta=theta, normalise_obs=False)
    try:
        steps = run(env, [DO_NOTHING] * 5)
    finally:
        env.close()
    for obs, reward, *_ in steps[1:]:
        assert reward == pytest.approx(float(np.dot(theta, obs)), abs=1e-4)


def test_passing_is_counted():
    # One vehicle ahead in the agent's lane: move to the other lane and drive past it.
    env = HighwayEnv(num_vehicles=1, traffic="light", lead_gap=10.0, jitter=0.0)
    try:
        steps = run(env, [SHIFT_LANE] + [ACCELERATE] * 600)
    finally:
        env.close()
    infos = [s[4] for s in steps]
    assert infos[0]["to_pass"] == 1 and infos[0]["passed"] == 0
    assert infos[-1]["passed"] == 1 and not infos[-1]["collision"]


@pytest.mark.parametrize("backend", BACKENDS)
def test_rule_based_driver_passes_traffic_without_collisions(backend):
    env = HighwayEnv(backend=backend, traffic="light")
    try:
        results = []
        for seed in range(3):
            policy = HighwayRules(max_speed=22.0)
            obs, info = env.reset(seed=seed)
            done = False
            while not done:
                obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
                done = terminated or truncated
            results.append(info)
    finally:
        env.close()
    assert not any(r["collision"] for r in results)
    assert sum(r["passed"] for r in results) >= 6 and max(r["passed"] for r in results) == 6


def test_controller_action_indices_match_the_task():
    assert [rules.ACCELERATE, rules.DECELERATE, rules.SHIFT_LANE, rules.DO_NOTHING] == [
        ACTIONS.index(a) for a in ("accelerate", "decelerate", "shift_lane", "do_nothing")
    ]


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        ({"traffic": "heavy"}, "traffic"),
        ({"lanes": 0}, "lanes"),
        ({"lanes": 3}, "lanes"),
        ({"theta": [0.0, 0.2, -400.0]}, "theta"),
        ({"backend": "carla"}, "backend"),
        ({"length": 500.0}, "length"),
        ({"spacing": 5.0}, "spacing"),
        ({"num_agents": 0}, "num_agents"),
        ({"start_speed": 30.0}, "start_speed"),
    ],
)
def test_bad_config_names_the_key(overrides, key):
    with pytest.raises(ConfigError) as error:
        HighwayEnv(HighwayConfig(**overrides))
    assert error.value.key == key


def test_action_out_of_range_is_refused():
    env = HighwayEnv()
    try:
        env.reset(seed=0)
        for bad in (4, -1, 1.5, [0, 1]):
            with pytest.raises(ValueError, match=r"action: must be an integer in \[0, 3\]"):
                env.step(bad)
    finally:
        env.close()


def test_without_step_info_the_highway_drives_the_same_and_returns_empty_infos(assert_refused_in_one_line, tmp_path):
    from experiments import tasks

    policy = [ACCELERATE] * 20 + [SHIFT_LANE] + [DO_NOTHING] * 20
    with_info, without = HighwayEnv(traffic="medium"), HighwayEnv(traffic="medium", step_info=False)
    try:
        full, empty = run(with_info, policy, seed=5), run(without, policy, seed=5)
    finally:
        with_info.close()
        without.close()
    assert all(np.array_equal(a[0], b[0]) and a[1] == b[1] for a, b in zip(full, empty))
    assert all(b[4] == {} for b in empty) and "vehicle_x" in full[-1][4]
    task = tasks.get("highway")
    assert task.learner_env_overrides == {"step_info": False}
    overrides = ["env=highway", "controller=highway_rules", "env.step_info=false"]
    assert_refused_in_one_line("experiments.evaluate", overrides, "error: env.step_info", tmp_path / "run")
