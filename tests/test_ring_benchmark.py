"""The honest ring benchmark's parts: the safe fail-safe, the traffic metrics, the trivial baselines."""

import json
import subprocess

import numpy as np
import pytest
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf

from controllers import ConstantAccel, FollowerStopper, IDMController, IDMParams
from experiments import benchmark, cli, configs, schema
from experiments.studies.ring_benchmark_report import save_results, summary_lines
from experiments.table import STUDIES
from experiments.tasks.ring_describe import training_text
from experiments.tasks.ring_protocol import av_time_headways, protocol_overrides, ring_metrics, run_episode
from sumo_nets.ring import RingEnv

PROTOCOL = protocol_overrides(override_s=300.0, control_s=200.0)


def evaluate(policy, **env_kwargs):
    env = RingEnv(**(PROTOCOL | env_kwargs))
    try:
        trajectory = run_episode(env, policy, seed=0)
    finally:
        env.close()
    return ring_metrics(trajectory, window_s=100.0, idm=IDMParams(), vehicle_length=5.0), trajectory


@pytest.fixture(scope="module")
def waves():
    return evaluate(IDMController(max_accel=1.0), length=260.0)[0]


@pytest.fixture(scope="module")
def damped():
    return evaluate(FollowerStopper(), length=260.0)


def test_damping_the_wave_saves_fuel_and_raises_throughput(waves, damped):
    metrics, _ = damped
    assert metrics["fuel_l_per_100km"] < 0.85 * waves["fuel_l_per_100km"]
    assert metrics["throughput"] > waves["throughput"]
    assert metrics["stopped_fraction"] < waves["stopped_fraction"]
    assert 0 < metrics["fuel_l_per_h"] and 0 < metrics["av_fuel_l_per_100km"]


def test_time_headway_metric_matches_the_trajectory(damped):
    metrics, trajectory = damped
    times, headway = av_time_headways(trajectory, 5.0)
    assert len(times) == 2000 and np.nanmin(headway) == pytest.approx(metrics["av_min_time_headway_control"])
    assert metrics["av_min_time_headway_control"] >= 1.0  # the default fail-safe's floor


def test_the_seeds_failsafe_lets_a_creeping_constant_tailgate_and_the_default_does_not():
    seed_rule, _ = evaluate(ConstantAccel(0.05), length=260.0, failsafe="seed")
    safe, _ = evaluate(ConstantAccel(0.05), length=260.0)
    assert seed_rule["av_min_time_headway"] < 0.6  # the AV closes to about 1.5 m at 4.8 m/s
    assert safe["av_min_time_headway"] >= 1.0
    assert seed_rule["collisions"] == safe["collisions"] == 0


def test_constant_and_untrained_controllers_through_the_cli(run_cli, tmp_path):
    result = run_cli(
        "experiments.evaluate",
        "env=ring",
        "controller=untrained",
        "controller.init_seed=1",
        "protocol.override_s=30",
        "protocol.control_s=20",
        "protocol.window_s=10",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert {"fuel_l_per_100km", "av_min_time_headway", "min_time_to_collision", "throughput"} <= set(metrics)


@pytest.mark.parametrize(
    ("module", "overrides", "start"),
    [
        (
            "experiments.evaluate",
            ["env=ring", "controller=constant_accel", "controller.accel=2"],
            "error: controller.accel",
        ),
        (
            "experiments.evaluate",
            ["env=ring", "controller=untrained", "controller.algo=nope"],
            "error: controller.algo",
        ),
        ("experiments.evaluate", ["env=ring", "controller=idm", "env.failsafe=maybe"], "error: env.failsafe"),
        ("experiments.evaluate", ["env=ring", "controller=constant_speed"], "error: env.action"),
        (
            "experiments.evaluate",
            ["env=ring", "env.action=speed", "controller=constant_speed", "controller.speed=20"],
            "error: controller.speed",
        ),
        ("experiments.evaluate", ["env=ring", "env.action=speed", "controller=pi_saturation"], "error: env.action"),
        ("experiments.evaluate", ["env=ring", "controller=constant_offset"], "error: env.action"),
        (
            "experiments.evaluate",
            ["env=ring", "env.action=speed_offset", "controller=constant_offset"],
            "error: env.observe_speed_average_s",
        ),
        (
            "experiments.evaluate",
            [
                "env=ring",
                "env.action=speed_offset",
                "env.observe_speed_average_s=10",
                "controller=constant_offset",
                "controller.offset=2",
            ],
            "error: controller.offset",
        ),
        (
            "experiments.evaluate",
            [
                "env=ring",
                "env.action=catch_up_gain",
                "env.observe_speed_average_s=10",
                "controller=constant_gain",
                "controller.gain=2",
            ],
            "error: controller.gain",
        ),
        ("experiments.evaluate", ["env=ring", "controller=constant_gain"], "error: env.action"),
        ("experiments.benchmark", ["env=ring", "study.selection_seeds=[100]"], "error: study.selection_seeds"),
        ("experiments.benchmark", ["env=ring", "study.lengths=[100]"], "error: study.lengths"),
        ("experiments.benchmark", ["env=ring", "study.train_seeds=[0,1000]"], "error: study.train_seeds"),
        (
            "experiments.benchmark",
            ["env=ring", "study.rows.ppo_offset.train_seeds=[3,100]"],
            "error: study.rows.ppo_offset.train_seeds: must be disjoint from study.eval_seeds",
        ),
        ("experiments.benchmark", ["env=warehouse"], "error: env: env=warehouse has no benchmark"),
        (
            "experiments.benchmark",
            [
                "env=ring",
                "~study.rows",
                "+study.rows={c:{label:c,kind:constant,env_overrides:['env.action=discrete']}}",
            ],
            "error: env.action",
        ),
        (
            "experiments.benchmark",
            [
                "env=ring",
                "study.constant_offsets=[3.0]",
                "~study.rows",
                "+study.rows={c:{label:c,kind:constant,env_overrides:"
                "['env.action=speed_offset','env.observe_speed_average_s=10']}}",
            ],
            "error: study.constant_offsets",
        ),
        (
            "experiments.benchmark",
            [
                "env=ring",
                "study.constant_gains=[-0.5]",
                "~study.rows",
                "+study.rows={c:{label:c,kind:constant,env_overrides:"
                "['env.action=catch_up_gain','env.observe_speed_average_s=10']}}",
            ],
            "error: study.constant_gains",
        ),
        (
            "experiments.benchmark",
            [
                "env=ring",
                "~study.rows",
                "+study.rows={c:{label:c,kind:constant,constants:[-0.5,3.0],env_overrides:"
                "['env.action=speed_offset','env.observe_speed_average_s=10','env.offset_catch_up_gain=0.75']}}",
            ],
            "error: study.rows.c.constants",
        ),
    ],
)
def test_bad_benchmark_config_is_one_line(assert_refused_in_one_line, module, overrides, start, tmp_path):
    assert_refused_in_one_line(module, overrides, start, tmp_path / "run")


@pytest.mark.parametrize("env", sorted(p.stem for p in (STUDIES.parent / "benchmark").glob("*.yaml")))
def test_every_shipped_benchmark_passes_its_own_checks(env):
    # Every row's env, controller and sweep values, e.g. a constant sweep inside its row's action range.
    schema.register(*configs.schemas())
    assert cli.precheck("benchmark", [f"env={env}"], benchmark.check) is None


def test_benchmark_scores_every_kind_of_row_at_every_length(run_cli, tmp_path):
    rows = (
        "{follower_stopper:{label:FS,name:follower_stopper},oracle:{label:FS oracle,kind:follower_stopper_oracle},"
        "c:{label:best constant,kind:constant},u:{label:PPO untrained,kind:untrained,name:ppo,init_seeds:[0,1]},"
        "c3:{label:3 AVs constant,kind:constant,env:ring_multi},"
        "co3:{label:3 AVs offset,kind:constant,env:ring_multi,"
        "env_overrides:['env.action=speed_offset','env.observe_speed_average_s=10']},"
        "cg:{label:catch-up gain,kind:constant,"
        "env_overrides:['env.action=catch_up_gain','env.observe_speed_average_s=10']},"
        "cr:{label:offset on the rule,kind:constant,constants:[-0.1,0.0],env_overrides:"
        "['env.action=speed_offset','env.observe_speed_average_s=10','env.offset_catch_up_gain=0.75']}}"
    )
    result = run_cli(
        "experiments.benchmark",
        "env=ring",
        "study.lengths=[230,260]",
        "study.eval_seeds=[100,101]",
        "study.selection_seeds=[1000]",
        "study.constant_accels=[0.05,1.0]",
        "study.constant_offsets=[0.25,0.5]",
        "study.constant_gains=[0.5,0.75]",
        "study.oracle_fractions=[0.9,1.0]",
        "study.protocol.override_s=60",
        "study.protocol.control_s=40",
        "study.protocol.window_s=20",
        "~study.rows",
        f"+study.rows={rows}",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "results.md").read_text()
    for line in (
        "| FS | 2 evaluation seeds |",
        "| PPO untrained, init 1 (an acceleration in [-1, 1] m/s^2) |",
        "| 3 AVs constant [accel +",
        "| 3 AVs offset [offset +0.",
        "| catch-up gain [gain +",
    ):
        assert line in text, line
    assert "| FS oracle [U per length {230.0: " in text and "Total wall time" in text
    assert text.index("### means over the lengths") < text.index("### control-phase return")
    assert (tmp_path / "lengths.png").exists() and (tmp_path / "headway.png").exists()
    rows_json = json.loads((tmp_path / "results.json").read_text())["rows"]
    assert set(rows_json["u"]["per_init"]) == {"0", "1"}
    sweep = rows_json["cg"]["selection_returns"]  # what the constant's sweep saw, every value
    assert set(sweep) == {"0.5", "0.75"} and rows_json["cg"]["chosen"] == f"gain +{max(sweep, key=sweep.get)} m/s"
    assert set(rows_json["cr"]["selection_returns"]) == {"-0.1", "0"}  # the row's own constants, not the study's
    # an offset of 0 on the rule drives as the catch-up gain 0.75
    assert rows_json["cr"]["selection_returns"]["0"] == pytest.approx(sweep["0.75"], rel=1e-9)

    # The report again from results.json alone, running nothing: the same text, then without a removed row
    for name in ("results.md", "lengths.png", "headway.png"):
        (tmp_path / name).unlink()
    run_overrides = (tmp_path / ".hydra" / "overrides.yaml").read_text()
    again = run_cli("experiments.benchmark", "env=ring", "study.report_only=true", f"hydra.run.dir={tmp_path}")
    assert again.returncode == 0, again.stderr
    assert "running nothing" in again.stdout and " at 230 m: " not in again.stdout  # no episode's progress line
    assert (tmp_path / "results.md").read_text() == text
    assert (tmp_path / "lengths.png").exists() and (tmp_path / "headway.png").exists()
    # a row of the shipped config, so that Hydra can remove it
    drop = "~study.rows.follower_stopper"
    fewer = run_cli("experiments.benchmark", "env=ring", "study.report_only=true", drop, f"hydra.run.dir={tmp_path}")
    assert fewer.returncode == 0, fewer.stderr
    report = (tmp_path / "results.md").read_text()
    assert "| FS | " not in report and "| FS oracle [U" in report
    assert (tmp_path / ".hydra" / "overrides.yaml").read_text() == run_overrides  # the runs' config, kept


def test_report_only_without_a_results_json_is_refused_in_one_line(run_cli, tmp_path):
    result = run_cli("experiments.benchmark", "env=ring", "study.report_only=true", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 2 and result.stderr.strip().count("\n") == 0, result.stderr
    assert result.stderr.startswith("error: study.report_only") and "results.json" in result.stderr


def test_report_only_that_removes_every_row_is_refused_in_one_line(run_cli, tmp_path):
    schema.register(*configs.schemas())
    with initialize_config_module("experiments.conf", version_base="1.3"):
        study_config = OmegaConf.to_container(compose("benchmark", overrides=["env=ring"]).study)
    save_results(tmp_path / "results.json", study_config, {"idm": {"label": "IDM only"}}, {}, None, 1.0)
    result = run_cli(
        "experiments.benchmark", "env=ring", "study.report_only=true", "~study.rows", f"hydra.run.dir={tmp_path}"
    )
    assert result.returncode == 2 and result.stderr.strip().count("\n") == 0, result.stderr
    assert result.stderr.startswith("error: study.rows: leaves none of the rows")


def test_a_learner_row_chooses_best_pt_over_the_lengths_and_reuses_only_a_run_of_the_same_settings(run_cli, tmp_path):
    def benchmark(frames: int) -> subprocess.CompletedProcess:
        row = (
            f"{{p:{{label:PPO,kind:learner,name:ppo,frames:{frames},"
            "overrides:['algo.frames_per_batch=200','algo.minibatch_size=100','env.warmup_s=5','eval_every=200']}}"
        )
        return run_cli(
            "experiments.benchmark",
            "env=ring",
            "study.lengths=[230,260]",
            "study.eval_seeds=[100]",
            "study.selection_seeds=[1000]",
            "study.train_seeds=[0]",
            "study.protocol.override_s=20",
            "study.protocol.control_s=20",
            "study.protocol.window_s=10",
            "~study.rows",
            f"+study.rows={row}",
            f"hydra.run.dir={tmp_path}",
        )

    first = benchmark(400)
    assert first.returncode == 0, first.stderr
    run = tmp_path / "runs" / "p" / "seed0"
    saved = OmegaConf.load(run / ".hydra" / "config.yaml")
    assert list(saved.env.eval_lengths) == [230.0, 260.0] and list(saved.eval_seeds) == [1000]
    curve = json.loads((run / "curve.json").read_text())
    assert curve and all(point["length"] == pytest.approx(245.0) for point in curve)  # the mean of both lengths
    assert (
        "| PPO, last.pt (400 decisions every 0.1 s, an acceleration in [-1, 1] m/s^2) |"
        in (tmp_path / "results.md").read_text()
    )
    again = benchmark(400)
    assert again.returncode == 0 and "p seed 0: reusing" in again.stdout + again.stderr
    other = benchmark(600)
    assert other.returncode == 2
    assert other.stderr.startswith("error: study.rows.p: ") and "frames: 400 -> 600" in other.stderr
    assert len(other.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("overrides", "text"),
    [
        (["algo=ppo", "env=ring"], "120k decisions every 0.1 s, an acceleration in [-1, 1] m/s^2"),
        (
            [
                "algo=vdn",
                "env=ring_multi",
                "env.action=discrete_speed_offset",
                "env.discrete_levels=5",
                "env.observe_speed_average_s=10",
                "env.min_speed_offset=0.5",
                "env.max_speed_offset=1.5",
                "env.action_repeat=5",
            ],
            "120k team decisions every 0.5 s, 5 speed offsets +0.5..+1.5 m/s on the AV's 10 s mean speed",
        ),
        (
            [
                "algo=ppo",
                "env=ring",
                "env.action=catch_up_gain",
                "env.observe_speed_average_s=10",
                "env.max_catch_up_gain=4",
            ],
            "120k decisions every 0.1 s, a catch-up gain in [0, 4] m/s on the AV's 10 s mean speed",
        ),
    ],
)
def test_a_learned_rows_budget_and_action_set_are_read_from_its_composed_env(overrides, text):
    # A user's override of the action set reaches the table, not the hand-written note.
    schema.register(*configs.schemas())
    with initialize_config_module("experiments.conf", version_base="1.3"):
        _, env = configs.env_config(compose("train", overrides=overrides).env)
    assert training_text(env, 120_000) == text


def synthetic_run(ret: float, headway: float, num_avs: int = 1) -> dict:
    return {
        "return": ret,
        "saturated_velocity": ret / 100,
        "speed_std": 0.1,
        "fuel_l_per_100km": 15.0,
        "av_fuel_l_per_100km": 16.0,
        "fuel_l_per_h": 0.9,
        "av_min_time_headway_control": headway,
        "min_time_to_collision": None,
        "collisions": 0,
        "num_avs": num_avs,
    }


def test_the_paired_difference_finds_a_gain_that_the_evaluation_seeds_spread_hides():
    # the evaluation seeds differ a lot (a hard seed, an easy one, ...), and the learner gains 20 on every
    # one of them: the two rows' intervals overlap, the paired difference's stays above 0
    lengths = [220.0, 270.0]
    seed_level = [900.0, 1000.0, 1100.0, 950.0, 1050.0]
    rule = {L: [synthetic_run(r, 1.5) for r in seed_level] for L in lengths}

    def learner(label: str, gain_per_training_seed: list[float]) -> dict:
        seeds = {
            s: {L: [synthetic_run(r + g, 1.5) for r in seed_level] for L in lengths}
            for s, g in enumerate(gain_per_training_seed)
        }
        return {"label": label, "kind": "learner", "over": "training seeds", "checkpoints": {"last": seeds}}

    results = {
        "rule": {"label": "rule", "kind": "constant", "trivial": True, "over": "evaluation seeds", "per_length": rule},
        "gain": learner("gain", [18.0, 20.0, 22.0]),
        "noise": learner("noise", [-30.0, 5.0, 40.0]),
    }
    text = "\n".join(summary_lines(results, lengths))
    lines = {line.split(" | ")[0].removeprefix("| "): line for line in text.splitlines() if line.startswith("| ")}
    assert "+2.0 % against rule (1000): above, the intervals overlap |" in lines["gain, last.pt"]
    assert lines["gain, last.pt"].endswith("| +20 ± 5, the interval above 0 |")
    assert "the interval holds 0 |" in lines["noise, last.pt"]


def test_the_summary_sets_each_learned_row_against_the_best_trivial_row_with_as_many_avs():
    lengths = [220.0, 270.0]

    def controller(label, returns, trivial, num_avs=1):
        per_length = {L: [synthetic_run(r + 2 * k, 1.5 + k, num_avs) for r in returns] for k, L in enumerate(lengths)}
        kind = "constant" if trivial else "controller"
        return {"label": label, "kind": kind, "trivial": trivial, "over": "evaluation seeds", "per_length": per_length}

    def learner(label, returns, num_avs=1):
        seeds = {s: {L: [synthetic_run(r, 1.2, num_avs)] * 2 for L in lengths} for s, r in enumerate(returns)}
        return {"label": label, "kind": "learner", "over": "training seeds", "checkpoints": {"last": seeds}}

    results = {
        "pi": controller("PI", [500, 510, 520], trivial=False),  # stronger, but not trivial
        "c": controller("constant", [100, 102, 98], trivial=True) | {"chosen": "accel +0.05 m/s^2"},
        "u": controller("untrained", [150, 150, 150], trivial=True),
        "good": learner("good", [200, 205, 210]),
        "close": learner("close", [140, 160, 175]),
        "bad": learner("bad", [120, 130, 140]),
        "three": learner("3 AVs", [200, 210, 220], num_avs=3),
    }
    text = "\n".join(summary_lines(results, lengths))
    lines = {line.split(" | ")[0].removeprefix("| "): line for line in text.splitlines() if line.startswith("| ")}
    assert "| +35.8 % against untrained (151): above, the intervals apart |" in lines["good, last.pt"]
    assert "against untrained (151): above, the intervals overlap |" in lines["close, last.pt"]
    assert "| -13.9 % against untrained (151): below |" in lines["bad, last.pt"]
    assert lines["3 AVs, last.pt"].endswith("| no trivial row with as many AVs |  |")
    # these learners ran 2 evaluation seeds and the trivial rows 3: nothing to pair
    assert lines["good, last.pt"].endswith("| — (other evaluation seeds) |")
    # every return is the mean over the lengths (each controller unit: r at 220 m, r + 2 at 270 m), the
    # lowest headway the lowest of any run, and a controller row has no verdict
    constant = lines["constant [accel +0.05 m/s^2]"]  # a constant row's label says which constant it chose
    assert constant.startswith("| constant [accel +0.05 m/s^2] | 3 evaluation seeds | 101 ± ")
    assert "| 15.00 | 16.00 | 0.900 | 1.50 | — | 0 |  |  |" in constant  # fuel per distance and per hour
