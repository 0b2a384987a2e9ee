"""Line-follower perception (seed 002's OpenCV pipeline), its state and action maps, the floor
camera, and the tracks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from controllers.errors import ConfigError
from robots.drive import PIONEER_P3DX, DifferentialDriveRobot, wheel_to_body
from robots.line_follower import (
    PerceptionConfig,
    action_to_wheel_speeds,
    circle,
    correcting_action,
    eight,
    eight_length,
    line_offset,
    make_track,
    offset_to_state,
    oval,
)
from robots.sensors import P3DX_CAMERA, LineCamera, LineCameraConfig
from robots.world import World

W, H = 64, 48


def stripe(first: int, width: int = 6, value: int = 30, rows: slice = slice(None)) -> np.ndarray:
    image = np.full((H, W), 255, dtype=np.uint8)
    image[rows, max(first, 0) : first + width] = value
    return image


@pytest.mark.parametrize(
    ("first", "expected"),
    [(29, 0.0), (45, 0.5), (0, -1.0), (W - 4, 1.0), (13, -0.5)],
    ids=["centre", "three-quarters", "left-edge", "right-edge", "quarter"],
)
def test_stripe_offset(first: int, expected: float) -> None:
    width = 4 if first in (0, W - 4) else 6
    assert line_offset(stripe(first, width)) == pytest.approx(expected, abs=0.05)


def test_bgr_images_and_the_roi() -> None:
    image = stripe(45)
    bgr = np.repeat(image[:, :, None], 3, axis=2)
    assert line_offset(bgr) == pytest.approx(line_offset(image))
    assert line_offset(stripe(45, rows=slice(0, H // 2))) is None  # only above the lower half
    assert line_offset(stripe(45, rows=slice(0, H // 2)), PerceptionConfig(roi_fraction=1.0)) is not None


def test_blank_and_low_contrast_images_are_lost() -> None:
    assert line_offset(np.full((H, W), 255, dtype=np.uint8)) is None
    faint = stripe(29, value=150)
    assert line_offset(faint) is None  # below the fixed threshold of 100: the seed's known weakness
    assert line_offset(faint, PerceptionConfig(otsu=True)) == pytest.approx(0.0, abs=0.05)


@pytest.mark.parametrize("n", [3, 5, 7, 9])
def test_state_mapping_matches_the_seed_formula(n: int) -> None:
    for offset in np.linspace(-1.0, 1.0, 41):
        assert offset_to_state(float(offset), n) == min(int((offset + 1) / (2 / n)), n - 1)
    assert offset_to_state(-1.0, n) == 0 and offset_to_state(1.0, n) == n - 1
    assert offset_to_state(0.0, n) == n // 2
    assert offset_to_state(None, n) == n


@pytest.mark.parametrize("n", [3, 5, 7, 9])
def test_action_mapping_matches_the_seed_formula(n: int) -> None:
    base, turn = 4.0, 1.5
    for a in range(n):
        p = a / (n - 1) * 2 - 1
        assert action_to_wheel_speeds(a, n, base, turn) == pytest.approx((base - turn * p, base + turn * p))
    assert action_to_wheel_speeds(n // 2, n, base, turn) == pytest.approx((base, base))
    with pytest.raises(ValueError):
        action_to_wheel_speeds(n, n, base, turn)


@pytest.mark.parametrize("bad", [1, 2, 4, 8, 0, -3, 5.0])
def test_table_sizes_must_be_odd_and_at_least_three(bad: int) -> None:
    with pytest.raises(ConfigError) as err:
        offset_to_state(0.0, bad)
    assert err.value.key == "num_states"
    with pytest.raises(ConfigError) as err:
        action_to_wheel_speeds(0, bad, 1.0, 1.0)
    assert err.value.key == "num_actions"


def test_a_positive_offset_is_corrected_by_turning_right() -> None:
    for n in (3, 5, 7, 9):
        action = correcting_action(0.8, n)
        assert action < n // 2
        _, omega = wheel_to_body(PIONEER_P3DX, *action_to_wheel_speeds(action, n, 5.0, 2.0))
        assert omega < 0  # clockwise, towards the robot's right
        assert correcting_action(0.0, n) == n // 2 == correcting_action(None, n)


def camera_over(line: np.ndarray, pose: tuple[float, float, float], width: float = 0.05) -> LineCamera:
    world = World()
    world.add_floor_line(line, width)
    robot = DifferentialDriveRobot(world, "a", PIONEER_P3DX, pose)
    return LineCamera(robot, P3DX_CAMERA)


@pytest.mark.parametrize("heading", [0.0, 1.0, -2.5])
def test_camera_over_a_straight_line(heading: float) -> None:
    along = np.array([math.cos(heading), math.sin(heading)])
    right = np.array([along[1], -along[0]])
    line = np.array([-2.0 * along, 2.0 * along])
    centred = camera_over(line, (0.0, 0.0, heading)).render()
    assert centred.shape == (H, W) and centred.dtype == np.uint8
    assert line_offset(centred) == pytest.approx(0.0, abs=0.05)
    shifted = line_offset(camera_over(line + 0.2 * right, (0.0, 0.0, heading)).render())
    assert shifted is not None and shifted > 0.3
    assert line_offset(camera_over(line - 0.2 * right, (0.0, 0.0, heading)).render()) < -0.3
    assert line_offset(camera_over(line + 5.0 * right, (0.0, 0.0, heading)).render()) is None


def test_fast_render_matches_the_per_pixel_reference_and_noise_is_seeded() -> None:
    track = eight(spacing=0.05)
    world = World()
    track.add_to(world)
    robot = DifferentialDriveRobot(world, "a", PIONEER_P3DX)
    camera = LineCamera(robot, dataclasses.replace(P3DX_CAMERA, noise_std=8.0))
    rng = np.random.default_rng(3)
    for _ in range(40):
        x, y = track.points[rng.integers(len(track.points))] + rng.normal(0.0, 0.2, 2)
        robot.reset((x, y, rng.uniform(-math.pi, math.pi)))
        assert np.array_equal(camera.render(), camera.render_per_pixel())
    noisy = [camera.render(np.random.default_rng(5)) for _ in range(2)]
    assert np.array_equal(noisy[0], noisy[1]) and not np.array_equal(noisy[0], camera.render())


def self_crossings(points: np.ndarray) -> list[tuple[int, int]]:
    a, b = points, np.roll(points, -1, axis=0)
    r = b - a

    def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    denom = cross(r[:, None], r[None, :])
    qp = a[None, :] - a[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross(qp, r[None, :]) / denom
        u = cross(qp, r[:, None]) / denom
    hit = (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    n = len(points)
    return [(i, j) for i, j in zip(*np.nonzero(hit), strict=True) if i < j and (j - i) % n not in (1, n - 1)]


def test_track_lengths_start_poses_and_crossings() -> None:
    assert circle(radius=1.5).length == pytest.approx(2 * math.pi * 1.5, rel=1e-3)
    assert oval(straight=2.0, radius=1.0).length == pytest.approx(4.0 + 2 * math.pi, rel=1e-3)
    assert eight(lobe_radius=1.0, lobe_offset=1.5).length == pytest.approx(eight_length(1.0, 1.5), rel=1e-3)
    tangents = {"circle": math.pi / 2, "oval": 0.0, "eight": math.pi / 2}  # counter-clockwise at the start
    for name, tangent in tangents.items():
        track = make_track(name, spacing=0.1)
        x, y, heading = track.start_pose
        assert track.distance((x, y)) < 1e-12
        assert heading == pytest.approx(tangent, abs=0.02)
        assert track.arc_position((x, y)) == pytest.approx(0.0, abs=1e-9)
        crossings = self_crossings(track.points)
        if name == "eight":
            assert crossings and all(np.hypot(*track.points[i]) < 0.15 for i, _ in crossings)  # at the origin
        else:
            assert crossings == []


def test_arc_position_progress_and_the_lap_sensor() -> None:
    track = circle(radius=1.5)
    quarter = track.arc_position((0.0, 1.6))
    assert quarter == pytest.approx(track.length / 4, rel=1e-3)
    assert track.progress(track.length - 0.1, 0.1) == pytest.approx(0.2)
    assert track.crossed_start_line((1.5, -0.01), (1.5, 0.01))
    assert not track.crossed_start_line((1.5, 0.01), (1.5, -0.01))  # backwards
    assert not track.crossed_start_line((1.5, 0.0), (1.5, 0.01))  # leaving the start pose
    assert not track.crossed_start_line((1.0, -0.01), (1.0, 0.01))  # off the line

    eight_track = eight()
    hint = eight_track.arc_position((0.3, 0.2))  # on the branch heading down-left to the origin
    branch = eight_track.arc_position((0.0, 0.0), hint=hint)
    assert 0.0 < eight_track.progress(hint, branch) < 0.5


def test_bad_track_names_and_parameters() -> None:
    with pytest.raises(ConfigError) as err:
        make_track("square")
    assert err.value.key == "track"
    with pytest.raises(ConfigError) as err:
        circle(radius=0.0)
    assert err.value.key == "radius"
    with pytest.raises(ConfigError) as err:
        eight(lobe_radius=1.0, lobe_offset=1.0)
    assert err.value.key == "lobe_offset"
    with pytest.raises(ConfigError):
        make_track("oval", bogus=1.0)


@pytest.mark.parametrize("name", ["circle", "oval", "eight"])
def test_a_proportional_follower_laps_every_track(name: str) -> None:
    track = make_track(name)
    world = World()
    track.add_to(world)
    robot = DifferentialDriveRobot(world, "a", PIONEER_P3DX, track.start_pose)
    camera = LineCamera(robot, P3DX_CAMERA)
    s, travelled = 0.0, 0.0
    for _ in range(1000):
        offset = line_offset(camera.render())
        assert offset is not None
        robot.set_wheel_speeds(*action_to_wheel_speeds(correcting_action(offset, 7), 7, 6.0, 2.0))
        before = robot.position
        world.step()
        s_now = track.arc_position(robot.position, hint=s)
        travelled += track.progress(s, s_now)
        s = s_now
        assert track.distance(robot.position) < 0.2
        if track.crossed_start_line(before, robot.position):
            break
    else:
        pytest.fail("no lap in 1000 steps")
    assert travelled == pytest.approx(track.length, rel=0.01)


def test_bad_camera_and_perception_settings_name_their_key() -> None:
    with pytest.raises(ConfigError) as err:
        LineCameraConfig(near=0.3, far=0.2)
    assert err.value.key == "far"
    with pytest.raises(ConfigError) as err:
        PerceptionConfig(blur_kernel=4)
    assert err.value.key == "blur_kernel"
