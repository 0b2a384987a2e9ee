# Fuzzy Q-iteration on the task's model (seed 000's Run 1: triangular memberships on the env's
# cores, gamma 0.96, xi 0.05). A frame is one backed-up (core, action) pair; training stops at
# convergence. Every key: marl/config.py, FuzzyQConfig.
defaults:
  - fuzzy_q_schema
  - _self_

name: fuzzy_q
membership: triangular   # or gaussian (gaussian_width, gaussian_support)
gamma: 0.96
xi: 0.05
synchronise: true        # a faster robot dawdles so that both arrive at the same step
