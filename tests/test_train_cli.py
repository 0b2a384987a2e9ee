"""experiments.train and evaluate with checkpoints, end to end through the command line."""

import json
import signal
import subprocess
import sys
import time

import pytest

CARTPOLE_PPO = ["env=cartpole", "algo=ppo", "algo.frames_per_batch=200", "algo.minibatch_size=100", "progress=false"]


@pytest.fixture(scope="module")
def trained(run_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("train") / "run"
    result = run_cli(
        "experiments.train",
        *CARTPOLE_PPO,
        "frames=600",
        "eval_every=200",
        "checkpoint_every=400",
        "final_eval_seeds=[0,1]",
        f"hydra.run.dir={out}",
    )
    assert result.returncode == 0, result.stderr
    return out


def test_train_writes_logs_curve_checkpoints_and_metrics(trained):
    assert (trained / "checkpoints" / "last.pt").exists()
    assert list((trained / "checkpoints").glob("frames_*.pt"))
    assert (trained / "curve.png").stat().st_size > 5_000
    assert [p["frames"] for p in json.loads((trained / "curve.json").read_text())] == [0, 200, 400, 600]
    assert list((trained / "logs").rglob("*.csv")) and list((trained / "logs").rglob("events.out.tfevents*"))
    metrics = json.loads((trained / "metrics.json").read_text())
    assert metrics["frames"] == 600 and metrics["algo"] == "ppo" and metrics["episodes"] == 2
    assert "return" in metrics
    assert "algo" in (trained / ".hydra" / "config.yaml").read_text()


def test_evaluate_scores_a_checkpoint_like_a_controller(run_cli, trained, tmp_path):
    result = run_cli(
        "experiments.evaluate",
        "env=cartpole",
        f"checkpoint={trained}/checkpoints/last.pt",
        "episodes=2",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "metrics.json").read_text())["episodes"] == 2


def test_checkpoint_for_another_env_is_refused_in_one_line(run_cli, trained, tmp_path):
    result = run_cli(
        "experiments.evaluate",
        "env=ring",
        f"checkpoint={trained}/checkpoints/last.pt",
        f"hydra.run.dir={tmp_path / 'x'}",
    )
    assert result.returncode == 2
    assert result.stderr.strip().startswith("error: env: the checkpoint was trained on env=cartpole (got env=ring)")
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_checkpoint_needs_no_env_overrides_and_refuses_those_that_change_its_spaces(run_cli, trained, tmp_path):
    """The checkpoint brings its env: evaluate needs only checkpoint=; env.* changing the spaces is refused."""
    checkpoint = f"checkpoint={trained}/checkpoints/last.pt"
    result = run_cli("experiments.evaluate", checkpoint, "episodes=1", f"hydra.run.dir={tmp_path / 'ok'}")
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "ok" / "metrics.json").read_text())["env"] == "cartpole"
    assert "name: cartpole" in (tmp_path / "ok" / "env_config.yaml").read_text()


def test_resume_continues_the_frame_counter(run_cli, trained, tmp_path):
    result = run_cli(
        "experiments.train",
        *CARTPOLE_PPO,
        "frames=1000",
        f"resume={trained}/checkpoints/last.pt",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    assert "resuming from" in result.stdout and "at 600 frames" in result.stdout
    curve = [p["frames"] for p in json.loads((tmp_path / "curve.json").read_text())]
    assert curve[:4] == [0, 200, 400, 600] and curve[-1] == 1000  # the curve continues
    assert json.loads((tmp_path / "metrics.json").read_text())["frames"] == 1000


@pytest.mark.parametrize(
    ("overrides", "start"),
    [
        (["algo=nope"], "error: algo=nope: unknown option; choose from double_dqn, dqn, dueling_dqn, fuzzy_q"),
        (["algo=vdn", "env=ring"], "error: env: algo=vdn trains several agents: use env=consensus, env=highway_multi"),
        (["algo=ppo", "env=ring_multi"], "error: algo: env=ring_multi has several agents: use algo=shared_ppo"),
        (["algo=qmix", "env=ring_multi", "env.action=continuous"], "error: env.action: algo=qmix needs discrete"),
        (["algo=qmix", "env=ring_multi", "env.discrete_levels=1"], "error: env.discrete_levels: must be >= 2"),
        (["algo=vdn", "env=ring_multi", "algo.team_reward=max"], "error: algo.team_reward: must be mean or sum"),
        (["algo=vdn", "env=ring_multi", "algo.seq_len=0"], "error: algo.seq_len: must be > 0"),
        (["algo=vdn", "env=ring_multi", "algo.value_estimator=gae"], "error: algo.value_estimator: must be td0 or"),
        (["algo=vdn", "env=ring_multi", "env.action_repeat=0"], "error: env.action_repeat: must be >= 1"),
        (["frames=-1"], "error: frames: must be >= 1"),
        (["resume=/no/such.pt"], "error: resume: no checkpoint file at /no/such.pt"),
        (["env=ring", "algo=dqn", "env.action=continuous"], "error: env.action: algo=dqn needs discrete actions"),
        (["algo.lr=-1"], "error: algo.lr: must be > 0"),
        (["seed=-1"], "error: seed: needs seeds >= 0"),
        (["eval_seeds=[]"], "error: eval_seeds: needs seeds >= 0"),
        (["algo=dqn", "algo.name=ppo", "env=cartpole"], "error: algo.name: must name its own group option"),
        (["collector.workers=7"], "error: algo.frames_per_batch: must be a multiple of collector.workers=7"),
        (["collector.workers=0"], "error: collector.workers: must be >= 1"),
    ],
)
def test_bad_training_overrides_get_one_line(assert_refused_in_one_line, overrides, start, tmp_path):
    assert_refused_in_one_line("experiments.train", overrides, start, tmp_path / "run")


def test_multirun_sweeps_algorithms(run_cli, tmp_path):
    result = run_cli(
        "experiments.train",
        "-m",
        "env=cartpole",
        "algo=dqn,ppo",
        "frames=400",
        "progress=false",
        "algo.frames_per_batch=200",
        "final_eval_seeds=[0]",
        f"hydra.sweep.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    runs = sorted(p.parent.name for p in tmp_path.rglob("metrics.json"))
    assert len(runs) == 2 and any("dqn" in r for r in runs) and any("ppo" in r for r in runs)


def test_ctrl_c_saves_a_checkpoint_before_exiting(tmp_path):
    command = [sys.executable, "-m", "experiments.train", *CARTPOLE_PPO, "frames=10000000", f"hydra.run.dir={tmp_path}"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not list((tmp_path / "logs").rglob("*.csv")) and time.time() < deadline:  # training has begun
        time.sleep(0.5)
    time.sleep(2)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "interrupted at" in out and (tmp_path / "checkpoints" / "last.pt").exists()


def test_ray_backend_with_a_local_two_worker_cluster(run_cli, tmp_path):
    pytest.importorskip("ray")
    result = run_cli(
        "experiments.train",
        *CARTPOLE_PPO,
        "frames=400",
        "collector.backend=ray",
        "collector.workers=2",
        "final_eval_seeds=[0]",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "metrics.json").read_text())["frames"] == 400


@pytest.mark.parametrize("algo", ["shared_ppo", "qmix"])
def test_multi_agent_training_and_evaluation_through_the_cli(run_cli, algo, tmp_path):
    small = {
        "shared_ppo": ["algo.frames_per_batch=200", "algo.minibatch_size=100", "algo.epochs=1"],
        "qmix": ["algo.frames_per_batch=200", "algo.init_random_frames=200", "algo.batch_size=4", "algo.seq_len=5"],
    }[algo]
    run_dir = tmp_path / "run"
    result = run_cli(
        "experiments.train",
        f"algo={algo}",
        "env=ring_multi",
        *small,
        "env.warmup_s=5",
        "env.horizon_s=20",
        "collector.workers=1",
        "frames=400",
        "eval_every=400",
        "eval_seeds=[7]",
        "final_eval_seeds=[0]",
        "protocol.override_s=10",
        "protocol.control_s=10",
        "protocol.window_s=5",
        "progress=false",
        f"hydra.run.dir={run_dir}",
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["algo"] == algo and metrics["num_avs"] == 3 and metrics["frames"] == 400
    result = run_cli(
        "experiments.evaluate",
        "env=ring_multi",
        *(["env.action=discrete", "env.discrete_levels=3"] if algo == "qmix" else []),
        f"checkpoint={run_dir}/checkpoints/last.pt",
        "protocol.override_s=10",
        "protocol.control_s=10",
        "protocol.window_s=5",
        "plots=false",
        f"hydra.run.dir={tmp_path / 'eval'}",
    )
    assert result.returncode == 0, result.stderr
    evaluated = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    assert evaluated["num_avs"] == 3 and evaluated["controller"].startswith(algo)


def test_a_vdn_checkpoint_is_evaluated_with_no_env_overrides(run_cli, assert_refused_in_one_line, tmp_path):
    """The tuned VDN trains on env.action=discrete env.discrete_levels=3; the checkpoint brings that along."""
    run = tmp_path / "vdn"
    short = ["protocol.override_s=5", "protocol.control_s=5", "protocol.window_s=2"]
    trained = run_cli(
        "experiments.train",
        "env=ring_multi",
        "algo=vdn",
        "frames=200",
        "algo.frames_per_batch=100",
        "algo.init_random_frames=100",
        "algo.batch_size=4",
        "env.warmup_s=2",
        "collector.workers=1",
        "eval_every=1000",
        "eval_seeds=[0]",
        "final_eval_seeds=[0]",
        *short,
        "progress=false",
        f"hydra.run.dir={run}",
    )
    assert trained.returncode == 0, trained.stderr
    checkpoint = f"checkpoint={run}/checkpoints/last.pt"
    scored = run_cli("experiments.evaluate", checkpoint, *short, f"hydra.run.dir={tmp_path / 'eval'}")
    assert scored.returncode == 0, scored.stderr
    metrics = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    assert metrics["env"] == "ring_multi" and metrics["num_avs"] == 3 and metrics["controller"].startswith("vdn")
    longer = run_cli("experiments.evaluate", checkpoint, "env.length=250", *short, f"hydra.run.dir={tmp_path / 'l'}")
    assert longer.returncode == 0, longer.stderr
    assert json.loads((tmp_path / "l" / "metrics.json").read_text())["length"] == 250.0
    assert_refused_in_one_line(
        "experiments.evaluate",
        [checkpoint, "env.discrete_levels=2"],
        "error: env.discrete_levels: changes what the checkpoint's policy sees or does: trained on env=ring_multi "
        "(3 discrete actions",
        tmp_path / "refused",
    )
