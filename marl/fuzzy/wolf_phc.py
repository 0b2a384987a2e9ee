"""WoLF policy hill-climbing (Bowling & Veloso 2002) over a fuzzy partition, one learner per agent.

Each learner keeps, per membership core k, Q-parameters ``theta[k, u]`` (``Q(x, u) = sum_k
mu_k(x) theta[k, u]``), a mixed policy ``pi[k]`` and its running average ``pi_avg[k]``. From a
sampled transition (x, u, r, x') it

1. moves theta by fuzzy Q-learning: ``theta[k, u] += alpha mu_k(x) (r + gamma max_u' Q(x', u') - Q(x, u))``;
2. at every core with ``mu_k(x) > 0``: adds ``mu_k`` to the core's visit weight and moves
   ``pi_avg[k]`` towards ``pi[k]`` by ``mu_k / weight``;
3. "wins or learns fast": the step is ``delta_w`` if ``pi[k] . theta[k] > pi_avg[k] . theta[k]``
   (doing better than on average), else the larger ``delta_l``; scaled by ``mu_k``, it moves
   probability from the other actions to ``argmax theta[k]`` (each loses at most what it has, so
   ``pi[k]`` stays a distribution).

The action at x is drawn from ``sum_k mu_k(x) pi[k]`` (a distribution, as the memberships sum
to 1), uniformly at random with probability ``epsilon``.

Two ways to drive it:

- ``train_wolf_phc``: n learners on sampled episodes (model-free, from their own rewards).
- ``wolf_fuzzy_q_iteration``: the seed's "modified WoLF-PHC" as read here: the Q-parameters are
  updated by full fuzzy Q-iteration sweeps with the known model, and after each sweep the WoLF
  rule moves every core's ``pi`` towards the greedy action of the current theta.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from marl.fuzzy.fuzzy_q import (
    FuzzyQ,
    FuzzyQIteration,
    Transition,
    check_gamma,
    check_iterations,
    check_n_actions,
    check_xi,
)
from marl.fuzzy.membership import Partition


@dataclass(frozen=True)
class WoLFConfig:
    """Learning rates: ``alpha`` for Q, ``delta_w`` < ``delta_l`` for the policy (winning, losing)."""

    gamma: float = 0.96
    alpha: float = 0.3
    delta_w: float = 0.02
    delta_l: float = 0.08
    epsilon: float = 0.1

    def __post_init__(self) -> None:
        check_gamma(self.gamma)
        for key in ("alpha", "delta_w", "delta_l"):
            value = getattr(self, key)
            if not (isinstance(value, int | float) and math.isfinite(value) and 0 < value <= 1):
                raise ValueError(f"{key}: must be in (0, 1], got {value!r}")
        if not self.delta_l > self.delta_w:
            raise ValueError(f"delta_l: must exceed delta_w got {self.delta_l} <= {self.delta_w}")
        if not (isinstance(self.epsilon, int | float) and 0 <= self.epsilon <= 1):
            raise ValueError(f"epsilon: must be in [0, 1], got {self.epsilon!r}")


class FuzzyWoLFPHC:
    """One agent's WoLF-PHC learner over ``partition`` with ``n_actions`` discrete actions."""

    def __init__(self, partition: Partition, n_actions: int, config: WoLFConfig | None = None) -> None:
        self.partition = partition
        self.n_actions = check_n_actions(n_actions)
        self.config = config or WoLFConfig()
        n = partition.n_cores
        self.theta = np.zeros((n, self.n_actions))
        self.pi = np.full((n, self.n_actions), 1.0 / self.n_actions)
        self.pi_avg = self.pi.copy()
        self.weight = np.zeros(n)

    def _active(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        idx, w = self.partition.sparse(np.asarray(x, dtype=float)[None])
        keep = w[0] > 0
        return idx[0][keep], w[0][keep]

    def q_values(self, x: np.ndarray) -> np.ndarray:
        idx, w = self._active(x)
        return w @ self.theta[idx]

    def policy(self, x: np.ndarray) -> np.ndarray:
        """The mixed policy at x, (n_actions,)."""
        idx, w = self._active(x)
        p = w @ self.pi[idx]
        return p / p.sum()

    def act(self, x: np.ndarray, rng: np.random.Generator) -> int:
        if rng.random() < self.config.epsilon:
            return int(rng.integers(self.n_actions))
        return int(rng.choice(self.n_actions, p=self.policy(x)))

    def greedy_action(self, x: np.ndarray) -> int:
        return int(self.q_values(x).argmax())

    def update(self, x: np.ndarray, action: int, reward: float, x_next: np.ndarray, terminal: bool) -> float:
        """One WoLF-PHC step; returns the TD error."""
        cfg = self.config
        idx, w = self._active(x)
        target = reward if terminal else reward + cfg.gamma * float(self.q_values(x_next).max())
        td = target - float(w @ self.theta[idx, action])
        self.theta[idx, action] += cfg.alpha * w * td

        self.policy_step(idx, w)
        return td

    def policy_step(self, idx: np.ndarray, w: np.ndarray) -> None:
        """Steps 2 and 3 of the module docstring at cores ``idx`` with memberships ``w``."""
        cfg = self.config
        self.weight[idx] += w
        pi, avg, theta = self.pi[idx], self.pi_avg[idx], self.theta[idx]
        avg += (w / self.weight[idx])[:, None] * (pi - avg)
        winning = (pi * theta).sum(axis=1) > (avg * theta).sum(axis=1)
        delta = np.where(winning, cfg.delta_w, cfg.delta_l) * w
        best = theta.argmax(axis=1)
        rows = np.arange(len(idx))
        if self.n_actions > 1:
            step = np.minimum(pi, (delta / (self.n_actions - 1))[:, None])
            step[rows, best] = 0.0
            pi -= step
            pi[rows, best] += step.sum(axis=1)
        self.pi[idx], self.pi_avg[idx] = pi, avg

    def expected_action(self, x: np.ndarray, action_vectors: np.ndarray) -> np.ndarray:
        """The mean action vector of the mixed policy at x (the seed's interpolated action once pi is greedy)."""
        return self.policy(x) @ np.asarray(action_vectors, dtype=float)


class WoLFSweeps:
    """The seed's combination, one sweep at a time: a fuzzy Q-iteration backup, then a WoLF policy step at every core.

    The Q-parameters follow ``marl.fuzzy.fuzzy_q.FuzzyQIteration`` exactly; the mixed policy
    ``pi`` moves towards the greedy action of the current ``theta`` by ``delta_w`` or ``delta_l``
    per sweep. ``settled(xi)``: every core puts at least ``1 - xi`` on its greedy action. That
    can take far longer than theta's convergence: a policy step takes at most
    ``delta / (M - 1)`` from each other action, so mass an early greedy action gathered drains
    slowly.
    """

    def __init__(
        self, partition: Partition, n_actions: int, transition: Transition, config: WoLFConfig | None = None
    ) -> None:
        self.learner = FuzzyWoLFPHC(partition, n_actions, config)
        self.solver = FuzzyQIteration(partition, self.learner.n_actions, transition, self.learner.config.gamma)
        self.solver.result.theta = self.learner.theta
        self._cores, self._ones = np.arange(partition.n_cores), np.ones(partition.n_cores)

    @property
    def result(self) -> FuzzyQ:
        return self.solver.result

    def sweep(self) -> float:
        change = self.solver.sweep()
        start = time.perf_counter()
        self.learner.theta = self.solver.result.theta
        self.learner.policy_step(self._cores, self._ones)
        self.solver.result.iteration_time_s += time.perf_counter() - start
        return change

    def greedy_probability(self) -> np.ndarray:
        """Each core's probability of its greedy action, (n_cores,)."""
        return self.learner.pi[self._cores, self.learner.theta.argmax(axis=1)]

    def settled(self, xi: float) -> bool:
        return bool(self.greedy_probability().min() >= 1.0 - xi)


def wolf_fuzzy_q_iteration(
    partition: Partition,
    n_actions: int,
    transition: Transition,
    xi: float,
    config: WoLFConfig | None = None,
    max_iterations: int = 10_000,
    settle_policy: bool = False,
) -> tuple[FuzzyQ, FuzzyWoLFPHC]:
    """``WoLFSweeps`` until ``||theta_{l+1} - theta_l||_inf <= xi`` (the seed's rule), and with
    ``settle_policy`` only once the mixed policy has also settled. Returns the Q result and the
    learner holding pi."""
    xi, max_iterations = check_xi(xi), check_iterations(max_iterations)
    sweeps = WoLFSweeps(partition, n_actions, transition, config)
    for _ in range(max_iterations):
        change = sweeps.sweep()
        if change <= xi and (not settle_policy or sweeps.settled(xi)):
            sweeps.result.converged = True
            break
    return sweeps.result, sweeps.learner


JointStep = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray, bool]]


def train_wolf_phc(
    learners: Sequence[FuzzyWoLFPHC],
    step: JointStep,
    starts: Callable[[np.random.Generator], np.ndarray],
    observe: Callable[[np.ndarray, int], np.ndarray],
    episodes: int,
    max_steps: int = 200,
    seed: int = 0,
) -> dict[str, list]:
    """Train n learners together; return per-episode ``returns`` (summed over agents) and ``lengths``.

    ``step(state, actions (n,)) -> (next_state, rewards (n,), terminals (n,), done)``: each agent
    learns from its own reward and stops learning after its own terminal; the episode ends on
    ``done`` or after ``max_steps``. ``observe(state, i)`` is agent i's input to its partition.
    """
    if isinstance(episodes, bool) or int(episodes) != episodes or episodes < 1:
        raise ValueError(f"episodes: must be an integer >= 1, got {episodes!r}")
    rng = np.random.default_rng(seed)
    n = len(learners)
    history: dict[str, list] = {"returns": [], "lengths": []}
    for _ in range(int(episodes)):
        state = np.asarray(starts(rng), dtype=float)
        finished = np.zeros(n, dtype=bool)
        total, length = 0.0, 0
        while length < max_steps:
            length += 1
            obs = [observe(state, i) for i in range(n)]
            actions = np.array([learner.act(o, rng) for learner, o in zip(learners, obs)])
            nxt, rewards, terminals, done = step(state, actions)
            for i, learner in enumerate(learners):
                if not finished[i]:
                    learner.update(obs[i], int(actions[i]), float(rewards[i]), observe(nxt, i), bool(terminals[i]))
            total += float(np.sum(np.asarray(rewards)[~finished]))
            finished |= np.asarray(terminals, dtype=bool)
            state = nxt
            if done:
                break
        history["returns"].append(total)
        history["lengths"].append(length)
    return history
