# QMIX: a monotonic mixer of the agents' Qs, conditioned on the env's state() (TorchRL QMixer).
# Recurrent agents (GRU, last action as input), episodes sampled as sequences. Needs a
# multi-agent env with discrete actions (env=ring_multi env.action=discrete). Every key:
# marl/config.py, ValueDecompositionConfig.
defaults:
  - qmix_schema
  - _self_

name: qmix
num_cells: [64]
gru_hidden: 64
lr: 5.0e-4
gamma: 0.99
batch_size: 32
seq_len: 10
target_update: 200
