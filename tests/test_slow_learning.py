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
        # DQN trains CleanRL's 500k frames: 466 s on 2 idle cores, 817 s on a loaded CI machine. This
        # check is about learning; training speed is measured by experiments.bench_train (docs/performance.md).
        timeout_s=1800,
    )
    assert result.returncode == 0, result.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["return"] >= 475, metrics


def test_ring_ppo_learns_past_its_untrained_network_and_random_to_the_best_constant(run_cli, tmp_path):
    # PPO trained on the benchmark's protocol (length drawn per episode, 75 s warm-up, the safe
    # fail-safe), scored with the trivial rows on the same evaluation seeds at 260 m. Measured
    # (docs/results/ring.md, "Why PPO stops at the best constant"): PPO learns what the best
    # constant does, a creep and a brake, and no more; training seeds 0, 1, 2 return 100 %, 99 %
    # and 94 % of the best constant's 12,630 (one ring per worker), seeds 0 and 1 101 % and 100 %
    # on 8 rings per worker. "Beats the best constant" is the open research goal.
    network = ["env.observe_density=true", "env.action_repeat=5", "algo.init_policy_scale=0.01"]
    training = [
        *network,
        "env.length_range=[220,270]",
        "env.warmup_s=75",
        "algo.gamma=0.995",
        "algo.frames_per_batch=3000",
        "algo.minibatch_size=500",
        "algo.init_log_std=-2.0",
        "algo.anneal_lr=true",
        "eval_every=60000",
        "collector.workers=1",  # 8 rings in the worker's one simulation (RingVectorEnv)
        "collector.envs_per_worker=8",
    ]

    def quoted(overrides):
        return ",".join(f"'{o}'" for o in overrides)

    rows = (
        f"{{ppo:{{label:PPO,kind:learner,name:ppo,frames:120000,overrides:[{quoted(training)}]}},"
        "c:{label:constant,kind:constant},r:{label:random,name:random_accel},"
        f"u:{{label:untrained,kind:untrained,name:ppo,init_seeds:[0],overrides:[{quoted(network)}]}}}}"
    )
    result = run_cli(
        "experiments.benchmark",
        "env=ring",
        "study.lengths=[260]",
        "study.train_seeds=[0]",
        "study.constant_accels=[0.05,0.1]",
        "~study.rows",
        f"+study.rows={rows}",
        f"hydra.run.dir={tmp_path}",
        timeout_s=1800,  # a loaded CI machine can run at half speed
    )
    assert result.returncode == 0, result.stderr
    rows_json = json.loads((tmp_path / "results.json").read_text())["rows"]

    def mean_return(runs):
        return sum(r["return"] for r in runs) / len(runs)

    learned = mean_return(rows_json["ppo"]["checkpoints"]["last"]["0"]["260.0"])
    constant = mean_return(rows_json["c"]["per_length"]["260.0"])
    random = mean_return(rows_json["r"]["per_length"]["260.0"])
    untrained = mean_return(rows_json["u"]["per_init"]["0"]["260.0"])
    assert learned > 1.5 * max(random, untrained), (learned, random, untrained)
    assert learned > 0.93 * constant, (learned, constant)
