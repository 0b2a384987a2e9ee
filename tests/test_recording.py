"""MCAP recordings: what is written equals what the env reported, in time order, with Foxglove's schemas."""

from __future__ import annotations

import base64
import json
import subprocess
import sys
from pathlib import Path

import libsumo
import numpy as np
import pytest
from mcap.reader import make_reader

from experiments import tasks
from experiments.recording import Recorder, read_recording
from experiments.recording.traffic import Scene
from experiments.tasks.ring import RingEnvSchema
from experiments.tasks.ring_protocol import protocol_overrides
from robots.consensus import ConsensusConfig, ConsensusEnv
from robots.line_follower import LineFollowerConfig, LineFollowerEnv
from robots.warehouse import WarehouseConfig, WarehouseEnv


def record(env, recorder, task: str):
    """``env`` recording itself with its task's tap, as experiments.evaluate records it."""
    return tasks.get(task).recorded(env, recorder)


def read_mcap(path: Path) -> tuple[list[tuple[str, str, str, str, int, dict]], dict[str, dict[str, str]]]:
    """mcap's own reader, in file order: (topic, schema name, schema encoding, message encoding, log time, JSON)."""
    with path.open("rb") as stream:
        reader = make_reader(stream)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        rows = [
            (c.topic, s.name, s.encoding, c.message_encoding, m.log_time, json.loads(m.data))
            for s, c, m in reader.iter_messages(log_time_order=False)
        ]
    return rows, metadata


def run_ring(path: Path, inline: bool | None = None) -> list[dict]:
    """A 3 s warm-up and 3 s of control on the ring, recorded; the infos the env returned, with SUMO's x, y."""
    infos = []
    with Recorder(path, inline=inline) as recorder:
        env = record(tasks.make_env(RingEnvSchema(), **protocol_overrides(3.0, 3.0)), recorder, "ring")
        try:
            _, info = env.reset(seed=3)
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(np.array([0.5], dtype=np.float32))
                done = terminated or truncated
                xy = np.array([libsumo.vehicle.getPosition(v) for v in env.simulation.ids])
                infos.append({**info, "xy": xy})
        finally:
            env.close()
    return infos


def test_ring_recording_equals_the_envs_info(tmp_path):
    path = tmp_path / "ring.mcap"
    infos = run_ring(path)
    rows, metadata = read_mcap(path)
    times = [row[4] for row in rows]
    assert times == sorted(times), "messages are not in time order"
    schemas = {row[0]: row[1:4] for row in rows}
    assert schemas["/scene"] == ("foxglove.SceneUpdate", "jsonschema", "json")
    assert schemas["/vehicles"] == ("tmarl.Vehicles", "jsonschema", "json")
    assert schemas["/step"] == ("tmarl.Step", "jsonschema", "json")
    vehicles = {row[5]["time"]: row[5] for row in rows if row[0] == "/vehicles"}
    assert len(vehicles) == 61  # every SUMO step: the first one, 30 of warm-up, 30 controlled
    for info in infos:
        m = vehicles[info["time"]]
        assert np.array_equal(m["speed"], info["speeds"]) and np.array_equal(m["position"], info["positions"])
        assert np.abs(np.c_[m["x"], m["y"]] - info["xy"]).max() < 1e-4  # SUMO's own getPosition
        assert m["is_av"] == info["is_av"].tolist() and m["controlled"]
    steps = [row[5] for row in rows if row[0] == "/step"]
    assert [s["step"] for s in steps] == list(range(len(infos) + 1))
    assert steps[1]["action"] == [0.5] and steps[1]["info"]["speed"] == infos[0]["speed"]
    scene = next(row[5] for row in rows if row[0] == "/scene")
    cubes = scene["entities"][0]["cubes"]
    assert len(cubes) == 22 and sum(c["color"]["r"] > 0.8 and c["color"]["g"] < 0.2 for c in cubes) == 1  # 1 AV, red


def test_the_writer_process_and_inline_writing_give_the_same_file(tmp_path):
    run_ring(tmp_path / "process.mcap", inline=False)
    run_ring(tmp_path / "inline.mcap", inline=True)
    assert (tmp_path / "process.mcap").read_bytes() == (tmp_path / "inline.mcap").read_bytes()


def test_line_follower_recording_equals_the_envs_info(tmp_path):
    path = tmp_path / "line.mcap"
    env = LineFollowerEnv(LineFollowerConfig(max_lap_s=1.0, action="wheels"))  # the variant PID and rule-based drive
    rng = np.random.default_rng(0)
    infos, images = [], []
    with Recorder(path) as recorder:
        recorded = record(env, recorder, "line_follower")
        _, info = recorded.reset(seed=1)
        done = False
        while not done:
            infos.append(info)
            images.append(env.last_image.copy())
            wheels = (3.0, 3.0) if len(infos) == 1 else tuple(rng.uniform(2.5, 3.5, 2))
            _, _, terminated, truncated, info = recorded.step(wheels)
            done = terminated or truncated
        infos.append(info)
        images.append(env.last_image.copy())
    recording = read_recording(path)
    poses = recording.topic("/robots")
    assert len(poses) == len(infos) > 10
    for m, info in zip(poses, infos):
        robot = m["robots"][0]
        assert (robot["x"], robot["y"], robot["heading"]) == tuple(info["pose"]) and m["time"] == info["time"]
    frames = recording.topic("/camera")
    assert recording.schemas["/camera"] == "foxglove.RawImage"
    for frame, image in zip(frames, images):
        data = np.frombuffer(base64.b64decode(frame["data"]), dtype=np.uint8).reshape(frame["height"], frame["width"])
        assert frame["encoding"] == "mono8" and np.array_equal(data, image)
    steps = recording.topic("/step")
    assert [s["info"]["offset"] for s in steps] == [i["offset"] for i in infos]
    assert steps[1]["action"] == [3.0, 3.0]


def test_consensus_recording_has_poses_and_laser_scans(tmp_path):
    path = tmp_path / "consensus.mcap"
    env = ConsensusEnv(ConsensusConfig(max_steps=15))
    infos = []
    with Recorder(path) as recorder:
        recorded = record(env, recorder, "consensus")
        _, info = recorded.reset(seed=2)
        infos.append(info)
        while recorded.agents:
            _, _, _, _, info = recorded.step({a: 0 for a in recorded.agents})
            infos.append(info)
    recording = read_recording(path)
    assert recording.schemas["/robots/robot_0/scan"] == "foxglove.LaserScan"
    poses = recording.topic("/robots")
    for m, info in zip(poses, infos):
        for robot in m["robots"]:
            assert (robot["x"], robot["y"], robot["heading"]) == tuple(info[robot["id"]]["pose"])
    scan = recording.topic("/robots/robot_1/scan")[-1]
    sensors = env.arena.sensors[1]
    rays = np.flatnonzero(scan["intensities"])
    assert len(rays) == len(sensors.angles)  # 1-degree bins, only the rays' own bins lit
    assert np.degrees(scan["end_angle"] - scan["start_angle"]) == pytest.approx(len(scan["ranges"]) - 1)
    expected = np.sort(np.clip(sensors.read().distances, 0, sensors.config.max_range))
    assert np.allclose(np.sort(np.asarray(scan["ranges"])[rays]), expected, atol=1e-9)


def test_warehouse_recording_draws_the_grid_and_the_path(tmp_path):
    path = tmp_path / "warehouse.mcap"
    env = WarehouseEnv(WarehouseConfig(max_steps=5, start=[13, 15]))
    with Recorder(path) as recorder:
        recorded = record(env, recorder, "warehouse")
        _, info = recorded.reset()
        cells = [info["cell"]]
        for action in (1, 1, 3, 3, 3):  # right and left along an aisle row
            _, _, terminated, truncated, info = recorded.step(action)
            cells.append(info["cell"])
            if terminated or truncated:
                break
    recording = read_recording(path)
    xy = [(r["robots"][0]["x"], r["robots"][0]["y"]) for r in recording.topic("/robots")]
    assert xy == [(col + 0.5, env.grid.rows - row - 0.5) for row, col in cells]
    first, last = recording.topic("/scene")[0], recording.topic("/scene")[-1]
    grid = next(e for e in first["entities"] if e["id"] == "grid")
    assert len(grid["cubes"]) == int((np.asarray(env.grid.cells) != 1).sum())  # every shelf and the goal
    line = next(e for e in last["entities"] if e["id"] == "path")["lines"][0]
    assert [(p["x"], p["y"]) for p in line["points"]] == xy


def test_episodes_follow_one_another_on_one_clock(tmp_path):
    path = tmp_path / "two.mcap"
    env = WarehouseEnv(WarehouseConfig(max_steps=3, start=[13, 15]))
    with Recorder(path, inline=True) as recorder:
        recorded = record(env, recorder, "warehouse")
        for _ in range(2):
            recorded.reset()
            for _ in range(3):
                recorded.step(1)
    recording = read_recording(path)
    stamps = [(ns, m["episode"], m["time"]) for ns, m in recording.messages["/step"]]
    assert [e for _, e, _ in stamps] == [0] * 4 + [1] * 4
    assert stamps[4][0] == stamps[3][0] + 1_000_000_000  # episode 1 starts a second after episode 0 ends


def test_scene_template_is_the_json_of_the_scene(tmp_path):
    ns = 12_345_678_901
    x, y, yaw = np.array([1.23456, -2.0]), np.array([0.5, 3.14159]), np.array([0.3, -1.2])
    scene = json.loads(Scene(4.0)(ns, x, y, yaw, (True, False)))
    entity = scene["entities"][0]
    assert entity["timestamp"] == {"sec": 12, "nsec": 345_678_901}
    first = entity["cubes"][0]["pose"]
    assert first["position"] == {"x": 1.235, "y": 0.5, "z": 0.75}
    assert first["orientation"]["z"] == pytest.approx(np.sin(0.15), abs=1e-3)
    assert [c["size"]["x"] for c in entity["cubes"]] == [4.0, 4.0]


def test_a_writer_process_failure_is_raised_in_one_line(tmp_path):
    recorder = Recorder(tmp_path / "bad.mcap", inline=False)
    recorder.write("/step", "tmarl.Step", 0, {"value": object()})
    with pytest.raises(RuntimeError, match="cannot write a object as JSON"):
        recorder.close()


def test_the_recording_benchmark_reports_slowdown_and_size(tmp_path):
    short = ["protocol.override_s=2", "protocol.control_s=2", "protocol.window_s=1", "repeats=1"]
    run_dir = tmp_path / "bench"
    result = subprocess.run(
        [sys.executable, "-m", "experiments.bench", "env=ring", "record=true", *short, f"hydra.run.dir={run_dir}"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    bench = json.loads((run_dir / "bench.json").read_text())
    assert bench["steps"] == 40 and bench["plain_s"] > 0 and bench["file_mb"] > 0
    assert "slowdown" in result.stdout and "MB" in result.stdout
    assert read_recording(run_dir / "episode.mcap").topic("/vehicles")
