# @package _global_
# Chosen: by hand, a few trial runs (no search). A search: docs/sweeps.md.
# The grid world's table from random start cells, gamma 0.96 as the fuzzy rows. The world is
# deterministic, so lr 1; epsilon falls 1 -> 0.05 over 70% of the episodes. 2000 episodes cover
# 7 x 8; the 42 x 48 grid needs more: algo.episodes=30000 algo.decay_episodes=20000.
frames: 10000000
eval_every: 20000
algo:
  lr: 1.0
  gamma: 0.96
  epsilon: 1.0
  epsilon_end: 0.05
  decay_episodes: 1400
  episodes: 2000
