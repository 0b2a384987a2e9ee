"""The highway on libsumo: environment vehicles on SUMO's IDM, agents commanded by speed and lane."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

import libsumo
import numpy as np

from sumo_nets.highway.config import HighwayConfig
from sumo_nets.highway.network import AGENT_TYPE, ENV_TYPE, ROUTE, HighwayFiles, HighwayScenario, build_highway
from sumo_nets.highway.road import AgentCommand, RoadState
from sumo_nets.highway.traffic import Driver, Placement
from sumo_nets.session import LibsumoSession


def _getter(name: str) -> Callable[[str], float]:
    """libsumo's per-vehicle getter ``vehicle.<name>``, as its compiled function where libsumo exposes one.
    The public ``libsumo.vehicle.getX`` is a Python wrapper around ``_libsumo.vehicle_getX``; the reads run
    three times per vehicle per step, and the wrapper's frame is about a third of each call."""
    compiled = getattr(getattr(libsumo, "_libsumo", None), f"vehicle_{name}", None)
    return compiled if callable(compiled) else getattr(libsumo.vehicle, name)


GET_LANE_INDEX, GET_LANE_POSITION, GET_SPEED = map(_getter, ("getLaneIndex", "getLanePosition", "getSpeed"))

UNCHECKED_SPEED_MODE = 32  # a commanded speed is applied exactly, with no SUMO safety check
NO_LANE_CHANGES = 0  # laneChangeMode: no change of SUMO's own; TraCI requests are obeyed regardless of others
LANE_REQUEST_S = 1.0e6  # how long a lane request holds: until the agent asks for the other lane


class SumoHighway:
    """Owns the process's libsumo simulation (one per process; see sumo_nets.session)."""

    def __init__(self, cfg: HighwayConfig) -> None:
        self.cfg = cfg
        self._session = LibsumoSession(self)
        self._agents: list[str] = []
        self._lanes: tuple[list[str], list[int]] = ([], [])  # the last read's rows and their lanes
        self._present: tuple[str, ...] | None = None  # SUMO's vehicle list at the last read
        self._ids: list[str] = []  # the rows built from it
        self._is_agent = np.zeros(0, dtype=bool)
        self._targets: dict[str, int] = {}
        self._draw: Callable[[], Driver] | None = None
        self.drivers: dict[str, Driver] = {}
        self._t0 = 0.0
        self._scratch: Path | None = None  # this process's per-episode route file lives here

    def runs_here(self) -> bool:
        """Whether this process's libsumo simulation is free, or already this one's."""
        return self._session.free()

    def files(self) -> HighwayFiles:
        c, p = self.cfg, self.cfg.profile
        return build_highway(
            HighwayScenario(
                length=c.length,
                lanes=c.lanes,
                vehicle_length=c.vehicle_length,
                v0=p.v0,
                s0=p.s0,
                time_headway=p.time_headway,
                accel=p.accel,
                decel=p.decel,
                delta=p.delta,
                agent_max_speed=c.max_speed,
                step_length=c.step_length,
                lane_change_s=c.lane_change_s,
                inflow=c.inflow,
                start_speed=c.start_speed,
                end_s=c.horizon_steps * c.step_length,
            )
        )

    def reset(
        self,
        agents: list[Placement],
        vehicles: list[Placement],
        drivers: list[Driver],
        draw: Callable[[], Driver],
        seed: int,
    ) -> RoadState:
        files = self.files()
        routes = self._episode_routes(agents, vehicles, drivers)
        self._session.load(
            [
                "-c",
                str(files.sumocfg),
                "--route-files",  # the types and the inflow, then this episode's vehicles
                f"{files.routes},{routes}",
                "--seed",
                str(seed),
                "--no-step-log",
                "true",
                "--no-warnings",
                "true",
            ]
        )
        vehicle = libsumo.vehicle
        self._agents = [p.vid for p in agents]
        self._targets = {p.vid: p.lane for p in agents}
        self._draw = draw
        self.drivers = {}
        libsumo.simulationStep()  # inserts them
        self._t0 = libsumo.simulation.getTime()
        present = set(vehicle.getIDList())
        missing = [p.vid for p in agents + vehicles if p.vid not in present]
        if missing:
            raise RuntimeError(f"SUMO did not insert {len(missing)} vehicles, e.g. {missing[0]}")
        for vid in self._agents:
            vehicle.setSpeedMode(vid, UNCHECKED_SPEED_MODE)
            vehicle.setLaneChangeMode(vid, NO_LANE_CHANGES)
        for place, driver in zip(vehicles, drivers, strict=True):
            self._configure(place.vid, driver)
        self._lanes = ([], [])
        self._present = None
        return self._read(set())

    def step(self, commands: list[AgentCommand]) -> RoadState:
        vehicle = libsumo.vehicle
        for vid, command in zip(self._agents, commands, strict=True):
            vehicle.setSpeed(vid, command.speed)
            if command.target_lane != self._targets[vid]:
                vehicle.changeLane(vid, command.target_lane, LANE_REQUEST_S)
                self._targets[vid] = command.target_lane
        libsumo.simulationStep()
        for vid in libsumo.simulation.getDepartedIDList():
            if vid not in self.drivers and not vid.startswith("agent_"):
                self._configure(vid, self._draw())
        agents = set(self._agents)
        collided = set()
        for collision in libsumo.simulation.getCollisions():
            collided.update({collision.collider, collision.victim} & agents)
        return self._read(collided)

    def close(self) -> None:
        self._session.close()
        if self._scratch is not None:
            shutil.rmtree(self._scratch, ignore_errors=True)
            self._scratch = None

    def _episode_routes(self, agents: list[Placement], vehicles: list[Placement], drivers: list[Driver]) -> Path:
        """This episode's vehicles at their drawn positions. A file, not vehicle.add: only a file can
        switch off SUMO's insertion checks, which would otherwise hold back a vehicle placed closer to
        its leader than its car-following model likes, and every vehicle queued behind it."""
        if self._scratch is None:
            self._scratch = Path(tempfile.mkdtemp(prefix="tmarl-highway-"))
        lines = ["<routes>"]
        start = self.cfg.start_speed
        for place, type_id, speed in [(p, AGENT_TYPE, start) for p in agents] + [
            (p, ENV_TYPE, min(start, d.v0)) for p, d in zip(vehicles, drivers, strict=True)
        ]:
            lines.append(
                f'  <vehicle id="{place.vid}" type="{type_id}" route="{ROUTE}" depart="0" departLane="{place.lane}" '
                f'departPos="{place.x:.3f}" departSpeed="{speed:.4f}" insertionChecks="none"/>'
            )
        lines.append("</routes>")
        path = self._scratch / "episode.rou.xml"
        path.write_text("\n".join(lines) + "\n")
        return path

    def _configure(self, vid: str, driver: Driver) -> None:
        vehicle = libsumo.vehicle
        vehicle.setMaxSpeed(vid, driver.v0)
        vehicle.setMinGap(vid, driver.s0)
        vehicle.setLaneChangeMode(vid, NO_LANE_CHANGES)
        self.drivers[vid] = driver

    def _lane_changes(self, ids: list[str], lanes: list[int]) -> int:
        """Environment vehicles whose lane differs from the last read's. Usually the same rows in the same
        lanes: two list comparisons answer that, without a per-vehicle pass."""
        previous_ids, previous_lanes = self._lanes
        changes = 0
        if ids != previous_ids or lanes != previous_lanes:
            before = dict(zip(previous_ids, previous_lanes))
            changes = sum(1 for v, lane in zip(ids, lanes) if v not in self._targets and before.get(v, lane) != lane)
        self._lanes = (ids, lanes)
        return changes

    def _rows(self, present: tuple[str, ...]) -> list[str]:
        """The vehicles in row order, agents first, then the others by id. Rebuilt only when SUMO's list
        changes (a vehicle entered or left); between those steps every read returns the same list."""
        if present != self._present:
            here = set(present)
            self._present = present
            self._ids = [v for v in self._agents if v in here] + sorted(here.difference(self._agents))
            self._is_agent = np.fromiter(map(self._targets.__contains__, self._ids), bool, len(self._ids))
        return self._ids

    def _read(self, collided: set[str]) -> RoadState:
        vehicle = libsumo.vehicle
        ids = self._rows(vehicle.getIDList())
        count = len(ids)
        lanes = list(map(GET_LANE_INDEX, ids))  # map, not a comprehension: this runs per vehicle per step
        changes = self._lane_changes(ids, lanes)
        return RoadState(
            time=round(libsumo.simulation.getTime() - self._t0, 9),
            ids=ids,
            x=np.fromiter(map(GET_LANE_POSITION, ids), float, count),
            lane=np.array(lanes, dtype=np.int64),
            speed=np.fromiter(map(GET_SPEED, ids), float, count),
            is_agent=self._is_agent.copy(),
            collided=collided,
            lane_changes=changes,
        )
