# @package _global_
# Chosen: cartpole_dqn's, set by hand (no search). A search: docs/sweeps.md.
defaults:
  - cartpole_dqn
