# The ring with several AVs, as a PettingZoo ParallelEnv; all AVs share the team reward.
# Every other key is env/ring's.
defaults:
  - ring
  - _self_

name: ring_multi
num_avs: 3
