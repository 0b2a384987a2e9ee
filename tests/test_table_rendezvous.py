"""experiments.table env=rendezvous end to end with 2 random starts, and its refusal of bad values."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from experiments.studies.rendezvous import COLUMNS, contraction_bound, draw_starts, summarise
from robots.rendezvous import RendezvousConfig

ROWS = (
    "| fuzzy Q-iteration, triangular, γ 0.96 | interpolated, synchronise=false |",
    "| fuzzy Q-iteration, triangular, γ 0.96 | interpolated, synchronise=true (+ synchroniser) |",
    "| fuzzy Q-iteration, Gaussian, γ 0.96 | interpolated, synchronise=false |",
    "| fuzzy Q-iteration, Gaussian, γ 0.8 | interpolated, synchronise=true (+ synchroniser) |",
    "| WoLF-PHC over fuzzy Q-iteration, triangular | mixed-policy mean force, synchronise=false |",
    "| WoLF-PHC over fuzzy Q-iteration, triangular | mixed-policy mean force, synchronise=true (+ synchroniser) |",
    "| constant action: no force | synchronise=false |",
    "| random forces (rng seed 0) | synchronise=false |",
    "| untrained: triangular θ = 0 (every core's first force) | synchronise=false |",
    "| grid Q-iteration, 7×8 one-cell world |",
    "| grid Q-learning, 7×8 one-cell world |",
    "| grid Q-iteration, 42×48 one-cell world |",
    "| grid Q-iteration, 42×48×5×5 on the model |",
)


def test_contraction_bound_caps_the_iterations():
    assert contraction_bound({"first_change": 1.0, "gamma": 0.96}) == 75
    assert contraction_bound({"first_change": 1.0, "gamma": 0.8}) == 15
    assert contraction_bound({"first_change": 0.01, "gamma": 0.8}) == 1


def test_random_starts_are_seeded_and_inside_the_bounds():
    config = RendezvousConfig()
    starts = draw_starts(config, 5, 3)
    assert starts.shape == (5, 8)
    assert np.array_equal(starts, draw_starts(config, 5, 3))
    assert np.all(np.abs(starts) <= config.state_high())
    assert draw_starts(config, 0, 0).shape == (0, 8)


def test_summary_gap_counts_only_episodes_where_both_arrived():
    runs = [
        {"arrival_time_difference_s": 0.4, "final_distance_max_m": 0.1, "time_s": 4.0, "success": True},
        {"arrival_time_difference_s": float("nan"), "final_distance_max_m": 3.0, "time_s": 80.0, "success": False},
    ]
    mean = summarise(runs)
    assert mean["arrival_time_difference_s"] == pytest.approx(0.4)
    assert mean["success"] == 0.5 and mean["time_s"] == pytest.approx(42.0)
    assert summarise([]) is None


@pytest.mark.slow  # a whole study end to end: minutes on 2 cores (pytest -m slow)
def test_table_writes_rows_beside_the_seed_and_both_plots(run_cli, tmp_path: Path):
    result = run_cli("experiments.table", "env=rendezvous", "study.random_starts=2", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "results.md").read_text()
    assert "| " + " | ".join(COLUMNS) + " |" in text
    for column in ("seed's iterations", "seed's accuracy", "seed's training"):
        assert column in text
    for row in ROWS:
        assert row in text
    assert "≈330" in text and "≈250" in text and "Where we disagree with the seed:" in text
    assert "Which results show learned coordination and which the synchroniser's:" in text
    results = json.loads((tmp_path / "results.json").read_text())
    assert len(results["random_starts"]) == 2
    assert all(r["random"]["episodes"] == 2 for r in results["rows"])
    assert results["rows"][0]["iterations"] >= 1
    for name in ("paths_triangular.png", "paths_gaussian.png"):
        assert (tmp_path / name).stat().st_size > 5_000
    assert "wrote" in result.stdout


@pytest.mark.parametrize("key", ["random_starts", "seed"])
def test_negative_value_is_one_line_naming_the_key(assert_refused_in_one_line, key: str, tmp_path: Path):
    overrides = ["env=rendezvous", f"study.{key}=-1"]
    assert_refused_in_one_line("experiments.table", overrides, f"error: study.{key}", tmp_path / "run")
