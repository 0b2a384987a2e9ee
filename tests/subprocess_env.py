"""A PettingZoo ParallelEnv living in a child process, so two libsumo envs can run side by side.

libsumo allows one simulation per process; PettingZoo's parallel_seed_test needs two live envs.
The child is started with ``spawn`` so it inherits no libsumo state.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable
from typing import Any


def _serve(factory: Callable[[], Any], conn) -> None:
    env = factory()
    conn.send(
        (
            env.possible_agents,
            {a: env.observation_space(a) for a in env.possible_agents},
            {a: env.action_space(a) for a in env.possible_agents},
        )
    )
    while True:
        method, args, kwargs = conn.recv()
        if method == "close":
            env.close()
            conn.send(None)
            return
        result = getattr(env, method)(*args, **kwargs)
        conn.send((result, list(env.agents)))


class SubprocessParallelEnv:
    def __init__(self, factory: Callable[[], Any]) -> None:
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._process = ctx.Process(target=_serve, args=(factory, child), daemon=True)
        self._process.start()
        self.possible_agents, self._obs_spaces, self._act_spaces = self._conn.recv()
        self.agents: list[str] = []
        self.metadata: dict = {}

    def observation_space(self, agent: str):
        return self._obs_spaces[agent]

    def action_space(self, agent: str):
        return self._act_spaces[agent]

    def _call(self, method: str, *args, **kwargs):
        self._conn.send((method, args, kwargs))
        result, self.agents = self._conn.recv()
        return result

    def reset(self, seed=None, options=None):
        return self._call("reset", seed=seed, options=options)

    def step(self, actions):
        return self._call("step", actions)

    def close(self) -> None:
        if self._process.is_alive():
            self._conn.send(("close", (), {}))
            self._conn.recv()
            self._process.join(timeout=10)
