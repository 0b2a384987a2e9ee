# @package _global_
# Chosen: copied from CleanRL's published PPO settings (no search here). A search: docs/sweeps.md.
# CleanRL's PPO settings for CartPole-v1 (SPEC.md), on the same learner.
algo:
  num_cells: [64, 64]
  lr: 2.5e-4
  anneal_lr: true
  frames_per_batch: 512
  epochs: 4
  minibatch_size: 128
  entropy_coeff: 0.01
frames: 200000
eval_every: 20000
