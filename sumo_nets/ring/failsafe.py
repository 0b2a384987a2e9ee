"""The AV fail-safe: SUMO's own checks are off for AVs, so this is what prevents rear-ending.

The AV may not end a step faster than the speed from which it could still stop behind its
leader should the leader brake as hard as ``decel`` from now on, braking as hard itself.
Positions follow SUMO's Euler update (x' = x + v' dt), under which stopping from speed v at
``decel`` takes about v^2 / (2 decel) + v dt / 2. The leader's speed after this step is taken
at its worst, max(0, v_l - decel dt). Braking to the safe speed may exceed the action bound:
safety outranks the action range. A standstill margin keeps the bumpers apart once both stop.
"""

from __future__ import annotations

import numpy as np

STANDSTILL_MARGIN = 1.0  # m


def safe_speed(gap: np.ndarray, leader_speed: np.ndarray, dt: float, decel: float) -> np.ndarray:
    """The largest v' with v' dt + D(v') <= gap - margin + v_l' dt + D(v_l'), D(v) = v^2/2b + v dt/2."""
    lead = np.maximum(leader_speed - decel * dt, 0.0)
    budget = gap - STANDSTILL_MARGIN + lead * dt + lead**2 / (2 * decel) + lead * dt / 2
    # v'^2 / (2 decel) + 1.5 dt v' - budget <= 0
    root = -1.5 * dt + np.sqrt(np.maximum(2.25 * dt**2 + 2 * budget / decel, 0.0))
    return np.maximum(decel * root, 0.0)


def apply_failsafe(
    accel: np.ndarray,
    speed: np.ndarray,
    gap: np.ndarray,
    leader_speed: np.ndarray,
    dt: float,
    decel: float,
    max_speed: float,
) -> np.ndarray:
    """The acceleration actually applied: the command, capped for safety, speed kept >= 0."""
    target = speed + accel * dt
    target = np.minimum(target, safe_speed(gap, leader_speed, dt, decel))
    target = np.clip(target, 0.0, max_speed)
    return (target - speed) / dt
