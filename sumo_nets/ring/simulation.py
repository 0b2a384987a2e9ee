"""The ring road on libsumo: humans on SUMO's IDM plus noise, AVs commanded by acceleration.

This is the layer both the Gymnasium and the PettingZoo environment drive. It knows nothing
of observations or rewards; it advances SUMO one step and reports the physical state. It can
hold several rings of the same config in the one simulation (``rings``), each with its own
length and random generator, which ``RingVectorEnv`` steps as a batch.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import libsumo
import numpy as np

from sumo_nets.ring.config import RingConfig, validate
from sumo_nets.ring.failsafe import apply_failsafe
from sumo_nets.ring.network import (
    NUM_EDGES,
    DriverType,
    RingFiles,
    RingScenario,
    build_ring,
    build_ring_batch,
    ring_prefix,
    vehicle_id,
)
from sumo_nets.session import LibsumoSession

# Speed mode 32: no SUMO check on a commanded speed, so a command is delivered exactly
# (the default 31 caps braking at `decel` and so lets noisy IDM humans collide).
UNCHECKED_SPEED_MODE = 32


@dataclass
class RingState:
    """The physical state after a step. Arrays are indexed by ring slot (0..n-1, in driving order;
    with several rings, ring r's slots are r*n .. r*n+n-1)."""

    time: float  # s since the episode (warm-up included) began
    positions: np.ndarray  # m along the ring, in [0, length)
    speeds: np.ndarray  # m/s
    gaps: np.ndarray  # m, bumper to bumper, to the vehicle ahead
    accels: np.ndarray  # m/s^2 applied in the last step
    collisions: int  # vehicles in collision during the last step
    controlled: bool  # True once the AVs follow their commands (warm-up over)
    fuel: np.ndarray | None = None  # mg/s per vehicle (SUMO's emission model), with cfg.measure_fuel
    ring_collisions: np.ndarray | None = None  # several rings: vehicles in collision per ring


StepListener = Callable[[RingState], None]


class RingSimulation:
    """Owns the process's libsumo simulation for one ring scenario (or ``rings`` of them) at a time."""

    def __init__(self, cfg: RingConfig, rings: int = 1) -> None:
        validate(cfg)
        if rings < 1:
            raise ValueError(f"rings: must be >= 1 (got {rings})")
        self.cfg = cfg
        self.rings = rings
        self.n = cfg.num_vehicles  # per ring
        self.av_slots = tuple(round(k * self.n / cfg.num_avs) for k in range(cfg.num_avs))  # within a ring
        self.ids = [vehicle_id(i, self.av_slots, ring_prefix(r, rings)) for r in range(rings) for i in range(self.n)]
        total = rings * self.n
        self.is_av = np.zeros(total, dtype=bool)
        self.is_av[[r * self.n + slot for r in range(rings) for slot in self.av_slots]] = True
        self._av_index = np.flatnonzero(self.is_av)
        self._av_list = self._av_index.tolist()
        self.human_slots = np.flatnonzero(~self.is_av).tolist()
        self.last_av_accel = np.zeros(len(self._av_list))
        # one lane, no overtaking: a fixed order, each ring closing on itself
        self.leader = (np.roll(np.arange(self.n), -1) + self.n * np.arange(rings)[:, None]).reshape(-1)
        self._leader_list = self.leader.tolist()
        self._all_followers = [(self.ids[i], i, lead, self.ids[lead]) for i, lead in enumerate(self._leader_list)]
        self._human_followers = [self._all_followers[i] for i in self.human_slots]
        self.dt = cfg.step_length
        self.noise_std = cfg.noise * (math.sqrt(self.dt) if cfg.noise_sqrt_dt else 1.0)
        self._listeners: list[StepListener] = []
        self._session = LibsumoSession(self)
        self.length = cfg.length  # of the first ring
        self.lengths = [cfg.length] * rings
        self._slot_lengths = np.full(total, cfg.length)
        self.state: RingState | None = None
        self._rngs = [np.random.default_rng() for _ in range(rings)]
        self._batch_folder: Path | None = None  # several rings: this simulation's network, rewritten per reset

    # -- lifecycle -------------------------------------------------------------------------

    def runs_here(self) -> bool:
        """Whether this process's libsumo simulation is free, or already this one's."""
        return self._session.free()

    def add_listener(self, listener: StepListener) -> None:
        """Call ``listener(state)`` after every SUMO step, warm-up included (plots, recordings)."""
        self._listeners.append(listener)

    def remove_listener(self, listener: StepListener) -> None:
        self._listeners.remove(listener)

    def scenario(self, length: float) -> RingScenario:
        human = self.cfg.human
        driver = DriverType(human.v0, human.s0, human.time_headway, human.accel, human.decel, human.delta, human.length)
        episode_s = self.cfg.warmup_s + self.cfg.horizon_s
        laps = math.ceil(episode_s * human.v0 / length) + 2
        return RingScenario(length, self.n, self.av_slots, driver, driver, self.dt, laps)

    def files(self, length: float) -> RingFiles:
        return build_ring(self.scenario(length))

    def reset(self, rng: np.random.Generator, length: float) -> RingState:
        """Load a fresh scenario of this ``length`` and run the warm-up (AVs as IDM humans)."""
        return self.reset_rings([rng], [length])

    def reset_rings(self, rngs: Sequence[np.random.Generator], lengths: Sequence[float]) -> RingState:
        """Load fresh rings of these ``lengths``, ring r's noise drawn from ``rngs[r]``, and run the warm-up.

        Ring r follows exactly the trajectory a lone ring of ``lengths[r]`` reset with ``rngs[r]`` would."""
        if len(rngs) != self.rings or len(lengths) != self.rings:
            raise ValueError(f"reset_rings: one generator and one length per ring ({self.rings})")
        self._rngs = list(rngs)
        self.lengths = [float(x) for x in lengths]
        self.length = self.lengths[0]
        self._slot_lengths = np.repeat(self.lengths, self.n)
        # each ring draws the SUMO seed a lone ring would, so its generator stays in step with one
        sumo_seeds = [int(rng.integers(2**31 - 1)) for rng in self._rngs]
        files = self.files(self.length) if self.rings == 1 else self._batch_files()
        self._session.load(
            [
                "-c",
                str(files.sumocfg),
                "--seed",
                str(sumo_seeds[0]),
                "--no-step-log",
                "true",
                "--no-warnings",
                "true",
            ]
        )
        libsumo.simulationStep()  # inserts every vehicle at its slot, at 0 m/s
        present = set(libsumo.vehicle.getIDList())
        missing = [v for v in self.ids if v not in present]
        if missing:
            raise RuntimeError(f"SUMO did not insert {len(missing)} vehicles, e.g. {missing[0]}")
        for vid in self.ids:
            libsumo.vehicle.setSpeedMode(vid, UNCHECKED_SPEED_MODE)
        self._slot_start = np.tile(np.arange(self.n), self.rings) * (self._slot_lengths / self.n)
        self.last_av_accel = np.zeros(len(self._av_list))
        self.state = self._read(np.zeros(len(self.ids)), collisions=0, controlled=False)
        self._notify()
        for _ in range(round(self.cfg.warmup_s / self.dt)):
            self.step(None)
        return self.state

    def _batch_files(self) -> RingFiles:
        if self._batch_folder is None:
            self._batch_folder = Path(tempfile.mkdtemp(prefix="tmarl-rings-"))
        return build_ring_batch([self.scenario(length) for length in self.lengths], self._batch_folder)

    def close(self) -> None:
        self._session.close()
        if self._batch_folder is not None:
            shutil.rmtree(self._batch_folder, ignore_errors=True)
            self._batch_folder = None

    # -- stepping --------------------------------------------------------------------------

    def step(self, av_accel: np.ndarray | None) -> RingState:
        """Advance one step. ``av_accel`` (m/s^2, one per AV, ring by ring) or None to drive AVs as IDM humans.

        The AVs' commands pass through the fail-safe first; ``last_av_accel`` holds what was applied.
        """
        state = self.state
        assert state is not None, "reset() first"
        target = self._idm_targets(self._human_followers if av_accel is not None else self._all_followers)
        if av_accel is not None:
            self.last_av_accel = self.av_applied_accel(np.asarray(av_accel, dtype=float))
            for k, slot in enumerate(self._av_list):
                target[slot] = state.speeds[slot] + self.last_av_accel[k] * self.dt
        set_speed = libsumo.vehicle.setSpeed
        for vid, speed in zip(self.ids, target, strict=True):
            set_speed(vid, speed)
        libsumo.simulationStep()
        collisions = libsumo.simulation.getCollidingVehiclesNumber()
        self.state = self._read(state.speeds, collisions, controlled=av_accel is not None)
        if self.rings > 1:
            self.state.ring_collisions = self._ring_collisions(collisions)
        self._notify()
        return self.state

    def av_applied_accel(self, av_accel: np.ndarray) -> np.ndarray:
        """What the AVs' commanded accelerations become after the fail-safe."""
        state = self.state
        speeds, gaps, dt = state.speeds, state.gaps, self.dt
        if self.cfg.failsafe == "off":
            return np.maximum(av_accel, -speeds[self._av_index] / dt)
        cfg = self.cfg
        headway = (cfg.human.s0, cfg.av_min_time_headway) if cfg.failsafe == "time_headway" else None
        leader = self._leader_list
        return np.array(
            [
                apply_failsafe(
                    float(accel),
                    float(speeds[slot]),
                    float(gaps[slot]),
                    float(speeds[leader[slot]]),
                    dt,
                    cfg.failsafe_decel,
                    cfg.human.v0,
                    headway,
                )
                for accel, slot in zip(av_accel.tolist(), self._av_list, strict=True)
            ]
        )

    def _ring_collisions(self, collisions: int) -> np.ndarray:
        per_ring = np.zeros(self.rings, dtype=int)
        if collisions:
            for vid in libsumo.simulation.getCollidingVehiclesIDList():
                per_ring[int(vid[1 : vid.index("_")])] += 1  # ids are r<ring>_...
        return per_ring

    def _idm_targets(self, followers: list[tuple[str, int, int, str]]) -> list[float]:
        """SUMO's own IDM speed for the next step plus Gaussian acceleration noise, for each
        (id, slot, leader slot, leader id) in ``followers``; other slots keep their speed."""
        state = self.state
        # Plain lists: indexing numpy arrays one element at a time is the slow part of a step.
        speeds, gaps = state.speeds.tolist(), state.gaps.tolist()
        s0, decel, dt = self.cfg.human.s0, self.cfg.human.decel, self.dt
        if self.noise_std > 0:
            draws = [rng.normal(0.0, self.noise_std * dt, self.n) for rng in self._rngs]
            noise = (draws[0] if self.rings == 1 else np.concatenate(draws)).tolist()
        else:
            noise = [0.0] * len(speeds)
        follow = libsumo.vehicle.getFollowSpeed
        target = list(speeds)
        for vid, slot, lead, lead_id in followers:
            # getFollowSpeed takes the gap net of minGap, as getLeader reports it.
            v = follow(vid, speeds[slot], gaps[slot] - s0, speeds[lead], decel, lead_id)
            target[slot] = max(0.0, v + noise[slot])
        return target

    def _read(self, previous_speeds: np.ndarray, collisions: int, controlled: bool) -> RingState:
        vehicle, ids = libsumo.vehicle, self.ids
        count = len(ids)
        odometer = np.fromiter(map(vehicle.getDistance, ids), float, count)
        speeds = np.fromiter(map(vehicle.getSpeed, ids), float, count)
        lengths = self.length if self.rings == 1 else self._slot_lengths
        positions = (self._slot_start + odometer) % lengths
        gaps = (positions[self.leader] - positions) % lengths - self.cfg.human.length
        time = libsumo.simulation.getTime()
        fuel = np.fromiter(map(vehicle.getFuelConsumption, ids), float, count) if self.cfg.measure_fuel else None
        return RingState(
            time=time,
            positions=positions,
            speeds=speeds,
            gaps=gaps,
            accels=(speeds - previous_speeds) / self.dt,
            collisions=collisions,
            controlled=controlled,
            fuel=fuel,
        )

    def lane_shapes(self) -> list[tuple[float, np.ndarray]]:
        """The ring's lanes in driving order from position 0: (length m, shape (k, 2) in network x, y).

        For recordings, which place vehicles in the network's coordinates without a call per vehicle."""
        lanes = [f"e{k}_0" for k in range(NUM_EDGES)]
        return [(libsumo.lane.getLength(lane), np.array(libsumo.lane.getShape(lane))) for lane in lanes]

    def _notify(self) -> None:
        for listener in self._listeners:
            listener(self.state)
