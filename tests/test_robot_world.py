"""The pymunk robot world: differential drive kinematics, contacts, and proximity sensors."""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pytest

from controllers.errors import ConfigError
from robots.drive import EPUCK, PIONEER_P3DX, DifferentialDriveRobot, DriveParams, preset, wheel_to_body
from robots.sensors import (
    EPUCK_SENSOR_ANGLES_DEG,
    ProximityConfig,
    ProximitySensors,
    discretise_proximity,
    distance_to_reading,
)
from robots.world import SENSOR_CATEGORY, World, WorldConfig


def drive(world: World, seconds: float) -> None:
    for _ in range(round(seconds / world.config.dt)):
        world.step()


@pytest.mark.parametrize("params", [EPUCK, PIONEER_P3DX], ids=["epuck", "p3dx"])
def test_equal_wheel_speeds_drive_straight_at_r_omega(params: DriveParams) -> None:
    world = World()
    heading = 0.7
    robot = DifferentialDriveRobot(world, "a", params, (0.5, -0.2, heading))
    omega = 0.8 * params.max_wheel_speed
    robot.set_wheel_speeds(omega, omega)
    drive(world, 2.0)
    x, y, h = robot.pose
    dx, dy = x - 0.5, y + 0.2
    assert math.hypot(dx, dy) / 2.0 == pytest.approx(params.wheel_radius * omega, rel=0.02)
    assert math.atan2(dy, dx) == pytest.approx(heading, abs=1e-6)
    assert h == pytest.approx(heading, abs=1e-6)
    assert robot.forward_speed == pytest.approx(params.wheel_radius * omega, rel=1e-3)


def test_opposite_wheel_speeds_turn_in_place_at_the_expected_rate() -> None:
    world = World()
    robot = DifferentialDriveRobot(world, "a", EPUCK, (1.0, 1.0, 0.0))
    robot.set_wheel_speeds(-3.0, 3.0)
    drive(world, 0.5)
    expected = EPUCK.wheel_radius * 6.0 / EPUCK.axle_length
    assert wheel_to_body(EPUCK, -3.0, 3.0) == pytest.approx((0.0, expected))
    assert robot.angular_velocity == pytest.approx(expected, rel=1e-3)
    x, y, h = robot.pose
    assert math.hypot(x - 1.0, y - 1.0) < 1e-6
    assert h == pytest.approx(expected * 0.5, rel=0.03)  # counter-clockwise: right wheel faster


def test_wheel_commands_are_clipped_and_reset_stops_the_robot() -> None:
    world = World()
    robot = DifferentialDriveRobot(world, "a", EPUCK)
    assert robot.set_wheel_speeds(100.0, -100.0) == (6.28, -6.28)
    drive(world, 0.2)
    robot.reset((2.0, 3.0, math.pi / 2))
    assert robot.pose == pytest.approx((2.0, 3.0, math.pi / 2))
    assert robot.wheel_speeds == (0.0, 0.0)
    world.step()
    assert robot.pose == pytest.approx((2.0, 3.0, math.pi / 2), abs=1e-9)


def test_same_commands_give_identical_poses() -> None:
    def run() -> list[tuple[float, float, float]]:
        rng = np.random.default_rng(7)
        world = World(WorldConfig(dt=0.05, substeps=4), rng=rng)
        world.add_box((0.3, 0.0), (0.1, 0.4))
        robots = [DifferentialDriveRobot(world, f"r{i}", EPUCK, (0.0, 0.1 * i, 0.0)) for i in range(2)]
        for _ in range(60):
            for robot in robots:
                robot.set_wheel_speeds(*world.rng.uniform(-2.0, 6.28, 2))
            world.step()
        return [robot.pose for robot in robots]

    assert run() == run()


def test_a_robot_driven_into_a_shelf_counts_contacts_and_stops_at_it() -> None:
    world = World()
    world.add_box((0.3, 0.0), (0.1, 0.4), kind="shelf")
    robot = DifferentialDriveRobot(world, "a", EPUCK, (0.0, 0.0, 0.0))
    robot.set_wheel_speeds(6.28, 6.28)
    drive(world, 5.0)  # far enough to go 0.64 m through an unblocked floor
    assert world.contacts["a"]["shelf"] >= 1
    assert world.contacts["a"]["wall"] == 0
    assert world.touching["a"]["shelf"] == 1
    shelf_face = 0.25
    assert robot.pose[0] + EPUCK.radius == pytest.approx(shelf_face, abs=2e-3)
    robot.set_wheel_speeds(-6.28, -6.28)
    drive(world, 0.5)
    assert world.touching["a"]["shelf"] == 0
    world.reset_contacts()
    assert world.contacts["a"]["shelf"] == 0


def test_robots_bumping_count_a_robot_contact_each() -> None:
    world = World()
    a = DifferentialDriveRobot(world, "a", EPUCK, (0.0, 0.0, 0.0))
    b = DifferentialDriveRobot(world, "b", EPUCK, (0.2, 0.0, math.pi))
    a.set_wheel_speeds(6.0, 6.0)
    b.set_wheel_speeds(6.0, 6.0)
    drive(world, 1.5)
    assert world.contacts["a"]["robot"] >= 1 and world.contacts["b"]["robot"] >= 1
    assert b.pose[0] - a.pose[0] >= 2 * EPUCK.radius - 2e-3


def test_proximity_readings_rise_as_a_wall_nears() -> None:
    world = World()
    world.add_wall((0.3, -0.5), (0.3, 0.5), radius=0.005)
    robot = DifferentialDriveRobot(world, "a", EPUCK, (0.05, 0.0, 0.0))
    sensors = ProximitySensors(robot)
    robot.set_wheel_speeds(2.0, 2.0)
    scans = []
    for _ in range(120):
        scans.append(sensors.read())
        world.step()
    scans.append(sensors.read())
    readings = np.array([s.readings for s in scans])
    assert readings[0].max() == 0.0  # the wall starts out of range
    assert np.all(np.diff(readings, axis=0) >= -1e-9)
    last = scans[-1]
    assert int(np.argmax(last.readings)) in (0, 7)  # ps0/ps7, ±17° either side of the heading
    assert last.readings[0] == pytest.approx(last.readings[7])
    assert last.touching and world.contacts["a"]["wall"] >= 1
    assert last.readings[3] == 0.0 and last.readings[4] == 0.0  # the rear ones see nothing


def test_rays_ignore_the_robot_itself_and_sensor_shapes_but_see_other_robots() -> None:
    world = World()
    robot = DifferentialDriveRobot(world, "a", EPUCK, (0.0, 0.0, 0.0))
    sensors = ProximitySensors(robot)
    scan = sensors.read()
    assert np.all(scan.distances == sensors.config.max_range) and np.all(scan.readings == 0.0)

    # A sensor shape filed under SENSOR_CATEGORY, and one someone forgot to file: both skipped.
    filed = pymunk.Circle(world.space.static_body, 0.02, (0.07, 0.0))
    filed.sensor = True
    filed.filter = pymunk.ShapeFilter(categories=SENSOR_CATEGORY)
    unfiled = pymunk.Circle(world.space.static_body, 0.02, (0.0, 0.07))
    unfiled.sensor = True
    world.space.add(filed, unfiled)
    assert np.all(sensors.read().readings == 0.0)

    rear_left = math.radians(150.0)
    DifferentialDriveRobot(world, "b", EPUCK, (0.12 * math.cos(rear_left), 0.12 * math.sin(rear_left), 0.0))
    distances = sensors.distances()
    assert distances[EPUCK_SENSOR_ANGLES_DEG.index(150.0)] == pytest.approx(0.12 - 2 * EPUCK.radius, abs=1e-6)


def test_reading_scale_is_over_100_only_when_touching() -> None:
    config = ProximityConfig()
    readings = distance_to_reading([config.max_range, 0.05, config.touch_distance, 0.0], config)
    assert readings[0] == 0.0 and 0.0 < readings[1] < 100.0
    assert readings[2] == pytest.approx(100.0) and readings[3] > 100.0


def test_discretise_proximity_matches_the_table() -> None:
    table = {0: 25, 25: 25, 26: 50, 50: 50, 51: 75, 75: 75, 76: 100, 100: 100, 130: 100}
    got = discretise_proximity(list(table))
    assert got.tolist() == list(table.values())


def test_bad_parameters_name_their_key() -> None:
    with pytest.raises(ConfigError) as err:
        DriveParams(radius=-0.1, mass=1.0, wheel_radius=0.02, axle_length=0.05, max_wheel_speed=6.0)
    assert err.value.key == "radius"
    with pytest.raises(ConfigError) as err:
        WorldConfig(substeps=0)
    assert err.value.key == "substeps"
    with pytest.raises(ConfigError) as err:
        preset("roomba")
    assert err.value.key == "robot"
    world = World()
    DifferentialDriveRobot(world, "a")
    with pytest.raises(ConfigError) as err:
        DifferentialDriveRobot(world, "a")
    assert err.value.key == "name"
