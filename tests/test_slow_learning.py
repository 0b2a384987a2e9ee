"""Long learning checks: `.venv/bin/python -m pytest -m slow`. Each takes a few minutes on 2 cores."""

import json

import pytest

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("algo", ["dqn", "ppo"])
def test_cartpole_reaches_475(run_cli, algo, tmp_path):
    # The tuned defaults (conf/tuned/cartpole_<algo>.yaml), scored greedily over 10 seeds.
    result = run_cli(
        "experiments.train",
        "env=cartpole",
        f"algo={algo}",
        "progress=false",
        "final_eval_seeds=[0,1,2,3,4,5,6,7,8,9]",
        f"hydra.run.dir={tmp_path}",
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["return"] >= 475, metrics
    # DQN trains CleanRL's 500k frames (466 s on 2 cores in CI); PPO trains in under 300 s
    assert metrics["train_wall_s"] < {"dqn": 600, "ppo": 300}[algo], metrics["train_wall_s"]
