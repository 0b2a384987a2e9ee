# Dueling DQN (value and advantage heads). Combine with double: algo=dueling_dqn algo.double=true
defaults:
  - dqn
  - _self_

name: dueling_dqn
dueling: true
