# @package _global_
# Chosen: copied from CleanRL's published DQN settings (no search here). A search: docs/sweeps.md.
# CleanRL's DQN settings for CartPole-v1 (SPEC.md), on the same learner.
algo:
  num_cells: [120, 84]
  lr: 2.5e-4
  buffer_size: 10000
  batch_size: 128
  target_update: 50
  train_every: 10
  frames_per_batch: 100
  eps_frames: 100000
  init_random_frames: 10000
frames: 200000
eval_every: 20000
