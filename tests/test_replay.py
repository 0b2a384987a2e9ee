"""experiments.replay: a recording alone rebuilds the run's plots and metrics; a bad file is refused in one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from experiments import replay
from experiments.recording import Recorder, read_recording
from experiments.recording.reader import RecordingError

SHORT_RING = ["protocol.override_s=5", "protocol.control_s=5", "protocol.window_s=2"]


@pytest.fixture(scope="module")
def ring_run(run_cli, tmp_path_factory) -> Path:
    """A short ring evaluation with record=true: its run dir."""
    folder = tmp_path_factory.mktemp("ring") / "run"
    result = run_cli("experiments.evaluate", "env=ring", *SHORT_RING, "record=true", f"hydra.run.dir={folder}")
    assert result.returncode == 0, result.stderr
    assert "episode.mcap" in result.stdout
    return folder


def test_evaluate_record_writes_the_metadata(ring_run):
    recording = read_recording(ring_run / "episode.mcap")
    assert "record: true" in recording.meta("config")["yaml"]
    assert len(recording.meta("git")["commit"]) in (40, len("unknown"))
    assert recording.meta("versions")["mcap"] == "1.6.0"
    assert recording.meta("run")["kind"] == "ring"
    assert recording.topic("/metrics")[-1]["metrics"] == json.loads((ring_run / "metrics.json").read_text())


def test_replay_rebuilds_the_ring_metrics_and_plots(ring_run, tmp_path):
    live = json.loads((ring_run / "metrics.json").read_text())
    metrics, written, _ = replay.replay(read_recording(ring_run / "episode.mcap"), tmp_path)
    rebuilt = {k: v for k, v in metrics.items() if k in live}
    assert rebuilt == {k: live[k] for k in rebuilt} and len(rebuilt) >= 14  # exactly, every metric but sumocfg
    assert written == ["space_time.png", "velocity.png"]
    assert all((tmp_path / name).stat().st_size > 10_000 for name in written)


def test_replay_cli_prints_the_metrics(run_cli, ring_run, tmp_path):
    result = run_cli("experiments.replay", str(ring_run / "episode.mcap"), "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert "saturated_velocity" in result.stdout
    assert "metrics rebuilt from the recording equal the live run's" in result.stdout
    assert (tmp_path / "space_time.png").exists() and (tmp_path / "velocity.png").exists()


def test_replay_of_a_robot_run_plots_its_trajectory(run_cli, tmp_path):
    folder = tmp_path / "run"
    overrides = ["env=line_follower", "controller=pid", "episodes=1", "env.max_lap_s=2", "record=true"]
    result = run_cli("experiments.evaluate", *overrides, f"hydra.run.dir={folder}")
    assert result.returncode == 0, result.stderr
    live = json.loads((folder / "metrics.json").read_text())
    metrics, written, _ = replay.replay(read_recording(folder / "episode.mcap"), tmp_path / "replay")
    assert written == ["trajectory.png"] and (tmp_path / "replay" / "trajectory.png").stat().st_size > 5_000
    assert metrics.keys() == live.keys() and replay.differences(metrics, live) == []  # scored again from /step
    assert metrics["mean_distance_to_line"] == live["mean_distance_to_line"]


def test_replay_scores_the_highway_again(run_cli, tmp_path):
    folder = tmp_path / "run"
    overrides = ["env=highway", "controller=highway_rules", "episodes=2", "env.horizon_steps=60", "record=true"]
    result = run_cli("experiments.evaluate", *overrides, f"hydra.run.dir={folder}")
    assert result.returncode == 0, result.stderr
    live = json.loads((folder / "metrics.json").read_text())
    metrics, written, _ = replay.replay(read_recording(folder / "episode.mcap"), tmp_path / "replay")
    assert metrics == live and metrics["episodes"] == 2  # run_highway_episode on the recorded steps
    assert written == ["space_time.png"] and (tmp_path / "replay" / "space_time.png").stat().st_size > 10_000


def test_a_difference_is_reported_and_nan_is_null():
    assert replay.differences({"speed": 1.0, "n": 2}, {"speed": 1.0 + 1e-6, "n": 2}) == ["speed: 1.0 (live 1.000001)"]
    assert replay.differences({"lap_time": float("nan")}, {"lap_time": None}) == []
    assert replay.differences({"lap_time": float("nan")}, {"lap_time": 3.0}) != []


@pytest.fixture
def small_recording(tmp_path) -> Path:
    path = tmp_path / "small.mcap"
    with Recorder(path, inline=True) as recorder:
        recorder.metadata("run", {"kind": "robots", "env": "warehouse", "controller": "x"})
        for k in range(200):
            recorder.write(
                "/step", "tmarl.Step", recorder.time_ns(k * 0.1), {"episode": 0, "step": k, "pad": "x" * 500}
            )
    return path


def bad_files(small: Path) -> dict[str, Path]:
    folder = small.parent
    data = small.read_bytes()
    (folder / "truncated.mcap").write_bytes(data[: len(data) // 2])
    (folder / "text.mcap").write_text("this is not an MCAP file\n")
    (folder / "empty.mcap").write_bytes(b"")
    damaged = bytearray(data)
    damaged[200:260] = b"\xff" * 60
    (folder / "damaged.mcap").write_bytes(bytes(damaged))
    names = ("truncated", "text", "empty", "damaged")
    return {name: folder / f"{name}.mcap" for name in names} | {"missing": folder / "missing.mcap"}


@pytest.mark.parametrize("kind", ["truncated", "text", "empty", "damaged", "missing"])
def test_a_bad_file_is_refused_in_one_line(small_recording, kind):
    path = bad_files(small_recording)[kind]
    with pytest.raises(RecordingError) as error:
        read_recording(path)
    assert "\n" not in str(error.value) and str(path) in str(error.value)


@pytest.mark.parametrize("kind", ["truncated", "text"])
def test_the_replay_cli_refuses_a_bad_file_without_a_traceback(run_cli, small_recording, kind):
    path = bad_files(small_recording)[kind]
    result = run_cli("experiments.replay", str(path))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}"), result.stderr
    assert "Traceback" not in result.stderr + result.stdout
    expected = "truncated" if kind == "truncated" else "not an MCAP file"
    assert expected in lines[0]


def test_a_recording_without_steps_prints_the_live_metrics(run_cli, tmp_path):
    """The rendezvous' scoring builds its own env: its recording holds metadata and metrics only."""
    path = tmp_path / "episode.mcap"
    with Recorder(path, inline=True) as recorder:
        recorder.metadata("run", {"kind": "robots", "env": "rendezvous", "controller": "fuzzy_q", "seed": 0})
        recorder.write("/metrics", "tmarl.Metrics", recorder.time_ns(0.0), {"metrics": {"return": -3.5}})
    assert replay.replay(read_recording(path), tmp_path) == ({"return": -3.5}, [], False)
    result = run_cli("experiments.replay", str(path))
    assert result.returncode == 0, result.stderr
    assert "return  -3.500" in result.stdout and "nothing to plot" in result.stdout
