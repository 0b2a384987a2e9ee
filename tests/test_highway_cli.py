"""The highway through the command line: training, cross-simulator evaluation, refusals."""

import json

import pytest

HIGHWAY_METRICS = ("return", "collision_rate", "collisions", "passed", "all_passed_rate", "mean_speed", "episode_steps")


@pytest.fixture(scope="module")
def trained(run_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("highway") / "run"
    result = run_cli(
        "experiments.train",
        "env=highway",
        "algo=dueling_dqn",
        "frames=1200",
        "eval_every=600",
        "algo.init_random_frames=200",
        "eval_seeds=[1000]",
        "final_eval_seeds=[0]",
        "progress=false",
        f"hydra.run.dir={out}",
    )
    assert result.returncode == 0, result.stderr
    return out


def test_training_on_the_highway_logs_collisions_and_plots(trained):
    metrics = json.loads((trained / "metrics.json").read_text())
    assert metrics["env"] == "highway" and metrics["frames"] == 1200 and metrics["backend"] == "sumo"
    assert all(key in metrics for key in HIGHWAY_METRICS)
    assert list((trained / "logs").rglob("episodes_terminated.csv"))  # collisions during training
    assert (trained / "space_time.png").stat().st_size > 5_000


@pytest.mark.parametrize("backend", ["sumo", "highway_env"])
def test_a_checkpoint_is_scored_the_same_way_on_both_simulators(run_cli, trained, backend, tmp_path):
    out = tmp_path / backend
    result = run_cli(
        "experiments.evaluate",
        "env=highway",
        f"env.backend={backend}",
        f"checkpoint={trained / 'checkpoints' / 'last.pt'}",
        "episodes=2",
        f"hydra.run.dir={out}",
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["backend"] == backend and metrics["episodes"] == 2
    assert all(key in metrics for key in HIGHWAY_METRICS)
    assert (out / "space_time.png").exists()


def test_rule_based_controller_on_the_multi_agent_highway(run_cli, tmp_path):
    out = tmp_path / "run"
    result = run_cli(
        "experiments.evaluate", "env=highway_multi", "controller=highway_rules", "episodes=1", f"hydra.run.dir={out}"
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["env"] == "highway_multi" and metrics["to_pass"] > 0


@pytest.mark.parametrize(
    ("module", "overrides", "start"),
    [
        (
            "experiments.evaluate",
            ["env=highway", "controller=highway_rules", "env.traffic=heavy"],
            "error: env.traffic",
        ),
        ("experiments.evaluate", ["env=highway", "controller=highway_rules", "env.lanes=0"], "error: env.lanes"),
        ("experiments.evaluate", ["env=highway", "controller=highway_rules", "env.theta=[0,1]"], "error: env.theta"),
        ("experiments.evaluate", ["env=highway", "controller=follower_stopper"], "error: controller"),
        ("experiments.evaluate", ["env=ring", "controller=highway_rules"], "error: controller"),
        ("experiments.train", ["env=highway", "algo=qmix"], "error: env"),
        ("experiments.train", ["env=highway_multi", "algo=dqn"], "error: algo"),
        ("experiments.train", ["env=highway", "env.num_agents=2"], "error: env.num_agents"),
    ],
)
def test_bad_highway_config_is_one_line(assert_refused_in_one_line, module, overrides, start, tmp_path):
    assert_refused_in_one_line(module, overrides, start, tmp_path / "run")


def test_a_highway_checkpoint_is_refused_on_the_ring(run_cli, trained, tmp_path):
    result = run_cli(
        "experiments.evaluate",
        "env=ring",
        f"checkpoint={trained / 'checkpoints' / 'last.pt'}",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 2 and result.stderr.startswith("error: env: the checkpoint was trained on env=highway")
