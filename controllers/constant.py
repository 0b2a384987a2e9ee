"""The trivial baseline every traffic table carries: the same action at every step."""

from __future__ import annotations

from typing import Any

import numpy as np


class ConstantAccel:
    """Commands ``accel`` m/s^2 whatever it sees (the env's fail-safe still applies)."""

    def __init__(self, accel: float) -> None:
        self.action = np.array([accel], dtype=np.float32)

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        return self.action.copy()

    def reset(self) -> None:
        pass


class ConstantSpeed(ConstantAccel):
    """Commands the speed ``speed`` m/s whatever it sees, in an env whose action is a speed command
    (the ring's ``action=speed``: the env tracks it, and its fail-safe still applies)."""
