# @package _global_
# Chosen: the line-follower paper's table 1 (no search). A search: docs/sweeps.md.
# Seed 002, table 1, the 7 x 7 row: epsilon 0.01, alpha 0.4 -> 0.05, gamma 0.9.
algo:
  lr: 0.4
  lr_end: 0.05
  gamma: 0.9
  epsilon: 0.01
  decay_episodes: 100
  episodes: 150
  log_every: 1
frames: 1000000
eval_every: 20000
eval_seeds: [1000, 1001, 1002]
