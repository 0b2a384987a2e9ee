"""FollowerStopper (Stern et al. 2018; seed §2.5 and table 4.2).

The commanded speed is piecewise linear in the gap dx, between thresholds that widen with
the closing speed: dx_k = dx_k^0 + (dv_-)^2 / (2 d_k), where dv_- = min(v_lead - v, 0).
Below dx_1 the AV stops; between dx_1 and dx_2 it follows min(v_lead, U) scaled down; between
dx_2 and dx_3 it blends up to U; beyond dx_3 it drives at U.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers.errors import ConfigError


@dataclass
class FollowerStopperParams:
    desired_speed: float = 4.15  # U, m/s: the seed's value (Flow's default is 15)
    dx0: list[float] = field(default_factory=lambda: [4.5, 5.25, 6.0])  # m
    decel: list[float] = field(default_factory=lambda: [1.5, 1.0, 0.5])  # d_k, m/s^2

    def validate(self, key: str = "controller") -> None:
        """Raise ConfigError at ``key.<field>`` for a value the controller cannot use."""
        if not self.desired_speed > 0 or not math.isfinite(self.desired_speed):
            raise ConfigError(f"{key}.desired_speed", f"must be a finite speed > 0 m/s (got {self.desired_speed})")
        if len(self.dx0) != 3 or not self.dx0[0] < self.dx0[1] < self.dx0[2]:
            raise ConfigError(f"{key}.dx0", f"must be three increasing gaps in m (got {list(self.dx0)})")
        d = self.decel
        if len(d) != 3 or not min(d) > 0 or not d[0] >= d[1] >= d[2]:
            raise ConfigError(f"{key}.decel", f"must be three decreasing decelerations > 0 (got {list(d)})")


def follower_stopper_speed(speed: float, leader_speed: float, gap: float, p: FollowerStopperParams) -> float:
    closing = min(leader_speed - speed, 0.0)
    dx1, dx2, dx3 = (x0 + closing**2 / (2 * d) for x0, d in zip(p.dx0, p.decel, strict=True))
    follow = min(max(leader_speed, 0.0), p.desired_speed)
    if gap <= dx1:
        return 0.0
    if gap <= dx2:
        return follow * (gap - dx1) / (dx2 - dx1)
    if gap <= dx3:
        return follow + (p.desired_speed - follow) * (gap - dx2) / (dx3 - dx2)
    return p.desired_speed


class FollowerStopper:
    """Tracks the commanded speed within one step, acceleration clipped to ±max_accel."""

    def __init__(self, params: FollowerStopperParams | None = None, step_length: float = 0.1, max_accel: float = 1.0):
        self.params = params or FollowerStopperParams()
        self.step_length = step_length
        self.max_accel = max_accel

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        v_cmd = follower_stopper_speed(info["speed"], info["leader_speed"], info["gap"], self.params)
        a = (v_cmd - info["speed"]) / self.step_length
        return np.array([np.clip(a, -self.max_accel, self.max_accel)], dtype=np.float32)

    def reset(self) -> None:
        pass
