"""Seed 003's consensus task for N e-pucks as a PettingZoo ParallelEnv (agents ``robot_0``, ``robot_1``, ...).

The robots must first meet (every pair within ``meet_distance``, 0.2 m: consensus, latched once
reached) and then arrive together at the destination: the episode succeeds, and terminates, when
every pair is within ``meet_distance`` and every robot within ``goal_radius`` of the destination.
It is truncated after ``max_steps`` steps of ``control_dt`` seconds.

Observation per agent, a float32 vector of 16 (lengths divided by the arena ``size``)::

    [0:8]   the eight raw proximity readings / 100   (0 … 1.02; over 1 means touching)
    [8:10]  own x / size, own y / size              (GPS)
    [10:12] cos(heading), sin(heading)               (compass)
    [12:14] (mean position of the others − own) / size   (zeros for a lone robot)
    [14:16] (destination − own) / size

``state()`` is every agent's observation concatenated in agent order.

Actions come in two variants (``action``). ``move`` (the default), ``Discrete(6)``, held for one
step: 0 forward at full speed, 1 arc left (left wheel at half speed), 2 arc right, 3 spin left
and 4 spin right (wheels at ±``spin_fraction`` of full speed), 5 stop. ``wheels``, a ``Box`` of
(left, right) wheel speeds in rad/s per agent, clipped to the robot's limit, for controllers
such as ``ConsensusProtocol``.

Team reward, the same for every agent, per step: −``step_penalty``; plus ``progress_weight``
times the metres gained — the decrease of the mean pairwise distance until consensus, then the
decrease of the robots' mean distance to the destination; −``collision_penalty`` per new
contact of any robot with a wall, an obstacle or another robot (a touch between two robots is a
contact of each, so it counts twice); +``success_bonus`` on success.

``info`` per agent: ``pose``, ``gps``, ``compass``, raw ``readings``, ``levels`` (discretised),
``others`` (the other robots' positions, (N − 1, 2)), ``distance_to_other`` (to the nearest
other, m), ``destination``, ``distance_to_destination`` (m), ``met`` (consensus latched),
``collisions`` (this robot's contact begins this episode), ``team_collisions``, ``success``,
``time`` and ``dt`` (s).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from controllers.errors import ConfigError
from robots.consensus.arena import Arena, ArenaConfig, build_arena
from robots.consensus.turns import NUM_SENSORS
from robots.sensors import discretise_proximity

OBS_SIZE = NUM_SENSORS + 8
NUM_MOVES = 6
ACTIONS = ("move", "wheels")


@dataclass(frozen=True)
class ConsensusConfig:
    """The task's settings: lengths in m, times in s, rewards in reward units."""

    arena: ArenaConfig = field(default_factory=ArenaConfig)
    control_dt: float = 0.1
    max_steps: int = 3000
    meet_distance: float = 0.2
    goal_radius: float = 0.3
    spin_fraction: float = 0.5
    step_penalty: float = 0.01
    progress_weight: float = 1.0
    collision_penalty: float = 1.0
    success_bonus: float = 10.0
    action: str = "move"  # move: the six discrete moves; wheels: (left, right) wheel speeds per agent, rad/s

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            raise ConfigError("action", f"must be one of {', '.join(ACTIONS)} (got {self.action!r})")
        for key in ("control_dt", "meet_distance", "goal_radius"):
            value = getattr(self, key)
            if not (isinstance(value, int | float) and value > 0 and math.isfinite(value)):
                raise ConfigError(key, f"must be a finite number > 0, got {value!r}")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ConfigError("max_steps", f"must be an integer >= 1, got {self.max_steps!r}")
        if not 0 < self.spin_fraction <= 1:
            raise ConfigError("spin_fraction", f"must be in (0, 1], got {self.spin_fraction!r}")
        for key in ("step_penalty", "progress_weight", "collision_penalty", "success_bonus"):
            value = getattr(self, key)
            if not (isinstance(value, int | float) and math.isfinite(value)):
                raise ConfigError(key, f"must be a finite number, got {value!r}")


def _pairwise(points: np.ndarray, pairs: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The distances (m) between the ``pairs`` (index arrays) of (N, 2) points, flat."""
    i, j = pairs
    return np.hypot(*(points[i] - points[j]).T)


class ConsensusEnv(ParallelEnv):
    """N e-pucks meeting and then driving together to a destination; see the module docstring."""

    metadata = {"render_modes": [], "name": "consensus_v0"}

    def __init__(self, config: ConsensusConfig | None = None) -> None:
        self.config = config or ConsensusConfig()
        c = self.config
        self._arena_config = replace(c.arena, world=replace(c.arena.world, dt=c.control_dt))
        n = c.arena.robots
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agents: list[str] = []
        high = np.array([1.05] * NUM_SENSORS + [1.0] * 8, dtype=np.float32)
        low = np.array([0.0] * NUM_SENSORS + [0.0, 0.0] + [-1.0] * 6, dtype=np.float32)
        self._obs_space = spaces.Box(low, high, dtype=np.float32)
        limit = c.arena.robot.max_wheel_speed
        self._act_space = (
            spaces.Box(-limit, limit, shape=(2,), dtype=np.float32)
            if c.action == "wheels"
            else spaces.Discrete(NUM_MOVES)
        )
        self.state_space = spaces.Box(np.tile(low, n), np.tile(high, n), dtype=np.float32)
        self._pairs = np.triu_indices(n, k=1)
        self.arena: Arena | None = None
        self._rng = np.random.default_rng()
        self._reset_counters()

    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Space:
        return self._act_space

    def _reset_counters(self) -> None:
        self.steps = 0
        self.met = False
        self.consensus_time: float | None = None
        self.success = False
        self._contacts = np.zeros(len(self.possible_agents), dtype=np.int64)
        self._readings = np.zeros((len(self.possible_agents), NUM_SENSORS))
        self._pos = np.zeros((len(self.possible_agents), 2))

    @property
    def time(self) -> float:
        """Seconds since the episode began."""
        return round(self.steps * self.config.control_dt, 9)

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self.arena = build_arena(self._arena_config, self._rng)
        self.agents = list(self.possible_agents)
        self._reset_counters()
        self._sense()
        self.met = self._all_met()
        if self.met:
            self.consensus_time = 0.0
        return self._observations(), self._infos()

    # -- stepping ---------------------------------------------------------------------------

    def step(self, actions: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One ``control_dt`` step: a discrete move, or (``action="wheels"``) wheel speeds, per agent."""
        if self.config.action == "wheels":
            return self._step_wheels(actions)
        self._require_actions(actions)
        full = self.config.arena.robot.max_wheel_speed
        spin = self.config.spin_fraction * full
        table = ((full, full), (full / 2, full), (full, full / 2), (-spin, spin), (spin, -spin), (0.0, 0.0))
        wheels = {}
        for agent in self.agents:
            a = actions[agent]
            a = a.item() if isinstance(a, np.ndarray) and a.shape == () else a
            if isinstance(a, bool) or not isinstance(a, int | np.integer) or not 0 <= a < NUM_MOVES:
                raise ValueError(f"actions[{agent!r}]: must be an integer in [0, {NUM_MOVES - 1}], got {a!r}")
            wheels[agent] = table[int(a)]
        return self._advance(wheels)

    def _step_wheels(self, wheels: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One step with (left, right) wheel speeds in rad/s per agent (clipped to the robot's limit)."""
        self._require_actions(wheels)
        pairs = {}
        for agent in self.agents:
            pair = np.asarray(wheels[agent], dtype=float)
            if pair.shape != (2,) or not np.all(np.isfinite(pair)):
                raise ValueError(
                    f"actions[{agent!r}]: must be a finite (left, right) pair in rad/s, got {wheels[agent]!r}"
                )
            pairs[agent] = (float(pair[0]), float(pair[1]))
        return self._advance(pairs)

    def _require_actions(self, actions: Mapping[str, Any]) -> None:
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset() first")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions: missing an action for {', '.join(missing)}")

    def _advance(self, wheels: Mapping[str, tuple[float, float]]) -> tuple[dict, dict, dict, dict, dict]:
        arena, c = self.arena, self.config
        assert arena is not None
        before_pair, before_goal = self.mean_pair_distance(), self.mean_goal_distance()
        for i, agent in enumerate(self.possible_agents):
            arena.robots[i].set_wheel_speeds(*wheels[agent])
        arena.world.step()
        self.steps += 1
        self._sense()
        totals = np.array([sum(arena.world.contacts[r.name].values()) for r in arena.robots], dtype=np.int64)
        new_contacts = int((totals - self._contacts).sum())
        self._contacts = totals
        was_met = self.met
        if not self.met and self._all_met():
            self.met, self.consensus_time = True, self.time
        gained = before_goal - self.mean_goal_distance() if was_met else before_pair - self.mean_pair_distance()
        self.success = self._succeeded()
        reward = (
            -c.step_penalty
            + c.progress_weight * gained
            - c.collision_penalty * new_contacts
            + (c.success_bonus if self.success else 0.0)
        )
        truncated = not self.success and self.steps >= c.max_steps
        agents = self.agents
        if self.success or truncated:
            self.agents = []
        return (
            self._observations(agents),
            {a: float(reward) for a in agents},
            {a: self.success for a in agents},
            {a: truncated for a in agents},
            self._infos(agents),
        )

    # -- measurements -----------------------------------------------------------------------

    def _sense(self) -> None:
        assert self.arena is not None
        self._readings = np.array([s.read().readings for s in self.arena.sensors])
        self._pos = np.array([r.position for r in self.arena.robots])

    def positions(self) -> np.ndarray:
        """Every robot's (x, y), m, as (N, 2)."""
        return self._pos.copy()

    @property
    def collisions(self) -> int:
        """Contact begins of all robots this episode."""
        return int(self._contacts.sum())

    def mean_pair_distance(self) -> float:
        """The mean pairwise distance between robots, m (0 for one robot)."""
        d = _pairwise(self._pos, self._pairs)
        return float(d.mean()) if len(d) else 0.0

    def mean_goal_distance(self) -> float:
        """The robots' mean distance to the destination, m."""
        assert self.arena is not None
        return float(np.hypot(*(self._pos - self.arena.destination).T).mean())

    def _all_met(self) -> bool:
        d = _pairwise(self._pos, self._pairs)
        return bool(len(d) == 0 or d.max() <= self.config.meet_distance)

    def _succeeded(self) -> bool:
        assert self.arena is not None
        to_goal = np.hypot(*(self._pos - self.arena.destination).T)
        return self._all_met() and bool(to_goal.max() <= self.config.goal_radius)

    def _observations(self, agents: list[str] | None = None) -> dict[str, np.ndarray]:
        obs = self._all_observations()
        return {a: obs[i] for i, a in enumerate(self.possible_agents) if a in (agents or self.agents)}

    def _all_observations(self) -> np.ndarray:
        arena = self.arena
        assert arena is not None
        size = arena.size
        pos = self._pos
        n = len(pos)
        out = np.zeros((n, OBS_SIZE), dtype=np.float32)
        for i, robot in enumerate(arena.robots):
            others = np.delete(pos, i, axis=0)
            rel = (others.mean(axis=0) - pos[i]) / size if len(others) else np.zeros(2)
            h = robot.heading
            out[i] = np.concatenate(
                [
                    self._readings[i] / 100.0,
                    pos[i] / size,
                    [math.cos(h), math.sin(h)],
                    rel,
                    (arena.destination - pos[i]) / size,
                ]
            )
        return np.clip(out, self._obs_space.low, self._obs_space.high)

    def state(self) -> np.ndarray:
        """Every agent's observation concatenated in agent order, float32 (16 N,)."""
        return self._all_observations().reshape(-1)

    def _infos(self, agents: list[str] | None = None) -> dict[str, dict[str, Any]]:
        arena = self.arena
        assert arena is not None
        pos = self._pos
        infos = {}
        for i, agent in enumerate(self.possible_agents):
            if agent not in (agents or self.agents):
                continue
            others = np.delete(pos, i, axis=0)
            near = float(np.hypot(*(others - pos[i]).T).min()) if len(others) else 0.0
            infos[agent] = {
                "pose": arena.robots[i].pose,
                "gps": pos[i].copy(),
                "compass": arena.robots[i].heading,
                "readings": self._readings[i].copy(),
                "levels": discretise_proximity(self._readings[i]),
                "others": others,
                "distance_to_other": near,
                "destination": arena.destination.copy(),
                "distance_to_destination": float(np.hypot(*(arena.destination - pos[i]))),
                "met": self.met,
                "collisions": int(self._contacts[i]),
                "team_collisions": int(self._contacts.sum()),
                "success": self.success,
                "time": self.time,
                "dt": self.config.control_dt,
            }
        return infos

    def close(self) -> None:
        self.arena = None


StepFn = Callable[[dict, dict], tuple[dict, dict, dict, dict, dict]]


def run_team_episode(
    env: ConsensusEnv, step: StepFn, seed: int | None = None, watch: Callable[[ConsensusEnv], None] | None = None
) -> dict[str, Any]:
    """Run one episode, ``step(obs, infos)`` advancing ``env`` (by ``env.step``, watched or adapted).

    ``watch(env)`` is called before every step. Returns ``success``, ``collisions`` (contact
    begins, all robots), ``time_to_destination`` (s at success, else None), ``consensus_time`` (s
    when consensus latched, else None), ``mean_inter_robot_distance_after_consensus`` (m, the mean
    pairwise distance averaged over the steps from the latch on; None without consensus),
    ``steps``, ``time`` and ``return`` (the team reward summed).
    """
    obs, infos = env.reset(seed=seed)
    total = 0.0
    after: list[float] = []
    if env.met:
        after.append(env.mean_pair_distance())
    while env.agents:
        if watch is not None:
            watch(env)
        obs, rewards, _, _, infos = step(obs, infos)
        total += next(iter(rewards.values()))
        if env.met:
            after.append(env.mean_pair_distance())
    return {
        "success": bool(env.success),
        "collisions": env.collisions,
        "time_to_destination": env.time if env.success else None,
        "consensus_time": env.consensus_time,
        "mean_inter_robot_distance_after_consensus": float(np.mean(after)) if after else None,
        "steps": env.steps,
        "time": env.time,
        "return": total,
    }


def run_protocol_episode(
    env: ConsensusEnv, protocol: Any, seed: int | None = None, watch: Callable[[ConsensusEnv], None] | None = None
) -> dict[str, Any]:
    """``run_team_episode`` under a policy with the controller call shape (``act(obs, infos)``, ``reset()``)."""
    protocol.reset()
    return run_team_episode(env, lambda obs, infos: env.step(protocol.act(obs, infos)), seed, watch)
