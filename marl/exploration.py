"""ε-greedy exploration whose annealing costs microseconds per batch, with TorchRL's ε bit for bit."""

from __future__ import annotations

import numpy as np
from torchrl.modules import EGreedyModule


class EGreedy(EGreedyModule):
    """TorchRL's EGreedyModule, its annealing run on float32 scalars instead of tensors.

    EGreedyModule.step(frames) takes one float32 step of ε per frame, each a few tensor ops:
    23 µs per frame on this project's machine, 8 % of a DQN training frame (docs/performance.md).
    The same float32 recurrence on NumPy scalars gives the same ε after every call, so runs
    reproduce the trajectories they gave before, in 0.3 µs per frame. (A closed form would be
    cheaper still, but TorchRL's float32 steps drift from the straight line: after 30,000 of
    50,000 frames it reads 0.41057 where the line says 0.41100, and a different ε flips some
    exploring actions.) The state is EGreedyModule's ``eps`` buffer, so checkpoints load either way.
    """

    def step(self, frames: int = 1) -> None:
        end = np.float32(self.eps_end.item())
        decay = np.float32(np.float32(self.eps_init.item()) - end) / np.float32(self.annealing_num_steps)
        eps = np.float32(self.eps.item())
        for _ in range(frames):
            if eps == end:
                break
            eps = max(end, np.float32(eps - decay))
        self.eps.data.fill_(float(eps))
