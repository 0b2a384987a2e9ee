# @package _global_
# Chosen: by hand, a few trial runs (no search). A search: docs/sweeps.md.
# The seed's DQN acts in {-1, +1} m/s^2 (table 4.4). Gradient steps: batch 128 every 16 frames,
# the same 8 sampled transitions per frame as the seed's batch 32 every 4, in a quarter of the
# steps. Each TorchRL DQNLoss step costs about 1.3 ms here, so per-frame or per-4-frame steps
# make training update-bound and a second worker barely helps (1.16x, 1.40x; README).
env:
  action: discrete
algo:
  batch_size: 128
  train_every: 16
