"""ε-greedy exploration whose annealing costs one tensor op per batch, not one per frame."""

from __future__ import annotations

import torch
from torchrl.modules import EGreedyModule


class LinearEGreedy(EGreedyModule):
    """TorchRL's EGreedyModule, annealed by ``frames`` in one step.

    EGreedyModule.step(frames) loops over the frames in Python, one tensor op each: 23 µs per
    frame on this project's machine, 8 % of a DQN training frame (docs/performance.md). Its
    float32 steps also round: after 30,000 of 50,000 annealing frames it reads 0.4106 where the
    schedule says 0.4110. One step per batch follows the linear schedule to float rounding.
    The state (the ``eps`` buffer) is EGreedyModule's, so checkpoints load either way.
    """

    def step(self, frames: int = 1) -> None:
        decay = frames * (self.eps_init - self.eps_end) / self.annealing_num_steps
        self.eps.data.copy_(torch.maximum(self.eps_end, self.eps - decay))
