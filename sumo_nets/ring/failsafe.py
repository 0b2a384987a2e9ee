"""The AV fail-safe: SUMO's own checks are off for AVs, so this is what prevents rear-ending.

Two rules. The seed's (``failsafe="seed"``): the AV may not end a step faster than the speed
from which it could still stop behind its leader should the leader brake as hard as ``decel``
from now on, braking as hard itself (a 1 m margin at standstill). The default
(``failsafe="time_headway"``) keeps the humans' own IDM spacing as well, so that an AV cannot buy
speed for the humans by tailgating: the same stop with ``s0`` to spare and a time headway ``T``
on top, v' dt + D(v') + T v' <= gap - s0 + (the leader's stop). Because it plans the stop, it
brakes early for a queue ahead and the gap stays above ``s0 + T v`` whenever the leader brakes
no harder than ``decel``. At a steady speed v behind a leader as fast, the worst case of the
leader braking within this step makes it ask for s0 + (T + dt) v + decel dt^2: a step's travel
more than the humans' IDM spacing (about 1.1 s at T = 1 s), which costs an AV-led uniform flow a
few per cent of the analytic equilibrium speed. It brakes at no more than ``decel`` (an AV
handed over inside a jam closes on that spacing gradually); only the seed's rule, which it also
applies, brakes harder.
Positions follow SUMO's Euler update (x' = x + v' dt), under which stopping from speed v at
``decel`` takes about v^2 / (2 decel) + v dt / 2. The leader's speed after this step is taken
at its worst, max(0, v_l - decel dt). Braking to the safe speed may exceed the action bound:
safety outranks the action range. A standstill margin keeps the bumpers apart once both stop.
"""

from __future__ import annotations

import math

STANDSTILL_MARGIN = 1.0  # m


# Plain floats and math, one AV at a time: numpy's per-call cost on one-element arrays was a
# fifth of a ring step (docs/performance.md).
def safe_speed(
    gap: float,
    leader_speed: float,
    dt: float,
    decel: float,
    margin: float = STANDSTILL_MARGIN,
    time_headway: float = 0.0,
) -> float:
    """The largest v' with v' dt + D(v') + T v' <= gap - margin + v_l' dt + D(v_l'), D(v) = v^2/2b + v dt/2."""
    lead = max(leader_speed - decel * dt, 0.0)
    budget = gap - margin + lead * dt + lead * lead / (2 * decel) + lead * dt / 2
    # v'^2 / (2 decel) + (1.5 dt + T) v' - budget <= 0
    linear = 1.5 * dt + time_headway
    root = -linear + math.sqrt(max(linear * linear + 2 * budget / decel, 0.0))
    return max(decel * root, 0.0)


def apply_failsafe(
    accel: float,
    speed: float,
    gap: float,
    leader_speed: float,
    dt: float,
    decel: float,
    max_speed: float,
    headway: tuple[float, float] | None = None,
) -> float:
    """The acceleration actually applied: the command, capped for safety, speed kept >= 0.

    ``headway`` = (min_gap m, time headway s) adds the time-headway rule; None is the seed's rule."""
    target = speed + accel * dt
    if headway is not None:
        spaced = safe_speed(gap, leader_speed, dt, decel, *headway)
        target = min(target, max(spaced, speed - decel * dt))
    target = min(target, safe_speed(gap, leader_speed, dt, decel))
    target = min(max(target, 0.0), max_speed)
    return (target - speed) / dt
