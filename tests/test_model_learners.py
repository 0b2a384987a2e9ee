"""algo=fuzzy_q, algo=wolf_phc and the grid world's q_table behind the learner API and the CLI (seed 000),
and seed 003's avoidance table trained by the CLI and transferred into the consensus protocol."""

import json
from dataclasses import replace

import numpy as np
import pytest

from experiments import tasks
from experiments.tasks.rendezvous import RendezvousEnvSchema, rendezvous_metrics
from experiments.tasks.rendezvous_grid import RendezvousGridEnvSchema, grid_metrics
from marl import CollectorConfig, FuzzyQConfig, QTableConfig, WoLFPHCConfig, make_learner
from marl import checkpoint as ckpt
from marl.fuzzy import TriangularPartition, fuzzy_q_iteration
from robots.rendezvous import RendezvousConfig, RendezvousGridConfig, RendezvousGridEnv, RendezvousModel

# A coarser partition than the seed's: a checkpoint of the seed's does not fit it.
SMALL = {"position_cores": [-6.0, -0.3, 0.0, 0.3, 6.0], "velocity_cores": [-3.0, 0.0, 3.0]}


def learner_for(env_cfg, cfg, seed=0):
    return make_learner(tasks.env_source(env_cfg), cfg, CollectorConfig(), seed)


class RandomForces:
    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, obs, info=None):
        return self.rng.uniform(-2.0, 2.0, size=(2, 2))

    def reset(self):
        pass


@pytest.fixture(scope="module")
def solved():
    env_cfg = RendezvousEnvSchema()
    learner = learner_for(env_cfg, FuzzyQConfig())
    learner.train(10**12)
    return env_cfg, learner


def test_fuzzy_q_learner_is_fuzzy_q_iteration_and_stops_at_convergence(solved):
    env_cfg, learner = solved
    config = tasks.task_of(env_cfg).robot_config(env_cfg)
    model = RendezvousModel(config)
    cores = [config.position_cores] * 2 + [config.velocity_cores] * 2
    direct = fuzzy_q_iteration(TriangularPartition(cores), model.n_actions, model.robot_transition, 0.96, 0.05)
    assert learner.converged and learner.changes == direct.changes
    assert np.allclose(learner.theta, direct.theta)
    assert learner.frames_done == direct.iterations * 2025 * 25  # a frame is one backed-up (core, action)
    assert all(b < a for a, b in zip(learner.changes[5:], learner.changes[6:]))
    assert learner.summary()["iterations"] == direct.iterations


def test_fuzzy_policy_brings_both_robots_home_together_and_beats_random(solved):
    env_cfg, learner = solved
    env = tasks.make_env(env_cfg)
    learned = rendezvous_metrics(env, learner.policy(), seeds=[0, 1, 2])
    random = rendezvous_metrics(env, RandomForces(0), seeds=[0, 1, 2])
    assert learned["success_rate"] == 1.0 and learned["s0_success"] == 1.0
    assert learned["arrival_time_difference_s"] == 0.0  # synchronised
    assert learned["final_distance_max_m"] <= env_cfg.goal_radius
    assert random["success_rate"] == 0.0 and learned["return"] > random["return"] + 100


def test_without_the_synchroniser_the_robots_arrive_apart(solved):
    env_cfg, learner = solved
    learner.cfg = replace(learner.cfg, synchronise=False)
    try:
        alone = rendezvous_metrics(tasks.make_env(env_cfg), learner.policy(), seeds=[0, 1, 2])
    finally:
        learner.cfg = replace(learner.cfg, synchronise=True)
    assert alone["success_rate"] == 1.0 and alone["arrival_time_difference_s"] > 0.0


def test_fuzzy_checkpoint_resumes_to_the_same_solution_and_actions(solved, tmp_path):
    env_cfg, learner = solved
    partial = learner_for(env_cfg, FuzzyQConfig())
    partial.train(10 * 2025 * 25)
    assert len(partial.changes) == 10 and not partial.converged
    path = tmp_path / "fuzzy.pt"
    ckpt.save(path, partial, "fuzzy_q", {}, tasks.identity(env_cfg), {}, {})
    resumed = learner_for(env_cfg, FuzzyQConfig(), seed=7)
    resumed.load_state_dict(ckpt.load(path)["learner"])
    resumed.train(10**12)
    assert resumed.changes == learner.changes and np.array_equal(resumed.theta, learner.theta)
    obs = np.array(RendezvousConfig().start)
    assert np.array_equal(resumed.policy().act(obs), learner.policy().act(obs))
    other = learner_for(RendezvousEnvSchema(**SMALL), FuzzyQConfig())
    with pytest.raises(ValueError, match="checkpoint: its theta is"):
        other.load_state_dict(learner.state_dict())


def test_wolf_phc_learner_follows_fuzzy_q_and_settles_its_policy():
    env_cfg = RendezvousEnvSchema()
    # Larger policy steps than the defaults, so that the mixed policy settles within a few dozen sweeps.
    learner = learner_for(env_cfg, WoLFPHCConfig(delta_w=0.4, delta_l=0.9))
    learner.train(10**12)
    sweeps = len(learner.changes)
    theta_done = next(k + 1 for k, c in enumerate(learner.changes) if c <= 0.05)
    assert learner.converged and theta_done < sweeps  # the policy settles after theta has converged
    config = tasks.task_of(env_cfg).robot_config(env_cfg)
    model = RendezvousModel(config)
    partition = TriangularPartition([config.position_cores] * 2 + [config.velocity_cores] * 2)
    direct = fuzzy_q_iteration(partition, 25, model.robot_transition, 0.96, 1e-12, max_iterations=sweeps)
    assert np.allclose(learner.theta, direct.theta)  # theta is exactly fuzzy Q-iteration's
    assert np.allclose(learner.pi.sum(axis=1), 1.0) and learner.summary()["min_greedy_probability"] >= 0.95
    metrics = rendezvous_metrics(tasks.make_env(env_cfg), learner.policy(), seeds=[0, 1])
    assert metrics["success_rate"] == 1.0 and metrics["s0_success"] == 1.0
    assert metrics["s0_arrival_time_difference_s"] == 0.0


def test_grid_world_q_table_takes_the_fewest_moves_from_every_cell():
    env_cfg = RendezvousGridEnvSchema()
    cfg = QTableConfig(lr=1.0, gamma=0.96, epsilon=1.0, epsilon_end=0.05, decay_episodes=1400, episodes=2000)
    learner = learner_for(env_cfg, cfg)
    learner.train(10**9)
    env = RendezvousGridEnv(RendezvousGridConfig())
    model, policy = env.model, learner.policy()
    goal = np.array([[i, j] for i in range(7) for j in range(8) if model.in_goal(np.array([i, j]))[0]])
    for index in range(model.n_cells):
        cell = model.cell_of_index(index)
        fewest = int(np.abs(goal - cell).max(axis=1).min())  # Chebyshev: diagonal moves count one
        moves, c = 0, cell[None].astype(float)
        while not model.in_goal(c)[0] and moves < 20:
            c, _, _ = model.transition(c, np.array([policy.act(int(model.index(c)[0]))]))
            moves += 1
        assert moves == fewest, cell
    both = grid_metrics(env, policy, seeds=[0, 1, 2])
    assert both["success_rate"] == 1.0 and both["arrival_time_difference_s"] == 0.0


def test_bad_learner_parameters_name_their_key():
    for cfg, message in (
        (WoLFPHCConfig(delta_w=0.1, delta_l=0.05), "algo.delta_l: must exceed delta_w"),
        (FuzzyQConfig(gamma=1.0), "algo.gamma: must be in"),
        (FuzzyQConfig(membership="box"), "algo.membership: must be one of triangular, gaussian"),
    ):
        with pytest.raises(ValueError, match=message):
            cfg.validate()
    with pytest.raises(ValueError, match="needs the task's model"):
        learner_for(RendezvousGridEnvSchema(), FuzzyQConfig())


def test_grid_env_refuses_bad_config_and_moves():
    with pytest.raises(ValueError, match="cells"):
        RendezvousGridConfig(cells=(7, 0))
    env = RendezvousGridEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: must be a move index"):
        env.step(9)


def test_cli_trains_fuzzy_q_to_convergence_and_evaluates_the_checkpoint(run_cli, assert_refused_in_one_line, tmp_path):
    run = tmp_path / "fuzzy"
    trained = run_cli("experiments.train", "env=rendezvous", "algo=fuzzy_q", "progress=false", f"hydra.run.dir={run}")
    assert trained.returncode == 0, trained.stderr
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["converged"] == 1.0 and metrics["iterations"] < 100 and metrics["success_rate"] == 1.0
    evaluated = run_cli(
        "experiments.evaluate",
        "env=rendezvous",
        f"checkpoint={run}/checkpoints/last.pt",
        "seed=100",  # seeds 100-102: train's final_eval_seeds
        "episodes=3",
        f"hydra.run.dir={tmp_path / 'eval'}",
    )
    assert evaluated.returncode == 0, evaluated.stderr
    again = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    for key in ("success_rate", "final_distance_max_m", "time_s", "s0_time_s"):
        assert again[key] == metrics[key], key
    assert_refused_in_one_line(
        "experiments.evaluate",
        ["env=rendezvous", f"checkpoint={run}/checkpoints/last.pt", "env.velocity_cores=[-3,0,3]"],
        "error: env.velocity_cores: changes what the checkpoint's policy sees or does",
        tmp_path / "refused",
    )


@pytest.mark.parametrize(
    ("overrides", "start"),
    [
        (["env=rendezvous", "algo=dqn"], "error: algo: env=rendezvous is solved on its model"),
        (["env=warehouse", "algo=fuzzy_q"], "error: algo: algo=fuzzy_q solves a known model"),
        (["env=rendezvous", "algo=fuzzy_q", "algo.xi=0"], "error: algo.xi:"),
        (["env=rendezvous_grid", "algo=q_table", "env.cells=[7,-8]"], "error: env.cells:"),
    ],
)
def test_bad_model_learner_config_is_refused_in_one_line(assert_refused_in_one_line, overrides, start, tmp_path):
    assert_refused_in_one_line("experiments.train", overrides, start, tmp_path / "run")


def test_avoidance_table_trained_by_the_cli_drives_the_consensus_protocol(
    run_cli, assert_refused_in_one_line, tmp_path
):
    run = tmp_path / "avoid"
    trained = run_cli(
        "experiments.train", "env=obstacle_avoidance", "algo=q_table", "progress=false", f"hydra.run.dir={run}"
    )
    assert trained.returncode == 0, trained.stderr
    assert json.loads((run / "metrics.json").read_text())["clear_rate"] == 1.0
    table = f"controller.q_table={run}/checkpoints/last.pt"
    evaluated = run_cli(
        "experiments.evaluate",
        "env=consensus",
        "controller=consensus_protocol",
        table,
        "episodes=1",
        f"hydra.run.dir={tmp_path / 'eval'}",
    )
    assert evaluated.returncode == 0, evaluated.stderr
    metrics = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    assert metrics["success_rate"] == 1.0 and metrics["collisions"] == 0
    assert metrics["mean_inter_robot_distance_after_consensus"] < 0.2
    grid = tmp_path / "grid"
    assert run_cli("experiments.train", "env=rendezvous_grid", "algo=q_table", f"hydra.run.dir={grid}").returncode == 0
    assert_refused_in_one_line(
        "experiments.evaluate",
        ["env=consensus", "controller=consensus_protocol", f"controller.q_table={grid}/checkpoints/last.pt"],
        "error: controller.q_table: trained on env=rendezvous_grid",
        tmp_path / "refused",
    )
