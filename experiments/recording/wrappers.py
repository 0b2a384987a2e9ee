"""Recording wrappers: an env that records itself, so no episode loop changes.

``record(env, recorder)`` wraps a Gymnasium env or a PettingZoo ParallelEnv. Each ``reset`` starts
an episode on the recorder's clock; each ``step`` writes ``/step`` (action, reward, the flags and
the scalar entries of ``info``) and hands ``info`` to the env's tap, which writes the physical
topics. Every other attribute (``simulation``, ``task``, ``agents``, ``step_wheels`` ...) is the
wrapped env's, so the evaluation helpers drive a recorded env exactly as a bare one.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from pettingzoo import ParallelEnv

from experiments.recording import robots
from experiments.recording.traffic import HighwayTap, RingTap
from experiments.recording.writer import Recorder

SCALARS = (bool, int, float, str, type(None))


def scalars(info: dict[str, Any]) -> dict[str, Any]:
    """The scalar entries of one agent's info: the step's own metrics (speed, gap, offset ...)."""
    return {k: v for k, v in info.items() if isinstance(v, SCALARS) or getattr(v, "ndim", None) == 0}


class Tapped:
    """What both wrappers share: the clock, the taps and ``/step``."""

    def _setup(self, env: Any, recorder: Recorder, multi: bool) -> None:
        self._env, self.recorder, self._multi = env, recorder, multi
        base = env.unwrapped
        self._ring = hasattr(base, "simulation")
        self._highway = hasattr(base, "task") and hasattr(base.task, "backend")
        self._listener = RingTap(recorder, base.simulation) if self._ring else None
        self._highway_tap = HighwayTap(recorder, base.task.cfg) if self._highway else None
        self._robot_tap = None if self._ring or self._highway else robot_tap(base, recorder)
        self._steps, self._time = 0, 0.0
        if self._listener is not None:
            base.simulation.add_listener(self._listener)  # every SUMO step, the warm-up inside reset too

    def _first(self, info: dict[str, Any]) -> dict[str, Any]:
        return next(iter(info.values()), {}) if self._multi else info

    def _clock(self, info: dict[str, Any]) -> float:
        """The episode's simulation time, s; a step without infos (every agent gone) keeps the last one."""
        if self._robot_tap is not None:
            self._time = self._robot_tap.clock(self._env, info)
        elif "time" in (first := self._first(info)):
            self._time = float(first["time"])
        return self._time

    def _begin(self) -> None:
        self.recorder.begin_episode()
        self._steps, self._time = 0, 0.0

    def _after(self, info: dict[str, Any], step: dict[str, Any] | None) -> None:
        time = self._clock(info)
        ns = self.recorder.time_ns(time)
        if self._highway_tap is not None and self._first(info):
            self._highway_tap(self._first(info), ns)
        if self._robot_tap is not None:
            (self._robot_tap.reset if step is None else self._robot_tap.step)(self._env, info, ns)
        per_agent = {a: scalars(i) for a, i in info.items()} if self._multi else scalars(info)
        message = {"episode": self.recorder.episode, "step": self._steps, "time": time}
        message |= step or {"action": None, "reward": None, "terminated": False, "truncated": False}
        self.recorder.write("/step", "tmarl.Step", ns, {**message, "info": per_agent})

    def _detach(self) -> None:
        if self._listener is not None:
            self._env.unwrapped.simulation.remove_listener(self._listener)
            self._listener = None


def robot_tap(env: Any, recorder: Recorder) -> robots.RobotTap:
    name = type(env).__name__
    taps = {
        "LineFollowerEnv": robots.LineFollowerTap,
        "WarehouseEnv": robots.WarehouseTap,
        "ConsensusEnv": robots.ConsensusTap,
        "RendezvousEnv": robots.RendezvousTap,
        "RendezvousGridEnv": robots.RendezvousGridTap,
        "ObstacleAvoidanceEnv": robots.AvoidanceTap,
    }
    if name not in taps:
        raise ValueError(f"record: no recording for {name} (recorded: {', '.join(taps)})")
    return taps[name](recorder)


class RecordingEnv(gym.Wrapper, Tapped):
    """A Gymnasium env that records itself (ring, highway, warehouse, line follower, rendezvous, avoidance)."""

    def __init__(self, env: gym.Env, recorder: Recorder) -> None:
        super().__init__(env)
        self._setup(env, recorder, multi=False)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        self._begin()
        obs, info = self.env.reset(**kwargs)
        self._after(info, None)
        return obs, info

    def _record(self, action: Any, out: tuple) -> tuple:
        obs, reward, terminated, truncated, info = out
        self._steps += 1
        self._after(info, {"action": action, "reward": reward, "terminated": terminated, "truncated": truncated})
        return out

    def step(self, action: Any) -> tuple:
        return self._record(action, self.env.step(action))

    def step_wheels(self, left: float, right: float) -> tuple:
        """The line follower's wheel-speed step (PID and rule-based controllers)."""
        return self._record([left, right], self.env.step_wheels(left, right))

    def step_forces(self, forces: Any) -> tuple:
        """The rendezvous' force step."""
        return self._record(forces, self.env.step_forces(forces))

    def close(self) -> None:
        self._detach()
        self.env.close()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.env, name)


class RecordingParallelEnv(ParallelEnv, Tapped):
    """A PettingZoo ParallelEnv that records itself (ring_multi, highway_multi, consensus)."""

    def __init__(self, env: ParallelEnv, recorder: Recorder) -> None:
        self.env = env
        self.metadata = env.metadata
        self._setup(env, recorder, multi=True)

    @property
    def agents(self) -> list[str]:
        return self.env.agents

    @property
    def possible_agents(self) -> list[str]:
        return self.env.possible_agents

    @property
    def unwrapped(self) -> ParallelEnv:
        return self.env.unwrapped

    def observation_space(self, agent: str) -> Any:
        return self.env.observation_space(agent)

    def action_space(self, agent: str) -> Any:
        return self.env.action_space(agent)

    def state(self) -> Any:
        return self.env.state()

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        self._begin()
        obs, infos = self.env.reset(seed=seed, options=options)
        self._after(infos, None)
        return obs, infos

    def _record(self, actions: Any, out: tuple) -> tuple:
        obs, rewards, terminations, truncations, infos = out
        self._steps += 1
        step = {"action": actions, "reward": rewards, "terminated": terminations, "truncated": truncations}
        self._after(infos, step)
        return out

    def step(self, actions: dict[str, Any]) -> tuple:
        return self._record(actions, self.env.step(actions))

    def step_wheels(self, wheels: dict[str, Any]) -> tuple:
        return self._record(wheels, self.env.step_wheels(wheels))

    def close(self) -> None:
        self._detach()
        self.env.close()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_") or name == "env":
            raise AttributeError(name)
        return getattr(self.env, name)


def record(env: Any, recorder: Recorder) -> Any:
    """``env``, recording itself into ``recorder``."""
    if isinstance(env, ParallelEnv):
        return RecordingParallelEnv(env, recorder)
    return RecordingEnv(env, recorder)
