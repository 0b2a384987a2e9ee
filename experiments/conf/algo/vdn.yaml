# VDN: Q_tot is the sum of the agents' Qs (TorchRL VDNMixer).
# Recurrent agents (GRU, last action as input), episodes sampled as sequences. Needs a
# multi-agent env with discrete actions (env=ring_multi env.action=discrete). Every key:
# marl/config.py, ValueDecompositionConfig.
defaults:
  - vdn_schema
  - _self_

name: vdn
num_cells: [64]
gru_hidden: 64
lr: 5.0e-4
gamma: 0.99
batch_size: 32
seq_len: 10
target_update: 200
