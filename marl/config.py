"""Hyperparameters of every learner, in one visible place per algorithm.

Defaults are the seed's tables (SPEC.md) where they exist; per-task tuning lives in
experiments/conf/tuned/. Each ``validate`` raises ConfigError naming the key and what it allows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from controllers.errors import ConfigError

COLLECTOR_BACKENDS = ("process", "ray")


@dataclass
class CollectorConfig:
    workers: int = 1  # env worker processes; libsumo runs one simulation per process
    # envs each worker steps as one batch, so the policy runs once per batch: the task's own vector
    # env where it has one (the ring: every ring in the worker's one simulation), else each env in
    # a process of its own (Gymnasium's AsyncVectorEnv, or TorchRL's ParallelEnv for several agents)
    envs_per_worker: int = 1
    backend: str = "process"  # process: torchrl MultiSyncCollector; ray: torchrl RayCollector
    ray_address: str | None = None  # None starts a local Ray cluster
    # Off-policy learners, one worker: the worker collects the next batch while the learner updates
    # on this one (TorchRL's MultiAsyncCollector), so a batch is collected with weights one update
    # behind. Weights move only between batches, so a seed still gives one trajectory.
    overlap: bool = False

    def validate(self, key: str = "collector") -> None:
        if self.workers < 1:
            raise ConfigError(f"{key}.workers", f"must be >= 1 (got {self.workers})")
        if self.envs_per_worker < 1:
            raise ConfigError(f"{key}.envs_per_worker", f"must be >= 1 (got {self.envs_per_worker})")
        if self.backend not in COLLECTOR_BACKENDS:
            raise ConfigError(
                f"{key}.backend", f"must be one of {', '.join(COLLECTOR_BACKENDS)} (got {self.backend!r})"
            )
        if self.overlap and (self.workers != 1 or self.backend != "process"):
            # With several workers the batches would arrive in the order the workers finish them.
            raise ConfigError(
                f"{key}.overlap",
                f"needs collector.workers=1 and backend=process, so that runs reproduce "
                f"(got workers={self.workers}, backend={self.backend})",
            )


@dataclass
class DQNConfig:
    """DQN, Double DQN and Dueling DQN (seed table 4.4 for the ring)."""

    name: str = "dqn"
    double: bool = False
    dueling: bool = False
    num_cells: list[int] = field(default_factory=lambda: [128, 128, 128])
    lr: float = 1e-4
    gamma: float = 0.99
    batch_size: int = 32
    buffer_size: int = 1_000_000
    frames_per_batch: int = 200  # frames collected between rounds of updates
    train_every: int = 1  # one gradient step per this many frames
    target_update: int = 50  # gradient steps between hard target updates (seed: 50)
    # > 0: a Polyak target instead, moved this fraction of the way to the online network every step
    # (TorchRL's SoftUpdate; target_update is then unused)
    target_tau: float = 0.0
    eps_init: float = 1.0
    eps_end: float = 0.05
    eps_frames: int = 50_000  # frames over which epsilon anneals linearly
    init_random_frames: int = 1000  # uniformly random actions before learning starts
    grad_clip: float = 10.0
    loss: str = "l2"  # l2 or smooth_l1
    reward_scale: float = 1.0  # rewards are multiplied by this before they are stored (Q is in scaled units)

    def validate(self, key: str = "algo") -> None:
        _positive(
            key,
            self,
            "lr",
            "batch_size",
            "buffer_size",
            "frames_per_batch",
            "train_every",
            "target_update",
            "reward_scale",
        )
        _unit(key, self, "gamma", "eps_init", "eps_end", "target_tau")
        _non_negative(key, self, "eps_frames", "init_random_frames", "grad_clip")
        if self.eps_end > self.eps_init:
            raise ConfigError(f"{key}.eps_end", f"must be <= eps_init={self.eps_init} (got {self.eps_end})")
        if self.loss not in ("l2", "smooth_l1"):
            raise ConfigError(f"{key}.loss", f"must be l2 or smooth_l1 (got {self.loss!r})")
        _cells(key, self.num_cells)


@dataclass
class PPOConfig:
    """Clipped PPO with GAE. Continuous actions: a tanh-squashed Gaussian within the action bounds."""

    name: str = "ppo"
    num_cells: list[int] = field(default_factory=lambda: [64, 64])
    lr: float = 3e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_epsilon: float = 0.2
    entropy_coeff: float = 0.0
    critic_coeff: float = 0.5
    critic_loss: str = "smooth_l1"  # smooth_l1 or l2
    frames_per_batch: int = 2048
    epochs: int = 10
    minibatch_size: int = 64
    grad_clip: float = 0.5
    reward_scale: float = 1.0  # rewards are multiplied by this before GAE
    # Subtract the running mean reward before GAE (reward centering, Naik et al. 2024): with
    # gamma near 1 the value is otherwise a large offset the critic is slow to fit.
    reward_center: bool = False
    init_log_std: float = 0.0  # continuous actions: initial log std of the Gaussian (pre-tanh)
    # Multiply the policy's output layer by this at initialisation; 0.01 starts every agent near
    # the action 0 (Andrychowicz et al. 2021), instead of a random bias it may never unlearn.
    init_policy_scale: float = 1.0
    # Continuous actions: the action the initial network commands (its output layer's bias), e.g. a
    # trivial baseline's best constant to start from; with init_policy_scale=0.01 the observation barely
    # moves it. None: the middle of the action range.
    init_action: float | None = None
    anneal_lr: bool = False
    # Continuous actions: anneal the log std linearly from init_log_std to this over the training
    # run, instead of learning it (on the ring the learned one barely moves: docs/results/ring.md).
    # None: the std is learned.
    final_log_std: float | None = None
    # Train only the critic on the batches collected in the first this many frames, so that the
    # first policy updates follow a fitted value instead of a random critic's advantages.
    critic_warmup_frames: int = 0

    def validate(self, key: str = "algo") -> None:
        _positive(
            key,
            self,
            "lr",
            "frames_per_batch",
            "epochs",
            "minibatch_size",
            "clip_epsilon",
            "reward_scale",
            "init_policy_scale",
        )
        _unit(key, self, "gamma", "gae_lambda")
        _non_negative(key, self, "entropy_coeff", "critic_coeff", "grad_clip", "critic_warmup_frames")
        if self.critic_loss not in ("smooth_l1", "l2"):
            raise ConfigError(f"{key}.critic_loss", f"must be smooth_l1 or l2 (got {self.critic_loss!r})")
        if self.minibatch_size > self.frames_per_batch:
            raise ConfigError(f"{key}.minibatch_size", f"must be <= frames_per_batch={self.frames_per_batch}")
        _cells(key, self.num_cells)


@dataclass
class MultiAgentPPOConfig(PPOConfig):
    """PPO for a group of agents: ``shared_ppo`` shares one policy, ``independent_ppo`` keeps one per agent.

    Independent PPO has nothing shared: each agent's network, action scale, advantage
    normalisation and gradient clipping are its own (Adam is per-parameter already).
    """

    name: str = "shared_ppo"
    centralised_critic: bool = False  # the critic sees every agent's observation (MAPPO); False: its own only
    # the critic also sees the env's global state (asymmetric actor-critic): on the ring, every
    # vehicle's speed and gap, so it can tell where the waves are that decide the coming return
    critic_state: bool = False


@dataclass
class ValueDecompositionConfig:
    """VDN and QMIX: recurrent agent Q-networks (GRU, last action as input) mixed into Q_tot.

    Defaults follow PyMARL's QMIX (SPEC), in frames instead of episodes.
    """

    name: str = "qmix"
    num_cells: list[int] = field(default_factory=lambda: [64])  # the MLP before the GRU
    gru_hidden: int = 64
    agent_id_input: bool = True  # append a one-hot agent index to each agent's input (shared network)
    mixing_embed_dim: int = 32  # QMIX only
    lr: float = 5e-4
    gamma: float = 0.99
    batch_size: int = 32  # sequences per gradient step
    seq_len: int = 10  # frames per sequence (the seed's max sequence length)
    buffer_size: int = 200_000  # frames
    frames_per_batch: int = 600
    train_every: int = 8  # one gradient step per this many frames
    target_update: int = 200  # gradient steps between hard target updates
    # > 0: a Polyak target instead, moved this fraction of the way to the online network every step
    # (TorchRL's SoftUpdate; target_update is then unused)
    target_tau: float = 0.0
    eps_init: float = 1.0
    eps_end: float = 0.05
    eps_frames: int = 50_000
    init_random_frames: int = 2000  # frames collected (epsilon-greedy) before the first gradient step
    grad_clip: float = 10.0
    # TD target: td0 (one step), or td_lambda over each sampled sequence (pymarl2's QMIX uses 0.6)
    value_estimator: str = "td0"
    lmbda: float = 0.6
    team_reward: str = "mean"  # how the agents' rewards make the team reward Q_tot learns: mean or sum
    reward_scale: float = 1.0  # the team reward is multiplied by this
    # Learn on the team reward minus its running mean (reward centering, Naik et al. 2024): with
    # gamma near 1 the Q-values are otherwise a large offset r / (1 - gamma).
    reward_center: bool = False

    def validate(self, key: str = "algo") -> None:
        _positive(
            key,
            self,
            "gru_hidden",
            "mixing_embed_dim",
            "lr",
            "batch_size",
            "seq_len",
            "buffer_size",
            "frames_per_batch",
            "train_every",
            "target_update",
            "reward_scale",
        )
        _unit(key, self, "gamma", "eps_init", "eps_end", "target_tau")
        _non_negative(key, self, "eps_frames", "init_random_frames", "grad_clip")
        if self.eps_end > self.eps_init:
            raise ConfigError(f"{key}.eps_end", f"must be <= eps_init={self.eps_init} (got {self.eps_end})")
        if self.value_estimator not in ("td0", "td_lambda"):
            raise ConfigError(f"{key}.value_estimator", f"must be td0 or td_lambda (got {self.value_estimator!r})")
        _unit(key, self, "lmbda")
        if self.team_reward not in ("mean", "sum"):
            raise ConfigError(f"{key}.team_reward", f"must be mean or sum (got {self.team_reward!r})")
        if self.buffer_size < self.batch_size * self.seq_len:
            raise ConfigError(f"{key}.buffer_size", "must hold at least batch_size * seq_len frames")
        _cells(key, self.num_cells)


def _positive(key: str, cfg: object, *names: str) -> None:
    for name in names:
        value = getattr(cfg, name)
        if not value > 0:
            raise ConfigError(f"{key}.{name}", f"must be > 0 (got {value})")


def _non_negative(key: str, cfg: object, *names: str) -> None:
    for name in names:
        value = getattr(cfg, name)
        if not value >= 0:
            raise ConfigError(f"{key}.{name}", f"must be >= 0 (got {value})")


def _unit(key: str, cfg: object, *names: str) -> None:
    for name in names:
        value = getattr(cfg, name)
        if not 0.0 <= value <= 1.0:
            raise ConfigError(f"{key}.{name}", f"must be in [0, 1] (got {value})")


def _cells(key: str, cells: list[int]) -> None:
    if not cells or min(cells) < 1:
        raise ConfigError(f"{key}.num_cells", f"must be a non-empty list of layer widths >= 1 (got {list(cells)})")


@dataclass
class QTableConfig:
    """Tabular Q-learning (seed 001's warehouse defaults; seed 002's schedules for the line follower).

    Seed 001's "epsilon 0.9" means the greedy action 90% of the time: ``epsilon`` here is the
    probability of a random action, 0.1.
    """

    name: str = "q_table"
    lr: float = 0.9  # alpha (at the start, when lr_end is set)
    lr_end: float | None = None  # decays linearly to this over decay_episodes; None: constant
    gamma: float = 0.9
    epsilon: float = 0.1  # probability of a uniformly random action (at the start, when epsilon_end is set)
    epsilon_end: float | None = None
    decay_episodes: int = 1000
    episodes: int = 10_000  # training stops after this many episodes, or at the frames budget
    init_q: float = 0.0
    log_every: int = 100  # episodes per logged block (and per callback)

    def validate(self, key: str = "algo") -> None:
        _positive(key, self, "episodes", "log_every", "decay_episodes")
        _unit(key, self, "gamma", "epsilon")
        if not 0 < self.lr <= 1:
            raise ConfigError(f"{key}.lr", f"must be in (0, 1] (got {self.lr})")
        if self.lr_end is not None and not 0 < self.lr_end <= 1:
            raise ConfigError(f"{key}.lr_end", f"must be in (0, 1] or null (got {self.lr_end})")
        if self.epsilon_end is not None and not 0 <= self.epsilon_end <= 1:
            raise ConfigError(f"{key}.epsilon_end", f"must be in [0, 1] or null (got {self.epsilon_end})")


MEMBERSHIPS = ("triangular", "gaussian")


@dataclass
class FuzzyQConfig:
    """Fuzzy Q-iteration with the task's model (seed 000's Run 1: triangular cores, gamma 0.96, xi 0.05).

    A frame is one backed-up (core, action) pair, so one sweep is n_cores x n_actions frames.
    """

    name: str = "fuzzy_q"
    membership: str = "triangular"  # or gaussian
    gaussian_width: float = 0.5  # sigma as a fraction of the mean gap to the neighbouring cores
    gaussian_support: int = 3  # memberships kept per dimension
    gamma: float = 0.96
    xi: float = 0.05  # stop once ||theta_{l+1} - theta_l||_inf <= xi
    max_iterations: int = 10_000
    synchronise: bool = True  # a faster agent dawdles so that all arrive at the same step
    log_every: int = 1  # sweeps per logged block (and per callback)

    def validate(self, key: str = "algo") -> None:
        if self.membership not in MEMBERSHIPS:
            raise ConfigError(f"{key}.membership", f"must be one of {', '.join(MEMBERSHIPS)} (got {self.membership!r})")
        _positive(key, self, "gaussian_width", "gaussian_support", "xi", "max_iterations", "log_every")
        if not 0.0 <= self.gamma < 1.0:
            raise ConfigError(f"{key}.gamma", f"must be in [0, 1) (got {self.gamma})")


@dataclass
class WoLFPHCConfig(FuzzyQConfig):
    """WoLF-PHC (Bowling & Veloso 2002) over the fuzzy partition, as seed 000 combines them.

    Every sweep backs theta up by fuzzy Q-iteration and then moves each core's mixed policy
    towards its greedy action by ``delta_w`` (winning) or ``delta_l`` > ``delta_w`` (losing).
    Training ends once theta has converged (xi) and every core puts >= 1 - xi on its greedy action.
    """

    name: str = "wolf_phc"
    delta_w: float = 0.02
    delta_l: float = 0.08
    max_iterations: int = 3000

    def validate(self, key: str = "algo") -> None:
        super().validate(key)
        for name in ("delta_w", "delta_l"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ConfigError(f"{key}.{name}", f"must be in (0, 1] (got {getattr(self, name)})")
        if not self.delta_l > self.delta_w:
            raise ConfigError(f"{key}.delta_l", f"must exceed delta_w={self.delta_w} (got {self.delta_l})")
