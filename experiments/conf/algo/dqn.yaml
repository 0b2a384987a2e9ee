# DQN (seed table 4.4). Every key: marl/config.py, DQNConfig. Per-task tuning: conf/tuned/.
defaults:
  - dqn_schema
  - _self_

name: dqn
double: false
dueling: false
num_cells: [128, 128, 128]
lr: 1.0e-4
gamma: 0.99
batch_size: 32
buffer_size: 1000000
target_update: 50
