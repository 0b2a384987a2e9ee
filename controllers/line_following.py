"""Hand-written line followers for the line-following task (seed 002's PID and rule-based baselines).

Both read only ``info["offset"]``: the line's normalised position in the camera image, in
[−1, 1], positive when the line is to the robot's right; lost when ``info["line_lost"]`` (or the
offset is None or NaN). Both return
(left, right) wheel speeds in rad/s, for ``LineFollowerEnv`` with ``action="wheels"``. Turning right means
the left wheel faster than the right one.

On a lost line they turn on the spot towards the side the line was last seen on; the task ends
an episode on a lost line, so this only matters where that rule is switched off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from controllers.errors import ConfigError, require_finite


@dataclass
class PIDParams:
    """The PID line follower's gains and limits (see ``PIDLineFollower``); the base speed is the env's."""

    kp: float = 3.0
    ki: float = 1.0
    kd: float = 0.1
    max_speed: float = 12.0
    integral_limit: float = 1.0
    search_speed: float = 1.0

    def validate(self, key: str = "controller") -> None:
        require_finite(self, key, positive=("max_speed", "integral_limit"))


@dataclass
class RuleBasedParams:
    """The three-zone line follower's settings (see ``RuleBasedLineFollower``); the base speed is the env's."""

    threshold: float = 0.1
    turn_speed: float = 0.8
    max_speed: float = 12.0
    search_speed: float = 1.0

    def validate(self, key: str = "controller") -> None:
        require_finite(self, key, positive=("max_speed",))
        if not self.threshold < 1:
            raise ConfigError(f"{key}.threshold", f"must be in [0, 1) (got {self.threshold!r})")


def _lost(offset: float | None, info: dict[str, Any]) -> bool:
    return bool(info.get("line_lost")) or offset is None or not math.isfinite(offset)


def _clip(value: float, limit: float) -> float:
    return min(max(value, -limit), limit)


class _Searching:
    """Shared lost-line behaviour: spin towards the side of the last seen offset."""

    search_speed: float
    max_speed: float
    _last_offset: float

    def _search(self) -> tuple[float, float]:
        side = 1.0 if self._last_offset >= 0 else -1.0
        spin = _clip(self.search_speed, self.max_speed)
        return side * spin, -side * spin


class PIDLineFollower(_Searching):
    """PID on the offset: ``u = kp·e + ki·∫e dt + kd·de/dt``, wheels ``base + u`` (left) and ``base − u`` (right).

    Gains are in rad/s of wheel speed per unit of offset (``ki`` per offset·s, ``kd`` per
    offset/s); ``dt`` (s) is the control period, one camera frame. Wheel speeds are clipped to
    ±``max_speed`` rad/s and the integral to ±``integral_limit`` (offset·s) against windup. The
    defaults follow the circle, oval and figure eight at the task's default 3 rad/s.
    """

    def __init__(
        self,
        kp: float = 3.0,
        ki: float = 1.0,
        kd: float = 0.1,
        dt: float = 1.0 / 30.0,
        base_speed: float = 3.0,
        max_speed: float = 12.0,
        integral_limit: float = 1.0,
        search_speed: float = 1.0,
    ) -> None:
        for key, value in (("dt", dt), ("max_speed", max_speed)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{key}: must be a finite number > 0, got {value!r}")
        self.kp, self.ki, self.kd = float(kp), float(ki), float(kd)
        self.dt = float(dt)
        self.base_speed = float(base_speed)
        self.max_speed = float(max_speed)
        self.integral_limit = float(integral_limit)
        self.search_speed = float(search_speed)
        self.reset()

    def reset(self) -> None:
        self._integral = 0.0
        self._previous: float | None = None
        self._last_offset = 0.0

    def act(self, obs: Any, info: dict[str, Any]) -> tuple[float, float]:
        offset = info["offset"]
        if _lost(offset, info):
            self._previous = None  # no derivative kick across the gap
            return self._search()
        e = float(offset)
        self._last_offset = e
        self._integral = _clip(self._integral + e * self.dt, self.integral_limit)
        derivative = 0.0 if self._previous is None else (e - self._previous) / self.dt
        self._previous = e
        u = self.kp * e + self.ki * self._integral + self.kd * derivative
        return _clip(self.base_speed + u, self.max_speed), _clip(self.base_speed - u, self.max_speed)


class RuleBasedLineFollower(_Searching):
    """Three zones: ``offset < −threshold`` turn left, ``> threshold`` turn right, otherwise straight.

    A turn adds ``turn_speed`` rad/s to the outer wheel and takes it from the inner one, around
    ``base_speed`` rad/s; all clipped to ±``max_speed``.
    """

    def __init__(
        self,
        threshold: float = 0.1,
        base_speed: float = 3.0,
        turn_speed: float = 0.8,
        max_speed: float = 12.0,
        search_speed: float = 1.0,
    ) -> None:
        if not (math.isfinite(threshold) and 0 <= threshold < 1):
            raise ValueError(f"threshold: must be in [0, 1), got {threshold!r}")
        if not (math.isfinite(max_speed) and max_speed > 0):
            raise ValueError(f"max_speed: must be a finite number > 0, got {max_speed!r}")
        self.threshold = float(threshold)
        self.base_speed = float(base_speed)
        self.turn_speed = float(turn_speed)
        self.max_speed = float(max_speed)
        self.search_speed = float(search_speed)
        self.reset()

    def reset(self) -> None:
        self._last_offset = 0.0

    def act(self, obs: Any, info: dict[str, Any]) -> tuple[float, float]:
        offset = info["offset"]
        if _lost(offset, info):
            return self._search()
        self._last_offset = float(offset)
        if offset > self.threshold:
            u = self.turn_speed
        elif offset < -self.threshold:
            u = -self.turn_speed
        else:
            u = 0.0
        return _clip(self.base_speed + u, self.max_speed), _clip(self.base_speed - u, self.max_speed)
