"""The Task protocol: what the entry points need of one task, so that they never name one.

A task module (``experiments/tasks/<name>.py``) subclasses ``Task`` and registers an instance
(``experiments.tasks.register``). The entry points look the task up by the env config's
``name`` and ask it for everything task-specific: its schema and checks, its env, what it offers
learners, its controllers, how a policy is scored, its plots, its recording tap and replay, and
its benchmark. The defaults here suit a plain Gymnasium task scored by its mean return.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from omegaconf import DictConfig, OmegaConf
from pettingzoo import ParallelEnv
from torchrl.envs import EnvBase, GymWrapper
from torchrl.envs import ParallelEnv as TorchRLParallelEnv

from controllers import PerAgent, Policy
from controllers.errors import ConfigError
from experiments.schema import refuse_non_finite
from marl import EnvSource, LearnedPolicy, caps, pettingzoo_env
from marl.model import AgentModel
from marl.team_env import TeamVectorEnv

Scored = tuple[dict[str, Any], Any]  # metrics, and a trajectory for the task's plots (or None)


@dataclass(frozen=True)
class ControllerSpec:
    """A hand-written policy a task offers: its config schema and how to build it for an env config.

    ``env_overrides`` are env config values the controller needs (an action-space variant, such
    as wheel speeds instead of discrete moves); the entry points apply them before building the env.
    """

    schema: type
    make: Callable[[Any, Any], Policy]
    env_overrides: Mapping[str, Any] = field(default_factory=dict)
    check: Callable[[Any, Any, str], None] | None = None  # (controller cfg, env cfg, key): extra checks


def per_agent(spec: ControllerSpec) -> ControllerSpec:
    """The one-AV controller, one copy per AV."""

    def make(cfg: Any, env: Any) -> Policy:
        return PerAgent(lambda: spec.make(cfg, env))

    return ControllerSpec(spec.schema, make, spec.env_overrides, spec.check)


class Task:
    """One task. Subclasses set ``name`` and ``schema`` and override what differs from the defaults."""

    name: ClassVar[str]
    schema: ClassVar[type]  # the env config dataclass (it has a ``name`` field); Hydra checks types with it
    controllers: ClassVar[Mapping[str, ControllerSpec]] = {}
    # Capabilities a learner must *need* to train here: a task only solved on its model requires MODEL.
    requires: ClassVar[frozenset[str]] = frozenset()
    # How a config offers a capability it lacks by default: capability -> (key, what to set).
    hints: ClassVar[Mapping[str, tuple[str, str]]] = {}
    default_episodes: ClassVar[int] = 10  # evaluation episodes when `episodes` is not given
    compare_columns: ClassVar[tuple[str, ...]] = ()  # the metrics experiments.compare tabulates
    has_paths: ClassVar[bool] = False  # experiments.path plans a greedy path on it (``check_start``, ``path``)
    # make_env overrides for the envs learners train on, where nothing reads what they leave out
    learner_env_overrides: ClassVar[Mapping[str, Any]] = {}

    # -- config ---------------------------------------------------------------------------------

    def config(self, node: DictConfig | Any) -> Any:
        """The env config as its schema's dataclass, range-checked; errors name ``env.<key>``."""
        cfg = OmegaConf.to_object(node) if isinstance(node, DictConfig) else node
        if type(cfg) is not self.schema:
            raise ConfigError("env.name", f"{cfg.name} is its own env group option: use env={cfg.name}")
        refuse_non_finite(cfg, "env")
        try:
            self.check(cfg)
            self.check_learner_only(cfg)
        except ConfigError as error:
            raise error.under("env") from None
        return cfg

    def check_learner_only(self, cfg: Any) -> None:
        """Refuse a value that only the learners' envs take (``learner_env_overrides``): whatever reads an
        env a user configures, a controller or the scoring, may read what that value leaves out."""
        for key, value in self.learner_env_overrides.items():
            if getattr(cfg, key) == value:
                raise ConfigError(key, f"{value!r} is for the envs learners train on only (training sets it)")

    def check(self, cfg: Any) -> None:
        """Range checks beyond the schema's types; raise ConfigError with keys relative to ``env``."""

    def check_protocol(self, protocol: Any, cfg: Any, key: str) -> None:
        """Refuse an evaluation protocol this task's config cannot run (raise ConfigError at ``key.*``)."""

    def fields(self, cfg: Any, drop: tuple[str, ...] = ("name",)) -> dict[str, Any]:
        """The config's values without ``drop``: the keyword arguments of the package's own config."""
        return {f.name: getattr(cfg, f.name) for f in fields(cfg) if f.name not in drop}

    # -- the env --------------------------------------------------------------------------------

    def make_env(self, cfg: Any, **overrides: Any) -> Any:
        """The task's Gymnasium env or PettingZoo ParallelEnv; building it starts no simulation."""
        raise NotImplementedError

    def make_vector_env(self, cfg: Any, count: int, **overrides: Any) -> Any:
        """``count`` of the task's envs stepped as one batch in this process (a Gymnasium VectorEnv with
        autoreset disabled), or None where the task has no such env: each env then runs in a process
        of its own (``collector.envs_per_worker``)."""
        return None

    def offers(self, cfg: Any) -> frozenset[str]:
        """What this config offers learners (``marl.capabilities``)."""
        return frozenset({caps.ONE_AGENT})

    def details(self, cfg: Any) -> dict[str, Any]:
        """Config values the observations depend on beyond the spaces (scales ...): part of a checkpoint's identity."""
        return {}

    def model(self, cfg: Any) -> AgentModel | None:
        """The task's known model, for the learners that need one."""
        return None

    def identity(self, cfg: Any) -> dict[str, Any]:
        """What a checkpoint must match: the name, the declared spaces and ``details``; no simulation runs."""
        env = self.make_env(cfg)
        try:
            if isinstance(env, ParallelEnv):
                agents = list(env.possible_agents)
                obs, act = env.observation_space(agents[0]), env.action_space(agents[0])
            else:
                agents, obs, act = [], env.observation_space, env.action_space
        finally:
            env.close()
        identity = {
            "env": self.name,
            "observation": describe_space(obs),
            "actions": describe_actions(act),
            "details": self.details(cfg),
        }
        if agents:
            identity["agents"] = agents
        return identity

    def env_source(self, cfg: Any) -> EnvSource:
        """What a learner knows of the task: a picklable factory of TorchRL envs, and the model if any."""
        maker = TorchRLEnvMaker(self, cfg)
        source = EnvSource.probe(maker, self.name, make_raw=maker.raw, model=self.model(cfg))
        source.make_vector = maker.vector
        return source

    # -- scoring and its outputs ----------------------------------------------------------------

    def evaluation_seeds(self, seed: int, episodes: int | None) -> list[int]:
        """The seeds an evaluation runs: ``episodes`` of them from ``seed``."""
        return [seed + k for k in range(self.default_episodes if episodes is None else episodes)]

    def describe_evaluation(self, cfg: Any, label: str, seeds: list[int], protocol: Any) -> str:
        return f"evaluating {label} on {self.name} over {len(seeds)} episodes"

    def score(self, cfg: Any, policy: Policy, seeds: list[int], protocol: Any, recorder: Any = None) -> Scored:
        """Metrics of ``policy`` over episodes with ``seeds``, and a trajectory for ``plots``.

        The default plays each episode and reports the mean return."""
        returns = []
        for seed in seeds:
            env = self.recorded(self.make_env(cfg), recorder)
            try:
                returns.append(play(env, policy, seed))
            finally:
                env.close()
        return {"return": float(np.mean(returns)), "return_std": float(np.std(returns)), "episodes": len(returns)}, None

    def plots(self, trajectory: Any, folder: Path, title: str) -> list[str]:
        """Draw a scored run's plots into ``folder``; return their file names."""
        return []

    solvable: ClassVar[bool] = False  # whether ``solved`` can tell (train's stop_when_solved)

    def solved(self, env: Any, policy: Policy) -> bool:
        """Whether ``policy`` solves the task in ``env`` (built by ``make_env``), exactly: training may stop."""
        raise NotImplementedError

    def learner_policy(self, policy: Policy, cfg: Any) -> Policy:
        """A trained policy as the scoring code drives it: a network fed one-hot discrete observations."""
        env = self.make_env(cfg)
        try:
            space = (
                env.observation_space(env.possible_agents[0]) if isinstance(env, ParallelEnv) else env.observation_space
            )
        finally:
            env.close()
        if isinstance(policy, LearnedPolicy) and isinstance(space, spaces.Discrete | spaces.MultiDiscrete):
            return OneHotPolicy(policy, space)
        return policy

    # -- recordings (experiments.recording) -----------------------------------------------------

    recordable: ClassVar[bool] = True  # experiments.evaluate record=true writes an MCAP file of it
    recorded_family: ClassVar[str] = "robots"  # the replay's family: which plots a recording rebuilds

    def tap(self, env: Any, recorder: Any) -> Any:
        """What the task writes besides ``/step`` (a ``recording.Tap``), or None where nothing is recorded."""
        return None

    def recorded(self, env: Any, recorder: Any) -> Any:
        """``env``, recording itself into ``recorder`` when one is given."""
        if recorder is None:
            return env
        from experiments.recording import record

        return record(env, recorder, self.tap(env, recorder))

    def run_metadata(self, cfg: Any, protocol: Any) -> dict[str, Any]:
        """What ``experiments.replay`` needs besides the messages to rebuild this task's metrics."""
        return {"kind": self.recorded_family}

    def replay(self, recording: Any, out: Path) -> tuple[dict[str, Any], list[str], bool]:
        """The recording's metrics, the plots drawn into ``out``, and whether the metrics were rebuilt
        from the steps (True) or are the live run's (False)."""
        from experiments.recording import rebuild

        live = rebuild.live_metrics(recording)
        if not recording.topic("/robots"):
            return live, [], False
        tracks = rebuild.robot_tracks(recording)
        rebuild.plot_robot_tracks(tracks, out / "trajectory.png", f"{rebuild.label(recording)} (replayed)")
        return live, ["trajectory.png"], False

    # -- benchmark -----------------------------------------------------------------------------

    benchmark: ClassVar[str] = ""  # what ``experiments.bench env=<task>`` measures, in a few words; "": no benchmark

    def bench(self, cfg: DictConfig, env_cfg: Any, folder: Path) -> dict[str, Any] | None:
        """``python -m experiments.bench env=<task>``: time the task, print a report, return the numbers."""
        raise NotImplementedError

    def check_bench(self, cfg: DictConfig, env_cfg: Any) -> None:
        """Refuse bench options this task does not take (``record=true`` ...)."""
        if cfg.record:
            raise ConfigError("record", f"env={self.name} has no recording benchmark")

    scaling_vehicles: ClassVar[tuple[int, ...]] = ()  # ``bench scaling=true``'s default counts; (): no sweep

    def bench_scaling(self, cfg: DictConfig, env_cfg: Any, vehicles: list[int]) -> list[dict[str, Any]]:
        """``bench scaling=true``: one row per (series, vehicle count): ``series``, ``vehicles``,
        ``steps_per_s``, ``simulated_s_per_s``; a series is what is timed (the env, a bare loop ...)."""
        raise NotImplementedError


def describe_space(space: spaces.Space) -> str:
    if isinstance(space, spaces.Discrete):
        return f"{int(space.n)} discrete"
    if isinstance(space, spaces.MultiDiscrete):
        return f"discrete {list(map(int, space.nvec))}"
    if isinstance(space, spaces.Box):
        return f"continuous {tuple(space.shape)}"
    return type(space).__name__


def describe_actions(space: spaces.Space) -> str:
    if isinstance(space, spaces.Discrete):
        return f"{int(space.n)} discrete actions"
    if isinstance(space, spaces.Box):
        return f"continuous {tuple(space.shape)} in [{float(space.low.min()):g}, {float(space.high.max()):g}]"
    return describe_space(space)


class TorchRLEnvMaker:
    """Builds one TorchRL env for the task; picklable, so it can start envs in worker processes."""

    def __init__(self, task: Task, env_cfg: Any) -> None:
        self.task, self.env_cfg = task, env_cfg

    def __call__(self) -> EnvBase:
        env = self.task.make_env(self.env_cfg, **self.task.learner_env_overrides)
        if isinstance(env, ParallelEnv):
            return pettingzoo_env(env)
        return GymWrapper(network_view(env), categorical_action_encoding=True, device="cpu")

    def raw(self) -> Any:
        """The task's own Gymnasium env, for learners that step it directly (tabular Q-learning)."""
        return self.task.make_env(self.env_cfg)

    def vector(self, count: int) -> EnvBase:
        """``count`` of the task's envs as one batched TorchRL env: the task's own vector env where it
        has one (``Task.make_vector_env``), else each env in its own process (Gymnasium's
        AsyncVectorEnv; TorchRL's ParallelEnv for a ParallelEnv)."""
        from gymnasium.vector import AsyncVectorEnv, AutoresetMode

        probe = self.task.make_env(self.env_cfg)  # starts no simulation
        agents = list(probe.possible_agents) if isinstance(probe, ParallelEnv) else []
        probe.close()
        envs = self.task.make_vector_env(self.env_cfg, count, **self.task.learner_env_overrides)
        if agents:
            if envs is None:
                return TorchRLParallelEnv(count, self, mp_start_method="spawn")
            return TeamVectorEnv(envs, agents)
        if envs is None:
            # DISABLED: TorchRL resets the finished envs itself, so every step's next observation is the true one.
            envs = AsyncVectorEnv(
                [self.learner_view] * count, shared_memory=True, autoreset_mode=AutoresetMode.DISABLED
            )
        return GymWrapper(envs, categorical_action_encoding=True, device="cpu")

    def learner_view(self) -> Any:
        """One Gymnasium env as learners see it (``network_view``), for a vector env's worker."""
        return network_view(self.task.make_env(self.env_cfg, **self.task.learner_env_overrides))


def network_view(env: Any) -> Any:
    """A discrete observation (a cell, a table state) one-hot in float32, as networks take it; others unchanged."""
    from gymnasium.wrappers import TransformObservation

    space = env.observation_space
    if not isinstance(space, spaces.Discrete | spaces.MultiDiscrete):
        return env
    size = spaces.flatdim(space)
    return TransformObservation(env, OneHot(space), spaces.Box(0.0, 1.0, (size,), np.float32))


class OneHot:
    def __init__(self, space: spaces.Space) -> None:
        self.space = space

    def __call__(self, obs: Any) -> np.ndarray:
        return spaces.flatten(self.space, obs).astype(np.float32)


class OneHotPolicy:
    """A network trained on one-hot observations, driven with the env's own discrete ones."""

    def __init__(self, policy: LearnedPolicy, space: spaces.Space) -> None:
        self.policy, self.one_hot = policy, OneHot(space)

    def act(self, obs: Any, info: Any = None) -> Any:
        return self.policy.act(self.one_hot(obs), info)

    def reset(self) -> None:
        self.policy.reset()


def play(env: Any, policy: Policy, seed: int) -> float:
    """One episode of a Gymnasium env under ``policy``: its return."""
    policy.reset()
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs, info))
        total += float(reward)
        done = terminated or truncated
    return total


def with_overrides(cfg: Any, overrides: Mapping[str, Any]) -> Any:
    """``cfg`` with some of its values replaced (a controller's ``env_overrides``)."""
    return replace(cfg, **overrides) if overrides else cfg
