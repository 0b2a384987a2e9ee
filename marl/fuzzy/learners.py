"""``algo=fuzzy_q`` and ``algo=wolf_phc``: the fuzzy solvers behind the learner API.

Both need the task's model (``EnvSource.model``, a ``marl.model.AgentModel``): they solve one
agent's problem over a fuzzy partition of its state and every agent uses the solution. A frame
is one backed-up (core, action) pair, so one sweep costs n_cores x n_actions frames; training
stops at convergence (or ``max_iterations``) even with frames to spare.

The policy acts for every agent from its own state: the seed's interpolated action vector when
the env takes vectors, else the greedy action index. With ``synchronise`` (the default) a
``RolloutSynchroniser`` lets a faster agent dawdle so that all arrive at the same step.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from marl.fuzzy.coordination import RolloutSynchroniser
from marl.fuzzy.fuzzy_q import FuzzyQ, FuzzyQIteration
from marl.fuzzy.membership import GaussianPartition, Partition, TriangularPartition
from marl.fuzzy.wolf_phc import WoLFConfig, WoLFSweeps
from marl.learner import Callback, Learner, StopTraining
from marl.model import AgentModel

BatchPolicy = Callable[[np.ndarray], np.ndarray]


def make_partition(cfg: Any, cores: Sequence[Sequence[float]]) -> Partition:
    if cfg.membership == "gaussian":
        return GaussianPartition(cores, width=cfg.gaussian_width, support=cfg.gaussian_support)
    return TriangularPartition(cores)


class FuzzyPolicy:
    """Every agent's action from its own state by ``base``, synchronised or not (a controller's call shape)."""

    def __init__(self, model: AgentModel, base: BatchPolicy, synchronise: bool) -> None:
        self.model, self.base = model, base
        self.sync: RolloutSynchroniser | None = None
        if synchronise:
            transition = model.vector_transition if model.continuous else model.transition
            candidates = model.action_vectors if model.continuous else np.arange(model.n_actions)
            n = model.n_agents
            self.sync = RolloutSynchroniser([base] * n, [transition] * n, [candidates] * n, horizon=model.horizon)

        self.hopeless = False

    def act(self, obs: Any, info: dict | None = None) -> np.ndarray:
        states = self.model.agent_states(obs)
        if self.sync is None or self.hopeless:
            return np.asarray(self.base(states))
        actions = np.stack(self.sync(list(states), active=~self.model.arrived(states)))
        # An agent the base policy never brings home within an episode has no step to be met at;
        # the rollouts would cost an episode's length every step, so stop synchronising.
        self.hopeless = self.sync.last_target > self.sync.horizon
        return actions

    def reset(self) -> None:
        self.hopeless = False


class FuzzyQLearner(Learner):
    """Fuzzy Q-iteration (``marl.fuzzy.fuzzy_q``) on the task's model."""

    def _build(self) -> None:
        model = self.source.model
        if model is None:
            raise ValueError(f"algo={self.cfg.name}: needs the task's model; env={self.source.name} gives none")
        self.model: AgentModel = model
        self.partition = make_partition(self.cfg, model.cores)
        self.theta = np.zeros((self.partition.n_cores, model.n_actions))
        self.changes: list[float] = []
        self.converged = False
        self.sweep_time_s = 0.0
        self._solver: Any = None

    @property
    def frames_per_sweep(self) -> int:
        return self.partition.n_cores * self.model.n_actions

    def _make_solver(self) -> Any:
        return FuzzyQIteration(
            self.partition, self.model.n_actions, self.model.transition, self.cfg.gamma, theta0=self.theta
        )

    def _sync_from_solver(self) -> None:
        self.theta = self._solver.result.theta

    def _done(self, change: float) -> bool:
        return change <= self.cfg.xi

    def train(self, frames: int, callbacks: Sequence[Callback] = ()) -> None:
        """Sweeps until ``frames`` more frames, convergence or ``algo.max_iterations`` sweeps in all
        (or a callback raises ``StopTraining``)."""
        try:
            self._sweeps(frames, callbacks)
        except StopTraining:
            pass

    def _sweeps(self, frames: int, callbacks: Sequence[Callback]) -> None:
        if self._solver is None:
            self._solver = self._make_solver()
        budget = self.frames_done + frames
        block_change, block = 0.0, 0
        while self.frames_done < budget and not self.converged and len(self.changes) < self.cfg.max_iterations:
            before = self._solver.result.iteration_time_s
            change = self._solver.sweep()
            self.sweep_time_s += self._solver.result.iteration_time_s - before
            self._sync_from_solver()
            self.changes.append(change)
            self.converged = self._done(change)
            self.frames_done += self.frames_per_sweep
            self.updates_done += 1
            block_change, block = max(block_change, change), block + 1
            last = self.converged or len(self.changes) >= self.cfg.max_iterations or self.frames_done >= budget
            if block == self.cfg.log_every or last:
                stats = {"max_change": block_change, **self.summary(), "frames": float(self.frames_done)}
                block_change, block = 0.0, 0
                for callback in callbacks:
                    callback(self, stats)

    def summary(self) -> dict[str, float]:
        return {
            "iterations": float(len(self.changes)),
            "converged": float(self.converged),
            "last_change": self.changes[-1] if self.changes else float("nan"),
            "ms_per_iteration": 1e3 * self.sweep_time_s / max(len(self.changes), 1),
        }

    def solution(self) -> FuzzyQ:
        return FuzzyQ(self.partition, self.theta, self.cfg.gamma, list(self.changes), self.converged)

    def _base(self) -> BatchPolicy:
        q, vectors = self.solution(), self.model.action_vectors
        if self.model.continuous:
            return lambda x: q.interpolated_action(x, vectors)
        return lambda x: np.atleast_1d(q.greedy_action(x))

    def policy(self) -> FuzzyPolicy:
        return FuzzyPolicy(self.model, self._base(), self.cfg.synchronise)

    def _state(self) -> dict[str, Any]:
        return {"theta": self.theta.copy(), "changes": list(self.changes), "converged": self.converged}

    def _check_shape(self, name: str, array: Any, shape: tuple[int, ...]) -> np.ndarray:
        array = np.asarray(array, dtype=float)
        if array.shape != shape:
            raise ValueError(f"checkpoint: its {name} is {array.shape}, this env and partition need {shape}")
        return array

    def _load_state(self, state: dict[str, Any]) -> None:
        self.theta = self._check_shape("theta", state["theta"], self.theta.shape).copy()
        self.changes = [float(c) for c in state["changes"]]
        self.converged = bool(state["converged"])
        self._solver = None


class WoLFPHCLearner(FuzzyQLearner):
    """The seed's WoLF-PHC over fuzzy Q-iteration (``marl.fuzzy.wolf_phc.WoLFSweeps``)."""

    def _build(self) -> None:
        super()._build()
        n = self.partition.n_cores
        self.pi = np.full((n, self.model.n_actions), 1.0 / self.model.n_actions)
        self.pi_avg = self.pi.copy()
        self.weight = np.zeros(n)

    def _make_solver(self) -> WoLFSweeps:
        wolf = WoLFConfig(gamma=self.cfg.gamma, delta_w=self.cfg.delta_w, delta_l=self.cfg.delta_l)
        sweeps = WoLFSweeps(self.partition, self.model.n_actions, self.model.transition, wolf)
        learner = sweeps.learner
        learner.theta, learner.pi, learner.pi_avg, learner.weight = self.theta, self.pi, self.pi_avg, self.weight
        sweeps.solver.result.theta = self.theta
        return sweeps

    def _sync_from_solver(self) -> None:
        learner = self._solver.learner
        self.theta, self.pi, self.pi_avg, self.weight = learner.theta, learner.pi, learner.pi_avg, learner.weight

    def _done(self, change: float) -> bool:
        return change <= self.cfg.xi and self._solver.settled(self.cfg.xi)

    def summary(self) -> dict[str, float]:
        greedy = self.pi[np.arange(len(self.pi)), self.theta.argmax(axis=1)]
        return {**super().summary(), "min_greedy_probability": float(greedy.min())}

    def _base(self) -> BatchPolicy:
        partition, pi, vectors = self.partition, self.pi, self.model.action_vectors
        if self.model.continuous:
            return lambda x: partition.interpolate(np.atleast_2d(x), pi) @ vectors
        return lambda x: partition.interpolate(np.atleast_2d(x), pi).argmax(axis=1)

    def _state(self) -> dict[str, Any]:
        return {**super()._state(), "pi": self.pi.copy(), "pi_avg": self.pi_avg.copy(), "weight": self.weight.copy()}

    def _load_state(self, state: dict[str, Any]) -> None:
        super()._load_state(state)
        self.pi = self._check_shape("pi", state["pi"], self.pi.shape).copy()
        self.pi_avg = self._check_shape("pi_avg", state["pi_avg"], self.pi_avg.shape).copy()
        self.weight = self._check_shape("weight", state["weight"], self.weight.shape).copy()
