"""The obstacle-avoidance vocabulary shared by the learning env and the consensus protocol.

State: the eight proximity readings discretised to seed 003's levels 25/50/75/100
(``robots.sensors.discretise_proximity``), written as level *indices* 0..3 (25 → 0, 50 → 1,
75 → 2, 100 → 3); ``state_index`` flattens the eight indices to one of 4⁸ = 65536 rows, sensor
ps0 most significant, exactly as ``numpy.ravel_multi_index`` over ``[4] * 8`` (and so as the
project's ``marl.q_table.StateIndex`` for a ``MultiDiscrete([4] * 8)`` space).

The obstacle threshold *holds* while any discretised reading is at or above ``threshold``, one
of 50, 75 or 100 on the discretised scale. The default 75 means a raw reading over 50, an
obstacle within about 5 cm of the body with the default 0.1 m sensor range.

Actions: six turns in place, left (counter-clockwise) or right by 35°, 55° or 100°. A
``Maneuver`` executes one: it spins the robot until the heading change is done (within
``heading_tolerance``), then drives straight ahead ``forward_distance`` metres at full speed,
so a turn is judged by where it takes the robot and not only by where it points the sensors.
Given the readings, the drive slows so as to stop ``stop_gap`` short of whatever its four front
rays (ps0, ps1, ps6, ps7) see, as an e-puck controller would rather than ram it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from controllers.errors import ConfigError
from robots.drive import DriveParams
from robots.sensors import EPUCK_PROXIMITY, ProximityConfig, discretise_proximity

LEVELS: tuple[int, ...] = (25, 50, 75, 100)
NUM_SENSORS = 8
NUM_STATES = len(LEVELS) ** NUM_SENSORS
# Signed turn angles in degrees, counter-clockwise (left) positive, in action order.
TURN_DEGREES: tuple[float, ...] = (35.0, 55.0, 100.0, -35.0, -55.0, -100.0)
ACTION_NAMES: tuple[str, ...] = ("TL35", "TL55", "TL100", "TR35", "TR55", "TR100")
NUM_ACTIONS = len(TURN_DEGREES)
THRESHOLDS: tuple[int, ...] = (50, 75, 100)
FRONT_SENSORS: tuple[int, ...] = (0, 1, 6, 7)


def check_threshold(threshold: object, key: str = "threshold") -> int:
    """``threshold`` as an int, or a ``ConfigError`` unless it is 50, 75 or 100."""
    if isinstance(threshold, bool) or threshold not in THRESHOLDS:
        raise ConfigError(key, f"must be one of {THRESHOLDS} on the discretised scale, got {threshold!r}")
    return int(threshold)  # type: ignore[call-overload]


def level_index(readings: np.ndarray | Sequence[float]) -> np.ndarray:
    """Raw readings to level indices 0..3 (levels 25, 50, 75, 100), int64."""
    return discretise_proximity(readings) // 25 - 1


def state_index(levels: np.ndarray | Sequence[int]) -> int:
    """Eight level indices 0..3 to one Q-table row in [0, 4⁸)."""
    idx = np.asarray(levels, dtype=np.int64).reshape(-1)
    if idx.shape != (NUM_SENSORS,) or np.any((idx < 0) | (idx >= len(LEVELS))):
        raise ValueError(f"levels: need {NUM_SENSORS} indices in 0..3, got {levels!r}")
    return int(np.ravel_multi_index(tuple(idx), (len(LEVELS),) * NUM_SENSORS))


def threshold_holds(readings: np.ndarray | Sequence[float], threshold: int = 75) -> bool:
    """True while any discretised reading is at or above ``threshold``."""
    return bool(np.any(discretise_proximity(readings) >= threshold))


def default_turn(readings: np.ndarray | Sequence[float]) -> int:
    """The turn used where a Q-table row was never learnt: 55° away from the busier side.

    Sensors ps0–ps2 look right of the heading and ps5–ps7 left; ties turn left.
    """
    r = np.asarray(readings, dtype=float)
    return TURN_DEGREES.index(-55.0) if r[5:8].sum() > r[0:3].sum() else TURN_DEGREES.index(55.0)


def spin_wheel_speed(params: DriveParams, turn_rate: float) -> float:
    """The wheel speed (rad/s, right wheel; the left is its negative) for a turn rate in rad/s."""
    return turn_rate * params.axle_length / (2.0 * params.wheel_radius)


class Maneuver:
    """One avoidance action as a small state machine: spin by the turn angle, then drive ahead.

    Call ``command(x, y, heading, readings)`` once per control period of ``dt`` s; it returns the
    wheel speeds (rad/s) for the next period, or None when the action is complete. ``readings``
    (raw, optional) let the drive stop ``stop_gap`` m short of what the front rays see; their
    scale is ``proximity``'s. Each phase has a time limit (twice its nominal duration plus ten
    periods), so a robot pinned against something still finishes.
    """

    def __init__(
        self,
        action: int,
        heading: float,
        params: DriveParams,
        dt: float,
        forward_distance: float = 0.1,
        heading_tolerance: float = math.radians(1.0),
        stop_gap: float = 0.005,
        proximity: ProximityConfig = EPUCK_PROXIMITY,
    ) -> None:
        if not 0 <= int(action) < NUM_ACTIONS:
            raise ValueError(f"action: must be in [0, {NUM_ACTIONS - 1}], got {action!r}")
        self.action = int(action)
        self.params = params
        self.dt = float(dt)
        self.forward_distance = float(forward_distance)
        self.tolerance = float(heading_tolerance)
        self.stop_gap = float(stop_gap)
        self.proximity = proximity
        angle = math.radians(TURN_DEGREES[self.action])
        self.target = math.remainder(heading + angle, math.tau)
        max_rate = 2.0 * params.wheel_radius * params.max_wheel_speed / params.axle_length
        self._turn_limit = 2 * math.ceil(abs(angle) / max_rate / self.dt) + 10
        self._drive_limit = 2 * math.ceil(self.forward_distance / params.max_linear_speed / self.dt) + 10
        self.phase = "turn"
        self._steps = 0
        self._origin: tuple[float, float] | None = None

    @property
    def done(self) -> bool:
        return self.phase == "done"

    def front_gap(self, readings: np.ndarray | Sequence[float]) -> float:
        """The smallest surface distance (m) the front rays see, from their readings."""
        c = self.proximity
        front = np.asarray(readings, dtype=float)[list(FRONT_SENSORS)]
        return float(np.min(c.max_range - front / 100.0 * (c.max_range - c.touch_distance)))

    def command(
        self, x: float, y: float, heading: float, readings: np.ndarray | Sequence[float] | None = None
    ) -> tuple[float, float] | None:
        if self.phase == "turn":
            err = math.remainder(self.target - heading, math.tau)
            if abs(err) > self.tolerance and self._steps < self._turn_limit:
                self._steps += 1
                # Ask for the turn rate that would finish within this period; the clip caps it.
                w = spin_wheel_speed(self.params, err / self.dt)
                cap = self.params.max_wheel_speed
                w = min(max(w, -cap), cap)
                return -w, w
            self.phase, self._steps, self._origin = "drive", 0, (x, y)
        if self.phase == "drive":
            assert self._origin is not None
            left = self.forward_distance - math.dist(self._origin, (x, y))
            if left > 1e-4 and self._steps < self._drive_limit:
                self._steps += 1
                v = min(self.params.max_linear_speed, left / self.dt)
                if readings is not None:
                    v = min(v, (self.front_gap(readings) - self.stop_gap) / self.dt)
                if v > 1e-4:
                    w = v / self.params.wheel_radius
                    return w, w
            self.phase = "done"
        return None
