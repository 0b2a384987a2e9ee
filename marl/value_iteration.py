"""Value iteration on a deterministic tabular model: the optimal Q-table, given the model.

The floor a model-free learner's wall time is measured against (the warehouse study): the same
greedy policy, computed from the transitions instead of learnt from episodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ValueIterationResult:
    q: np.ndarray  # (states, actions)
    sweeps: int
    converged: bool


def value_iteration(
    next_state: np.ndarray,
    reward: np.ndarray,
    terminal: np.ndarray,
    gamma: float,
    tol: float = 1e-9,
    max_sweeps: int = 100_000,
) -> ValueIterationResult:
    """Q(s, a) = r(s, a) + gamma * max_b Q(s', b), with no future after entering a terminal s'.

    ``next_state`` and ``reward`` are (states, actions), ``terminal`` is (states,); sweeps until no
    value moves by more than ``tol``, or ``max_sweeps``.
    """
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f"gamma: must be in [0, 1), got {gamma}")
    next_state = np.asarray(next_state)
    reward = np.asarray(reward, dtype=float)
    if next_state.shape != reward.shape or next_state.ndim != 2 or len(terminal) != len(next_state):
        raise ValueError(
            f"value_iteration: next_state {next_state.shape} and reward {reward.shape} must be (states, actions) "
            f"and terminal ({len(terminal)},) one flag per state"
        )
    continues = gamma * ~np.asarray(terminal, dtype=bool)[next_state]
    q = np.zeros_like(reward)
    for sweep in range(1, max_sweeps + 1):
        updated = reward + continues * q.max(axis=1)[next_state]
        change = float(np.abs(updated - q).max())
        q = updated
        if change <= tol:
            return ValueIterationResult(q, sweep, True)
    return ValueIterationResult(q, max_sweeps, False)
