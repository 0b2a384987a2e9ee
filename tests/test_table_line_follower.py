"""experiments.table env=line_follower end to end on tiny budgets, and its refusal of bad values."""

import json

import pytest

from experiments.studies.line_follower import converge_episode

TINY = ["study.train_episodes=3", "study.eval_episodes=1", "study.seeds=[0]"]


def test_converge_episode_is_the_first_of_a_run_of_laps():
    assert converge_episode([False, True, True, False, True, True, True], 3) == 5
    assert converge_episode([True, True], 1) == 1
    assert converge_episode([True, False, True], 2) is None


def test_tiny_tables_write_results_and_plots(run_cli, tmp_path):
    result = run_cli("experiments.table", "env=line_follower", *TINY, f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "results.md").read_text()
    for header in (
        "| Q-table | ε | α | γ | mean \\|offset\\| | seed's mean displacement | episodes to converge "
        "| seed's episodes to converge |",
        "| track | mean \\|offset\\| | seed's mean deviation | success | seed's success | lap time (s) "
        "| seed's lap time (s) |",
        "| controller | mean \\|offset\\| | seed's mean deviation | success | seed's success |",
    ):
        assert header in text
    for row in ("| 3×3 | 0 | 0.2 | 0.8 |", "| 9×9 | 0.2→0.01 | 0.4→0.05 | 0.95 |", "| figure eight |", "| PID |"):
        assert row in text
    assert "not within 3" in text  # 5 laps in a row cannot happen in 3 episodes
    results = json.loads((tmp_path / "results.json").read_text())
    assert [r["label"] for r in results["table1"]] == ["3×3", "5×5", "7×7", "9×9"]
    assert [r["track"] for r in results["table2"]] == ["circle", "oval", "eight"]
    assert [r["key"] for r in results["table3"]] == ["q_learning", "pid", "rule_based"]
    assert len(results["table1"][0]["runs"][0]["returns"]) == 3
    for size in ("3x3", "5x5", "7x7", "9x9"):
        assert (tmp_path / f"training_{size}.png").stat().st_size > 5_000
    assert "Table 3 done" in result.stdout


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("study.eval_episodes=0", "study.eval_episodes"),
        ("study.train_episodes=0", "study.train_episodes"),
        ("study.seeds=[]", "study.seeds"),
        ("study.converge_run=0", "study.converge_run"),
    ],
)
def test_bad_value_is_one_line_naming_the_key(assert_refused_in_one_line, override, key, tmp_path):
    overrides = ["env=line_follower", override]
    assert_refused_in_one_line("experiments.table", overrides, f"error: {key}", tmp_path / "run")
