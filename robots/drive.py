"""A differential-drive robot: a round dynamic body pulled by a kinematic control body.

The control body is the "wish": before every substep it is given the velocity and turn rate
the wheels ask for, v = r(ωL + ωR)/2 along the heading and ω = r(ωR − ωL)/L. A pivot joint
and a gear joint, both force-limited and with their position correction turned off, drag the
real body towards that motion. The force limits stand in for wheel traction, so a robot
pushing a wall stalls instead of tunnelling through it, and collisions stay fully physical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymunk

from controllers.errors import ConfigError
from robots.world import ROBOT_CATEGORY, World

# Traction: the default pivot force limit is mass times this acceleration (m/s^2).
DEFAULT_TRACTION_ACCEL = 20.0


@dataclass(frozen=True)
class DriveParams:
    """Body and drive parameters, SI units.

    ``radius`` (m) and ``mass`` (kg) of the round body; ``wheel_radius`` r (m);
    ``axle_length`` L (m), the distance between the wheels; ``max_wheel_speed`` (rad/s), the
    clip on each wheel command. ``max_force`` (N) and ``max_torque`` (N·m) cap what the drive
    can apply; ``None`` derives them from the mass (``DEFAULT_TRACTION_ACCEL``).
    """

    radius: float
    mass: float
    wheel_radius: float
    axle_length: float
    max_wheel_speed: float
    max_force: float | None = None
    max_torque: float | None = None

    def __post_init__(self) -> None:
        for key in ("radius", "mass", "wheel_radius", "axle_length", "max_wheel_speed"):
            value = getattr(self, key)
            if not (isinstance(value, int | float) and value > 0 and math.isfinite(value)):
                raise ConfigError(key, f"must be a finite number > 0, got {value!r}")
        for key in ("max_force", "max_torque"):
            value = getattr(self, key)
            if value is not None and not value > 0:
                raise ConfigError(key, f"must be > 0 or None, got {value!r}")

    @property
    def max_linear_speed(self) -> float:
        """Top forward speed, m/s."""
        return self.wheel_radius * self.max_wheel_speed

    @property
    def moment(self) -> float:
        """Moment of inertia of a uniform disc, kg·m²."""
        return pymunk.moment_for_circle(self.mass, 0.0, self.radius)

    def force_limit(self) -> float:
        return self.max_force if self.max_force is not None else self.mass * DEFAULT_TRACTION_ACCEL

    def torque_limit(self) -> float:
        # A force at the rim: angular acceleration 2·a/radius for a disc.
        return self.max_torque if self.max_torque is not None else self.force_limit() * self.radius


# The e-puck: 70 mm diameter, wheel radius 20.5 mm, axle 52 mm, 6.28 rad/s (about 0.13 m/s).
# Mass about 150 g.
EPUCK = DriveParams(radius=0.035, mass=0.15, wheel_radius=0.0205, axle_length=0.052, max_wheel_speed=6.28)

# Approximately a Pioneer P3-DX: wheels 195 mm across, 330 mm apart, about 1.2 m/s top speed
# (12 rad/s), 9 kg. The real body is a 455 x 381 mm rounded box; a 0.25 m disc stands in for it.
PIONEER_P3DX = DriveParams(radius=0.25, mass=9.0, wheel_radius=0.0975, axle_length=0.33, max_wheel_speed=12.0)

PRESETS: dict[str, DriveParams] = {"epuck": EPUCK, "pioneer_p3dx": PIONEER_P3DX}


def preset(name: str) -> DriveParams:
    """A named preset: ``"epuck"`` or ``"pioneer_p3dx"``."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ConfigError("robot", f"unknown preset {name!r}; choose one of {sorted(PRESETS)}") from None


def wheel_to_body(params: DriveParams, left: float, right: float) -> tuple[float, float]:
    """Wheel speeds (rad/s) to (forward speed m/s, turn rate rad/s, counter-clockwise positive)."""
    r = params.wheel_radius
    return r * (left + right) / 2.0, r * (right - left) / params.axle_length


class DifferentialDriveRobot:
    """A round differential-drive robot living in a ``World`` under ``name``.

    Command with ``set_wheel_speeds(left, right)`` (rad/s, clipped to ``max_wheel_speed``);
    the command holds until changed and takes effect on the next ``world.step()``.
    """

    def __init__(
        self,
        world: World,
        name: str,
        params: DriveParams = EPUCK,
        pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        self.world = world
        self.name = name
        self.params = params
        self.left = 0.0
        self.right = 0.0
        # The shape only holds a weak reference to its body, so the robot owns both bodies.
        self.body = pymunk.Body(params.mass, params.moment)
        self.shape = pymunk.Circle(self.body, params.radius)
        self.shape.friction = world.config.friction
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.pivot = pymunk.PivotJoint(self.control, self.body, (0.0, 0.0), (0.0, 0.0))
        self.pivot.max_bias = 0.0
        self.pivot.max_force = params.force_limit()
        self.gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        self.gear.max_bias = 0.0
        self.gear.max_force = params.torque_limit()
        self.group = world.attach(self)
        world.space.add(self.body, self.shape, self.control, self.pivot, self.gear)
        self.shape.filter = pymunk.ShapeFilter(group=self.group, categories=ROBOT_CATEGORY)
        self.reset(pose)

    def set_wheel_speeds(self, left: float, right: float) -> tuple[float, float]:
        """Command the wheels (rad/s); returns the speeds after clipping to ±``max_wheel_speed``."""
        cap = self.params.max_wheel_speed
        self.left = min(max(float(left), -cap), cap)
        self.right = min(max(float(right), -cap), cap)
        return self.left, self.right

    @property
    def wheel_speeds(self) -> tuple[float, float]:
        return self.left, self.right

    def before_substep(self, dt: float) -> None:
        """Point the control body's motion along the current heading (called by ``World.step``)."""
        v, omega = wheel_to_body(self.params, self.left, self.right)
        angle = self.body.angle
        # Keep the control body on the robot so its heading never winds up while blocked.
        self.control.position = self.body.position
        self.control.angle = angle
        self.control.velocity = (v * math.cos(angle), v * math.sin(angle))
        self.control.angular_velocity = omega

    @property
    def pose(self) -> tuple[float, float, float]:
        """(x m, y m, heading rad in (−π, π]), heading counter-clockwise from +x."""
        x, y = self.body.position
        heading = math.remainder(self.body.angle, math.tau)
        return float(x), float(y), heading

    @property
    def position(self) -> tuple[float, float]:
        x, y = self.body.position
        return float(x), float(y)

    @property
    def heading(self) -> float:
        return math.remainder(self.body.angle, math.tau)

    @property
    def velocity(self) -> tuple[float, float]:
        """World-frame velocity (vx, vy), m/s."""
        vx, vy = self.body.velocity
        return float(vx), float(vy)

    @property
    def angular_velocity(self) -> float:
        """Turn rate, rad/s, counter-clockwise positive."""
        return float(self.body.angular_velocity)

    @property
    def forward_speed(self) -> float:
        """Velocity along the heading, m/s."""
        vx, vy = self.body.velocity
        a = self.body.angle
        return float(vx * math.cos(a) + vy * math.sin(a))

    def reset(self, pose: tuple[float, float, float]) -> None:
        """Place the robot at (x, y, heading), at rest, with the wheels stopped."""
        x, y, heading = (float(v) for v in pose)
        self.left = self.right = 0.0
        for body in (self.body, self.control):
            body.position = (x, y)
            body.angle = heading
            body.velocity = (0.0, 0.0)
            body.angular_velocity = 0.0
        self.world.space.reindex_shapes_for_body(self.body)
