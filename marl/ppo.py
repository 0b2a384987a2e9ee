"""PPO from TorchRL's parts: collector -> GAE -> ClipPPOLoss over shuffled minibatches -> Adam.

Continuous actions: a Gaussian with a state-independent scale, squashed by tanh into the
action bounds (TanhNormal). Discrete actions: a categorical over the logits.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule
from tensordict.nn.distributions import AddStateIndependentNormalScale
from torch import nn
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.data.replay_buffers.samplers import SamplerWithoutReplacement
from torchrl.modules import ProbabilisticActor, TanhNormal, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from marl.learner import TorchRLLearner
from marl.networks import mlp, refuse_continuous_options_on_discrete, scale_output_layer, set_output_bias, tanh_preimage


class PPOLearner(TorchRLLearner):
    reward_key: Any = ("next", "reward")

    def _networks(self) -> tuple[ProbabilisticActor, TensorDictModule]:
        """The actor and the critic; the multi-agent learners override this."""
        cfg, spec = self.cfg, self.source.action_spec
        n_obs = self.source.observation_shape[-1]
        if self.source.discrete:
            refuse_continuous_options_on_discrete(cfg, self.source)
            head = mlp(n_obs, spec.n, cfg.num_cells)
            scale_output_layer(head, cfg.init_policy_scale)
            logits = TensorDictModule(head, ["observation"], ["logits"])
            actor = ProbabilisticActor(
                logits,
                in_keys=["logits"],
                spec=spec,
                distribution_class=torch.distributions.Categorical,
                return_log_prob=True,
            )
        else:
            n_act = spec.shape[-1]
            head = mlp(n_obs, n_act, cfg.num_cells)
            scale_output_layer(head, cfg.init_policy_scale)
            if cfg.init_action is not None:
                set_output_bias(
                    head, tanh_preimage(cfg.init_action, spec.space.low, spec.space.high, "algo.init_action")
                )
            body = nn.Sequential(
                head,
                AddStateIndependentNormalScale(n_act, init_value=cfg.init_log_std),
            )
            params = TensorDictModule(body, ["observation"], ["loc", "scale"])
            actor = ProbabilisticActor(
                params,
                in_keys=["loc", "scale"],
                spec=spec,
                distribution_class=TanhNormal,
                distribution_kwargs={"low": spec.space.low, "high": spec.space.high},
                return_log_prob=True,
            )
        critic = ValueOperator(mlp(n_obs, 1, cfg.num_cells), in_keys=["observation"])
        probe = TensorDict({"observation": torch.zeros(self.source.observation_shape)}, [])
        actor(probe)
        critic(probe)
        return actor, critic

    def _log_std(self) -> nn.Parameter:
        """The actor's state-independent log std (the multi-agent learners keep theirs elsewhere)."""
        return self.actor.module[0].module[1].state_independent_scale

    def _loss_options(self) -> dict[str, Any]:
        return {}

    def _configure(self, advantage: GAE, loss: ClipPPOLoss) -> None:
        """Point the advantage and the loss at the data's keys (the multi-agent ones differ)."""

    def _clip_gradients(self) -> None:
        torch.nn.utils.clip_grad_norm_(self.loss.parameters(), self.cfg.grad_clip)

    def _losses(self, minibatch: TensorDictBase) -> TensorDictBase:
        return self.loss(minibatch)

    def _build(self) -> None:
        cfg = self.cfg
        self.actor, self.critic = self._networks()
        # vectorized=True: TorchRL 0.15's GAE leaves it None, which runs the Python loop over every
        # time step, 5-10x slower on long batches (docs/performance.md); the result agrees to float rounding.
        self.advantage = GAE(
            gamma=cfg.gamma, lmbda=cfg.gae_lambda, value_network=self.critic, average_gae=False, vectorized=True
        )
        self.loss = ClipPPOLoss(
            self.actor,
            self.critic,
            clip_epsilon=cfg.clip_epsilon,
            entropy_bonus=cfg.entropy_coeff > 0,
            entropy_coeff=cfg.entropy_coeff,
            critic_coeff=cfg.critic_coeff,
            normalize_advantage=True,
            loss_critic_type=cfg.critic_loss,
            **self._loss_options(),
        )
        self._configure(self.advantage, self.loss)
        if cfg.final_log_std is not None:  # continuous actions only: _networks refused it on discrete ones
            self._log_std().requires_grad_(False)  # scheduled, not learned
        self.optimizer = torch.optim.Adam([p for p in self.loss.parameters() if p.requires_grad], lr=cfg.lr)
        self.buffer = TensorDictReplayBuffer(
            storage=LazyTensorStorage(cfg.frames_per_batch),
            sampler=SamplerWithoutReplacement(),
            batch_size=cfg.minibatch_size,
        )
        self._lr_horizon: int | None = None
        self.reward_sum, self.reward_count = 0.0, 0  # for reward centering

    def _collection_policy(self) -> TensorDictModule:
        return self.actor

    def _greedy_actor(self) -> TensorDictModule:
        return self.actor

    def train(self, frames: int, callbacks=()) -> None:
        self._lr_horizon = self.frames_done + frames  # for anneal_lr
        super().train(frames, callbacks)

    def _learn(self, batch: TensorDictBase) -> dict[str, float]:
        cfg = self.cfg
        batch = batch.clone()
        reward = batch[self.reward_key]
        if cfg.reward_center:
            self.reward_sum += reward.sum().item()
            self.reward_count += reward.numel()
            reward = reward - self.reward_sum / self.reward_count
        batch[self.reward_key] = reward * cfg.reward_scale
        if cfg.anneal_lr and self._lr_horizon:
            for group in self.optimizer.param_groups:
                group["lr"] = cfg.lr * max(0.0, 1.0 - self.frames_done / self._lr_horizon)
        if cfg.final_log_std is not None and self._lr_horizon:
            # The std the next batch is collected with; the loss sees the one this batch was collected with.
            done = min(1.0, self.frames_done / self._lr_horizon)
            next_log_std = cfg.init_log_std + (cfg.final_log_std - cfg.init_log_std) * done
        else:
            next_log_std = None
        actor_held = self.frames_done <= cfg.critic_warmup_frames  # frames_done already counts this batch
        totals: dict[str, float] = {}
        count = 0
        for _ in range(cfg.epochs):
            with torch.no_grad():
                self.advantage(batch)
            self.buffer.empty()
            self.buffer.extend(batch.reshape(-1))
            for minibatch in self.buffer:
                losses = self._losses(minibatch)
                loss = losses["loss_critic"]
                if not actor_held:
                    loss = loss + losses["loss_objective"] + losses.get("loss_entropy", 0.0)
                self.optimizer.zero_grad()
                loss.backward()
                self._clip_gradients()
                self.optimizer.step()
                self.updates_done += 1
                count += 1
                for key in ("loss_objective", "loss_critic", "entropy", "kl_approx"):
                    if key in losses.keys():
                        totals[key] = totals.get(key, 0.0) + losses[key].mean().item()
        if next_log_std is not None:
            with torch.no_grad():
                self._log_std().fill_(next_log_std)
        return {key: value / count for key, value in totals.items()}

    def _state(self) -> dict[str, Any]:
        return {
            "loss": self.loss.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "reward_sum": self.reward_sum,
            "reward_count": self.reward_count,
        }

    def _load_state(self, state: dict[str, Any]) -> None:
        self.loss.load_state_dict(state["loss"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.reward_sum, self.reward_count = state["reward_sum"], state["reward_count"]
