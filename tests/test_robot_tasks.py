"""The robot tasks through the learner API and the CLI: tabular Q-learning, DQN unchanged, paths, controllers."""

import json

import numpy as np
import pytest
from gymnasium import spaces
from omegaconf import OmegaConf

from controllers.errors import ConfigError
from experiments import configs, tasks
from experiments.tasks.line_follower import LineFollowerEnvSchema
from experiments.tasks.warehouse import WarehouseEnvSchema, greedy_path, warehouse_metrics
from marl import CollectorConfig, QTableConfig, make_learner
from marl.q_table import StateIndex
from robots.warehouse import free_cells, generate_layout, shortest_path_length


def q_learner(env_cfg, seed=0, **algo):
    return make_learner(tasks.env_source(env_cfg), QTableConfig(**algo), CollectorConfig(), seed)


@pytest.mark.parametrize("layout", ["default", "generated"])
def test_q_learning_finds_the_bfs_shortest_path_from_every_free_cell(layout):
    text = None if layout == "default" else generate_layout(np.random.default_rng(7))
    env_cfg = WarehouseEnvSchema(map=text)
    learner = q_learner(env_cfg, init_q=100.0)  # the tuned optimistic start (conf/tuned/warehouse_q_table.yaml)
    untrained = warehouse_metrics(tasks.make_env(env_cfg), learner.policy())
    learner.train(10**9)  # stops at the seed's 10,000 episodes
    assert learner.episodes_done == 10_000
    env = tasks.make_env(env_cfg)
    policy = learner.policy()
    for start in free_cells(env.grid):
        cells, _, at_goal = greedy_path(env, policy, start)
        assert at_goal and len(cells) - 1 == shortest_path_length(env.grid, start), start
    assert untrained["optimal_path_fraction"] < 0.2


LOOP = """
###G###
#.....#
#.###.#
#.....#
#######
"""


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_learner_takes_the_shorter_way_round_a_loop(seed):
    """From (3, 4) the goal is 6 moves round the right of the rack and 8 round the left."""
    env_cfg = WarehouseEnvSchema(map=LOOP, rows=5, cols=7)
    learner = q_learner(env_cfg, seed=seed, init_q=100.0, episodes=500)
    learner.train(10**9)
    cells, _, at_goal = greedy_path(tasks.make_env(env_cfg), learner.policy(), (3, 4))
    assert at_goal and len(cells) - 1 == 6 and (2, 5) in cells, cells


def test_a_looping_greedy_path_is_cut_with_the_return_the_env_would_give():
    env = tasks.make_env(WarehouseEnvSchema(max_steps=50))

    class Bounce:  # right, left, right, ...: never reaches the goal
        def __init__(self):
            self.k = 0

        def act(self, obs, info):
            self.k += 1
            return 1 if self.k % 2 else 3

        def reset(self):
            self.k = 0

    cells, total, at_goal = greedy_path(env, Bounce(), (13, 15))
    env.reset(options={"start": (13, 15)})
    policy, full, done = Bounce(), 0.0, False
    while not done:
        _, reward, terminated, truncated, _ = env.step(policy.act(None, None))
        full, done = full + reward, terminated or truncated
    assert not at_goal and len(cells) == 3 and total == full == -50.0


def test_q_table_checkpoint_reloads_to_the_same_actions():
    env_cfg = WarehouseEnvSchema()
    learner = q_learner(env_cfg, seed=3, episodes=500)
    learner.train(10**9)
    state = learner.state_dict()
    again = q_learner(env_cfg, seed=99, episodes=500)
    again.load_state_dict(state)
    a, b = learner.policy(), again.policy()
    assert np.array_equal(a.q, b.q) and again.episodes_done == 500
    assert all(a.act(s, {}) == b.act(s, {}) for s in range(env_cfg.rows * env_cfg.cols))


def test_same_seed_same_table_and_schedules_decay():
    env_cfg = WarehouseEnvSchema()
    first, second = (q_learner(env_cfg, seed=5, episodes=300) for _ in range(2))
    first.train(10**9)
    second.train(10**9)
    assert np.array_equal(first.q, second.q)
    decaying = q_learner(env_cfg, episodes=10, epsilon=0.5, epsilon_end=0.0, lr=0.4, lr_end=0.05, decay_episodes=10)
    assert decaying.schedule() == (0.5, 0.4)
    decaying.episodes_done = 10
    assert decaying.schedule() == pytest.approx((0.0, 0.05))


def test_state_index_flattens_multi_discrete():
    index = StateIndex(spaces.MultiDiscrete([4, 4, 4]))
    assert index.size == 64 and index([0, 0, 0]) == 0 and index([3, 3, 3]) == 63 and index([1, 0, 2]) == 18
    with pytest.raises(ValueError, match="algo=q_table: needs a Discrete or MultiDiscrete"):
        StateIndex(spaces.Box(0, 1, (3,)))


def test_bad_warehouse_map_is_refused_with_the_key():
    node = OmegaConf.structured(WarehouseEnvSchema(map="#G#\n#.#\n###", rows=3, cols=4))
    with pytest.raises(ConfigError) as error:
        configs.env_config(node)
    assert error.value.key == "env.map"


@pytest.fixture(scope="module")
def warehouse_run(run_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("warehouse") / "run"
    result = run_cli("experiments.train", "env=warehouse", "algo=q_table", "progress=false", f"hydra.run.dir={out}")
    assert result.returncode == 0, result.stderr
    (out / "stdout.txt").write_text(result.stdout)
    return out


def test_train_and_evaluate_q_table_through_the_cli(run_cli, warehouse_run, tmp_path):
    metrics = json.loads((warehouse_run / "metrics.json").read_text())
    assert metrics["algo"] == "q_table" and metrics["optimal_path_fraction"] == 1.0
    assert metrics["train_wall_s"] > 0  # reported; its speed is experiments.bench's to measure, not a test's
    # the tuned config stops at the first check where every path is a shortest one, far inside its budget
    assert 0 < metrics["solved_at_frames"] == metrics["frames"] and metrics["training_episodes"] < 10_000
    assert f"solved at {metrics['frames']} frames" in (warehouse_run / "stdout.txt").read_text()
    result = run_cli(
        "experiments.evaluate",
        "env=warehouse",
        f"checkpoint={warehouse_run / 'checkpoints' / 'last.pt'}",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "metrics.json").read_text())["optimal_path_fraction"] == 1.0


def test_path_prints_the_route_and_a_robot_drives_it(run_cli, warehouse_run, tmp_path):
    checkpoint = warehouse_run / "checkpoints" / "last.pt"
    result = run_cli("experiments.path", f"checkpoint={checkpoint}", "start=[13,15]", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    assert "15 moves, BFS shortest 15: the shortest" in result.stdout
    assert "reverse: (0,13) -> (1,13)" in result.stdout
    record = json.loads((tmp_path / "path.json").read_text())
    for leg in ("to_goal", "from_goal"):
        assert record["robot"][leg]["reached"] and record["robot"][leg]["shelf_contacts"] == 0
    assert (tmp_path / "path.png").stat().st_size > 5_000
    bad = run_cli("experiments.path", f"checkpoint={checkpoint}", "start=[2,2]", f"hydra.run.dir={tmp_path / 'bad'}")
    assert bad.returncode == 2 and bad.stderr.startswith("error: start: must be [row, col] of a free aisle cell")


def test_dqn_trains_on_the_warehouse_unchanged(run_cli, tmp_path):
    result = run_cli(
        "experiments.train",
        "env=warehouse",
        "algo=dqn",
        "frames=600",
        "eval_every=600",
        "algo.init_random_frames=200",
        "progress=false",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    assert "optimal_path_fraction" in json.loads((tmp_path / "metrics.json").read_text())


def test_pid_follows_the_circle_through_the_cli(run_cli, tmp_path):
    result = run_cli(
        "experiments.evaluate", "env=line_follower", "controller=pid", "episodes=2", f"hydra.run.dir={tmp_path}"
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["success_rate"] == 1.0 and metrics["mean_abs_offset"] < 0.2


def test_q_table_trains_on_the_line_follower(tmp_path):
    env_cfg = LineFollowerEnvSchema(num_states=5, num_actions=5)
    learner = q_learner(env_cfg, episodes=2, log_every=1, lr=0.2, gamma=0.8, epsilon=0.0)
    stats = []
    learner.train(10**9, [lambda _, s: stats.append(s)])
    assert learner.episodes_done == 2 and len(stats) == 2 and learner.q.shape == (6, 5)


@pytest.mark.parametrize(
    ("module", "overrides", "start"),
    [
        ("experiments.train", ["env=ring", "algo=q_table"], "error: algo: algo=q_table needs a discrete state space"),
        ("experiments.train", ["env=warehouse", "algo=q_table", "algo.lr=0"], "error: algo.lr"),
        ("experiments.train", ["env=line_follower", "algo=q_table", "env.num_states=4"], "error: env.num_states"),
        ("experiments.train", ["env=line_follower", "algo=q_table", "env.num_actions=1"], "error: env.num_actions"),
        ("experiments.train", ["env=line_follower", "algo=q_table", "env.track=square"], "error: env.track"),
        ("experiments.evaluate", ["env=warehouse", "controller=pid"], "error: controller"),
        ("experiments.train", ["env=cartpole", "stop_when_solved=true"], "error: stop_when_solved: env=cartpole"),
        ("experiments.evaluate", ["env=line_follower", "controller=idm"], "error: controller"),
        (
            "experiments.table",
            ["env=warehouse", '+study.exploration.bad=["algo.epsilon=3"]'],
            "error: study.exploration.bad: algo.epsilon",
        ),
        ("experiments.train", ["env=rendezvous", "algo=ppo"], "error: algo: env=rendezvous is solved on its model"),
        ("experiments.train", ["env=consensus", "algo=dqn"], "error: algo"),
        ("experiments.evaluate", ["env=consensus"], "error: controller"),
        ("experiments.train", ["env=consensus", "algo=shared_ppo", "env.num_obstacles=-1"], "error: env.num_obstacles"),
    ],
)
def test_bad_robot_config_is_one_line(assert_refused_in_one_line, module, overrides, start, tmp_path):
    assert_refused_in_one_line(module, overrides, start, tmp_path / "run")


def test_warehouse_table_reports_both_settings_the_floor_and_the_trivial_rows(run_cli, tmp_path):
    result = run_cli(
        "experiments.table",
        "env=warehouse",
        "study.seeds=[0]",
        "study.loop_maps=[3]",
        "study.tree_maps=[]",
        "study.check_every=500",
        "study.timing_repeats=2",
        "~study.exploration",
        '+study.exploration={eps3:["algo.epsilon=0.3"]}',
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "results.md").read_text()
    assert "| eps3 | 2 of 2 |" in text and "| chosen (Q0 100, to 100%) | 2 of 2 |" in text
    assert (
        "| default map (loops) | chosen (Q0 100, to 100%) | 1 × 1 | 240 | 14.0 | 100.0% (min 100.0%) | 1 of 1 |" in text
    )
    for row in ("seed 001's (Q0 0, 10,000 episodes)", "value iteration, model given", "constant action", "random"):
        assert f"| generated, with loops | {row}" in text, row
    maps = json.loads((tmp_path / "results.json").read_text())["maps"]
    chosen = maps[0]["runs"]["chosen (Q0 100, to 100%)"][0]
    assert chosen["wall_s_to_full"] > 0 and chosen["episodes"] == chosen["episodes_to_full"] < 10_000
    assert maps[0]["value_iteration"]["optimal_path_fraction"] == 1.0 and maps[0]["trivial"]["constant"][0] < 0.2
    assert (tmp_path / "optimal_fraction.png").exists()


def test_multi_agent_learner_trains_on_consensus(run_cli, tmp_path):
    result = run_cli(
        "experiments.train",
        "env=consensus",
        "algo=shared_ppo",
        "frames=400",
        "env.max_steps=300",  # 30 s episodes: the metrics' keys are checked, not the robots' success
        "algo.frames_per_batch=200",
        "algo.minibatch_size=100",
        "eval_seeds=[0]",
        "final_eval_seeds=[0]",
        "progress=false",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert {"success_rate", "collisions", "time_to_destination", "return"} <= set(metrics)


@pytest.mark.parametrize(("env", "expect"), [("rendezvous", "ms per iteration"), ("consensus", "steps/s")])
def test_robot_benchmarks_report(run_cli, env, expect, tmp_path):
    result = run_cli("experiments.bench", f"env={env}", "steps=300", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    assert expect in result.stdout and json.loads((tmp_path / "bench.json").read_text())
