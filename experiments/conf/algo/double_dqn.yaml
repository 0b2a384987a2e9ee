# Double DQN: the target's action is chosen by the online network.
defaults:
  - dqn
  - _self_

name: double_dqn
double: true
