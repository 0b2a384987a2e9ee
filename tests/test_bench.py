"""The throughput commands: the vehicle-count sweep and the training benchmark, run with tiny budgets."""

import json
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest


@pytest.mark.parametrize(
    ("overrides", "start"),
    [
        (["env=warehouse", "scaling=true"], "error: scaling: env=warehouse has no vehicle-count sweep"),
        (["env=ring", "scaling=true", "vehicles=[0,22]"], "error: vehicles"),
        (["env=ring", "vector_rings=0"], "error: vector_rings: must be >= 1"),
    ],
)
def test_bad_sweeps_are_refused_in_one_line(assert_refused_in_one_line, tmp_path, overrides, start):
    assert_refused_in_one_line("experiments.bench", overrides, start, tmp_path / "run")


def test_ring_sweep_times_env_and_bare_loop_at_each_count_with_the_density_kept(run_cli, tmp_path):
    args = ["env=ring", "scaling=true", "vehicles=[22,44]", "steps=200", "warmup_steps=10"]
    result = run_cli("experiments.bench", *args, f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    rows = json.loads((tmp_path / "scaling.json").read_text())
    assert {(r["series"], r["vehicles"]) for r in rows} == {
        (series, n)
        for series in (
            "RingEnv.step",
            "RingEnv.step, no info (training)",
            "bare libsumo loop",
            "RingVectorEnv, rings of 22",  # 1 and 2 rings of 22 in one simulation
        )
        for n in (22, 44)
    }
    assert {r["vehicles"]: r["length_m"] for r in rows} == {22: 260.0, 44: 520.0}
    assert all(r["steps_per_s"] > 0 and r["simulated_s_per_s"] == pytest.approx(r["steps_per_s"] * 0.1) for r in rows)
    assert (tmp_path / "scaling.png").stat().st_size > 10_000 and "| bare libsumo loop | 44 |" in result.stdout


@pytest.fixture
def short_scratch_dir() -> Iterator[Path]:
    # multiprocessing puts its forkserver socket under TMPDIR, and an AF_UNIX path may hold only
    # 107 bytes: a folder inside tmp_path (/tmp/pytest-of-USER/pytest-NNN/popen-gwN/test_...) is too long
    scratch = Path(tempfile.mkdtemp(prefix="tmarl-scratch-"))
    yield scratch
    shutil.rmtree(scratch, ignore_errors=True)


def test_bench_train_times_a_learner_beside_its_env_and_sb3(run_cli, tmp_path, monkeypatch, short_scratch_dir):
    scratch = short_scratch_dir
    monkeypatch.setenv("TMPDIR", str(scratch))  # where SB3's default logger would leave a folder per run
    args = [
        "algos=[ppo]",
        "workers=[1]",
        "envs_per_worker=[2]",
        "seconds=0.2",
        "env_seconds=0.2",
        "algo_overrides.ppo=['algo.frames_per_batch=200','algo.minibatch_size=100','env.warmup_s=1']",
    ]
    result = run_cli("experiments.bench_train", *args, f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    timed = json.loads((tmp_path / "bench_train.json").read_text())
    ppo = timed["rows"]["ppo"]
    assert ppo["env_frames_per_s"] > 0 and ppo["cells"]["1 worker"] > 0 and ppo["cells"]["1 worker x 2 envs"] > 0
    assert set(ppo["update_share"]) == set(ppo["cells"]) and all(0 < u < 1 for u in ppo["update_share"].values())
    one, two = timed["sb3_ppo"]["1 worker"], timed["sb3_ppo"]["1 worker x 2 envs"]
    assert (one["envs"], one["n_steps"], two["envs"], two["n_steps"]) == (1, 200, 2, 100)  # the same batch
    assert one["frames_per_s"] > 0 and two["frames_per_s"] > 0
    assert "tmarl PPO / SB3 on the same envs" in result.stdout and "1 worker x 2 envs" in result.stdout
    assert not list(scratch.glob("SB3-*")), "the benchmark leaves nothing in the temp folder"


def test_a_bench_train_cell_times_training_not_the_collection_before_the_first_update(run_cli, tmp_path):
    # VDN updates only once its replay holds 4 x batch_size x seq_len frames (1,280 here), after
    # several of these 200-frame batches: a window from the first batch on would time collection alone
    args = [
        "algos=[vdn]",
        "workers=[1]",
        "envs_per_worker=[]",
        "overlapped_algos=[]",
        "seconds=0.5",
        "env_seconds=0.2",
        "sb3=false",
        "algo_overrides.vdn=['algo.frames_per_batch=200','algo.init_random_frames=200','env.warmup_s=1']",
    ]
    result = run_cli("experiments.bench_train", *args, f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    vdn = json.loads((tmp_path / "bench_train.json").read_text())["rows"]["vdn"]
    assert vdn["cells"]["1 worker"] > 0 and vdn["update_share"]["1 worker"] > 0.05


def test_highway_bench_reports_the_best_of_alternating_runs_and_the_ratio_to_highway_v0(run_cli, tmp_path):
    result = run_cli("experiments.bench", "env=highway", "steps=300", "repeats=2", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    timed = json.loads((tmp_path / "bench.json").read_text())
    runs = timed["runs_steps_per_s"]
    assert {name: len(values) for name, values in runs.items()} == {"sumo": 2, "highway_env": 2, "stock_highway_v0": 2}
    for name in ("sumo", "highway_env", "stock_highway_v0"):
        assert timed[name]["steps_per_s"] == max(runs[name]) > 0
    ratio = timed["sumo"]["simulated_s_per_s"] / timed["stock_highway_v0"]["simulated_s_per_s"]
    assert timed["ratio_sumo_over_highway_v0_simulated_s"] == pytest.approx(ratio)
    assert f"ratio SUMO / highway-v0, simulated s per wall s: {ratio:.0f}x" in result.stdout
    assert result.stdout.count("  run ") == 2


def test_the_env_alone_in_two_processes_at_once_gives_each_its_own_rate():
    from hydra import compose, initialize_config_module

    from experiments import configs, schema
    from experiments.env_rate import env_frames_per_second_at_once

    schema.register(*configs.schemas())
    with initialize_config_module("experiments.conf", version_base="1.3"):
        cfg = compose("train", overrides=["env=ring", "algo=ppo", "env.warmup_s=1"])
    rates = env_frames_per_second_at_once(cfg.env, 2, 1.0, 0)
    assert len(rates) == 2 and all(rate > 100 for rate in rates)


def test_the_training_table_sets_two_workers_beside_the_env_alone_in_two_processes(capsys):
    from omegaconf import OmegaConf

    from experiments.bench_train import print_table

    cfg = OmegaConf.create({"workers": [1, 2], "envs_per_worker": [], "batched_algos": [], "overlapped_algos": []})
    rows = {
        "dqn": {
            "env": "ring",
            "env_frames_per_s": 1000.0,
            "env_frames_per_s_at_once": [990.0, 1010.0],
            "cells": {"1 worker": 100.0, "2 workers": 150.0},
            "update_share": {"1 worker": 0.5, "2 workers": 0.7},
        }
    }
    print_table(cfg, rows, {})
    header, _, line = capsys.readouterr().out.strip().splitlines()
    assert header.endswith("| 2 workers ÷ 1 worker | env in 2 processes ÷ env | most by 1 worker's update share |")
    # half the time updating: 2 workers halve only the other half, at most 1 / (0.5 + 0.25) = 1.33x
    assert line == "| dqn | ring | 1000 | 100 | 150 | 0.10 | 0.15 | 1.50x | 2.00x | 1.33x |"


def test_the_envs_rate_is_never_below_what_each_of_several_processes_stepped_at_once():
    from experiments.bench_train import env_rate_taken

    assert env_rate_taken(1000.0, [900.0, 950.0]) == 1000.0  # two processes, each a little slower: as timed
    assert env_rate_taken(600.0, [1000.0, 1100.0]) == 1050.0  # the one process was timed in a slow moment


def test_the_workers_bound_splits_only_the_collection_among_them():
    from experiments.bench_train import CellTiming

    assert CellTiming(100.0, 0.0).bound_with(2) == 2.0  # no update: the collection alone, twice as fast
    assert CellTiming(100.0, 1.0).bound_with(4) == 1.0  # all update: more workers give nothing
    assert CellTiming(100.0, 0.2).bound_with(4, timed_workers=2) == pytest.approx(1 / (0.2 + 0.8 / 2))


def test_highway_sweep_times_both_backends_and_highway_v0(run_cli, tmp_path):
    args = ["env=highway", "scaling=true", "vehicles=[6]", "steps=200", "repeats=2", f"hydra.run.dir={tmp_path}"]
    result = run_cli("experiments.bench", *args)
    assert result.returncode == 0, result.stderr
    rows = json.loads((tmp_path / "scaling.json").read_text())
    assert [(r["series"], r["vehicles"]) for r in rows] == [
        ("SUMO backend", 6),
        ("highway-env backend", 6),
        ("highway-v0 (its defaults, 1 s steps)", 50),
    ]
    assert all(r["steps_per_s"] > 0 for r in rows) and (tmp_path / "scaling.png").stat().st_size > 10_000


def test_the_off_policy_algos_get_their_batched_cells_again_overlapped():
    from omegaconf import OmegaConf

    from experiments.bench_train import cell_name, layouts

    cfg = OmegaConf.create(
        {"workers": [1, 2], "envs_per_worker": [8], "batched_algos": ["dqn", "ppo"], "overlapped_algos": ["dqn"]}
    )
    assert [cell_name(*cell) for cell in layouts(cfg, "dqn")] == [
        "1 worker",
        "2 workers",
        "1 worker x 8 envs",
        "1 worker x 8 envs, overlapped",
    ]
    assert (1, 8, True) not in layouts(cfg, "ppo")
