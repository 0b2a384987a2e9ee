"""The same highway on the highway-env package: its road, IDM vehicles, kinematics and collisions.

highway-env's own environments fix the action set (meta-actions that step a target speed by
5 m/s) and the observation; this backend instead drives highway-env's ``Road`` directly so the
agents take exactly the tmarl MDP's commands. Where the simulators still differ (README,
"Highway: SUMO and highway-env"):

- highway-env integrates a kinematic bicycle model with explicit Euler, one step of
  ``step_length``; SUMO moves vehicles along lanes with its own IDM integration.
- highway-env's IDM measures the gap centre to centre; its ``DISTANCE_WANTED`` is set to
  s0 + vehicle length per vehicle, so the desired gap at rest matches SUMO's bumper-to-bumper s0.
- A lane change is steered by highway-env's lateral controller (about 1-2 s, lanes 4 m wide);
  SUMO moves the vehicle over in ``lane_change_s`` (lanes 3.2 m wide).
- Collisions are polygon overlaps in highway-env, and bumper overlaps within a lane in SUMO.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from highway_env.road.road import Road, RoadNetwork
from highway_env.vehicle.behavior import IDMVehicle
from highway_env.vehicle.controller import ControlledVehicle
from highway_env.vehicle.kinematics import Vehicle

from sumo_nets.highway.config import ROAD_SPEED, HighwayConfig, TrafficProfile
from sumo_nets.highway.road import AgentCommand, RoadState
from sumo_nets.highway.traffic import Driver, Placement


class ProfileIDMVehicle(IDMVehicle):
    """highway-env's IDM with the traffic profile's parameters and this vehicle's own v0 and s0; never changes lane."""

    def __init__(self, road: Road, position, speed: float, lane_id: tuple, driver: Driver, profile: TrafficProfile):
        super().__init__(road, position, speed=speed, target_lane_index=lane_id, target_speed=driver.v0)
        self.enable_lane_change = False
        self.COMFORT_ACC_MAX = profile.accel
        self.COMFORT_ACC_MIN = -profile.decel
        self.TIME_WANTED = profile.time_headway
        self.DELTA = profile.delta
        self.DISTANCE_WANTED = driver.s0 + self.LENGTH  # centre-to-centre gap, as highway-env measures it


class CommandedVehicle(ControlledVehicle):
    """An agent: its acceleration is commanded; highway-env's lane controller steers it to its target lane."""

    MIN_SPEED = 0.0

    def __init__(self, road: Road, position, speed: float, lane_id: tuple, max_speed: float):
        super().__init__(road, position, speed=speed, target_lane_index=lane_id, target_speed=speed)
        self.MAX_SPEED = max_speed
        self.commanded_accel = 0.0

    def act(self, action=None) -> None:
        self.follow_road()
        steering = float(
            np.clip(self.steering_control(self.target_lane_index), -self.MAX_STEERING_ANGLE, self.MAX_STEERING_ANGLE)
        )
        Vehicle.act(self, {"steering": steering, "acceleration": self.commanded_accel})


class HighwayEnvRoad:
    """A ``HighwayBackend`` over highway-env. Lane 0 (right) is highway-env's lane id 1."""

    def __init__(self, cfg: HighwayConfig) -> None:
        self.cfg = cfg
        self.road: Road | None = None
        self._agents: list[CommandedVehicle] = []
        self._agent_ids: list[str] = []
        self._ids: dict[int, str] = {}
        self._draw: Callable[[], Driver] | None = None
        self._inflow_credit = np.zeros(cfg.lanes)
        self._spawned = 0
        self.time = 0.0
        self.drivers: dict[str, Driver] = {}

    def _lane_id(self, lane: int) -> tuple:
        return ("0", "1", self.cfg.lanes - 1 - lane)

    def _position(self, lane: int, x_front: float) -> np.ndarray:
        return self.road.network.get_lane(self._lane_id(lane)).position(x_front - self.cfg.vehicle_length / 2, 0.0)

    def runs_here(self) -> bool:
        return True  # highway-env is pure Python: any number per process

    def reset(
        self,
        agents: list[Placement],
        vehicles: list[Placement],
        drivers: list[Driver],
        draw: Callable[[], Driver],
        seed: int,
    ) -> RoadState:
        cfg = self.cfg
        network = RoadNetwork.straight_road_network(lanes=cfg.lanes, length=cfg.length, speed_limit=ROAD_SPEED)
        self.road = Road(network=network, np_random=np.random.RandomState(seed % 2**32), record_history=False)
        self._agents, self._agent_ids, self._ids, self.drivers = [], [], {}, {}
        for place in agents:
            v = CommandedVehicle(
                self.road,
                self._position(place.lane, place.x),
                cfg.start_speed,
                self._lane_id(place.lane),
                cfg.max_speed,
            )
            v.LENGTH = cfg.vehicle_length
            self._add(v, place.vid)
            self._agents.append(v)
            self._agent_ids.append(place.vid)
        for place, driver in zip(vehicles, drivers, strict=True):
            self._add_env_vehicle(place, driver)
        self._draw = draw
        self._inflow_credit = np.zeros(cfg.lanes)
        self._spawned = 0
        self.time = 0.0
        return self._read(set(), 0)

    def step(self, commands: list[AgentCommand]) -> RoadState:
        dt = self.cfg.step_length
        for v, command in zip(self._agents, commands, strict=True):
            v.commanded_accel = (command.speed - v.speed) / dt
            v.target_lane_index = self._lane_id(command.target_lane)
        before = {id(v): v.lane_index for v in self.road.vehicles if v not in self._agents}
        self.road.act()
        self.road.step(dt)
        self.time += dt
        changes = sum(1 for v in self.road.vehicles if id(v) in before and v.lane_index != before[id(v)])
        self._drop_finished()
        self._inflow(dt)
        collided = {vid for vid, v in zip(self._agent_ids, self._agents) if v.crashed}
        return self._read(collided, changes)

    def close(self) -> None:
        self.road = None

    # -- helpers ---------------------------------------------------------------------------

    def _add(self, vehicle: Vehicle, vid: str) -> None:
        self.road.vehicles.append(vehicle)
        self._ids[id(vehicle)] = vid

    def _add_env_vehicle(self, place: Placement, driver: Driver) -> None:
        v = ProfileIDMVehicle(
            self.road,
            self._position(place.lane, place.x),
            min(self.cfg.start_speed, driver.v0),
            self._lane_id(place.lane),
            driver,
            self.cfg.profile,
        )
        self._add(v, place.vid)
        self.drivers[place.vid] = driver

    def _drop_finished(self) -> None:
        """Vehicles past the road's end leave it, as they do in SUMO."""
        end = self.cfg.length
        self.road.vehicles = [v for v in self.road.vehicles if v in self._agents or v.position[0] + v.LENGTH / 2 < end]

    def _inflow(self, dt: float) -> None:
        """``inflow`` vehicles per hour per lane enter at the road's start when it is clear."""
        if self.cfg.inflow <= 0:
            return
        self._inflow_credit += self.cfg.inflow / 3600.0 * dt
        for lane in range(self.cfg.lanes):
            if self._inflow_credit[lane] < 1.0:
                continue
            x = self.cfg.vehicle_length
            clear = all(
                not (
                    v.lane_index[2] == self._lane_id(lane)[2]
                    and v.position[0] - v.LENGTH / 2 < x + 2 * self.cfg.profile.s0
                )
                for v in self.road.vehicles
            )
            if clear:
                self._inflow_credit[lane] -= 1.0
                self._add_env_vehicle(Placement(f"inflow_{lane}.{self._spawned}", lane, x), self._draw())
                self._spawned += 1

    def _read(self, collided: set[str], changes: int) -> RoadState:
        vehicles = self._agents + [v for v in self.road.vehicles if v not in self._agents]
        lanes = self.cfg.lanes
        return RoadState(
            time=round(self.time, 9),
            ids=[self._ids[id(v)] for v in vehicles],
            x=np.array([v.position[0] + v.LENGTH / 2 for v in vehicles]),
            lane=np.array([lanes - 1 - v.lane_index[2] for v in vehicles], dtype=np.int64),
            speed=np.array([v.speed for v in vehicles]),
            is_agent=np.array([k < len(self._agents) for k in range(len(vehicles))], dtype=bool),
            collided=collided,
            lane_changes=changes,
        )
