"""Sweeps on Hydra's own plugins: the joblib launcher runs seeds side by side, Optuna searches, typos stop a sweep."""

from __future__ import annotations

import json

import yaml

TINY = ["env=cartpole", "algo=dqn", "frames=600", "algo.frames_per_batch=100", "algo.init_random_frames=100"]
QUIET = ["eval_every=1000000", "final_eval_seeds=[0]", "progress=false"]


def test_a_joblib_sweep_trains_every_seed_in_its_own_job(run_cli, tmp_path):
    result = run_cli(
        "experiments.train", "-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", *TINY, *QUIET,
        "seed=0,1", f"hydra.sweep.dir={tmp_path}", "hydra.sweep.subdir=seed${seed}",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    seeds = [json.loads((tmp_path / f"seed{k}" / "metrics.json").read_text())["seed"] for k in (0, 1)]
    assert seeds == [0, 1]


def test_the_optuna_sweeper_searches_and_reports_the_best_value(run_cli, tmp_path):
    result = run_cli(
        "experiments.train", "-m", "hydra/sweeper=optuna", "hydra.sweeper.n_trials=2",
        "hydra.sweeper.direction=maximize", "algo.lr=tag(log, interval(1e-4, 1e-2))", *TINY, *QUIET,
        f"hydra.sweep.dir={tmp_path}",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    best = yaml.safe_load((tmp_path / "optimization_results.yaml").read_text())
    assert 1e-4 <= best["best_params"]["algo.lr"] <= 1e-2 and best["best_value"] > 0


def test_a_bad_value_stops_a_sweep_before_any_job(run_cli, tmp_path):
    result = run_cli("experiments.train", "-m", *TINY, "seed=0,1", "algo.lr=-1", f"hydra.sweep.dir={tmp_path}")
    assert result.returncode == 2 and result.stderr.strip() == "error: algo.lr: must be > 0 (got -1.0)"
    assert not tmp_path.exists() or not any(tmp_path.iterdir())
