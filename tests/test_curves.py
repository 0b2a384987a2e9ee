"""experiments.curves: several algorithms x seeds, their learning curves, and reuse of finished runs."""

import json

import pytest

TINY = [
    "algos=[dqn,dueling_dqn]",
    "seeds=[0]",
    "frames=800",
    "eval_seeds=[0]",
    "overrides=['collector.workers=1','eval_every=800','eval_seeds=[1000]','algo.init_random_frames=200']",
]


@pytest.mark.slow  # a whole study end to end: minutes on 2 cores (pytest -m slow)
def test_curves_train_plot_summarise_and_reuse(run_cli, tmp_path):
    out = tmp_path / "curves"
    first = run_cli("experiments.curves", *TINY, f"hydra.run.dir={out}")
    assert first.returncode == 0, first.stderr
    assert (out / "average_reward.png").stat().st_size > 5_000 and (out / "collisions.png").stat().st_size > 5_000
    summary = json.loads((out / "results.json").read_text())
    assert set(summary["results"]) == {"dqn", "dueling_dqn"}
    curve = summary["curves"]["dqn"][0]
    assert len(curve["collisions"]) == len(summary["grid"]) and curve["episodes"] >= 1
    assert curve["collisions"] == sorted(curve["collisions"])  # cumulative
    assert "Ordering by average reward" in (out / "results.md").read_text()
    again = run_cli("experiments.curves", *TINY, f"hydra.run.dir={out}")
    assert again.returncode == 0 and again.stdout.count("reusing") == 2


def test_curves_refuse_bad_config_in_one_line(assert_refused_in_one_line, tmp_path):
    for overrides, start in (
        (["algos=[]"], "error: algos"),
        (["algos=[qmix]"], "error: env"),
        (["algos=[dqn_typo]"], "error: algo=dqn_typo"),
        (["frames=0"], "error: frames"),
    ):
        assert_refused_in_one_line("experiments.curves", overrides, start, tmp_path / "run")
