"""A hand-written highway driver: keep a safe gap, overtake through the other lane when it is clear.

A baseline for the highway task, for either backend: it reads the physical quantities in
``info`` and returns one of the task's four actions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from controllers.errors import require_finite

# The highway task's action indices (sumo_nets.highway.ACTIONS; a test checks they agree).
ACCELERATE, DECELERATE, SHIFT_LANE, DO_NOTHING = 0, 1, 2, 3


@dataclass
class HighwayRulesParams:
    time_headway: float = 0.6  # s of gap kept per m/s of own speed
    min_gap: float = 4.0  # m kept at any speed
    braking: float = 3.0  # m/s^2 assumed when working out the gap a speed difference needs
    back_min_gap: float = 2.0  # m left to a follower in the other lane when cutting in
    back_time_headway: float = 0.2  # s of gap left to that follower per m/s of its speed
    lane_change_cooldown_s: float = 2.0  # no second lane change before the first is done

    def validate(self, key: str = "controller") -> None:
        """Every value a finite number >= 0 (``braking`` > 0); ConfigError at ``key.<field>``."""
        require_finite(self, key, positive=("braking",))


def needed_gap(v_follow: float, v_lead: float, braking: float, min_gap: float, headway: float) -> float:
    """The gap a follower at ``v_follow`` needs behind a leader at ``v_lead``."""
    closing = max(0.0, v_follow - v_lead)
    return min_gap + headway * v_follow + closing**2 / (2 * braking)


class HighwayRules:
    def __init__(self, params: HighwayRulesParams | None = None, dt: float = 0.1, max_speed: float = 22.0) -> None:
        self.params = params or HighwayRulesParams()
        self.dt = dt
        self.max_speed = max_speed  # the task's top speed: accelerate up to it
        self._since_change = float("inf")

    def reset(self) -> None:
        self._since_change = float("inf")

    def act(self, obs: Any, info: dict[str, Any]) -> int:
        p, v = self.params, info["speed"]
        self._since_change += self.dt
        need_ahead = needed_gap(v, info["speed_front"], p.braking, p.min_gap, p.time_headway)
        ahead_ok = info["gap_front"] > need_ahead
        other_front_ok = info["other_gap_front"] > needed_gap(
            v, info["other_speed_front"], p.braking, p.min_gap, p.time_headway
        )
        other_back_ok = info["other_gap_back"] > needed_gap(
            info["other_speed_back"], v, p.braking, p.back_min_gap, p.back_time_headway
        )
        can_change = other_front_ok and other_back_ok and self._since_change >= p.lane_change_cooldown_s
        faster_there = (
            info["other_speed_front"] > info["speed_front"] + 0.5 or info["other_gap_front"] > info["gap_front"] + 20
        )
        if not ahead_ok:
            return self._shift() if can_change and faster_there else DECELERATE
        blocked = info["gap_front"] < 3 * need_ahead and info["speed_front"] < v
        if blocked and can_change and faster_there:
            return self._shift()
        return ACCELERATE if v < self.max_speed - 0.1 else DO_NOTHING

    def _shift(self) -> int:
        self._since_change = 0.0
        return SHIFT_LANE
