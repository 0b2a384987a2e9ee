"""The command line: bad input is refused in one line before SUMO starts; good runs write their outputs."""

import json

import pytest


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        (["env.length=100"], "env.length"),
        (["env.num_vehicles=1"], "env.num_vehicles"),
        (["env=ring_multi", "env.num_avs=23"], "env.num_avs"),
        (["env.noise=-0.1"], "env.noise"),
        (["controller=pid_typo"], "controller=pid_typo"),
        (["env.lenght=230"], "env.lenght"),
        (["env.noise=loud"], "env.noise"),
        (["controller=idm", "controller.name=pi_saturation"], "controller.name"),
        (["protocol.control_s=0.01"], "protocol.control_s"),
        (["controller.decel=[0.5,1.0,1.5]"], "controller.decel"),
        (["env.action=discrete"], "env.action"),
    ],
)
def test_bad_config_is_one_line_naming_the_key(assert_refused_in_one_line, overrides, key, tmp_path):
    assert_refused_in_one_line("experiments.evaluate", overrides, f"error: {key}", tmp_path / "run")


@pytest.mark.parametrize(
    ("module", "overrides", "key"),
    [
        ("experiments.evaluate", ["env.length=100"], "env.length"),
        ("experiments.train", ["env.lenght=230"], "env.lenght"),
        ("experiments.train", ["algo=ppo", "env.action=discrete", "algo.final_log_std=-2"], "algo.final_log_std"),
        ("experiments.train", ["algo=ppo", "env.action=discrete", "algo.init_action=0.2"], "algo.init_action"),
        ("experiments.table", ["study.train_seeds=[]"], "study.train_seeds"),
    ],
)
def test_the_command_line_exits_2_with_one_line_and_no_traceback(run_cli, module, overrides, key, tmp_path):
    result = run_cli(module, *overrides, f"hydra.run.dir={tmp_path / 'run'}")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {key}"), result.stderr
    assert "Traceback" not in result.stderr + result.stdout
    assert not (tmp_path / "run").exists()  # refused before any run started


def test_evaluate_writes_metrics_plots_and_resolved_config(run_cli, tmp_path):
    out = tmp_path / "run"
    result = run_cli(
        "experiments.evaluate", "env=ring", "controller=follower_stopper", "seed=0", f"hydra.run.dir={out}"
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    for key in (
        "saturated_velocity",
        "speed_std",
        "mean_speed",
        "collisions",
        "av_mean_abs_accel",
        "equilibrium_speed",
    ):
        assert key in metrics
    assert metrics["saturated_velocity"] == pytest.approx(4.15, abs=0.05)
    assert (out / "space_time.png").stat().st_size > 10_000
    assert (out / "velocity.png").stat().st_size > 10_000
    assert "follower_stopper" in (out / ".hydra" / "config.yaml").read_text()


def test_compare_prints_both_controllers_side_by_side(run_cli, tmp_path):
    out = tmp_path / "cmp"
    result = run_cli(
        "experiments.compare",
        "protocol.override_s=100",
        "protocol.control_s=60",
        "protocol.window_s=30",
        f"hydra.run.dir={out}",
    )
    assert result.returncode == 0, result.stderr
    assert "| metric | idm | follower_stopper |" in result.stdout
    for name in ("idm", "follower_stopper"):
        assert (out / name / "metrics.json").exists() and (out / name / "space_time.png").exists()


def test_bench_reports_both_loops_and_their_ratio(run_cli, tmp_path):
    result = run_cli("experiments.bench", "steps=300", "warmup_steps=50", f"hydra.run.dir={tmp_path / 'b'}")
    assert result.returncode == 0, result.stderr
    bench = json.loads((tmp_path / "b" / "bench.json").read_text())
    assert bench["env_steps_per_s"] > 0 and bench["bare_libsumo_steps_per_s"] > 0
    assert "ratio first env / bare libsumo" in result.stdout and "a second one" in result.stdout
    assert bench["second_env_steps_per_s"] > 0 and bench["bare_traci_steps_per_s"] > 0
    assert bench["vector_rings"] == 8 and bench["vector_ring_steps_per_s"] > 0 and "RingVectorEnv.step" in result.stdout
