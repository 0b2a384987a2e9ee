"""Fuzzy Q-iteration (Busoniu, Babuska, De Schutter, Ernst) with a known deterministic model.

The Q-function is ``Q(x, u_j) = sum_k mu_k(x) theta[k, j]`` over the cores ``x_k`` of a fuzzy
partition and a discrete action set ``u_1 .. u_M``. One iteration is

    theta_{l+1}[i, j] = r(x_i, u_j) + gamma * max_j' sum_k mu_k(f(x_i, u_j)) theta_l[k, j']

with the continuation dropped where ``f(x_i, u_j)`` is terminal. The memberships of the M * N
next states never change, so they are computed once, sparsely: scipy is not a dependency, so the
"sparse matrix" is a pair of (N * M, S) index and weight arrays and one iteration is S gathers of
``theta`` rows. Memberships are non-negative and sum to 1, so the mapping is a gamma-contraction
in the infinity norm and ``||theta_{l+1} - theta_l||_inf`` shrinks at least geometrically; the
iteration stops once it is <= ``xi``.

The model interface, shared with ``marl.fuzzy.grid_q`` and ``marl.fuzzy.wolf_phc``:
``transition(states (B, d), actions (B,) int) -> (next_states (B, d), rewards (B,), terminal (B,) bool)``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from marl.fuzzy.membership import Partition

Transition = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def check_gamma(gamma: float) -> float:
    if not (isinstance(gamma, int | float) and 0 <= gamma < 1):
        raise ValueError(f"gamma: must be in [0, 1), got {gamma!r}")
    return float(gamma)


def check_xi(xi: float) -> float:
    if not (isinstance(xi, int | float) and math.isfinite(xi) and xi > 0):
        raise ValueError(f"xi: the stopping threshold must be > 0, got {xi!r}")
    return float(xi)


def check_n_actions(n_actions: int) -> int:
    if isinstance(n_actions, bool) or int(n_actions) != n_actions or n_actions < 1:
        raise ValueError(f"n_actions: must be an integer >= 1, got {n_actions!r}")
    return int(n_actions)


def sample_model(
    points: np.ndarray, n_actions: int, transition: Transition
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Call ``transition`` once for every (point, action): (next (P*M, d), reward (P, M), terminal (P*M,))."""
    n = points.shape[0]
    states = np.repeat(points, n_actions, axis=0)
    actions = np.tile(np.arange(n_actions), n)
    nxt, reward, terminal = transition(states, actions)
    nxt = np.asarray(nxt, dtype=float).reshape(n * n_actions, -1)
    reward = np.asarray(reward, dtype=float).reshape(n, n_actions)
    terminal = np.asarray(terminal, dtype=bool).reshape(n * n_actions)
    return nxt, reward, terminal


class GreedyBackup:
    """``reward + gamma * max_j' sum_s weight[:, s] theta[idx[:, s], j']`` for a fixed sparse next-state map.

    ``idx`` and ``weight`` are (R, S) with R = ``reward.size``; rows with zero weight (terminal
    next states) keep only their reward. The gathers go into preallocated buffers, since
    allocating a fresh (R, M) temporary for each of the S terms costs about as much as the work.
    """

    def __init__(self, idx: np.ndarray, weight: np.ndarray, reward: np.ndarray, gamma: float) -> None:
        self.idx = np.ascontiguousarray(idx.T)
        self.weight = np.ascontiguousarray(weight.T)[:, :, None]
        self.reward = reward
        self.gamma = gamma
        self._q: np.ndarray | None = None
        self._buf: np.ndarray | None = None

    def __call__(self, theta: np.ndarray) -> np.ndarray:
        shape = (self.idx.shape[1], theta.shape[1])
        if self._q is None or self._q.shape != shape:
            self._q, self._buf = np.empty(shape), np.empty(shape)
        q, buf = self._q, self._buf
        q.fill(0.0)
        for idx_s, w_s in zip(self.idx, self.weight):
            np.take(theta, idx_s, axis=0, out=buf)
            np.multiply(buf, w_s, out=buf)
            np.add(q, buf, out=q)
        return self.reward + self.gamma * q.max(axis=1).reshape(self.reward.shape)


@dataclass
class FuzzyQ:
    """A solved (or partly solved) fuzzy Q-function and how the iteration went."""

    partition: Partition
    theta: np.ndarray  # (n_cores, n_actions)
    gamma: float
    changes: list[float] = field(default_factory=list)  # ||theta_{l+1} - theta_l||_inf, one per iteration
    converged: bool = False
    setup_time_s: float = 0.0  # the model calls and next-state memberships
    iteration_time_s: float = 0.0  # the iterations alone

    @property
    def iterations(self) -> int:
        return len(self.changes)

    @property
    def time_per_iteration_s(self) -> float:
        return self.iteration_time_s / max(self.iterations, 1)

    def q_values(self, x: np.ndarray) -> np.ndarray:
        """Q(x, u) for points (B, d) or one point (d,): (B, M) or (M,)."""
        x = np.asarray(x, dtype=float)
        q = self.partition.interpolate(np.atleast_2d(x), self.theta)
        return q[0] if x.ndim == 1 else q

    def value(self, x: np.ndarray) -> np.ndarray | float:
        q = self.q_values(x)
        return q.max(axis=-1) if q.ndim == 2 else float(q.max())

    def greedy_action(self, x: np.ndarray) -> np.ndarray | int:
        """argmax_u Q(x, u), the first on ties."""
        q = self.q_values(x)
        return q.argmax(axis=-1) if q.ndim == 2 else int(q.argmax())

    def local_best_actions(self) -> np.ndarray:
        """The best action index at every core, (n_cores,)."""
        return self.theta.argmax(axis=1)

    def interpolated_action(self, x: np.ndarray, action_vectors: np.ndarray) -> np.ndarray:
        """The seed's policy: ``sum_k mu_k(x) u*_k`` with ``u*_k`` the best action vector at core k.

        ``action_vectors`` (M, k) gives each discrete action as a continuous one (a force, say);
        the result is a continuous action, (B, k) or (k,), generally not in the discrete set.
        """
        x = np.asarray(x, dtype=float)
        best = np.asarray(action_vectors, dtype=float)[self.local_best_actions()]
        u = self.partition.interpolate(np.atleast_2d(x), best)
        return u[0] if x.ndim == 1 else u


class FuzzyQIteration:
    """Fuzzy Q-iteration one sweep at a time (what ``fuzzy_q_iteration`` loops, and learners step).

    Building it samples the model once at every (core, action) and computes the next states'
    memberships; ``sweep()`` then applies one backup to ``result.theta`` and returns the
    infinity-norm change.
    """

    def __init__(
        self,
        partition: Partition,
        n_actions: int,
        transition: Transition,
        gamma: float,
        theta0: np.ndarray | None = None,
    ) -> None:
        gamma, n_actions = check_gamma(gamma), check_n_actions(n_actions)
        start = time.perf_counter()
        nxt, reward, terminal = sample_model(partition.core_points, n_actions, transition)
        idx, weight = partition.sparse(nxt)
        weight[terminal] = 0.0
        theta = np.zeros((partition.n_cores, n_actions)) if theta0 is None else np.array(theta0, dtype=float)
        if theta.shape != (partition.n_cores, n_actions):
            raise ValueError(f"theta0: must have shape {(partition.n_cores, n_actions)}, got {theta.shape}")
        self.result = FuzzyQ(partition, theta, gamma, setup_time_s=time.perf_counter() - start)
        self.backup = GreedyBackup(idx, weight, reward, gamma)

    def sweep(self) -> float:
        """One backup of every (core, action); returns ``||theta_{l+1} - theta_l||_inf``."""
        start = time.perf_counter()
        new = self.backup(self.result.theta)
        change = float(np.abs(new - self.result.theta).max())
        self.result.theta = new
        self.result.changes.append(change)
        self.result.iteration_time_s += time.perf_counter() - start
        return change


def check_iterations(max_iterations: int) -> int:
    if isinstance(max_iterations, bool) or int(max_iterations) != max_iterations or max_iterations < 1:
        raise ValueError(f"max_iterations: must be an integer >= 1, got {max_iterations!r}")
    return int(max_iterations)


def fuzzy_q_iteration(
    partition: Partition,
    n_actions: int,
    transition: Transition,
    gamma: float,
    xi: float,
    max_iterations: int = 10_000,
    theta0: np.ndarray | None = None,
) -> FuzzyQ:
    """Iterate from ``theta0`` (zeros by default) until ``||theta_{l+1} - theta_l||_inf <= xi``."""
    xi, max_iterations = check_xi(xi), check_iterations(max_iterations)
    solver = FuzzyQIteration(partition, n_actions, transition, gamma, theta0)
    for _ in range(max_iterations):
        if solver.sweep() <= xi:
            solver.result.converged = True
            break
    return solver.result
