"""Making agents that each solved their own minimum-time problem finish at the same step.

Each agent i has a base policy ``pi_i`` (say the greedy policy of its own fuzzy Q-function) and
a local deterministic model ``f_i``. Rolling ``pi_i`` out in ``f_i`` gives ``T_i``, the step at
which agent i would arrive. If the slowest agent keeps to its base policy and the others can
dawdle, the earliest common arrival is ``max_i T_i``. ``RolloutSynchroniser`` keeps the slowest
agent (and any agent already on time) on its base policy and lets every faster agent pick,
among its base action and a fixed list of candidate actions, the one whose rollout arrives
closest to that common step (its base action on ties). Once the arrival steps agree, every
agent follows its base policy, so the team behaves like the independent policies, only later.

The models are the same interface as ``marl.fuzzy.fuzzy_q``, with actions in whatever form the
base policies return (indices or continuous vectors):
``transition(states (B, d), actions (B, ...)) -> (next (B, d), reward (B,), terminal (B,))``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from marl.fuzzy.fuzzy_q import Transition

BatchPolicy = Callable[[np.ndarray], np.ndarray]


def arrival_steps(policy: BatchPolicy, transition: Transition, states: np.ndarray, horizon: int) -> np.ndarray:
    """Steps until each of ``states`` (B, d) reaches a terminal state under ``policy``; ``horizon + 1`` if never."""
    x = np.array(states, dtype=float)
    steps = np.full(x.shape[0], horizon + 1)
    live = np.arange(x.shape[0])
    for t in range(1, horizon + 1):
        if live.size == 0:
            break
        nxt, _, terminal = transition(x[live], policy(x[live]))
        terminal = np.asarray(terminal, dtype=bool)
        steps[live[terminal]] = t
        x[live] = nxt
        live = live[~terminal]
    return steps


class RolloutSynchroniser:
    """Joint action of n agents that share a goal time (see the module docstring)."""

    def __init__(
        self,
        policies: Sequence[BatchPolicy],
        transitions: Sequence[Transition],
        candidates: Sequence[np.ndarray],
        horizon: int = 200,
    ) -> None:
        if len(policies) == 0 or len(policies) != len(transitions) or len(policies) != len(candidates):
            raise ValueError("policies: need one policy, one transition and one candidate list per agent")
        if isinstance(horizon, bool) or int(horizon) != horizon or horizon < 1:
            raise ValueError(f"horizon: must be an integer >= 1, got {horizon!r}")
        self.policies = list(policies)
        self.transitions = list(transitions)
        self.candidates = [np.asarray(c) for c in candidates]
        self.horizon = int(horizon)
        self.last_target = 0  # the common arrival step the last call aimed at (> horizon: none)

    def arrival(self, agent: int, states: np.ndarray) -> np.ndarray:
        return arrival_steps(self.policies[agent], self.transitions[agent], states, self.horizon)

    def __call__(self, agent_states: Sequence[np.ndarray], active: Sequence[bool] | None = None) -> list[np.ndarray]:
        """One action per agent. Inactive agents (already arrived) get their base action and count as arrived."""
        n = len(self.policies)
        if len(agent_states) != n:
            raise ValueError(f"agent_states: need {n} states, got {len(agent_states)}")
        active = [True] * n if active is None else list(active)
        xs = [np.asarray(x, dtype=float)[None] for x in agent_states]
        base = [self.policies[i](xs[i])[0] for i in range(n)]
        due = [int(self.arrival(i, xs[i])[0]) if active[i] else 0 for i in range(n)]
        target = self.last_target = max(due)
        actions = list(base)
        if target > self.horizon:  # someone never arrives within the horizon: no common step to aim for
            return actions
        for i in range(n):
            if not active[i] or due[i] >= target:
                continue
            options = np.concatenate([base[i][None], self.candidates[i]], axis=0)
            nxt, _, terminal = self.transitions[i](np.repeat(xs[i], len(options), axis=0), options)
            later = self.arrival(i, nxt)
            steps = np.where(np.asarray(terminal, dtype=bool), 1, 1 + later)
            actions[i] = options[int(np.abs(steps - target).argmin())]
        return actions
