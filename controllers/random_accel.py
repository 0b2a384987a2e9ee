"""The other trivial baseline: an acceleration drawn uniformly at random at every step."""

from __future__ import annotations

from typing import Any

import numpy as np


class RandomAccel:
    """Commands an acceleration uniform in [-max_accel, max_accel] m/s^2 (the env's fail-safe still applies).

    The draws restart from ``seed`` at every ``reset()``, so an episode replays exactly."""

    def __init__(self, max_accel: float, seed: int = 0) -> None:
        self.max_accel, self.seed = max_accel, seed
        self.reset()

    def act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        return self.rng.uniform(-self.max_accel, self.max_accel, size=1).astype(np.float32)

    def reset(self) -> None:
        self.rng = np.random.default_rng(self.seed)
