"""A recording's ``/step`` messages played back as an env, so the live run's own scoring code scores it again.

``PlaybackEnv`` (Gymnasium) and ``PlaybackParallelEnv`` (PettingZoo) ignore the actions they are
given: each ``reset`` starts the next recorded episode, each ``step`` returns that step's
recorded reward, flags and info (the scalar entries; ``extra`` adds per-step keys, such as the
highway's vehicles from ``/vehicles``). The observation is None: the policy driving a playback
must not need one (``Replayer``).
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import gymnasium as gym
from gymnasium import spaces
from pettingzoo import ParallelEnv

Info = dict[str, Any]


def episodes(steps: list[dict[str, Any]]) -> list[list[dict[str, Any]]]:
    """``/step`` messages grouped by episode, in order; each episode's first message is its reset."""
    grouped: dict[int, list[dict[str, Any]]] = defaultdict(list)
    for message in steps:
        grouped[message["episode"]].append(message)
    return [grouped[k] for k in sorted(grouped)]


class Replayer:
    """The policy of a playback: its actions are never used."""

    def reset(self) -> None:
        pass

    def act(self, obs: Any, info: Any) -> int:
        return 0


class _Playback:
    def _setup(self, recorded: list[list[dict[str, Any]]], extra: list[list[Info]] | None, **attributes: Any) -> None:
        self._episodes, self._extra = recorded, extra
        self._episode, self._step = -1, 0
        for name, value in attributes.items():
            setattr(self, name, value)

    def _info(self, step: int) -> Any:
        message = self._episodes[self._episode][step]
        info = message["info"]
        if self._extra is not None:
            extra = self._extra[self._episode][step]
            info = {a: {**i, **extra} for a, i in info.items()} if self._multi else {**info, **extra}
        return message, info

    def _next_episode(self) -> Any:
        self._episode += 1
        if self._episode >= len(self._episodes):
            raise IndexError(f"playback: the recording has {len(self._episodes)} episodes; asked for more")
        self._step = 0
        return self._info(0)[1]

    def _advance(self) -> tuple[dict[str, Any], Any]:
        self._step += 1
        return self._info(self._step)


class PlaybackEnv(_Playback, gym.Env):
    _multi = False
    observation_space = spaces.Discrete(1)
    action_space = spaces.Discrete(1)

    def __init__(self, recorded: list[list[dict[str, Any]]], extra: list[list[Info]] | None = None, **attrs: Any):
        self._setup(recorded, extra, **attrs)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[None, Info]:
        return None, self._next_episode()

    def step(self, action: Any) -> tuple[None, float, bool, bool, Info]:
        message, info = self._advance()
        return None, message["reward"], message["terminated"], message["truncated"], info


class PlaybackParallelEnv(_Playback, ParallelEnv):
    _multi = True

    def __init__(self, recorded: list[list[dict[str, Any]]], extra: list[list[Info]] | None = None, **attrs: Any):
        self._setup(recorded, extra, **attrs)
        self.possible_agents = list(recorded[0][0]["info"])
        self.agents: list[str] = []

    def observation_space(self, agent: str) -> spaces.Space:
        return spaces.Discrete(1)

    def action_space(self, agent: str) -> spaces.Space:
        return spaces.Discrete(1)

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        infos = self._next_episode()
        self.agents = list(infos)
        return dict.fromkeys(self.agents), infos

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        message, infos = self._advance()
        terminated, truncated = message["terminated"], message["truncated"]
        self.agents = [a for a in self.agents if not (terminated.get(a) or truncated.get(a))]
        return dict.fromkeys(infos), message["reward"], terminated, truncated, infos
