"""Proportional-integral controller with saturation (Stern et al. 2018; seed §2.6, table 4.3).

The target speed U is the AV's own mean speed over the last ``history_s`` seconds, plus a
catch-up term v_catch * clip((dx - s_lower) / (s_upper - s_lower), 0, 1). The command blends U
with the leader's speed by alpha = clip((dx - dx_safe) / gamma, 0, 1), with
dx_safe = max(2 dv, safe_gap_min) and dv = v_lead - v, and low-pass filters it by
beta = 1 - alpha / 2. The seed's
table is garbled; the defaults are Flow's and the literature's (SPEC.md), ``safe_gap_min`` 4 m
included. With 4 m an AV that takes over inside a jam (standstill gaps of about s0 = 2 m) has
alpha = 0 for good: it copies its leader's speed and never opens the gap it needs. With
``safe_gap_min=1`` (a changed parameter, which tables name in the row) it dissolves the wave
under the seed's fail-safe.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.errors import ConfigError


@dataclass
class PISaturationParams:
    history_s: float = 38.0
    gamma: float = 2.0  # m
    s_lower: float = 7.0  # m
    s_upper: float = 30.0  # m
    v_catch: float = 1.0  # m/s
    safe_gap_min: float = 4.0  # m (Flow's and the literature's; see the module docstring)

    def validate(self, key: str = "controller") -> None:
        """Raise ConfigError at ``key.<field>`` for a value the controller cannot use."""
        for name in ("history_s", "gamma"):
            value = getattr(self, name)
            if not value > 0 or not math.isfinite(value):
                raise ConfigError(f"{key}.{name}", f"must be finite and > 0 (got {value})")
        for name in ("s_lower", "v_catch", "safe_gap_min"):
            value = getattr(self, name)
            if not value >= 0 or not math.isfinite(value):
                raise ConfigError(f"{key}.{name}", f"must be finite and >= 0 (got {value})")
        if not self.s_upper > self.s_lower or not math.isfinite(self.s_upper):
            raise ConfigError(f"{key}.s_upper", f"must be finite and > s_lower={self.s_lower} (got {self.s_upper})")


class PISaturation:
    def __init__(self, params: PISaturationParams | None = None, step_length: float = 0.1, max_accel: float = 1.0):
        self.params = params or PISaturationParams()
        self.step_length = step_length
        self.max_accel = max_accel
        self.reset()

    def reset(self) -> None:
        self._history: deque[float] = deque(maxlen=max(1, round(self.params.history_s / self.step_length)))
        self._v_cmd: float | None = None

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        p = self.params
        speed, leader_speed, gap = info["speed"], info["leader_speed"], info["gap"]
        self._history.append(speed)
        catch_up = float(np.clip((gap - p.s_lower) / (p.s_upper - p.s_lower), 0.0, 1.0))
        target = float(np.mean(self._history)) + p.v_catch * catch_up
        safe_gap = max(2 * (leader_speed - speed), p.safe_gap_min)  # dv = v_lead - v, as Flow
        alpha = float(np.clip((gap - safe_gap) / p.gamma, 0.0, 1.0))
        beta = 1 - alpha / 2
        previous = speed if self._v_cmd is None else self._v_cmd
        self._v_cmd = beta * (alpha * target + (1 - alpha) * leader_speed) + (1 - beta) * previous
        a = (self._v_cmd - speed) / self.step_length
        return np.array([np.clip(a, -self.max_accel, self.max_accel)], dtype=np.float32)
