"""Seed 003's consensus controller for N e-pucks: meet, then drive together, Q-table turns round obstacles.

Per robot and control step, reading only each agent's ``info`` (``gps``, ``compass``,
``readings``, ``destination``, ``dt``, as ``ConsensusEnv`` gives them):

1. An avoidance turn under way (``turns.Maneuver``: spin, then ``forward_distance`` ahead) goes on.
2. Else, if the obstacle threshold holds, the Q-table's greedy turn for the current state starts
   one. For a row never learnt (all values equal) the seed uses "predefined actions or default
   behavior" without saying which; ours is ``turns.default_turn`` (``fallback_turn``; off, the
   row's first turn, as an argmax over equal values gives).
3. Else, while any two robots are more than ``meet_distance`` apart: head for the mean position
   of the other robots.
4. Else (consensus): head for the destination.

Heading for a point: spin on the spot while the heading error exceeds ``turn_in_place_deg``,
else drive at full speed steering proportionally to the error (the seed rotates to face the
target and then drives, with no numbers given).

That much is the seed's protocol (its Algorithm 2). Four additions, each a flag, on by default;
``SEED_PROTOCOL`` turns them all off:

- ``commit_side``: a purely reactive avoider that re-aims at a goal straight behind an obstacle
  dithers: each re-aim makes the obstacle look to be on the other side, so the next turn undoes
  the last. With it, the first turn of a detour fixes its side (left or right), later turns
  take the best Q-value *on that side*, and the detour ends after ``detour_clear`` metres
  driven without the threshold holding.
- ``formation_slots``: after consensus each robot heads for its own slot ``formation_spacing / 2``
  from the destination, on the side it held when consensus was reached, so the team arrives
  side by side instead of converging on one point.
- ``leader_slowdown``: a robot more than ``lead_slack`` closer to its slot than the others' mean
  slows down (to a stop at twice that lead) until they catch up.
- ``regroup``: consensus latches; the team meets again only once it spreads beyond
  ``regroup_distance``, and drives on when back within ``meet_distance`` (hysteresis). Off, the
  seed's rule: meet again whenever any pair is more than ``meet_distance`` apart.

``turn_counts`` counts, since the last ``reset``, the turns taken from the table, from the
fallback, and from an unlearnt row's first turn.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers.errors import ConfigError
from robots.consensus.turns import (
    NUM_ACTIONS,
    NUM_STATES,
    TURN_DEGREES,
    Maneuver,
    check_threshold,
    default_turn,
    level_index,
    state_index,
    threshold_holds,
)
from robots.drive import EPUCK, DriveParams

Policy = Callable[[np.ndarray], int]

ADDITIONS = ("commit_side", "formation_slots", "leader_slowdown", "regroup")
SEED_PROTOCOL = dict.fromkeys(ADDITIONS, False)  # seed 003's protocol alone: ConsensusProtocol(q, **SEED_PROTOCOL)
TURN_SOURCES = ("table", "fallback", "unlearnt_first")  # the keys of ConsensusProtocol.turn_counts


@dataclass
class _RobotState:
    maneuver: Maneuver | None = None
    detour_side: int = 0
    free_distance: float = 0.0
    last_position: np.ndarray | None = None
    slot: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass
class _TeamState:
    met: bool = False
    regrouping: bool = False
    robots: dict[str, _RobotState] = field(default_factory=dict)


def _check_table(table: np.ndarray | Policy) -> np.ndarray | Policy:
    if callable(table):
        return table
    q = np.asarray(table, dtype=float)
    if q.shape != (NUM_STATES, NUM_ACTIONS):
        raise ConfigError("q_table", f"must have shape ({NUM_STATES}, {NUM_ACTIONS}), got {q.shape}")
    return q


class ConsensusProtocol:
    """The controller; ``act(obs, infos)`` returns ``{agent: (left, right)}`` wheel speeds in rad/s, for a
    ``ConsensusEnv`` with ``action="wheels"``; it reads only the infos.

    ``q_table`` is a (4⁸, 6) array (rows as ``turns.state_index``, columns as
    ``turns.TURN_DEGREES``) or a policy mapping the eight level indices to a turn index, shared
    by every robot; or a mapping agent → such a table, one per robot (``qtable_io.transfer``).
    Distances are in m, angles in degrees, ``steering_gain`` in (rad/s) per rad of error.
    """

    def __init__(
        self,
        q_table: np.ndarray | Policy | Mapping[str, np.ndarray | Policy],
        threshold: int = 75,
        meet_distance: float = 0.2,
        forward_distance: float = 0.1,
        formation_spacing: float = 0.14,
        arrive_radius: float = 0.03,
        lead_slack: float = 0.1,
        regroup_distance: float = 0.5,
        turn_in_place_deg: float = 30.0,
        steering_gain: float = 3.0,
        commit_side: bool = True,
        detour_clear: float = 0.4,
        formation_slots: bool = True,
        leader_slowdown: bool = True,
        regroup: bool = True,
        fallback_turn: bool = True,
        params: DriveParams = EPUCK,
    ) -> None:
        if isinstance(q_table, Mapping):
            if not q_table:
                raise ConfigError("q_table", "a per-robot mapping needs at least one table")
            self._tables: dict[str, np.ndarray | Policy] = {str(a): _check_table(t) for a, t in q_table.items()}
            self._shared: np.ndarray | Policy | None = None
        else:
            self._tables, self._shared = {}, _check_table(q_table)
        self.threshold = check_threshold(threshold)
        for key, value in (
            ("meet_distance", meet_distance),
            ("formation_spacing", formation_spacing),
            ("arrive_radius", arrive_radius),
            ("lead_slack", lead_slack),
            ("turn_in_place_deg", turn_in_place_deg),
            ("steering_gain", steering_gain),
        ):
            if not (isinstance(value, int | float) and value > 0 and math.isfinite(value)):
                raise ConfigError(key, f"must be a finite number > 0, got {value!r}")
        if not formation_spacing < meet_distance:
            raise ConfigError("formation_spacing", f"must be below meet_distance {meet_distance} m")
        if not regroup_distance > meet_distance:
            raise ConfigError("regroup_distance", f"must exceed meet_distance {meet_distance} m")
        self.meet_distance = float(meet_distance)
        self.forward_distance = float(forward_distance)
        self.formation_spacing = float(formation_spacing)
        self.arrive_radius = float(arrive_radius)
        self.lead_slack = float(lead_slack)
        self.regroup_distance = float(regroup_distance)
        self.turn_in_place = math.radians(turn_in_place_deg)
        self.steering_gain = float(steering_gain)
        for key, flag in (
            ("commit_side", commit_side),
            ("formation_slots", formation_slots),
            ("leader_slowdown", leader_slowdown),
            ("regroup", regroup),
            ("fallback_turn", fallback_turn),
        ):
            if not isinstance(flag, bool | np.bool_):
                raise ConfigError(key, f"must be true or false, got {flag!r}")
        self.commit_side = bool(commit_side)
        self.detour_clear = float(detour_clear)
        self.formation_slots = bool(formation_slots)
        self.leader_slowdown = bool(leader_slowdown)
        self.regroup = bool(regroup)
        self.fallback_turn = bool(fallback_turn)
        self.params = params
        self.team = _TeamState()
        self.turn_counts = dict.fromkeys(TURN_SOURCES, 0)

    def reset(self) -> None:
        """Forget every robot's turn, detour and slot, the consensus latch and the turn counts."""
        self.team = _TeamState()
        self.turn_counts = dict.fromkeys(TURN_SOURCES, 0)

    @property
    def met(self) -> bool:
        return self.team.met

    # -- the turn the Q-table picks ---------------------------------------------------------

    def table_for(self, agent: str | None = None) -> np.ndarray | Policy:
        """The Q-table (or policy) ``agent`` decides with."""
        if self._shared is not None:
            return self._shared
        if agent not in self._tables:
            raise KeyError(f"q_table: no table for {agent!r}; have {', '.join(self._tables)}")
        return self._tables[agent]

    def choose_turn(self, readings: np.ndarray, side: int = 0, agent: str | None = None) -> int:
        """The greedy turn for these raw readings; ``side`` +1/−1 keeps to left/right turns."""
        levels = level_index(readings)
        allowed = [a for a in range(NUM_ACTIONS) if side == 0 or np.sign(TURN_DEGREES[a]) == side]
        table = self.table_for(agent)
        if callable(table):
            self.turn_counts["table"] += 1
            action = int(table(levels))
            if action in allowed:
                return action
            return max(allowed, key=lambda a: abs(TURN_DEGREES[a]))
        row = table[state_index(levels)]
        if np.all(row == row[0]):
            if not self.fallback_turn:
                self.turn_counts["unlearnt_first"] += 1
                return allowed[0]
            self.turn_counts["fallback"] += 1
            action = default_turn(readings)
            if action in allowed:
                return action
            return next(a for a in allowed if abs(TURN_DEGREES[a]) == abs(TURN_DEGREES[action]))
        self.turn_counts["table"] += 1
        return max(allowed, key=lambda a: row[a])

    # -- control ----------------------------------------------------------------------------

    def act(self, obs: Any, infos: Mapping[str, Mapping[str, Any]]) -> dict[str, tuple[float, float]]:
        agents = list(infos)
        pos = {a: np.asarray(infos[a]["gps"], dtype=float) for a in agents}
        for a in agents:
            self.team.robots.setdefault(a, _RobotState())
        spread = max((math.dist(pos[a], pos[b]) for i, a in enumerate(agents) for b in agents[i + 1 :]), default=0.0)
        if not self.team.met and spread <= self.meet_distance:
            self.team.met = True
            self._assign_slots(pos)
        if self.team.met:
            apart = spread > (self.regroup_distance if self.regroup else self.meet_distance)
            if apart:
                self.team.regrouping = True
            elif self.team.regrouping and spread <= self.meet_distance:
                # The robots may have swapped sides on the way: slots from before would cross paths.
                self.team.regrouping = False
                self._assign_slots(pos)
        return {a: self._control(a, infos[a], pos) for a in agents}

    def _assign_slots(self, pos: Mapping[str, np.ndarray]) -> None:
        centre = np.mean(list(pos.values()), axis=0)
        for k, (agent, p) in enumerate(pos.items()):
            offset = p - centre
            norm = float(np.hypot(*offset))
            if norm < 1e-6:
                angle = math.tau * k / len(pos)
                offset, norm = np.array([math.cos(angle), math.sin(angle)]), 1.0
            radius = self.formation_spacing / 2 if len(pos) > 1 and self.formation_slots else 0.0
            self.team.robots[agent].slot = offset / norm * radius

    def _control(self, agent: str, info: Mapping[str, Any], pos: Mapping[str, np.ndarray]) -> tuple[float, float]:
        me = self.team.robots[agent]
        p = pos[agent]
        heading = float(info["compass"])
        dt = float(info["dt"])
        readings = np.asarray(info["readings"], dtype=float)
        if me.maneuver is not None:
            wheels = me.maneuver.command(float(p[0]), float(p[1]), heading, readings)
            if wheels is not None:
                return wheels
            me.maneuver = None
        if me.detour_side and me.last_position is not None:
            me.free_distance += math.dist(me.last_position, p)
            if me.free_distance >= self.detour_clear:
                me.detour_side = 0
        me.last_position = p.copy()
        if threshold_holds(readings, self.threshold):
            action = self.choose_turn(readings, me.detour_side if self.commit_side else 0, agent)
            if self.commit_side and not me.detour_side:
                me.detour_side = int(np.sign(TURN_DEGREES[action]))
            me.free_distance = 0.0
            me.maneuver = Maneuver(action, heading, self.params, dt, self.forward_distance)
            wheels = me.maneuver.command(float(p[0]), float(p[1]), heading, readings)
            return wheels if wheels is not None else (0.0, 0.0)
        others = [q for a, q in pos.items() if a != agent]
        if not others:
            return self._drive_to(p, heading, np.asarray(info["destination"], dtype=float), 1.0, dt)
        if not self.team.met or self.team.regrouping:
            target = np.mean(others, axis=0)
            if math.dist(p, target) <= self.meet_distance / 2:
                return 0.0, 0.0
            return self._drive_to(p, heading, target, 1.0, dt)
        destination = np.asarray(info["destination"], dtype=float)
        target = destination + me.slot
        mine = math.dist(p, target)
        theirs = np.mean([math.dist(pos[a], destination + self.team.robots[a].slot) for a in pos if a != agent])
        lead = theirs - mine
        scale = min(1.0, max(0.0, 2.0 - lead / self.lead_slack)) if self.leader_slowdown else 1.0
        return self._drive_to(p, heading, target, scale, dt)

    def _drive_to(
        self, p: np.ndarray, heading: float, target: np.ndarray, scale: float, dt: float
    ) -> tuple[float, float]:
        delta = target - p
        if float(np.hypot(*delta)) <= self.arrive_radius:
            return 0.0, 0.0
        err = math.remainder(math.atan2(delta[1], delta[0]) - heading, math.tau)
        r, half_axle, cap = self.params.wheel_radius, self.params.axle_length / 2, self.params.max_wheel_speed
        if abs(err) > self.turn_in_place:
            w = min(max(err / dt * half_axle / r, -cap), cap)
            return -w, w
        v = scale * self.params.max_linear_speed
        omega = self.steering_gain * err
        left, right = (v - omega * half_axle) / r, (v + omega * half_axle) / r
        # Scale both wheels down together so clipping keeps the turn rate's sign and ratio.
        peak = max(abs(left), abs(right), cap)
        return left * cap / peak, right * cap / peak
