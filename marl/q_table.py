"""Tabular Q-learning behind the learner API: a Q-table over a discrete state space.

TorchRL has no tabular learner, and its collector would cost more per step than the whole
update, so this learner steps the task's Gymnasium env itself (``EnvSource.make_raw``). The
observation must be ``Discrete(n)`` or ``MultiDiscrete(nvec)`` (flattened to one index).
Exploration is epsilon-greedy with ties broken at random (Python's ``random``, seeded);
epsilon and the learning rate decay linearly over ``decay_episodes`` when an end value is given.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from marl.learner import Callback, Learner, StopTraining


class StateIndex:
    """Maps a discrete observation to a row of the table."""

    def __init__(self, space: spaces.Space) -> None:
        if isinstance(space, spaces.Discrete):
            self.size, self._nvec = int(space.n), None
            self._start = int(space.start)
        elif isinstance(space, spaces.MultiDiscrete) and space.nvec.ndim == 1:
            self.size, self._nvec = int(np.prod(space.nvec)), tuple(int(n) for n in space.nvec)
            self._start = 0
        else:
            raise ValueError(f"algo=q_table: needs a Discrete or MultiDiscrete observation space; this env has {space}")

    def __call__(self, obs: Any) -> int:
        if self._nvec is None:
            return int(obs) - self._start
        return int(np.ravel_multi_index(tuple(int(x) for x in np.asarray(obs).reshape(-1)), self._nvec))


class QTablePolicy:
    """The greedy policy of a Q-table, with a controller's call shape (ties: the lowest action)."""

    def __init__(self, q: np.ndarray, index: StateIndex) -> None:
        self.q, self.index = q, index

    def act(self, obs: Any, info: dict | None = None) -> int:
        return int(np.argmax(self.q[self.index(obs)]))

    def reset(self) -> None:
        pass


def linear(start: float, end: float | None, episode: int, over: int) -> float:
    if end is None or over <= 0:
        return start
    return start + (end - start) * min(1.0, episode / over)


class QTableLearner(Learner):
    def _build(self) -> None:
        if self.source.make_raw is None:
            raise ValueError("algo=q_table: the task gives no Gymnasium env to step (EnvSource.make_raw)")
        if self.source.multi_agent:
            raise ValueError("algo=q_table: learns one agent; this env has several")
        self._env = None
        self.episodes_done = 0
        probe = self.source.make_raw()
        try:
            self.index = StateIndex(probe.observation_space)
            if not isinstance(probe.action_space, spaces.Discrete):
                raise ValueError(f"algo=q_table: needs discrete actions; this env has {probe.action_space}")
            self.n_actions = int(probe.action_space.n)
        finally:
            probe.close()
        # Rows as Python lists: per step, list indexing and max() over a few actions cost a
        # fraction of numpy's per-call overhead, and the loop is nothing but such steps.
        self.q_rows = [[float(self.cfg.init_q)] * self.n_actions for _ in range(self.index.size)]
        self.rng = random.Random(self.seed)

    @property
    def q(self) -> np.ndarray:
        return np.array(self.q_rows)

    def schedule(self) -> tuple[float, float]:
        """This episode's (epsilon, learning rate)."""
        cfg, k = self.cfg, self.episodes_done
        return (
            linear(cfg.epsilon, cfg.epsilon_end, k, cfg.decay_episodes),
            linear(cfg.lr, cfg.lr_end, k, cfg.decay_episodes),
        )

    def train(self, frames: int, callbacks: Sequence[Callback] = ()) -> None:
        """Episodes until ``frames`` more env steps or ``algo.episodes`` in all, whichever comes first
        (or a callback raises ``StopTraining``)."""
        try:
            self._train(frames, callbacks)
        except StopTraining:
            pass

    def _train(self, frames: int, callbacks: Sequence[Callback]) -> None:
        cfg, q, rng, index = self.cfg, self.q_rows, self.rng, self.index
        if self._env is None:
            self._env = self.source.make_raw()
            self._env.reset(seed=self.seed + self.episodes_done)
        env, actions, gamma = self._env, range(self.n_actions), cfg.gamma
        budget = self.frames_done + frames
        block: list[tuple[float, int, bool]] = []
        block_change = 0.0
        while self.frames_done < budget and self.episodes_done < cfg.episodes:
            epsilon, lr = self.schedule()
            obs, _ = env.reset()
            s, total, steps, terminated, done = index(obs), 0.0, 0, False, False
            while not done:
                row = q[s]
                if rng.random() < epsilon:
                    a = rng.randrange(self.n_actions)
                else:
                    best = max(row)
                    ties = [b for b in actions if row[b] == best]
                    a = ties[0] if len(ties) == 1 else rng.choice(ties)
                obs, reward, terminated, truncated, _ = env.step(a)
                s2 = index(obs)
                target = reward if terminated else reward + gamma * max(q[s2])
                change = lr * (target - row[a])
                row[a] += change
                if abs(change) > block_change:
                    block_change = abs(change)
                s, total, steps = s2, total + float(reward), steps + 1
                done = terminated or truncated
            self.frames_done += steps
            self.updates_done += steps
            self.episodes_done += 1
            block.append((total, steps, terminated))
            if len(block) == cfg.log_every or self.episodes_done == cfg.episodes or self.frames_done >= budget:
                stats = {
                    "episode_return": float(np.mean([b[0] for b in block])),
                    "episode_length": float(np.mean([b[1] for b in block])),
                    "episodes": float(len(block)),
                    "episodes_terminated": float(sum(b[2] for b in block)),
                    "max_q_change": block_change,
                    "epsilon": epsilon,
                    "lr": lr,
                    "frames": float(self.frames_done),
                }
                block, block_change = [], 0.0
                for callback in callbacks:
                    callback(self, stats)

    def policy(self) -> QTablePolicy:
        return QTablePolicy(self.q, self.index)

    def summary(self) -> dict[str, float]:
        return {"training_episodes": float(self.episodes_done)}

    def close(self) -> None:
        if self._env is not None:
            self._env.close()
            self._env = None

    def _state(self) -> dict[str, Any]:
        return {"q": self.q, "episodes_done": self.episodes_done, "table_rng": self.rng.getstate()}

    def _load_state(self, state: dict[str, Any]) -> None:
        q = np.asarray(state["q"], dtype=float)
        if q.shape != (self.index.size, self.n_actions):
            raise ValueError(
                f"checkpoint: its Q-table is {q.shape}, this env needs {(self.index.size, self.n_actions)}"
            )
        self.q_rows = q.tolist()
        self.episodes_done = int(state["episodes_done"])
        self.rng.setstate(state["table_rng"])
