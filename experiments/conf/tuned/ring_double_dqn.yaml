# @package _global_
defaults:
  - ring_dqn
