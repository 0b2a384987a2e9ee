"""DQN, Double DQN and Dueling DQN from TorchRL's parts.

collector -> TensorDictReplayBuffer -> DQNLoss (double optional) -> Adam -> HardUpdate (or SoftUpdate),
with EGreedyModule (marl.exploration.EGreedy) exploring. ``algo.dueling`` swaps the MLP for DuelingMlpDQNet and combines
freely with ``algo.double``.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.modules import QValueActor
from torchrl.objectives import DQNLoss, HardUpdate, SoftUpdate

from marl.exploration import EGreedy
from marl.learner import TorchRLLearner
from marl.networks import dueling_q_net, mlp


class QLearner(TorchRLLearner):
    """What DQN and the value-decomposition learners share: a gradient step with a target network, and their state.

    Subclasses build ``loss``, ``optimizer``, ``target`` (``_target_updater()``) and ``exploration``.
    """

    off_policy = True

    def _target_updater(self) -> HardUpdate | SoftUpdate:
        """A copy of the online network every ``target_update`` steps, or with ``target_tau`` a Polyak average."""
        if self.cfg.target_tau > 0:
            return SoftUpdate(self.loss, tau=self.cfg.target_tau)
        return HardUpdate(self.loss, value_network_update_interval=self.cfg.target_update)

    def _q_step(self, loss: torch.Tensor) -> float:
        self.optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.loss.parameters(), self.cfg.grad_clip)
        self.optimizer.step()
        self.target.step()
        self.updates_done += 1
        return loss.item()

    def _state(self) -> dict[str, Any]:
        return {
            "loss": self.loss.state_dict(),  # the Q-network(s), the mixer if any, and their target copies
            "optimizer": self.optimizer.state_dict(),
            "exploration": self.exploration.state_dict(),
            "target_update_counter": getattr(self.target, "counter", 0),  # SoftUpdate keeps no count
        }

    def _load_state(self, state: dict[str, Any]) -> None:
        self.loss.load_state_dict(state["loss"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.exploration.load_state_dict(state["exploration"])
        if isinstance(self.target, HardUpdate):
            self.target.counter = state["target_update_counter"]


class DQNLearner(QLearner):
    def _build(self) -> None:
        cfg, spec = self.cfg, self.source.action_spec
        if not self.source.discrete:
            actions = self.source.actions_text()
            raise ValueError(f"algo={cfg.name}: needs discrete actions; this env has {actions}")
        n_obs = self.source.observation_shape[-1]
        net = dueling_q_net(spec.n, cfg.num_cells) if cfg.dueling else mlp(n_obs, spec.n, cfg.num_cells)
        self.actor = QValueActor(net, in_keys=["observation"], spec=spec)
        self.actor(TensorDict({"observation": torch.zeros(self.source.observation_shape)}, []))  # lazy layers
        self.exploration = EGreedy(spec, float(cfg.eps_init), float(cfg.eps_end), cfg.eps_frames)
        self.loss = DQNLoss(
            self.actor, delay_value=True, double_dqn=cfg.double, loss_function=cfg.loss, action_space=spec
        )
        self.loss.make_value_estimator(gamma=cfg.gamma)
        self.target = self._target_updater()
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=cfg.lr)
        # No batch_size: a round of updates draws all its minibatches in one sample (_learn).
        self.buffer = TensorDictReplayBuffer(storage=LazyTensorStorage(cfg.buffer_size))

    def _collection_policy(self) -> TensorDictModule:
        return TensorDictSequential(self.actor, self.exploration)

    def _greedy_actor(self) -> TensorDictModule:
        return self.actor

    def _init_random_frames(self) -> int:
        return self.cfg.init_random_frames if self.frames_done == 0 else 0

    def _learn(self, batch: TensorDictBase) -> dict[str, float]:
        cfg = self.cfg
        # Only what the loss reads is stored: 6 of the collector's 16 entries, so each sample
        # gathers fewer tensors and the buffer takes less than half the memory.
        flat = batch.reshape(-1).select(*self.loss.in_keys)
        if cfg.reward_scale != 1.0:
            flat.set(("next", "reward"), flat["next", "reward"] * cfg.reward_scale)
        self.buffer.extend(flat)
        self.exploration.step(flat.numel())
        if self.frames_done < cfg.init_random_frames or len(self.buffer) < cfg.batch_size:
            return {"epsilon": self.exploration.eps.item()}
        # The round's minibatches in one draw: the sampler draws with replacement, and the
        # buffer does not change during the round, so this is the same distribution as one
        # draw per step (and, with torch's sequential CPU generator, the same indices), at
        # one storage gather per round instead of one per step.
        steps = max(1, flat.numel() // cfg.train_every)
        minibatches = self.buffer.sample(steps * cfg.batch_size).split(cfg.batch_size)
        losses = [self._q_step(self.loss(minibatch)["loss"]) for minibatch in minibatches]
        return {"loss": sum(losses) / len(losses), "epsilon": self.exploration.eps.item()}
