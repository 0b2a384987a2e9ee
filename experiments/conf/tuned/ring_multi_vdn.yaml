# @package _global_
# Chosen: by hand, trial runs (no search). A search: docs/sweeps.md.
# Value decomposition for the 3 AVs of env=ring_multi. Three accelerations {-1, 0, +1} m/s^2
# (discrete_levels=3): with the seed's {-1, +1} an AV cannot hold a speed, only alternate.
# Training starts after the 300 s IDM warm-up the evaluation uses; rewards are scaled by 0.1
# so Q-values stay near 40 instead of 400 (gamma 0.99).
env:
  action: discrete
  discrete_levels: 3
  warmup_s: 300.0
algo:
  reward_scale: 0.1
  frames_per_batch: 1000
  train_every: 10
  eps_frames: 60000
  init_random_frames: 5000
collector:
  workers: 2
frames: 200000
eval_every: 25000
eval_seeds: [1000, 1001]
checkpoint_every: 50000
