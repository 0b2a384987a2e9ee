"""experiments.table env=consensus end to end on tiny budgets, and its refusal of bad values."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from experiments import subprocess_train
from experiments.studies import consensus as table_consensus
from experiments.tasks.consensus import ConsensusEnvSchema

# env.max_steps=1000 (100 s; the protocol needs about 50 s here) keeps the untrained learner's episodes short.
TINY = ["study.layouts=2", "study.avoidance_episodes=30", "study.learner_frames=400", "env.max_steps=1000"]
PROTOCOL_KEYS = [
    "seed",
    "seed+commit_side",
    "seed+formation_slots",
    "seed+leader_slowdown",
    "seed+regroup",
    "all",
    "seed_default_turn",
    "all_default_turn",
    "seed_no_fallback",
]


def test_tiny_table_writes_results_and_plots(run_cli, tmp_path: Path) -> None:
    result = run_cli("experiments.table", "env=consensus", *TINY, f"hydra.run.dir={tmp_path}")
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "results.md").read_text()
    assert "| row | success (95% CI) | collisions (episodes with any) |" in text
    for label in (
        "seed: seed 003's protocol + learnt table",
        "seed + `regroup`",
        "shared_ppo, end to end (400 frames)",
    ):
        assert f"| {label} |" in text
    assert "What the seed reports" in text
    results = json.loads((tmp_path / "results.json").read_text())
    rows = {r["row"]: r for r in results["rows"]}
    assert list(rows) == [*PROTOCOL_KEYS, "constant", "random", "untrained", "learner"]
    assert all(f"- {r['label']}: " in text for r in results["rows"])  # every row explained under the table
    for key in PROTOCOL_KEYS:
        row = rows[key]
        assert row["status"] == "ok" and row["episodes"] == 2
        assert [r["layout"] for r in row["runs"]] == [0, 1]
        assert 0.0 <= row["success_rate"] <= 1.0 and row["collisions"] >= 0
    assert rows["seed"]["flags"] == {
        "commit_side": False,
        "formation_slots": False,
        "leader_slowdown": False,
        "regroup": False,
    }
    turns = {k: sum(sum(r["turns"].values()) for r in rows[k]["runs"]) for k in PROTOCOL_KEYS}
    assert all(r["turns"]["table"] == 0 for r in rows["seed_default_turn"]["runs"])  # Q = 0: no learnt row
    assert turns["seed_default_turn"] == sum(r["turns"]["fallback"] for r in rows["seed_default_turn"]["runs"])
    assert all(r["turns"]["fallback"] == 0 for r in rows["seed_no_fallback"]["runs"])
    learner = rows["learner"]
    assert learner["status"] == "ok", learner["status"]
    assert rows["untrained"]["status"] == "ok" and rows["constant"]["episodes"] == 2
    assert [r["layout"] for r in learner["runs"]] == [0, 1]
    assert results["avoidance"]["episodes"] == 30 and results["avoidance"]["curve"]
    assert (tmp_path / "avoidance_q.npz").exists()
    for plot in ("trajectories.png", "avoidance.png"):
        assert (tmp_path / plot).stat().st_size > 5_000
    assert "wrote" in result.stdout


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("study.layouts=0", "study.layouts"),
        ("study.avoidance_episodes=0", "study.avoidance_episodes"),
        ("study.learner=dqn", "study.learner"),
        ("study.learner_frames=0", "study.learner_frames"),
        ("study.seed=-1", "study.seed"),
    ],
)
def test_bad_value_is_one_line_naming_the_key(assert_refused_in_one_line, override: str, key: str, tmp_path: Path):
    assert_refused_in_one_line("experiments.table", ["env=consensus", override], f"error: {key}", tmp_path / "run")


def test_a_failed_training_run_leaves_the_row_not_trained(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(folder: Path, overrides: list[str], label: str) -> None:
        raise RuntimeError(f"training {label} failed (exit 2): error: env: no")

    monkeypatch.setattr(subprocess_train, "train", fail)
    cfg = table_consensus.ConsensusStudySchema(layouts=1, learner="vdn")
    untrained, row = table_consensus.learner_rows(cfg, ConsensusEnvSchema(), tmp_path, print)
    assert row["status"] == untrained["status"] == "not trained: training vdn failed (exit 2): error: env: no"
    assert table_consensus.table_line(row).startswith("| vdn, end to end (200,000 frames) | not trained: training vdn")
