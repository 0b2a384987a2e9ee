# @package _global_
# Chosen: CleanRL's published DQN settings for CartPole-v1 (SPEC.md), on the same learner; no search
# here (a search: docs/sweeps.md). Its budget too: 500,000 frames, epsilon decaying over the first
# half. At 200,000 frames (epsilon over 100,000) the final policy scored 447 over seeds 0-9; with
# CleanRL's budget it holds 500 from 250,000 frames on.
algo:
  num_cells: [120, 84]
  lr: 2.5e-4
  buffer_size: 10000
  batch_size: 128
  target_update: 50
  train_every: 10
  frames_per_batch: 100
  eps_frames: 250000
  init_random_frames: 10000
frames: 500000
eval_every: 50000
