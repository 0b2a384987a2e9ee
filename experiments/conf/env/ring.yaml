# The 22-vehicle ring with one AV (seed 004, chapter 4). Every key: sumo_nets/ring/config.py.
defaults:
  - ring_schema
  - _self_

name: ring
length: 260.0
num_vehicles: 22
num_avs: 1
noise: 0.2
warmup_s: 75.0
horizon_s: 300.0
length_range: null
action: continuous
accel_penalty: 0.1
