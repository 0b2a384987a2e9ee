"""The rendezvous task's parameters (seed 000) and their validation.

Seed facts kept as defaults: step T = 0.4 s, positions in [-6, 6] m, force levels
{-2, -0.2, 0, 0.2, 2} per axis (25 actions per robot), Run 1's start state and its fuzzy cores.
The seed gives no mass, friction or goal tolerance; the choices here are:

- ``mass`` 1 kg and viscous ``damping`` c = 1 N s/m (``m dv/dt = u - c v``): the largest force,
  2 N per axis, then gives a terminal speed of about 2 m/s, inside the velocity cores' [-3, 3].
  Validation insists that the (discrete-time) terminal speed stays within ``velocity_bound``, so
  a start inside the bounds never leaves them and the clipped observation is the exact state.
- The walls at +-``bounds`` are inelastic: a robot that would cross one stops on it (the
  velocity component into the wall is zeroed).
- ``goal_radius`` 0.1 m and ``goal_speed`` 0.2 m/s: a robot within both tolerances *arrives*
  and is held there (docked). The 0.1 m matches the innermost position cores +-0.1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from controllers.errors import ConfigError

RUN1_START = (-4.0, -6.0, -2.0, 2.0, 5.0, 3.0, 2.0, -1.0)  # [x1, y1, vx1, vy1, x2, y2, vx2, vy2]
FORCE_LEVELS = (-2.0, -0.2, 0.0, 0.2, 2.0)
POSITION_CORES = (-6.0, -3.0, -0.3, -0.1, 0.0, 0.1, 0.3, 3.0, 6.0)
VELOCITY_CORES = (-3.0, -1.0, 0.0, 1.0, 3.0)
ACTION_MODES = ("index", "force")


def check_cores(cores: Sequence[float], key: str) -> tuple[float, ...]:
    """An odd-length (>= 3), finite, strictly increasing core list, else ConfigError(key, ...)."""
    arr = np.asarray(cores, dtype=float)
    if arr.ndim != 1 or arr.size < 3 or arr.size % 2 == 0:
        raise ConfigError(key, f"needs an odd number (>= 3) of cores, got {np.ravel(arr).tolist()}")
    if not np.all(np.isfinite(arr)) or not np.all(np.diff(arr) > 0):
        raise ConfigError(key, f"cores must be finite and strictly increasing, got {arr.tolist()}")
    return tuple(float(c) for c in arr)


def _positive(key: str, value: float, allow_zero: bool = False) -> float:
    ok = isinstance(value, int | float | np.number) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < 0 or (value == 0 and not allow_zero):
        raise ConfigError(key, f"must be a finite number {'>=' if allow_zero else '>'} 0, got {value!r}")
    return float(value)


def _integer(key: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ConfigError(key, f"must be an integer >= 1, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class RendezvousConfig:
    """Two robots on a plane, each pushed by a force, must reach the origin at the same time, fast.

    ``bounds`` is the half-extent of the arena (m), one number or (x, y). ``start`` is the 8-dim
    state [x1, y1, vx1, vy1, x2, y2, vx2, vy2]; with ``random_start`` each reset instead draws
    positions uniformly inside the bounds and velocities uniformly in +-``random_speed``.
    ``sync_penalty`` is the extra cost per step while exactly one robot has arrived (see
    ``robots.rendezvous.dynamics``). ``action``: ``"index"``, one force index per robot
    (``MultiDiscrete``), or ``"force"``, each robot's (fx, fy) in N within the force levels'
    range (a ``Box`` (2, 2)), for policies that interpolate between the discrete forces.
    """

    step_s: float = 0.4
    substeps: int = 20
    bounds: float | tuple[float, float] = 6.0
    velocity_bound: float = 3.0
    mass: float = 1.0
    damping: float = 1.0
    robot_radius: float = 0.05
    force_levels: tuple[float, ...] = FORCE_LEVELS
    start: tuple[float, ...] = RUN1_START
    random_start: bool = False
    random_speed: float = 0.0
    goal_radius: float = 0.1
    goal_speed: float = 0.2
    sync_penalty: float = 1.0
    max_steps: int = 200
    position_cores: tuple[float, ...] = POSITION_CORES
    velocity_cores: tuple[float, ...] = VELOCITY_CORES
    action: str = "index"

    def __post_init__(self) -> None:
        if self.action not in ACTION_MODES:
            raise ConfigError("action", f"must be one of {', '.join(ACTION_MODES)}, got {self.action!r}")
        _positive("step_s", self.step_s)
        _integer("substeps", self.substeps)
        _integer("max_steps", self.max_steps)
        try:
            bounds = np.asarray(self.bounds, dtype=float)
        except (TypeError, ValueError):
            bounds = np.array([np.nan])
        if bounds.ndim > 1 or bounds.size not in (1, 2) or not np.all(np.isfinite(bounds) & (bounds > 0)):
            raise ConfigError("bounds", f"must be one or two finite numbers > 0 (m), got {self.bounds!r}")
        bx, by = np.broadcast_to(bounds, (2,))
        object.__setattr__(self, "bounds", (float(bx), float(by)))
        for key in ("velocity_bound", "mass", "damping", "robot_radius", "goal_radius"):
            _positive(key, getattr(self, key))
        for key in ("random_speed", "goal_speed", "sync_penalty"):
            _positive(key, getattr(self, key), allow_zero=True)
        levels = np.asarray(self.force_levels, dtype=float)
        if levels.ndim != 1 or levels.size == 0 or not np.all(np.isfinite(levels)) or len(set(levels)) != levels.size:
            raise ConfigError("force_levels", f"must be distinct finite numbers (N), got {self.force_levels!r}")
        object.__setattr__(self, "force_levels", tuple(float(f) for f in levels))
        if self.terminal_speed > self.velocity_bound:
            raise ConfigError(
                "damping",
                f"the largest force {np.abs(levels).max()} N reaches {self.terminal_speed:.3f} m/s, over "
                f"velocity_bound {self.velocity_bound} m/s; raise damping or velocity_bound",
            )
        if self.random_speed > self.velocity_bound:
            raise ConfigError("random_speed", f"exceeds velocity_bound: {self.random_speed} > {self.velocity_bound}")
        object.__setattr__(self, "start", self.check_state(self.start, "start"))
        object.__setattr__(self, "position_cores", check_cores(self.position_cores, "position_cores"))
        object.__setattr__(self, "velocity_cores", check_cores(self.velocity_cores, "velocity_cores"))

    @property
    def dt(self) -> float:
        """One physics substep (s)."""
        return self.step_s / self.substeps

    @property
    def decay(self) -> float:
        """The factor a substep keeps of the velocity: exp(-c / m * dt)."""
        return math.exp(-self.damping / self.mass * self.dt)

    @property
    def terminal_speed(self) -> float:
        """Per-axis speed the largest force settles at under the substep scheme, ``u dt / (m (1 - decay))``."""
        return max(abs(f) for f in self.force_levels) * self.dt / (self.mass * (1.0 - self.decay))

    def state_high(self) -> np.ndarray:
        """Upper bounds of the 8-dim state (the lower bounds are their negatives)."""
        bx, by = self.bounds  # type: ignore[misc]
        v = self.velocity_bound
        return np.array([bx, by, v, v, bx, by, v, v])

    def check_state(self, state: Sequence[float], key: str = "start") -> tuple[float, ...]:
        """An 8-dim state inside the bounds as a tuple, else ConfigError(key, ...)."""
        arr = np.asarray(state, dtype=float)
        if arr.shape != (8,) or not np.all(np.isfinite(arr)):
            raise ConfigError(key, f"must be 8 finite numbers [x1, y1, vx1, vy1, x2, y2, vx2, vy2], got {state!r}")
        high = self.state_high()
        outside = np.flatnonzero(np.abs(arr) > high)
        if outside.size:
            i = int(outside[0])
            raise ConfigError(key, f"component {i} = {arr[i]} lies outside [-{high[i]}, {high[i]}]")
        return tuple(float(a) for a in arr)
