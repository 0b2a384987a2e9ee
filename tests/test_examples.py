"""The client examples (examples/) run as a user runs them, with tiny budgets."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True, text=True, timeout=600)


def test_sb3_ppo_trains_on_the_ring_with_an_eval_callback():
    budget = ["--timesteps", "512", "--n-steps", "128", "--eval-every", "256", "--horizon-s", "10"]
    result = run("sb3_ppo_ring.py", *budget)
    assert result.returncode == 0, result.stderr
    assert "trained 512 steps; last evaluation return" in result.stdout


def test_torchrl_pettingzoo_wrapper_takes_the_multi_av_ring():
    result = run("torchrl_pettingzoo_ring.py", "--steps", "30")
    assert result.returncode == 0, result.stderr
    assert "group ['av']: 30 steps, reward shape (30, 3, 1)" in result.stdout


@pytest.mark.parametrize("mode", ["rings", "sync", "async"])
def test_gymnasium_vector_env_over_the_ring(mode):
    result = run("gymnasium_vector_ring.py", "--envs", "3", "--mode", mode, "--steps", "30")
    assert result.returncode == 0, result.stderr
    assert f"3 rings ({mode}): 30 steps each" in result.stdout


def test_profile_of_a_training_frame_names_every_part():
    result = run("profile_training_frame.py", "--algo", "dqn", "--steps", "50", "env.warmup_s=2")
    assert result.returncode == 0, result.stderr
    for part in ("TorchRL wrapper step", "policy forward", "in-process collector, whole frame", "learner update"):
        assert part in result.stdout


def test_profile_of_a_value_decomposition_update_times_the_step_and_the_bare_gru():
    result = run("profile_value_decomposition_update.py", "--algo", "qmix", "--steps", "2", "--batches", "2")
    assert result.returncode == 0, result.stderr
    assert "qmix: " in result.stdout and "ms per gradient step (32 sequences of 10 frames, 3 agents" in result.stdout
    for rows in (96, 192, 384):
        assert f"bare GRU, {rows} sequences: " in result.stdout


def headroom_rows(*args: str) -> dict[str, list[float]]:
    result = run("ring_headroom.py", *args, "--lengths", "260", "--seeds", "1000")
    assert result.returncode == 0, result.stderr
    rows = [line.strip("|").split("|") for line in result.stdout.splitlines()[2:]]
    return {cells[0].strip(): [float(c.replace(",", "")) for c in cells[1:3]] for cells in rows}


def test_ring_headroom_drives_the_catch_up_gain_by_its_action_and_by_its_emulation_alike():
    by_action = headroom_rows("gain", "--rule", "10:0.75")
    emulated = headroom_rows("start", "--rule", "0:0")
    bound = by_action["uniform flow throughout (a bound)"][0]
    assert bound == emulated["uniform flow throughout (a bound)"][0]
    # the emulation reads the gap one SUMO step late; the two drive nearly the same ring
    assert abs(by_action["10:0.75"][0] - emulated["0:0"][0]) < 0.005 * by_action["10:0.75"][0]
    assert 0.8 * bound < by_action["10:0.75"][0] < bound


def test_ring_headroom_holds_a_decision_for_its_action_repeat_and_sums_the_return_over_sumo_steps():
    every_step = headroom_rows("offset", "--rule", "0:0.75", "--rule", "0.4:0")
    held = headroom_rows("offset", "--rule", "0:0.75", "--rule", "0.4:0", "--action-repeat", "50")
    # a constant offset is the same policy held or not; the catch-up rule reads its gap 5 s late
    assert held["0.4:0"][0] == every_step["0.4:0"][0]
    assert held["0:0.75"][0] != every_step["0:0.75"][0]
    assert abs(held["0:0.75"][0] - every_step["0:0.75"][0]) < 0.02 * every_step["0:0.75"][0]
    refused = run("ring_headroom.py", "offset", "--rule", "0:1", "--action-repeat", "0")
    assert refused.returncode == 2 and "--action-repeat: at least 1 SUMO step, got 0" in refused.stderr


def tiny_ring_checkpoint(folder: Path, action: str) -> Path:
    """One PPO update of 8 decisions on the ring: the network is still its initialisation."""
    command = [
        sys.executable,
        "-m",
        "experiments.train",
        "algo=ppo",
        "env=ring",
        f"env.action={action}",
        "env.observe_speed_average_s=10",
        "env.observe_density=true",
        "env.action_repeat=50",
        "env.warmup_s=10",
        "algo.frames_per_batch=8",
        "algo.minibatch_size=8",
        "algo.init_policy_scale=0.01",
        "algo.init_action=0.5",
        "collector.workers=1",
        "collector.envs_per_worker=1",
        "frames=8",
        "eval_every=1000",
        "final_eval_seeds=[0]",
        "protocol.override_s=10",
        "protocol.control_s=20",
        "protocol.window_s=10",
        "progress=false",
        f"hydra.run.dir={folder}",
    ]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    return folder / "checkpoints" / "last.pt"


def test_ring_policy_map_prints_an_offset_checkpoints_actions_beside_the_catch_up_rule(tmp_path):
    result = run("ring_policy_map.py", str(tiny_ring_checkpoint(tmp_path / "offset", "speed_offset")))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    policy_rows = [line.rsplit(":", 1)[1].split() for line in lines[1:-1]]
    assert len(policy_rows) == 6 and all(len(row) == 7 for row in policy_rows)
    # algo.init_action=0.5 with the output layer scaled by 0.01: +0.5 m/s at every gap
    assert all(abs(float(cell) - 0.5) < 0.02 for row in policy_rows for cell in row)
    assert lines[-1].rsplit(":", 1)[1].split() == ["+0.00", "+0.00", "+0.00", "+0.10", "+0.26", "+0.42", "+0.75"]


def test_ring_policy_map_refuses_a_checkpoint_on_accelerations_in_one_line(tmp_path):
    result = run("ring_policy_map.py", str(tiny_ring_checkpoint(tmp_path / "accel", "continuous")))
    assert result.returncode == 1
    assert (
        result.stderr.strip() == "error: checkpoint: needs a one-AV env=ring checkpoint on env.action=speed_offset "
        f"({tmp_path / 'accel' / 'checkpoints' / 'last.pt'})"
    )
