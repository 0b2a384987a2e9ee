# @package _global_
# Chosen: by hand, a few trial runs (no search). A search: docs/sweeps.md.
# Seed 003's avoidance Q-learning as the consensus table uses it (experiments/table_consensus.py):
# alpha 0.3, gamma 0.5, epsilon 1 -> 0.1 over 70% of 500 episodes.
frames: 100000
eval_every: 2000
algo:
  lr: 0.3
  gamma: 0.5
  epsilon: 1.0
  epsilon_end: 0.1
  decay_episodes: 350
  episodes: 500
  log_every: 20
