"""experiments.table end to end on a cut-down table, and its refusal of bad rows."""

import csv

import pytest

SHORT = [
    "study.protocol.override_s=20",
    "study.protocol.control_s=10",
    "study.protocol.window_s=5",
    "study.eval_seeds=[100]",
]
KEEP = ("equilibrium", "idm", "constant_creep", "untrained_ppo_0", "vdn")
DROP = [
    f"~study.rows.{row}"
    for row in (
        "follower_stopper",
        "pi_saturation",
        "constant_full",
        "untrained_ppo_1",
        "untrained_ppo_2",
        "constant_creep_3",
        "constant_full_3",
        "random",
        "random_3",
        "untrained_shared_ppo_3",
        "ppo",
        "shared_ppo",
        "independent_ppo",
        "qmix",
    )
]


@pytest.mark.slow  # a whole study end to end: minutes on 2 cores (pytest -m slow)
def test_a_small_table_writes_results_plots_and_runs(run_cli, tmp_path):
    def table(frames: int):
        return run_cli(
            "experiments.table",
            "table=quick",
            *DROP,
            *SHORT,
            "study.train_seeds=[0,1]",
            f"study.rows.vdn.frames={frames}",
            "study.rows.vdn.overrides=['algo.frames_per_batch=100','algo.init_random_frames=100','algo.batch_size=4',"
            "'env.warmup_s=5']",
            f"hydra.run.dir={tmp_path}",
        )

    result = table(300)
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader(open(tmp_path / "results.csv")))
    assert [r["row"] for r in rows] == list(KEEP)
    assert rows[4]["seeds"] == "2" and rows[4]["over"] == "training seeds" and rows[4]["seed_value"] == "5.8"
    equilibrium = float(rows[0]["saturated_velocity_mean"])
    assert equilibrium == pytest.approx(4.816, abs=1e-3)  # the analytic equilibrium at 260 m
    text = (tmp_path / "results.md").read_text()
    # the row's budget as trained (the override), not the shipped row's 120k
    assert "| VDN (300 team decisions every 0.1 s, 3 accelerations -1..+1 m/s^2; seed: 1M frames" in text
    assert "| constant +0.05 m/s^2 | ring |" in text
    assert (tmp_path / "saturated_velocity.png").stat().st_size > 5_000
    for row in KEEP:
        assert (tmp_path / "rows" / row / "space_time.png").exists()
    assert (tmp_path / "runs" / "vdn" / "seed1" / "checkpoints" / "best.pt").exists()
    again = table(300)
    assert again.returncode == 0 and again.stdout.count("reusing") == 2  # finished runs are not trained again
    other = table(400)  # a run of other settings is neither reused nor overwritten
    assert (
        other.returncode == 2
        and other.stderr.startswith("error: study.rows.vdn: ")
        and "frames: 300 -> 400" in other.stderr
    )


@pytest.mark.parametrize(
    ("overrides", "start"),
    [
        (["study.rows.vdn.frames=0"], "error: study.rows.vdn.frames: must be >= 1"),
        (["study.rows.vdn.name=nope"], "error: study.rows.vdn.name: must be a learner"),
        (["study.rows.vdn.overrides=['algo.lr=-1']"], "error: algo.lr: must be > 0"),
        (["study.rows.idm.kind=magic"], "error: study.rows.idm.kind: must be one of equilibrium, controller, learner"),
        (["study.checkpoint=first"], "error: study.checkpoint: must be one of best, last"),
        (["study.train_seeds=[]"], "error: study.train_seeds: needs seeds >= 0"),
        (["study.eval_seeds=[2,100]"], "error: study.eval_seeds: must be disjoint from study.train_seeds"),
    ],
)
def test_bad_table_config_gets_one_line(assert_refused_in_one_line, overrides, start, tmp_path):
    assert_refused_in_one_line("experiments.table", overrides, start, tmp_path / "run")


def test_each_cell_is_the_mean_and_the_half_width_of_its_95_percent_interval():
    from experiments.studies.ring_table import cell, summarise

    runs = [{"return": 1.0, "saturated_velocity": 4.0}, {"return": 2.0}, {"return": 3.0}]
    row = summarise(runs)
    assert row["return_mean"] == pytest.approx(2.0)
    assert row["return_ci95"] == pytest.approx(4.3027 / 3**0.5, rel=1e-4)  # t(0.975, 2) * s / sqrt(n), s = 1
    assert cell(row, "return", ".1f") == "2.0 ± 2.5"
    assert cell(row, "saturated_velocity", ".3f") == "4.000"  # one value: no interval
    assert cell(row, "fuel_l_per_100km", ".2f") == "—"  # no values
