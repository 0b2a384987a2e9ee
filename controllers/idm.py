"""The Intelligent Driver Model (Treiber et al. 2000) as an AV controller, and its equilibrium."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass
class IDMParams:
    v0: float = 30.0
    s0: float = 2.0
    time_headway: float = 1.0
    accel: float = 1.0
    decel: float = 1.5
    delta: float = 4.0


def idm_accel(speed: float, leader_speed: float, gap: float, p: IDMParams) -> float:
    """a [1 - (v/v0)^delta - (s*/s)^2] with s* = s0 + max(0, v T + v (v - v_l) / (2 sqrt(a b)))."""
    desired = p.s0 + max(
        0.0, speed * p.time_headway + speed * (speed - leader_speed) / (2 * math.sqrt(p.accel * p.decel))
    )
    gap = max(gap, 1e-3)
    return p.accel * (1 - (speed / p.v0) ** p.delta - (desired / gap) ** 2)


def equilibrium_speed(gap: float, p: IDMParams) -> float:
    """The uniform-flow speed at bumper gap ``gap``: solves gap = (s0 + v T) / sqrt(1 - (v/v0)^delta)."""
    if gap <= p.s0:
        return 0.0

    def excess(v: float) -> float:
        return (p.s0 + v * p.time_headway) / math.sqrt(1 - (v / p.v0) ** p.delta) - gap

    lo, hi = 0.0, p.v0 * (1 - 1e-12)
    for _ in range(200):  # bisection: excess is increasing in v
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


class IDMController:
    """Drives an AV as a noise-free IDM human would. Reads speed, leader_speed and gap from info."""

    def __init__(self, params: IDMParams | None = None, max_accel: float = 1.0) -> None:
        self.params = params or IDMParams()
        self.max_accel = max_accel

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        a = idm_accel(info["speed"], info["leader_speed"], info["gap"], self.params)
        return np.array([np.clip(a, -self.max_accel, self.max_accel)], dtype=np.float32)

    def reset(self) -> None:
        pass
