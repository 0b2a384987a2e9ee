"""The highway MDP on top of a backend: actions, observation, reward, termination and info.

The Gymnasium env (one agent) and the PettingZoo env (several) are thin shells over
``HighwayTask``, and the task is the same whichever backend simulates the road.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from sumo_nets.highway import traffic
from sumo_nets.highway.config import ACTIONS, HighwayConfig, validate
from sumo_nets.highway.features import agent_view, bounds, reward, scales
from sumo_nets.highway.road import AgentCommand, HighwayBackend, RoadState

ACCELERATE, DECELERATE, SHIFT_LANE, DO_NOTHING = range(len(ACTIONS))


def make_backend(cfg: HighwayConfig) -> HighwayBackend:
    if cfg.backend == "sumo":
        from sumo_nets.highway.sumo_backend import SumoHighway

        return SumoHighway(cfg)
    from sumo_nets.highway.highway_env_backend import HighwayEnvRoad  # highway-env is only needed here

    return HighwayEnvRoad(cfg)


class HighwayTask:
    def __init__(self, cfg: HighwayConfig) -> None:
        validate(cfg)
        self.cfg = cfg
        self.agents = traffic.agent_ids(cfg)
        self.theta = np.asarray(cfg.theta, dtype=np.float64)
        low, high = bounds(cfg)
        self._scale = scales(cfg) if cfg.normalise_obs else np.ones(len(low))
        self.observation_space = spaces.Box(
            (low / self._scale).astype(np.float32), (high / self._scale).astype(np.float32), dtype=np.float32
        )
        self._low = self.observation_space.low.astype(np.float64)
        self._high = self.observation_space.high.astype(np.float64)
        n = cfg.num_agents
        self.state_space = spaces.Box(
            np.tile(self.observation_space.low, n), np.tile(self.observation_space.high, n), dtype=np.float32
        )
        self.action_space = spaces.Discrete(len(ACTIONS))
        self._obs = np.zeros((n, len(low)), dtype=np.float32)  # the last observations, for global_state()
        self.backend = make_backend(cfg)
        self.state: RoadState | None = None
        self.steps = 0

    # -- the MDP ---------------------------------------------------------------------------

    def reset(self, rng: np.random.Generator) -> tuple[np.ndarray, list[dict[str, Any]]]:
        cfg = self.cfg
        agents = traffic.agent_placements(cfg)
        vehicles = traffic.vehicle_placements(cfg, rng)
        drivers = traffic.draw_drivers(cfg.profile, len(vehicles), rng)
        inflow_rng = np.random.default_rng(rng.integers(2**63))

        def draw() -> traffic.Driver:
            return traffic.draw_drivers(cfg.profile, 1, inflow_rng)[0]

        self.state = self.backend.reset(agents, vehicles, drivers, draw, int(rng.integers(2**31 - 1)))
        self.vehicle_names: list[str] = []  # index -> the simulator's id, this episode (agents first)
        self._vehicle_index: dict[str, int] = {}
        self.steps = 0
        self.targets = [p.lane for p in agents]
        self.collisions = np.zeros(len(agents), dtype=np.int64)
        self.env_lane_changes = 0
        self.accels = np.zeros(len(agents))
        self._to_pass = [self._ahead_of(k) for k in range(len(agents))]
        self._passed_rows: list[str] | None = None
        self._to_pass_mask: list[np.ndarray] = []
        self._indexed_rows: list[str] | None = None
        self._row_index = np.zeros(0, dtype=np.int64)
        views = self._views()
        return self._observe(views), self._infos(views)

    def step(self, actions: list[Any]) -> tuple[np.ndarray, np.ndarray, bool, bool, list[dict[str, Any]]]:
        decoded = [self.decode_action(a) for a in actions]
        previous = self.state.speed[: len(self.agents)].copy()
        self.state = self.backend.step([self._command(k, a) for k, a in enumerate(decoded)])
        self.steps += 1
        self.accels = (self.state.speed[: len(self.agents)] - previous) / self.cfg.step_length
        self.env_lane_changes += self.state.lane_changes
        for k, vid in enumerate(self.agents):
            self.collisions[k] += vid in self.state.collided
        views = self._views()
        rewards = np.array([reward(phi, self.theta) for phi, _, _ in views])
        terminated = bool(self.state.collided)
        truncated = self.steps >= self.cfg.horizon_steps and not terminated
        return self._observe(views), rewards, terminated, truncated, self._infos(views)

    def decode_action(self, action: Any) -> int:
        if type(action) is int and 0 <= action < len(ACTIONS):  # the common case, without numpy's overhead
            return action
        index = np.asarray(action).reshape(-1)
        if index.size != 1 or index[0] not in range(len(ACTIONS)):
            raise ValueError(
                f"action: must be an integer in [0, {len(ACTIONS) - 1}] "
                f"({', '.join(f'{i} {name}' for i, name in enumerate(ACTIONS))}), got {action!r}"
            )
        return int(index[0])

    def runs_here(self) -> bool:
        """Whether the backend can simulate in this process now (libsumo's one simulation is free)."""
        return self.backend.runs_here()

    def global_state(self) -> np.ndarray:
        """Every agent's observation, in agent order: what a centralised critic or mixer sees."""
        return self._obs.reshape(-1)

    def close(self) -> None:
        self.backend.close()

    # -- helpers ---------------------------------------------------------------------------

    def _command(self, k: int, action: int) -> AgentCommand:
        cfg, v = self.cfg, float(self.state.speed[k])
        if action == ACCELERATE:
            v = min(v + cfg.accel * cfg.step_length, cfg.max_speed)
        elif action == DECELERATE:
            v = max(v - cfg.decel * cfg.step_length, 0.0)
        elif action == SHIFT_LANE:
            self.targets[k] = 1 - int(self.state.lane[k])
        return AgentCommand(speed=v, target_lane=self.targets[k])

    def _ahead_of(self, k: int) -> set[str]:
        s = self.state
        return {vid for vid, x, agent in zip(s.ids, s.x, s.is_agent) if not agent and x > s.x[k]}

    def _passed(self, k: int) -> int:
        s = self.state
        if s.ids is not self._passed_rows:  # the rows changed: which of them agent k has to pass
            self._passed_rows = s.ids
            self._to_pass_mask = [np.fromiter(map(p.__contains__, s.ids), bool, len(s.ids)) for p in self._to_pass]
        rear = s.x[k] - self.cfg.vehicle_length
        return int(np.count_nonzero(self._to_pass_mask[k] & (s.x < rear)))

    def _views(self) -> list[tuple[np.ndarray, float, float]]:
        return [agent_view(self.state, k, self.cfg) for k in range(len(self.agents))]

    def _observe(self, views: list[tuple[np.ndarray, float, float]]) -> np.ndarray:
        """The agents' observations; kept for ``global_state``, which PettingZoo asks for after every step."""
        obs = np.array([phi for phi, _, _ in views])
        obs /= self._scale
        np.maximum(obs, self._low, out=obs)  # np.clip, without its dispatch overhead (this runs every step)
        np.minimum(obs, self._high, out=obs)
        self._obs = obs.astype(np.float32)
        return self._obs

    def _indices(self, ids: list[str]) -> np.ndarray:
        """Each vehicle's number in this episode, given in order of first appearance (info holds numbers only)."""
        if ids is not self._indexed_rows:
            for vid in ids:
                if vid not in self._vehicle_index:
                    self._vehicle_index[vid] = len(self.vehicle_names)
                    self.vehicle_names.append(vid)
            self._indexed_rows = ids
            self._row_index = np.array([self._vehicle_index[vid] for vid in ids], dtype=np.int64)
        return self._row_index.copy()

    def _infos(self, views: list[tuple[np.ndarray, float, float]]) -> list[dict[str, Any]]:
        if not self.cfg.step_info:
            return [{} for _ in views]
        s = self.state
        shared = {
            "time": s.time,
            "vehicle_index": self._indices(s.ids),
            "vehicle_x": s.x.copy(),
            "vehicle_lane": s.lane + 1,
            "vehicle_speed": s.speed.copy(),
            "vehicle_is_agent": s.is_agent.copy(),
            "env_lane_changes": self.env_lane_changes,
        }
        out = []
        for k, (phi, speed_front, speed_back) in enumerate(views):
            lane = int(s.lane[k])
            out.append(
                {
                    **shared,
                    "x": float(s.x[k]),
                    "lane": lane + 1,
                    "speed": float(s.speed[k]),
                    "accel": float(self.accels[k]),
                    "gap_front": float(phi[2]),
                    "speed_front": speed_front,
                    "gap_back": float(phi[3]),
                    "speed_back": speed_back,
                    "other_gap_front": float(phi[5]),
                    "other_gap_back": float(phi[6]),
                    "other_speed_front": float(phi[7]),
                    "other_speed_back": float(phi[8]),
                    "collision": bool(phi[4]),
                    "collisions": int(self.collisions[k]),
                    "passed": self._passed(k),
                    "to_pass": len(self._to_pass[k]),
                }
            )
        return out
