# @package _global_
# Chosen: the warehouse paper's settings (no search). A search: docs/sweeps.md.
# Seed 001: 10,000 episodes from random free cells, lr 0.9, gamma 0.9, greedy 90% of the time.
frames: 10000000
eval_every: 100000
