# The ring with several AVs, as a PettingZoo ParallelEnv; all AVs share the team reward.
defaults:
  - ring_schema
  - _self_

name: ring_multi
length: 260.0
num_vehicles: 22
num_avs: 3
noise: 0.2
warmup_s: 75.0
horizon_s: 300.0
length_range: null
action: continuous
accel_penalty: 0.1
