"""VDN and QMIX from TorchRL's parts: centralised training, decentralised execution.

collector -> episodes stored as sequences (TensorDictReplayBuffer + SliceSampler over the
collector's trajectory ids) -> QMixerLoss with VDNMixer or QMixer -> Adam -> HardUpdate (or SoftUpdate).
Agents act on a shared recurrent Q-network (marl.recurrent) of their own observation and last
action, exploring with EGreedyModule (marl.exploration.EGreedy); the QMIX mixer also sees the env's ``state()``.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.data import Composite, LazyTensorStorage, TensorDictReplayBuffer
from torchrl.data.replay_buffers.samplers import SliceSampler
from torchrl.modules import QMixer, QValueModule, VDNMixer
from torchrl.objectives import QMixerLoss, ValueEstimators

from marl.dqn import QLearner
from marl.envs import GROUP
from marl.exploration import EGreedy
from marl.recurrent import IN_KEYS, LAST_ACTION_KEY, OUT_KEYS, MultiAgentGRUQNet, OneHotAction, RecurrentTransforms

TRAJ_KEY = ("collector", "traj_ids")


class ValueDecompositionLearner(QLearner):
    def _build(self) -> None:
        cfg, source = self.cfg, self.source
        if not source.multi_agent:
            raise ValueError(f"algo={cfg.name}: needs a multi-agent env (PettingZoo); got env={source.name}")
        if not source.discrete:
            raise ValueError(f"algo={cfg.name}: needs discrete actions; this env has {source.actions_text()}")
        if cfg.name == "qmix" and source.state_shape is None:
            raise ValueError(f"algo=qmix: the mixer needs the env's state(); env={source.name} has none (use algo=vdn)")
        n, n_actions = source.n_agents, source.action_spec.n
        spec = source.group_action_spec()
        self.net = MultiAgentGRUQNet(
            source.observation_shape[-1], n_actions, n, list(cfg.num_cells), cfg.gru_hidden, cfg.agent_id_input
        )
        self.memory = RecurrentTransforms(n, cfg.gru_hidden, n_actions)
        q_values = TensorDictModule(self.net, in_keys=IN_KEYS, out_keys=OUT_KEYS)
        greedy = QValueModule(
            action_value_key=(GROUP, "action_value"),
            out_keys=[(GROUP, "action"), (GROUP, "action_value"), (GROUP, "chosen_action_value")],
            spec=Composite({GROUP: Composite({"action": spec}, shape=(n,))}),
            action_space=None,
        )
        self.qnet = TensorDictSequential(q_values, greedy)
        remember = TensorDictModule(OneHotAction(n_actions), [(GROUP, "action")], [("next", *LAST_ACTION_KEY)])
        self.actor = TensorDictSequential(self.qnet, remember)
        self.exploration = EGreedy(
            spec, float(cfg.eps_init), float(cfg.eps_end), cfg.eps_frames, action_key=(GROUP, "action")
        )
        self.explorer = TensorDictSequential(self.qnet, self.exploration, remember)
        if cfg.name == "qmix":
            mixer = QMixer(source.state_shape, cfg.mixing_embed_dim, n, device="cpu")
            self.mixer = TensorDictModule(mixer, [(GROUP, "chosen_action_value"), "state"], ["chosen_action_value"])
        else:
            self.mixer = TensorDictModule(
                VDNMixer(n, device="cpu"), [(GROUP, "chosen_action_value")], ["chosen_action_value"]
            )
        self.loss = QMixerLoss(self.qnet, self.mixer, delay_value=True, loss_function="l2", action_space=spec)
        self.loss.set_keys(
            action_value=(GROUP, "action_value"),
            local_value=(GROUP, "chosen_action_value"),
            global_value="chosen_action_value",
            action=(GROUP, "action"),
        )
        if cfg.value_estimator == "td_lambda":  # over the time dimension of each [batch, seq_len] sample
            self.loss.make_value_estimator(ValueEstimators.TDLambda, gamma=cfg.gamma, lmbda=cfg.lmbda)
        else:
            self.loss.make_value_estimator(ValueEstimators.TD0, gamma=cfg.gamma)
        self.target = self._target_updater()
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=cfg.lr)
        self.reward_sum, self.reward_count = 0.0, 0
        self.buffer = TensorDictReplayBuffer(
            storage=LazyTensorStorage(cfg.buffer_size),
            # cache_values: the trajectory boundaries are found once per extend, not once per sample
            # (each scans the whole storage); the cache is dropped whenever the storage changes.
            sampler=SliceSampler(slice_len=cfg.seq_len, traj_key=TRAJ_KEY, strict_length=True, cache_values=True),
            batch_size=cfg.batch_size * cfg.seq_len,
        )

    def _env_transforms(self) -> RecurrentTransforms:
        return self.memory

    def _policy_memory(self) -> dict[Any, torch.Tensor]:
        return self.memory.zeros()

    def _collection_policy(self) -> TensorDictModule:
        return self.explorer

    def _greedy_actor(self) -> TensorDictModule:
        return self.actor

    # No collector-side random frames: a random policy would not write the hidden state and last
    # action the recurrent network carries. eps_init=1 explores uniformly at the start instead.

    def _team_reward(self, batch: TensorDictBase) -> torch.Tensor:
        rewards = batch["next", GROUP, "reward"]  # [*B, agents, 1]
        team = rewards.mean(-2) if self.cfg.team_reward == "mean" else rewards.sum(-2)
        return team * self.cfg.reward_scale

    def _learn(self, batch: TensorDictBase) -> dict[str, float]:
        cfg = self.cfg
        batch = batch.exclude(("next", GROUP, "episode_reward"), (GROUP, "episode_reward"))
        batch.set(("next", "reward"), self._team_reward(batch))
        # Worker-major, so each worker's steps stay in time order for the slice sampler.
        flat = batch.reshape(-1)
        self.buffer.extend(flat)
        self.reward_sum += flat["next", "reward"].sum().item()
        self.reward_count += flat.numel()
        self.exploration.step(flat.numel())
        stats = {"epsilon": self.exploration.eps.item()}
        if self.frames_done < cfg.init_random_frames or len(self.buffer) < 4 * cfg.batch_size * cfg.seq_len:
            return stats
        # One draw per step. One draw of the round's steps x batch sequences has the same
        # distribution and takes 8-19 % off a round (docs/performance.md), but the
        # sampler's random numbers come in another order, so the published VDN and QMIX rows would
        # not reproduce until they are retrained with it.
        losses = []
        for _ in range(max(1, flat.numel() // cfg.train_every)):
            sample = self.buffer.sample().reshape(cfg.batch_size, cfg.seq_len)
            if cfg.reward_center:
                sample.set(("next", "reward"), sample["next", "reward"] - self.reward_sum / self.reward_count)
            with self.net.sequence_mode():
                losses.append(self._q_step(self.loss(sample)["loss"]))
        return {**stats, "loss": sum(losses) / len(losses)}

    def _state(self) -> dict[str, Any]:
        return {**super()._state(), "reward_sum": self.reward_sum, "reward_count": self.reward_count}

    def _load_state(self, state: dict[str, Any]) -> None:
        super()._load_state(state)
        self.reward_sum, self.reward_count = state["reward_sum"], state["reward_count"]
