"""Seed 003: e-puck arena, the Q-learnt avoidance sub-task, Q-table files and the consensus protocol."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

from controllers.errors import ConfigError
from robots.consensus import (
    NUM_ACTIONS,
    NUM_STATES,
    SEED_PROTOCOL,
    ArenaConfig,
    ConsensusConfig,
    ConsensusEnv,
    ConsensusProtocol,
    ObstacleAvoidanceEnv,
    build_arena,
    level_index,
    load_q_table,
    run_protocol_episode,
    save_q_table,
    state_index,
    transfer,
)
from robots.sensors import discretise_proximity

EMPTY_TWO = ArenaConfig(num_obstacles=0, starts=[[3.0, 3.0, 0.5], [5.5, 4.5, 2.0]], destination=[7.0, 8.0])


def q_learn(env: ObstacleAvoidanceEnv, episodes: int, seed: int = 1) -> np.ndarray:
    """The seed's tabular Q-learning (eq. 3.1) with ε decaying from 1 to 0.1 over 70% of the episodes."""
    q = np.zeros((NUM_STATES, NUM_ACTIONS))
    rng = np.random.default_rng(seed)
    alpha, gamma = 0.3, 0.5
    for episode in range(episodes):
        epsilon = max(0.1, 1.0 - episode / (0.7 * episodes))
        obs, _ = env.reset(seed=10_000 * seed + episode)
        s, done = state_index(obs), False
        while not done:
            a = int(rng.integers(NUM_ACTIONS)) if rng.random() < epsilon else int(np.argmax(q[s]))
            obs, r, terminated, truncated, _ = env.step(a)
            s2 = state_index(obs)
            target = r if terminated else r + gamma * q[s2].max()
            q[s, a] += alpha * (target - q[s, a])
            s, done = s2, terminated or truncated
    return q


def actions_to_clear(env: ObstacleAvoidanceEnv, policy, episodes: int, first_seed: int) -> np.ndarray:
    """Actions each episode needed to clear the threshold (a large number when it never did)."""
    out = []
    for k in range(episodes):
        obs, _ = env.reset(seed=first_seed + k)
        done, n, terminated = False, 0, False
        while not done:
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            n, done = n + 1, terminated or truncated
        out.append(n if terminated else 10**6)
    return np.array(out)


@pytest.fixture(scope="module")
def learnt_q() -> np.ndarray:
    return q_learn(ObstacleAvoidanceEnv(), episodes=500)


# -- API conformance ------------------------------------------------------------------------


def test_avoidance_env_passes_gymnasium_check() -> None:
    check_env(ObstacleAvoidanceEnv(), skip_render_check=True)


def test_consensus_env_passes_pettingzoo_parallel_api_test() -> None:
    parallel_api_test(ConsensusEnv(), num_cycles=50)


# -- sensing ----------------------------------------------------------------------------------


def test_front_readings_rise_as_an_obstacle_nears() -> None:
    cfg = ArenaConfig(obstacles=[[5.0, 5.0, 1.0, 1.0]], robots=1, starts=[[4.3, 5.0, 0.0]], destination=[1.0, 1.0])
    arena = build_arena(cfg)
    robot = arena.robots[0]
    robot.set_wheel_speeds(3.0, 3.0)
    front = []
    for _ in range(400):
        arena.world.step()
        r = arena.readings(0)
        front.append(max(r[0], r[7]))
        if front[-1] > 100:
            break
    front = np.array(front)
    assert np.all(np.diff(front) >= -1e-9)
    assert front.max() >= 75
    assert front[0] == 0.0  # 0.165 m from the box at first: out of the 0.1 m range


def test_discretisation_matches_the_spec_table() -> None:
    raw = [0, 10, 25, 26, 40, 50, 51, 60, 75, 76, 90, 100, 101.5]
    assert discretise_proximity(raw).tolist() == [25, 25, 25, 50, 50, 50, 75, 75, 75, 100, 100, 100, 100]
    assert level_index(raw).tolist() == [0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 3]
    assert state_index([0] * 8) == 0
    assert state_index([3] * 8) == NUM_STATES - 1 == 4**8 - 1
    assert state_index([1, 0, 0, 0, 0, 0, 0, 0]) == 4**7


def test_gps_and_compass_read_the_body() -> None:
    arena = build_arena(EMPTY_TWO)
    assert np.allclose(arena.gps(0), [3.0, 3.0])
    assert math.isclose(arena.compass(1), 2.0)
    assert np.allclose(arena.destination, [7.0, 8.0])


# -- the avoidance sub-task ---------------------------------------------------------------------


def test_avoidance_episode_starts_blocked_and_reports_physics() -> None:
    env = ObstacleAvoidanceEnv()
    obs, info = env.reset(seed=3)
    assert info["blocked"] and np.max(obs) >= 2
    assert set(info) >= {"readings", "levels", "pose", "collisions", "touching"}
    obs, reward, terminated, truncated, info = env.step(2)
    assert reward == (1.0 if terminated else -1.0)
    assert terminated == (not info["blocked"])
    with pytest.raises(ValueError, match="action"):
        env.step(6)


def test_q_learning_clears_the_threshold_faster_than_random(learnt_q: np.ndarray) -> None:
    env = ObstacleAvoidanceEnv()
    greedy = actions_to_clear(env, lambda o: int(np.argmax(learnt_q[state_index(o)])), 100, 50_000)
    rng = np.random.default_rng(7)
    random = actions_to_clear(env, lambda o: int(rng.integers(NUM_ACTIONS)), 100, 50_000)
    greedy_rate, random_rate = float(np.mean(greedy <= 2)), float(np.mean(random <= 2))
    print(f"cleared within 2 actions: greedy {greedy_rate:.2f}, random {random_rate:.2f}")
    assert greedy_rate >= 0.8
    assert greedy_rate > random_rate + 0.2


# -- Q-table files ----------------------------------------------------------------------------


def test_q_table_survives_save_load_and_transfer(tmp_path, learnt_q: np.ndarray) -> None:
    path = save_q_table(tmp_path / "epuck_q", learnt_q)
    assert path.suffix == ".npz"
    loaded = load_q_table(path)
    assert np.array_equal(loaded, learnt_q)
    copies = transfer(loaded, 2)
    assert len(copies) == 2 and copies[0] is not copies[1]
    states = np.random.default_rng(0).integers(0, NUM_STATES, 200)
    for q in copies:
        assert np.array_equal(q[states].argmax(axis=1), learnt_q[states].argmax(axis=1))
    copies[0][0, 0] += 1.0  # fine-tuning one robot's copy leaves the other alone
    assert copies[1][0, 0] == learnt_q[0, 0]


def test_q_table_shape_mismatch_is_refused(tmp_path) -> None:
    with pytest.raises(ValueError, match="q_table"):
        save_q_table(tmp_path / "bad.npz", np.zeros((10, 6)))
    np.savez(tmp_path / "small.npz", q=np.zeros((16, 6)))
    with pytest.raises(ValueError, match="q_table"):
        load_q_table(tmp_path / "small.npz")
    with pytest.raises(ConfigError, match="q_table"):
        ConsensusProtocol(np.zeros((4**8, 4)))


# -- consensus --------------------------------------------------------------------------------


def test_protocol_meets_then_reaches_the_destination_in_an_empty_arena() -> None:
    env = ConsensusEnv(ConsensusConfig(arena=EMPTY_TWO, action="wheels"))
    protocol = ConsensusProtocol(np.zeros((NUM_STATES, NUM_ACTIONS)))
    _, infos = env.reset(seed=0)
    assert math.isclose(infos["robot_0"]["distance_to_other"], math.dist((3, 3), (5.5, 4.5)))
    met_distance = None
    while env.agents:
        _, _, _, _, infos = env.step(protocol.act(None, infos))
        if met_distance is None and env.met:
            met_distance = env.mean_pair_distance()
    assert met_distance is not None and met_distance <= 0.2
    assert env.success
    for info in infos.values():
        assert info["distance_to_other"] <= 0.2 and info["distance_to_destination"] <= 0.3
        assert info["met"] and info["success"]


def test_protocol_metrics_with_per_robot_transferred_tables() -> None:
    env = ConsensusEnv(ConsensusConfig(arena=EMPTY_TWO, action="wheels"))
    tables = dict(zip(env.possible_agents, transfer(np.zeros((NUM_STATES, NUM_ACTIONS)), 2)))
    m = run_protocol_episode(env, ConsensusProtocol(tables), seed=0)
    assert m["success"] and m["collisions"] == 0
    assert 0 < m["consensus_time"] < m["time_to_destination"] <= env.config.max_steps * env.config.control_dt
    assert 0.07 <= m["mean_inter_robot_distance_after_consensus"] <= 0.2


def infos_at(positions, readings=None, destination=(7.0, 8.0)):
    """Per-robot infos as ConsensusEnv gives them, facing +x, for a protocol's act()."""
    return {
        f"robot_{k}": {
            "gps": np.array(p, dtype=float),
            "compass": 0.0,
            "readings": np.zeros(8) if readings is None else np.asarray(readings[k], dtype=float),
            "destination": np.array(destination),
            "dt": 0.1,
        }
        for k, p in enumerate(positions)
    }


def test_the_seed_protocol_heads_both_robots_for_the_destination_itself():
    q = np.zeros((NUM_STATES, NUM_ACTIONS))
    together = infos_at([(3.0, 3.0), (3.1, 3.0)])
    seed, ours = ConsensusProtocol(q, **SEED_PROTOCOL), ConsensusProtocol(q)
    seed.act(None, together), ours.act(None, together)
    assert all(np.allclose(r.slot, 0.0) for r in seed.team.robots.values())
    assert all(math.isclose(float(np.hypot(*r.slot)), 0.07) for r in ours.team.robots.values())


def test_regroup_off_meets_again_as_soon_as_the_pair_is_beyond_meet_distance():
    q = np.zeros((NUM_STATES, NUM_ACTIONS))
    protocols = {"seed rule": ConsensusProtocol(q, regroup=False), "hysteresis": ConsensusProtocol(q)}
    for protocol in protocols.values():
        protocol.act(None, infos_at([(3.0, 3.0), (3.1, 3.0)]))  # consensus
        protocol.act(None, infos_at([(3.0, 3.0), (3.3, 3.0)]))  # 0.3 m apart: beyond 0.2, within 0.5
    assert protocols["seed rule"].team.regrouping and not protocols["hysteresis"].team.regrouping


def test_leader_slowdown_off_keeps_the_leader_at_full_speed():
    q = np.zeros((NUM_STATES, NUM_ACTIONS))
    # After consensus robot_0 is 0.4 m nearer the destination (due east) than robot_1, which is
    # still within regroup_distance: twice lead_slack ahead, so with the slow-down it stops.
    wheels = {}
    for slowdown in (True, False):
        protocol = ConsensusProtocol(q, leader_slowdown=slowdown, formation_slots=False)
        protocol.act(None, infos_at([(6.0, 3.0), (5.9, 3.0)], destination=(7.0, 3.0)))  # consensus at 0.1 m
        wheels[slowdown] = protocol.act(None, infos_at([(6.0, 3.0), (5.6, 3.0)], destination=(7.0, 3.0)))
        assert protocol.met and not protocol.team.regrouping
    assert wheels[True]["robot_0"] == pytest.approx((0.0, 0.0)) and min(wheels[False]["robot_0"]) > 1.0


def test_turn_counts_say_where_each_turn_came_from(learnt_q: np.ndarray):
    blocked = np.full(8, 90.0)  # every sensor over the threshold
    unlearnt = np.zeros((NUM_STATES, NUM_ACTIONS))
    for table, flags, source in (
        (unlearnt, {}, "fallback"),
        (unlearnt, {"fallback_turn": False}, "unlearnt_first"),
    ):
        protocol = ConsensusProtocol(table, **flags)
        protocol.act(None, infos_at([(3.0, 3.0), (6.0, 6.0)], readings=[blocked, np.zeros(8)]))
        assert protocol.turn_counts[source] == 1 and sum(protocol.turn_counts.values()) == 1
        protocol.reset()
        assert sum(protocol.turn_counts.values()) == 0
    q = unlearnt.copy()
    q[state_index(level_index(blocked))] = [0, 0, 1, 0, 0, 0]
    protocol = ConsensusProtocol(q)
    protocol.act(None, infos_at([(3.0, 3.0), (6.0, 6.0)], readings=[blocked, np.zeros(8)]))
    assert protocol.turn_counts == {"table": 1, "fallback": 0, "unlearnt_first": 0}
    with pytest.raises(ConfigError, match="^regroup: must be true or false"):
        ConsensusProtocol(q, regroup="no")


def test_protocol_with_default_obstacles_runs_and_reports(learnt_q: np.ndarray) -> None:
    env = ConsensusEnv(ConsensusConfig(action="wheels"))
    results = [run_protocol_episode(env, ConsensusProtocol(learnt_q), seed=s) for s in range(3)]
    for m in results:
        assert set(m) >= {
            "success",
            "collisions",
            "time_to_destination",
            "mean_inter_robot_distance_after_consensus",
            "consensus_time",
        }
        assert isinstance(m["success"], bool) and m["collisions"] >= 0
    print("default layouts:", [(m["success"], m["collisions"], m["time_to_destination"]) for m in results])


def test_discrete_actions_and_observation_layout() -> None:
    env = ConsensusEnv(ConsensusConfig(arena=EMPTY_TWO))
    obs, _ = env.reset(seed=0)
    o = obs["robot_0"]
    assert o.shape == (16,) and o.dtype == np.float32
    assert np.allclose(o[8:10], [0.3, 0.3])
    assert np.allclose(o[10:12], [math.cos(0.5), math.sin(0.5)], atol=1e-6)
    assert np.allclose(o[12:14], [0.25, 0.15])
    assert np.allclose(o[14:16], [0.4, 0.5])
    assert env.state().shape == (32,)
    before = env.positions()
    _, rewards, _, _, _ = env.step({"robot_0": 0, "robot_1": 5})
    after = env.positions()
    assert np.linalg.norm(after[0] - before[0]) > 0.005 and np.allclose(after[1], before[1], atol=1e-6)
    assert rewards["robot_0"] == rewards["robot_1"]
    with pytest.raises(ValueError, match="robot_1"):
        env.step({"robot_0": 0})


# -- validation -------------------------------------------------------------------------------


def test_bad_configs_name_their_key() -> None:
    with pytest.raises(ConfigError, match="^starts: "):
        ArenaConfig(obstacles=[[5.0, 5.0, 1.0, 1.0]], starts=[[5.2, 5.0, 0.0], [2.0, 2.0, 0.0]])
    with pytest.raises(ConfigError, match="^starts: "):
        ArenaConfig(obstacles=[[5.0, 5.0, 1.0, 1.0]], starts=[[5.52, 5.0, 0.0], [2.0, 2.0, 0.0]])
    with pytest.raises(ConfigError, match="^destination: "):
        ArenaConfig(destination=[11.0, 5.0])
    with pytest.raises(ConfigError, match="^num_obstacles: "):
        ArenaConfig(num_obstacles=-1)
    with pytest.raises(ConfigError, match="^starts: "):
        ArenaConfig(robots=2, starts=[[1.0, 1.0, 0.0]])
    with pytest.raises(ConfigError, match="^obstacles: "):
        ArenaConfig(obstacles=[[9.8, 5.0, 1.0, 1.0]])
    with pytest.raises(ConfigError, match="^obstacle_size: "):
        ArenaConfig(obstacle_size=(1.0, 0.5))


def test_random_layouts_keep_starts_and_destination_clear() -> None:
    for seed in range(10):
        arena = build_arena(ArenaConfig(), np.random.default_rng(seed))
        assert len(arena.obstacles) == 3
        for p in [*arena.starts[:, :2], arena.destination]:
            assert arena.clearance(p) >= 0.3 - 1e-9
        assert 2.5 <= math.dist(arena.starts[0, :2], arena.starts[1, :2]) <= 3.5


# -- determinism ------------------------------------------------------------------------------


def _trajectory(seed: int, q: np.ndarray, steps: int = 300) -> np.ndarray:
    env = ConsensusEnv(ConsensusConfig(action="wheels"))
    protocol = ConsensusProtocol(q)
    _, infos = env.reset(seed=seed)
    out = [env.positions()]
    for _ in range(steps):
        if not env.agents:
            break
        _, _, _, _, infos = env.step(protocol.act(None, infos))
        out.append(env.positions())
    return np.array(out)


def test_same_seed_same_trajectory(learnt_q: np.ndarray) -> None:
    a, b = _trajectory(4, learnt_q), _trajectory(4, learnt_q)
    assert np.array_equal(a, b)
    assert not np.array_equal(a[0], _trajectory(5, learnt_q, steps=0)[0])
    env1, env2 = ObstacleAvoidanceEnv(), ObstacleAvoidanceEnv()
    o1, i1 = env1.reset(seed=9)
    o2, i2 = env2.reset(seed=9)
    assert np.array_equal(o1, o2) and i1["pose"] == i2["pose"]
    for action in (0, 4, 5):
        r1, r2 = env1.step(action), env2.step(action)
        assert np.array_equal(r1[0], r2[0]) and r1[4]["pose"] == r2[4]["pose"]
        if r1[2]:
            break
