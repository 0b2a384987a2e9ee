# Gymnasium's CartPole-v1, the sanity task for the learners.
defaults:
  - cartpole_schema
  - _self_

name: cartpole
