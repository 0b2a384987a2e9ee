"""Recording wrappers: an env that records itself, so no episode loop changes.

``record(env, recorder, tap)`` wraps a Gymnasium env or a PettingZoo ParallelEnv. Each ``reset``
starts an episode on the recorder's clock; each ``step`` writes ``/step`` (action, reward, the
flags and the scalar entries of ``info``) and hands the env and ``info`` to the task's ``tap``,
which writes the physical topics. Every other attribute (``simulation``, ``task``, ``agents`` ...)
is the wrapped env's, so the scoring code drives a recorded env exactly as a bare one.
"""

from __future__ import annotations

from typing import Any, Protocol

import gymnasium as gym
from pettingzoo import ParallelEnv

from experiments.recording.writer import Recorder

SCALARS = (bool, int, float, str, type(None))


class Tap(Protocol):
    """A task's part of a recording (its module has one). ``info`` is the env's: per agent for a ParallelEnv."""

    def attach(self, env: Any) -> None: ...  # before the first reset (a simulation listener, say)

    def detach(self, env: Any) -> None: ...

    def clock(self, env: Any, info: Any) -> float | None: ...  # the episode's simulation time, s; None: unchanged

    def reset(self, env: Any, info: Any, ns: int) -> None: ...

    def step(self, env: Any, info: Any, ns: int) -> None: ...


class NoTap:
    """A task that records only ``/step``."""

    def attach(self, env: Any) -> None:
        pass

    def detach(self, env: Any) -> None:
        pass

    def clock(self, env: Any, info: Any) -> float | None:
        return None

    def reset(self, env: Any, info: Any, ns: int) -> None:
        pass

    def step(self, env: Any, info: Any, ns: int) -> None:
        pass


def scalars(info: dict[str, Any]) -> dict[str, Any]:
    """The scalar entries of one agent's info: the step's own metrics (speed, gap, offset ...)."""
    return {k: v for k, v in info.items() if isinstance(v, SCALARS) or getattr(v, "ndim", None) == 0}


class Tapped:
    """What both wrappers share: the clock, the tap and ``/step``."""

    def _setup(self, env: Any, recorder: Recorder, tap: Tap | None, multi: bool) -> None:
        self._env, self.recorder, self._multi = env, recorder, multi
        self._tap = tap or NoTap()
        self._steps, self._time = 0, 0.0
        self._tap.attach(env)

    def _begin(self) -> None:
        self.recorder.begin_episode()
        self._steps, self._time = 0, 0.0

    def _after(self, info: dict[str, Any], step: dict[str, Any] | None) -> None:
        time = self._tap.clock(self._env, info)
        if time is not None:  # a step without infos (every agent gone) keeps the last time
            self._time = time
        ns = self.recorder.time_ns(self._time)
        (self._tap.reset if step is None else self._tap.step)(self._env, info, ns)
        per_agent = {a: scalars(i) for a, i in info.items()} if self._multi else scalars(info)
        message = {"episode": self.recorder.episode, "step": self._steps, "time": self._time}
        message |= step or {"action": None, "reward": None, "terminated": False, "truncated": False}
        self.recorder.write("/step", "tmarl.Step", ns, {**message, "info": per_agent})

    def _detach(self) -> None:
        self._tap.detach(self._env)


class RecordingEnv(gym.Wrapper, Tapped):
    """A Gymnasium env that records itself."""

    def __init__(self, env: gym.Env, recorder: Recorder, tap: Tap | None = None) -> None:
        super().__init__(env)
        self._setup(env, recorder, tap, multi=False)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        self._begin()
        obs, info = self.env.reset(**kwargs)
        self._after(info, None)
        return obs, info

    def step(self, action: Any) -> tuple:
        out = self.env.step(action)
        obs, reward, terminated, truncated, info = out
        self._steps += 1
        self._after(info, {"action": action, "reward": reward, "terminated": terminated, "truncated": truncated})
        return out

    def close(self) -> None:
        self._detach()
        self.env.close()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.env, name)


class RecordingParallelEnv(ParallelEnv, Tapped):
    """A PettingZoo ParallelEnv that records itself."""

    def __init__(self, env: ParallelEnv, recorder: Recorder, tap: Tap | None = None) -> None:
        self.env = env
        self.metadata = env.metadata
        self._setup(env, recorder, tap, multi=True)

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

    def step(self, actions: dict[str, Any]) -> tuple:
        out = self.env.step(actions)
        obs, rewards, terminations, truncations, infos = out
        self._steps += 1
        step = {"action": actions, "reward": rewards, "terminated": terminations, "truncated": truncations}
        self._after(infos, step)
        return out

    def close(self) -> None:
        self._detach()
        self.env.close()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_") or name == "env":
            raise AttributeError(name)
        return getattr(self.env, name)


def record(env: Any, recorder: Recorder, tap: Tap | None = None) -> Any:
    """``env``, recording itself into ``recorder``; ``tap`` is the task's (``Task.tap``)."""
    if isinstance(env, ParallelEnv):
        return RecordingParallelEnv(env, recorder, tap)
    return RecordingEnv(env, recorder, tap)


def first_info(info: dict[str, Any]) -> dict[str, Any]:
    """A ParallelEnv's first agent's info (what every agent shares: time, the vehicles), or {} without agents."""
    return next(iter(info.values()), {})
