# Distributed learning: one PPO policy whose parameters all agents share. Needs a
# multi-agent env (env=ring_multi). Every key: marl/config.py, MultiAgentPPOConfig.
defaults:
  - shared_ppo_schema
  - _self_

name: shared_ppo
num_cells: [64, 64]
lr: 3.0e-4
gamma: 0.99
gae_lambda: 0.95
clip_epsilon: 0.2
frames_per_batch: 2048
epochs: 10
minibatch_size: 64
centralised_critic: false
critic_state: false  # the critic also sees the env's global state (needs an env with one)
