# @package _global_
# Chosen: ring_dqn's, set by hand (no search). A search: docs/sweeps.md.
defaults:
  - ring_dqn
