"""The seed's 9 features of an agent's view of the road, its linear reward, and their scales.

phi(s) = [lane, velocity, GF, GB, collision, OGF, OGB, OFV, OBV] (seed 004, section 3.1.3):
lane in {1, 2} (1 is the right lane), velocity an integer in [0, max_speed], gaps bumper to
bumper in metres, capped at ``sensing_range``. A neighbour that is absent (or out of range)
reads as ``sensing_range`` away and driving at the agent's own speed.
"""

from __future__ import annotations

import math

import numpy as np

from sumo_nets.highway.config import ROAD_SPEED, HighwayConfig
from sumo_nets.highway.road import RoadState


def neighbours(
    xs: list[float], speeds: list[float], lanes: list[int], k: int, length: float, reach: float
) -> tuple[tuple[float, float, float, float], tuple[float, float, float, float]]:
    """(gap ahead, speed ahead, gap behind, speed behind) of row ``k`` in its own lane, then in the
    other lane, from the rows' positions, speeds and lanes as plain lists: one Python pass over
    the ~50 rows serves both lanes (it costs a fifth of the numpy calls it replaces). On a tie the
    first row counts."""
    x, v, lane = xs[k], speeds[k], lanes[k]
    other = 1 - lane
    own_front = own_back = other_front = other_back = -1
    own_ahead = other_ahead = math.inf
    own_behind = other_behind = -math.inf
    for j, (xj, lane_j) in enumerate(zip(xs, lanes)):
        dx = xj - x
        if lane_j == lane:
            if j == k:
                continue
            if dx >= 0:
                if dx < own_ahead:
                    own_ahead, own_front = dx, j
            elif dx > own_behind:
                own_behind, own_back = dx, j
        elif lane_j == other:
            if dx >= 0:
                if dx < other_ahead:
                    other_ahead, other_front = dx, j
            elif dx > other_behind:
                other_behind, other_back = dx, j
    return (
        _gaps(xs, speeds, x, v, own_front, own_back, length, reach),
        _gaps(xs, speeds, x, v, other_front, other_back, length, reach),
    )


def _gaps(
    xs: list[float], speeds: list[float], x: float, v: float, front: int, back: int, length: float, reach: float
) -> tuple[float, float, float, float]:
    """Bumper-to-bumper gaps to rows ``front`` and ``back`` (-1: none) and their speeds; beyond ``reach``,
    or absent, a neighbour reads as ``reach`` away at the agent's own speed."""
    gap_front, v_front, gap_back, v_back = reach, v, reach, v
    if front >= 0 and xs[front] - length - x < reach:
        gap_front, v_front = xs[front] - length - x, speeds[front]
    if back >= 0 and x - length - xs[back] < reach:
        gap_back, v_back = x - length - xs[back], speeds[back]
    return max(gap_front, 0.0), float(v_front), max(gap_back, 0.0), float(v_back)


def agent_view(state: RoadState, k: int, cfg: HighwayConfig) -> tuple[np.ndarray, float, float]:
    """phi(s) of the vehicle at row ``k`` (an agent), raw units, and the speeds ahead and behind in its own lane.

    The seed's features leave out the own-lane speeds; ``info`` reports them, from the same search.
    """
    lane = int(state.lane[k])
    xs, speeds, lanes = state.x.tolist(), state.speed.tolist(), state.lane.tolist()
    own, other = neighbours(xs, speeds, lanes, k, cfg.vehicle_length, cfg.sensing_range)
    gf, v_front, gb, v_back = own
    ogf, ofv, ogb, obv = other
    velocity = float(min(max(round(speeds[k]), 0), cfg.max_speed))  # round() is half-to-even, as np.rint
    collision = float(state.ids[k] in state.collided)
    phi = np.array([lane + 1, velocity, gf, gb, collision, ogf, ogb, ofv, obv], dtype=np.float64)
    return phi, v_front, v_back


def features(state: RoadState, k: int, cfg: HighwayConfig) -> np.ndarray:
    """phi(s) of the vehicle at row ``k`` of ``state`` (an agent), raw units."""
    return agent_view(state, k, cfg)[0]


def reward(phi: np.ndarray, theta: np.ndarray) -> float:
    """Seed eq. 3.1: R(s) = theta . phi(s), on the raw features."""
    return float(theta @ phi)


def bounds(cfg: HighwayConfig) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the raw features; they do not depend on the traffic profile."""
    r = cfg.sensing_range
    low = np.zeros(9)
    low[0] = 1.0
    high = np.array([2, cfg.max_speed, r, r, 1, r, r, ROAD_SPEED, ROAD_SPEED], dtype=np.float64)
    return low, high


def scales(cfg: HighwayConfig) -> np.ndarray:
    """What ``normalise_obs`` divides each feature by: lane by 2, speeds by max_speed, gaps by sensing_range."""
    r, v = cfg.sensing_range, cfg.max_speed
    return np.array([2, v, r, r, 1, r, r, v, v], dtype=np.float64)
